// The character at its bind pose as one vertex soup: every mesh instance's vertices in model
// space with their influences expressed as skeleton nodes (rigid parts get weight 1 on their
// node). The bake stages all read this.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sweepskin/export.h"
#include "sweepskin/scene.h"

namespace sweepskin::baker {

constexpr int kMaxInfluences = 8;

struct BindMesh {
    std::vector<glm::vec3> positions;  // model space at the bind pose
    std::vector<glm::vec3> normals;
    std::vector<std::array<int32_t, kMaxInfluences>> nodes;  // -1 for unused slots
    std::vector<std::array<float, kMaxInfluences>> weights;
    std::vector<std::array<uint32_t, 3>> triangles;       // indices into positions
    std::vector<uint32_t> surface;                        // per vertex: index into `surfaces`
    std::vector<std::pair<uint32_t, uint32_t>> surfaces;  // (instance, primitive) of each surface
    // Per vertex: its connected piece of surface (triangles joined through shared or coincident
    // vertices of one primitive), numbered by first vertex. Shells of a segmented character and
    // layered clothing are separate pieces; a primitive without triangles (a point cloud) is one.
    std::vector<uint32_t> piece;
    // Per vertex: the node its piece follows wholly where every vertex of the piece is weighted to
    // that one node (a rigid part: an armour plate, a robot's shell, a mesh parented to a bone),
    // which skinning moves exactly rigidly; else -1.
    std::vector<int32_t> rigid_node;
    std::vector<glm::mat4> bind_models;  // per skeleton node
    glm::vec3 min{0.0f}, max{0.0f};
    float height = 0.0f;  // largest extent of the bounding box

    // Sum of the vertex's weights on nodes for which `in_set[node]` is true.
    float weight_on(size_t vertex, const std::vector<char>& in_set) const;
};

// Which bind pose the meshes are skinned into where a scene's skins disagree on it.
enum class BindSkeleton {
    shared,    // set_bind_pose: one skeleton, as the sweep rig binds (what the bake fits)
    each_skin  // set_bind_pose_per_skin: every mesh as modelled (a glTF read as a scan)
};

// Vertices are numbered instance by instance, primitive by primitive, as Scene stores them.
SWEEPSKIN_BAKER_API BindMesh make_bind_mesh(const Scene& scene,
                                            BindSkeleton skeleton = BindSkeleton::shared);

}  // namespace sweepskin::baker
