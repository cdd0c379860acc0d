// Joint-local transforms: translation, rotation, scale, composed as glTF does (T * R * S).
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sweepskin/export.h"

namespace sweepskin {

struct Transform {
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // unit quaternion (w, x, y, z in glm's order)
    glm::vec3 scale{1.0f};
};

// T * R * S as a column-major matrix.
SWEEPSKIN_RUNTIME_API glm::mat4 to_matrix(const Transform& t);

// Splits an affine matrix into T * R * S. Shear is dropped; a negative determinant is put into
// the scale's x. Returns false (and the closest TRS it found) when the matrix is not affine or
// is singular.
SWEEPSKIN_RUNTIME_API bool decompose(const glm::mat4& m, Transform* out);

}  // namespace sweepskin
