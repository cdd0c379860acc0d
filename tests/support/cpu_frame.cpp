#include "cpu_frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin::testing {

Character character_in(const SweepAsset& asset, const SweepRig* rig, const ScenePose& pose,
                       Deformer deformer) {
    Character c;
    c.asset = &asset;
    c.rig = std::shared_ptr<const SweepRig>(std::shared_ptr<const SweepRig>(), rig);
    c.deformer = deformer;
    c.pose = pose;
    c.shape = make_sweep_shape(asset);
    return c;
}

Vertices deform_on_cpu(const Character& character, const SweepState* frame) {
    const size_t n = vertex_count(character.asset->scene);
    std::vector<glm::vec3> both(2 * n);
    EXPECT_TRUE(deform_character(character, frame, planar_layout(character.asset->scene),
                                 both.data(), both.size() * sizeof(glm::vec3)));
    return {std::vector<glm::vec3>(both.begin(), both.begin() + ptrdiff_t(n)),
            std::vector<glm::vec3>(both.begin() + ptrdiff_t(n), both.end()),
            {}};
}

Vertices deform_with_tangents(const Character& character, const SweepState* frame) {
    struct Record {
        glm::vec3 position, normal;
        glm::vec4 tangent;
    };
    static_assert(sizeof(Record) == 40);
    const Scene& scene = character.asset->scene;
    std::vector<Record> records(vertex_count(scene), Record{{}, {}, glm::vec4(0.0f)});
    EXPECT_TRUE(deform_character(character, frame,
                                 interleaved_layout(scene, sizeof(Record), 0, 12, 24),
                                 records.data(), records.size() * sizeof(Record)));
    Vertices out;
    for (const Record& r : records)
        out.positions.push_back(r.position), out.normals.push_back(r.normal),
            out.tangents.push_back(r.tangent);
    return out;
}

std::vector<glm::vec4> uv_tangents(const std::vector<glm::vec3>& positions,
                                   const std::vector<glm::vec3>& normals,
                                   const std::vector<glm::vec2>& uvs,
                                   const std::vector<uint32_t>& indices) {
    std::vector<glm::vec3> along_u(positions.size(), glm::vec3(0.0f)),
        along_v(positions.size(), glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const uint32_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
        const glm::vec3 e1 = positions[b] - positions[a], e2 = positions[c] - positions[a];
        const glm::vec2 d1 = uvs[b] - uvs[a], d2 = uvs[c] - uvs[a];
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (std::abs(det) < 1e-12f) continue;
        // dP/du and dP/dv of the triangle, weighted by its area (|e1 x e2| / |det| times det).
        const float area = glm::length(glm::cross(e1, e2));
        const glm::vec3 du = (e1 * d2.y - e2 * d1.y) / det, dv = (e2 * d1.x - e1 * d2.x) / det;
        for (uint32_t v : {a, b, c}) along_u[v] += area * du, along_v[v] += area * dv;
    }
    std::vector<glm::vec4> out(positions.size(), glm::vec4(0.0f));
    for (size_t v = 0; v < positions.size(); ++v) {
        const glm::vec3 n = normals[v];
        const glm::vec3 t = along_u[v] - glm::dot(along_u[v], n) * n;
        if (glm::length(t) < 1e-12f) continue;
        const float w = glm::dot(glm::cross(n, t), along_v[v]) < 0.0f ? -1.0f : 1.0f;
        out[v] = glm::vec4(glm::normalize(t), w);
    }
    return out;
}

void add_uv_tangents(SweepAsset& asset) {
    for (Mesh& mesh : asset.scene.meshes)
        for (Primitive& p : mesh.primitives) {
            if (p.uvs.size() != p.positions.size() || !p.tangents.empty()) continue;
            p.tangents = uv_tangents(p.positions, p.normals, p.uvs, p.indices);
            for (size_t v = 0; v < p.tangents.size(); ++v) {
                if (p.tangents[v] != glm::vec4(0.0f)) continue;
                const glm::vec3 n = p.normals[v];
                const glm::vec3 any =
                    std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
                p.tangents[v] = glm::vec4(glm::normalize(glm::cross(n, any)), 1.0f);
            }
        }
}

std::shared_ptr<SweepRig> rig_of(const SweepAsset& asset) {
    std::string error;
    std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    EXPECT_TRUE(rig) << error;
    return rig ? rig : std::make_shared<SweepRig>();
}

}  // namespace sweepskin::testing
