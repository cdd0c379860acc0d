// Tangents (glTF's TANGENT: xyz along the texture's u, w the bitangent's sign) through every
// deformer: skinning and dual quaternions carry them through the matrix whose cofactor takes the
// normal, morph targets move them, and the sweep turns them with the surface it makes, as the
// surface's own UVs say a tangent lies there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "cpu_frame.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/dual_quaternion_skinning.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/limb_motion.h"
#include "sweepskin/skinning.h"

namespace sweepskin {
namespace {

constexpr size_t kVertices = 7;  // a four-lane step and a tail of three

struct Streams {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec4> tangents;
};

// kVertices vertices with unit normals and unit tangents perpendicular to them.
Streams rest_streams() {
    Streams s;
    for (size_t i = 0; i < kVertices; ++i) {
        const float a = 0.7f * float(i);
        const glm::vec3 n = glm::normalize(glm::vec3(std::cos(a), std::sin(a), 0.3f * a - 0.5f));
        const glm::vec3 t = glm::normalize(glm::cross(n, glm::vec3(0.2f, 1.0f, 0.4f)));
        s.positions.push_back(glm::vec3(a, 1.0f - a, 0.5f * a));
        s.normals.push_back(n);
        s.tangents.push_back(glm::vec4(t, i % 2 ? -1.0f : 1.0f));
    }
    return s;
}

// Runs `job` (its joints set) with four influences per vertex from the rest streams into `out`.
template <typename Job>
void run_on(Job& job, const std::vector<uint16_t>& indices, const std::vector<float>& weights,
            const Streams& in, Streams& out) {
    job.joint_indices = indices;
    job.joint_weights = weights;
    job.vertex_count = kVertices;
    job.in_positions = {&in.positions[0].x, sizeof(glm::vec3)};
    job.in_normals = {&in.normals[0].x, sizeof(glm::vec3)};
    job.in_tangents = {&in.tangents[0].x, sizeof(glm::vec4)};
    out = {std::vector<glm::vec3>(kVertices), std::vector<glm::vec3>(kVertices),
           std::vector<glm::vec4>(kVertices)};
    job.out_positions = {&out.positions[0].x, sizeof(glm::vec3)};
    job.out_normals = {&out.normals[0].x, sizeof(glm::vec3)};
    job.out_tangents = {&out.tangents[0].x, sizeof(glm::vec4)};
    ASSERT_TRUE(job.run());
}

void expect_unit_and_perpendicular(const Streams& out) {
    for (size_t i = 0; i < kVertices; ++i) {
        EXPECT_NEAR(glm::length(glm::vec3(out.tangents[i])), 1.0f, 1e-5f) << i;
        EXPECT_NEAR(glm::dot(glm::vec3(out.tangents[i]), out.normals[i]), 0.0f, 1e-5f) << i;
    }
}

// A scaled, sheared and rotated joint and a mirroring one: every vertex's tangent is its blended
// matrix times the rest tangent, unit, and its w flips where the blend mirrors; in place too.
TEST(Tangents, SkinningCarriesThemThroughTheBlendedMatrix) {
    glm::mat4 a = glm::rotate(glm::mat4(1.0f), 0.6f, glm::vec3(0.3f, 0.2f, 1.0f));
    a = glm::scale(a, glm::vec3(2.0f, 1.0f, 0.5f));
    a[1][0] = 0.4f;  // shear
    a[3] = glm::vec4(1, 2, 3, 1);
    const glm::mat4 mirror = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
    const std::vector<glm::mat4> joints = {a, mirror};
    std::vector<uint16_t> indices;
    std::vector<float> weights;
    for (size_t i = 0; i < kVertices; ++i) {
        // Vertex 3 follows the mirror alone, the others blend.
        const float w = i == 3 ? 0.0f : 0.2f + 0.1f * float(i % 3);
        indices.insert(indices.end(), {0, 1, 0, 0});
        weights.insert(weights.end(), {w, 1.0f - w, 0.0f, 0.0f});
    }
    const Streams in = rest_streams();
    Streams out;
    SkinningJob job;
    job.joint_matrices = joints;
    run_on(job, indices, weights, in, out);
    expect_unit_and_perpendicular(out);
    for (size_t i = 0; i < kVertices; ++i) {
        const glm::mat3 m =
            glm::mat3(joints[0]) * weights[4 * i] + glm::mat3(joints[1]) * weights[4 * i + 1];
        const glm::vec3 expected = glm::normalize(m * glm::vec3(in.tangents[i]));
        EXPECT_LT(glm::length(glm::vec3(out.tangents[i]) - expected), 1e-5f) << i;
        const float sign = glm::determinant(m) < 0.0f ? -1.0f : 1.0f;
        EXPECT_EQ(out.tangents[i].w, sign * in.tangents[i].w) << i;
    }
    // In place (the outputs are the inputs), as the character job skins morphed vertices.
    Streams inout = in;
    job.in_positions = {&inout.positions[0].x, sizeof(glm::vec3)};
    job.in_normals = {&inout.normals[0].x, sizeof(glm::vec3)};
    job.in_tangents = {&inout.tangents[0].x, sizeof(glm::vec4)};
    job.out_positions = {&inout.positions[0].x, sizeof(glm::vec3)};
    job.out_normals = {&inout.normals[0].x, sizeof(glm::vec3)};
    job.out_tangents = {&inout.tangents[0].x, sizeof(glm::vec4)};
    ASSERT_TRUE(job.run());
    EXPECT_EQ(inout.tangents, out.tangents);
    // Tangents need normals.
    job.in_normals = {}, job.out_normals = {};
    EXPECT_FALSE(job.validate());
}

// Rigid joints: the dual quaternion blend rotates the tangent as it rotates the normal.
TEST(Tangents, DualQuaternionsRotateThem) {
    const std::vector<glm::mat4> matrices = {
        glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(0, 0, 1)),
        glm::rotate(glm::mat4(1.0f), 1.1f, glm::vec3(1, 0, 0))};
    std::vector<DualQuaternion> joints(2);
    ASSERT_TRUE(to_dual_quaternions(matrices, joints));
    std::vector<uint16_t> indices;
    std::vector<float> weights;
    for (size_t i = 0; i < kVertices; ++i) {
        indices.insert(indices.end(), {0, 1, 0, 0});
        weights.insert(weights.end(), {i == 0 ? 1.0f : 0.5f, i == 0 ? 0.0f : 0.5f, 0.0f, 0.0f});
    }
    const Streams in = rest_streams();
    Streams out;
    DualQuaternionSkinningJob job;
    job.joint_dual_quaternions = joints;
    run_on(job, indices, weights, in, out);
    expect_unit_and_perpendicular(out);
    const glm::vec3 rotated = glm::mat3(matrices[0]) * glm::vec3(in.tangents[0]);
    EXPECT_LT(glm::length(glm::vec3(out.tangents[0]) - rotated), 1e-5f);
    for (size_t i = 0; i < kVertices; ++i) EXPECT_EQ(out.tangents[i].w, in.tangents[i].w);
}

// A rigid triangle with a morph target that turns its tangents: the weighted delta, renormalized,
// in the caller's interleaved layout; the bytes of a primitive without tangents stay as they were.
TEST(Tangents, MorphTargetsMoveThemAndOnlyWhereThePrimitiveHasThem) {
    SweepAsset asset;
    Scene& s = asset.scene;
    s.skeleton.parents = {-1};
    s.skeleton.names = {"root"};
    s.skeleton.rest.resize(1);
    s.source_nodes = {0};
    Primitive p;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    p.normals.assign(3, glm::vec3(0, 0, 1));
    p.tangents.assign(3, glm::vec4(1, 0, 0, -1));
    p.indices = {0, 1, 2};
    p.targets = {{{}, {}, std::vector<glm::vec3>(3, glm::vec3(-1, 1, 0))}};
    Primitive bare = p;
    bare.tangents.clear(), bare.targets = {{}};
    s.meshes = {{"m", {p, bare}, {0.0f}}};
    s.instances = {{0, 0, -1, 0, 1}};
    s.rest_weights = {0.0f};
    Character character;
    std::string error;
    ASSERT_TRUE(make_character(asset, nullptr, Deformer::lbs, &character, &error)) << error;
    character.pose.weights = {0.5f};
    ASSERT_TRUE(update_character(character, nullptr));
    constexpr float kUntouched = 7.0f;
    std::vector<float> buffer(6 * 10, kUntouched);
    ASSERT_TRUE(deform_character(character, nullptr, interleaved_layout(s, 40, 0, 12, 24),
                                 buffer.data(), buffer.size() * sizeof(float)));
    for (size_t v = 0; v < 3; ++v) {
        const float* t = &buffer[10 * v + 6];
        EXPECT_NEAR(t[0], std::sqrt(0.5f), 1e-6f);  // (1, 0) + 0.5 (-1, 1), renormalized
        EXPECT_NEAR(t[1], std::sqrt(0.5f), 1e-6f);
        EXPECT_EQ(t[2], 0.0f);
        EXPECT_EQ(t[3], -1.0f);
        for (size_t k = 6; k < 10; ++k) EXPECT_EQ(buffer[10 * (3 + v) + k], kUntouched);
    }
}

// The angle (degrees) between two directions.
float degrees_between(const glm::vec3& a, const glm::vec3& b) {
    return glm::degrees(
        std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

float percentile(std::vector<float> v, float p) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0f : v[std::min(v.size() - 1, size_t(p * float(v.size())))];
}

// mannequiny with tangents from its UVs, an arm bent and twisted and a leg flexed: on the limbs,
// the sweep's tangents lie where the posed surface's UVs put them (the tangents uv_tangents makes
// of the sweep's own output, as it made the rest tangents of the rest mesh), much nearer than
// the skinning's tangents, which turn with the bones rather than with the sweep's surface.
TEST(Tangents, TheSweepTurnsThemWithItsSurface) {
    Scene scene;
    std::string error;
    ASSERT_TRUE(gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/mannequiny.glb", &scene, &error))
        << error;
    SweepAsset asset;
    baker::BakeReport report;
    ASSERT_TRUE(baker::bake(scene, {}, &asset, &report, &error)) << error;
    testing::add_uv_tangents(asset);
    const std::shared_ptr<SweepRig> rig = testing::rig_of(asset);
    ScenePose pose = make_pose(asset.scene);
    set_bind_pose(asset.scene, pose);
    std::vector<bool> on_limb(vertex_count(asset.scene), false);
    for (size_t l = 0; l < asset.limbs.size(); ++l) {
        const std::string& name = asset.limbs[l].name;
        if (name == "arm_left") {
            ASSERT_TRUE(apply_limb_motion(asset, l, LimbMotion::bend, 90.0f, pose));
            ASSERT_TRUE(apply_limb_motion(asset, l, LimbMotion::twist, 90.0f, pose));
        }
        if (name == "leg_right") {
            ASSERT_TRUE(apply_limb_motion(asset, l, LimbMotion::flex, 60.0f, pose));
        }
        if (name == "arm_left" || name == "leg_right")
            for (const LimbVertex& v : asset.limbs[l].vertices) on_limb[v.vertex] = true;
    }
    Character sweep = testing::character_in(asset, rig.get(), pose, Deformer::sweep);
    SweepStatePtr frame = make_sweep_state(asset);
    ASSERT_TRUE(update_character(sweep, frame.get()));
    const testing::Vertices swept = testing::deform_with_tangents(sweep, frame.get());
    Character skin = testing::character_in(asset, nullptr, pose, Deformer::lbs);
    ASSERT_TRUE(update_character(skin, nullptr));
    const testing::Vertices skinned = testing::deform_with_tangents(skin, nullptr);

    std::vector<float> sweep_error, skin_error;
    size_t first = 0, flipped = 0;
    for (const MeshInstance& inst : asset.scene.instances)
        for (const Primitive& p : asset.scene.meshes[inst.mesh].primitives) {
            const size_t n = p.positions.size();
            const auto part = [&](const auto& v) {
                return std::vector(v.begin() + ptrdiff_t(first), v.begin() + ptrdiff_t(first + n));
            };
            const std::vector<glm::vec4> surface =
                testing::uv_tangents(part(swept.positions), part(swept.normals), p.uvs, p.indices);
            for (size_t v = 0; v < n; ++v) {
                const glm::vec4 t = swept.tangents[first + v];
                ASSERT_NEAR(glm::length(glm::vec3(t)), 1.0f, 1e-4f);
                ASSERT_NEAR(glm::dot(glm::vec3(t), swept.normals[first + v]), 0.0f, 1e-4f);
                if (!on_limb[first + v] || surface[v] == glm::vec4(0.0f)) continue;
                sweep_error.push_back(degrees_between(glm::vec3(t), glm::vec3(surface[v])));
                skin_error.push_back(
                    degrees_between(glm::vec3(skinned.tangents[first + v]), glm::vec3(surface[v])));
                flipped += t.w != surface[v].w;
            }
            first += n;
        }
    ASSERT_GT(sweep_error.size(), 300u);
    const float sweep_median = percentile(sweep_error, 0.5f),
                sweep_90 = percentile(sweep_error, 0.9f);
    const float skin_median = percentile(skin_error, 0.5f), skin_90 = percentile(skin_error, 0.9f);
    std::printf(
        "limb tangents off the posed surface's: sweep median %.2f, 90%% %.2f degrees; "
        "skinning's median %.2f, 90%% %.2f (%zu vertices, %zu flipped)\n",
        sweep_median, sweep_90, skin_median, skin_90, sweep_error.size(), flipped);
    EXPECT_LT(sweep_median, 0.5f);
    EXPECT_LT(sweep_90, 2.0f);
    EXPECT_GT(skin_90, 2.0f * sweep_90);
    EXPECT_EQ(flipped, 0u);
}

}  // namespace
}  // namespace sweepskin
