// Rest-pose mesh data shared read-only by every character that uses it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace sweepskin {

// Per-vertex displacements of one blend shape; an array is empty when the target lacks it.
struct MorphTarget {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec3> tangents;  // xyz only: a target does not change the handedness
};

struct Primitive {
    std::vector<glm::vec3> positions;  // bind space for skinned meshes, node space otherwise
    std::vector<glm::vec3> normals;    // unit length, one per position
    // TANGENT, empty when absent: xyz unit and perpendicular to the normal, w +1 or -1 (the
    // bitangent is w cross(normal, tangent.xyz)), as glTF 2.0 defines it.
    std::vector<glm::vec4> tangents;
    std::vector<glm::vec2> uvs;     // TEXCOORD_0, empty when absent
    std::vector<uint32_t> indices;  // triangle list
    // Influences per vertex: 0 for a rigid primitive (it follows its node), else 4 or 8.
    uint32_t influences = 0;
    std::vector<uint16_t> joints;  // positions.size() * influences indices into Skin::joints
    std::vector<float> weights;    // positions.size() * influences, each vertex sums to 1
    std::vector<MorphTarget> targets;
    int32_t material = -1;
};

struct Mesh {
    std::string name;
    std::vector<Primitive> primitives;
    std::vector<float> default_weights;  // one per morph target
};

struct Skin {
    std::string name;
    std::vector<int32_t> joints;           // skeleton node of each joint
    std::vector<glm::mat4> inverse_binds;  // one per joint: model space -> joint space at bind
};

}  // namespace sweepskin
