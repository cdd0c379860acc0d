#include "bind_mesh.h"

#include <algorithm>
#include <map>
#include <numeric>

namespace sweepskin::baker {

float BindMesh::weight_on(size_t vertex, const std::vector<char>& in_set) const {
    float sum = 0.0f;
    for (int k = 0; k < kMaxInfluences; ++k) {
        const int32_t node = nodes[vertex][k];
        if (node >= 0 && in_set[node]) sum += weights[vertex][k];
    }
    return sum;
}

namespace {

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
}

void join(std::vector<uint32_t>& parent, uint32_t a, uint32_t b) {
    a = find_root(parent, a), b = find_root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

std::vector<uint32_t> connected_pieces(const BindMesh& mesh) {
    std::vector<uint32_t> parent(mesh.positions.size());
    std::iota(parent.begin(), parent.end(), 0u);
    for (const auto& t : mesh.triangles) join(parent, t[0], t[1]), join(parent, t[1], t[2]);
    // A surface without triangles (a point cloud) is one piece.
    std::vector<char> has_triangles(mesh.surfaces.size(), 0);
    for (const auto& t : mesh.triangles) has_triangles[mesh.surface[t[0]]] = 1;
    std::vector<int64_t> first_of(mesh.surfaces.size(), -1);
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        if (has_triangles[mesh.surface[v]]) continue;
        int64_t& first = first_of[mesh.surface[v]];
        if (first < 0) first = v;
        join(parent, uint32_t(first), v);
    }
    // Vertices split for UV or normal seams sit at the same position in the same surface.
    std::map<std::tuple<uint32_t, float, float, float>, uint32_t> first_at;
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        const glm::vec3& p = mesh.positions[v];
        const auto [it, inserted] = first_at.try_emplace({mesh.surface[v], p.x, p.y, p.z}, v);
        if (!inserted) join(parent, it->second, v);
    }
    for (uint32_t v = 0; v < parent.size(); ++v) parent[v] = find_root(parent, v);
    return parent;
}

// Per vertex, the one node its piece follows wholly, or -1.
std::vector<int32_t> rigid_nodes(const BindMesh& mesh) {
    constexpr float kWholly = 0.999f;
    const auto sole_node = [&](uint32_t v) {
        for (int k = 0; k < kMaxInfluences; ++k)
            if (mesh.nodes[v][k] >= 0 && mesh.weights[v][k] >= kWholly) return mesh.nodes[v][k];
        return -1;
    };
    constexpr int32_t kUnseen = -2;
    std::vector<int32_t> of_piece(mesh.positions.size(), kUnseen);  // by piece id
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        int32_t& node = of_piece[mesh.piece[v]];
        const int32_t own = sole_node(v);
        node = node == kUnseen || node == own ? own : -1;
    }
    std::vector<int32_t> out(mesh.positions.size());
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) out[v] = of_piece[mesh.piece[v]];
    return out;
}

}  // namespace

BindMesh make_bind_mesh(const Scene& scene, BindSkeleton skeleton) {
    BindMesh mesh;
    ScenePose pose = make_pose(scene);
    skeleton == BindSkeleton::shared ? set_bind_pose(scene, pose)
                                     : set_bind_pose_per_skin(scene, pose);
    mesh.bind_models = pose.models;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const MeshInstance& inst = scene.instances[i];
        const Mesh& m = scene.meshes[inst.mesh];
        for (size_t p = 0; p < m.primitives.size(); ++p) {
            const Primitive& prim = m.primitives[p];
            const size_t first = mesh.positions.size(), n = prim.positions.size();
            mesh.surface.insert(mesh.surface.end(), n, uint32_t(mesh.surfaces.size()));
            mesh.surfaces.push_back({uint32_t(i), uint32_t(p)});
            mesh.positions.resize(first + n);
            mesh.normals.resize(first + n);
            deform_primitive(scene, pose, i, p, {&mesh.positions[first].x},
                             {&mesh.normals[first].x});
            for (size_t v = 0; v < n; ++v) {
                std::array<int32_t, kMaxInfluences> nodes;
                std::array<float, kMaxInfluences> weights{};
                nodes.fill(-1);
                if (inst.skin < 0) {
                    nodes[0] = inst.node, weights[0] = 1.0f;
                } else {
                    const Skin& skin = scene.skins[inst.skin];
                    for (uint32_t k = 0; k < prim.influences; ++k) {
                        nodes[k] = skin.joints[prim.joints[v * prim.influences + k]];
                        weights[k] = prim.weights[v * prim.influences + k];
                    }
                }
                mesh.nodes.push_back(nodes);
                mesh.weights.push_back(weights);
            }
            for (size_t t = 0; t + 2 < prim.indices.size(); t += 3)
                mesh.triangles.push_back({uint32_t(first + prim.indices[t]),
                                          uint32_t(first + prim.indices[t + 1]),
                                          uint32_t(first + prim.indices[t + 2])});
        }
    }
    mesh.piece = connected_pieces(mesh);
    mesh.rigid_node = rigid_nodes(mesh);
    if (!mesh.positions.empty()) {
        mesh.min = mesh.max = mesh.positions[0];
        for (const glm::vec3& p : mesh.positions)
            mesh.min = glm::min(mesh.min, p), mesh.max = glm::max(mesh.max, p);
        const glm::vec3 ext = mesh.max - mesh.min;
        mesh.height = std::max({ext.x, ext.y, ext.z});
    }
    return mesh;
}

}  // namespace sweepskin::baker
