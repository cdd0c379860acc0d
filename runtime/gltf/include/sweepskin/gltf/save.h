// Writing plain triangle meshes as a glTF 2.0 binary (.glb), for inspection in any viewer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "sweepskin/export.h"
#include "sweepskin/span.h"

namespace sweepskin::gltf {

struct MeshView {
    std::string name;                 // of its node and its mesh
    Span<const glm::vec3> positions;  // at least one, finite
    Span<const glm::vec3> normals;    // one per position, unit length
    Span<const glm::vec2> uvs;        // empty, or one per position (TEXCOORD_0)
    Span<const uint32_t> indices;     // triangles, each index < positions.size; empty: points
};

// A scene of one node per mesh at the origin, each mesh a single triangle (or point) primitive with
// one shared matte, double-sided material, POSITION bounds included. On a mesh that breaks the
// contract above returns false and sets `error` to one sentence naming the mesh.
SWEEPSKIN_GLTF_API bool save_glb(const std::vector<MeshView>& meshes, const std::string& generator,
                                 std::vector<uint8_t>* bytes, std::string* error);

}  // namespace sweepskin::gltf
