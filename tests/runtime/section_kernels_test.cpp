// The sweep's vertex kernels at their widths: eight lanes (AVX) and four (SSE2) give the same bits,
// and the scalar formulas (the fallback without SSE2) agree with them, on a synthetic character
// bent far enough that the contact plane presses its elbows, twisted, scaled and volume-keeping.
#include "section_kernels.h"
#include "section_blend.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/sweep_deformer.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

struct Posed {
    SweepAsset asset;
    std::shared_ptr<SweepRig> rig;
    ScenePose pose;
    SweepShape shape;
    SweepState state;
};

// The synthetic humanoid with its elbows bent 165 degrees, its left wrist twisted, its right arm
// scaled, keeping volume.
Posed posed_character() {
    Posed p;
    baker::BakeReport report;
    std::string error;
    EXPECT_TRUE(baker::bake(testing::make_character(), {}, &p.asset, &report, &error)) << error;
    p.rig = make_sweep_rig(p.asset, &error);
    EXPECT_TRUE(p.rig) << error;
    const Scene& scene = p.asset.scene;
    p.pose = make_pose(scene);
    set_bind_pose(scene, p.pose);
    const auto rotate = [&](const char* joint, glm::vec3 axis, float degrees) {
        Transform& t = p.pose.locals[scene.skeleton.find(joint)];
        t.rotation = t.rotation * glm::angleAxis(glm::radians(degrees), axis);
    };
    rotate("lowerarm.l", glm::vec3(0, 0, 1), 165.0f);
    rotate("lowerarm.r", glm::vec3(0, 0, 1), -165.0f);
    rotate("hand.l", glm::vec3(1, 0, 0), 120.0f);
    update_matrices(scene, p.pose);
    p.shape = make_sweep_shape(p.asset);
    p.state = *make_sweep_state(p.asset);
    p.shape.keep_volume = true;
    p.shape.controls[1] = {1.2f, 1.0f, 0.9f, 0.3f};
    update_sweep(p.asset, *p.rig, p.pose, p.shape, p.state);
    return p;
}

struct Output {
    std::vector<glm::vec3> positions, normals;
};

// Every vertex, as character jobs over `parts` ranges (cutting primitives and blocks of four
// apart).
Output deform(const Posed& p, size_t parts) {
    Character c;
    c.asset = &p.asset, c.rig = p.rig, c.deformer = Deformer::sweep, c.pose = p.pose;
    const size_t n = vertex_count(p.asset.scene);
    std::vector<glm::vec3> both(2 * n);
    const std::vector<OutputPrimitive> layout = planar_layout(p.asset.scene);
    for (size_t part = 0; part < parts; ++part) {
        CharacterJob job;
        job.character = &c, job.frame = &p.state;
        job.first = n * part / parts, job.count = n * (part + 1) / parts - job.first;
        job.layout = layout, job.output = both.data();
        job.output_size = both.size() * sizeof(glm::vec3);
        EXPECT_TRUE(job.run());
    }
    return {std::vector<glm::vec3>(both.begin(), both.begin() + ptrdiff_t(n)),
            std::vector<glm::vec3>(both.begin() + ptrdiff_t(n), both.end())};
}

TEST(SectionKernels, EightAndFourLanesGiveTheSameBits) {
    const Posed p = posed_character();
    bool pressed = false;
    for (const LimbPose& limb : p.state.limbs) pressed |= limb.hinge_inside;
    ASSERT_TRUE(pressed) << "the elbows should be bent past where the fan fits";
    detail::set_kernel_lanes(8);
    if (detail::kernel_lanes() != 8) GTEST_SKIP() << "this CPU has no AVX: only four lanes run";
    const Output wide = deform(p, 1), wide_split = deform(p, 7);
    detail::set_kernel_lanes(4);
    const Output narrow = deform(p, 1), narrow_split = deform(p, 5);
    detail::set_kernel_lanes(8);
    for (size_t v = 0; v < wide.positions.size(); ++v) {
        for (const Output* o : {&wide_split, &narrow, &narrow_split}) {
            ASSERT_EQ(std::memcmp(&o->positions[v], &wide.positions[v], sizeof(glm::vec3)), 0) << v;
            ASSERT_EQ(std::memcmp(&o->normals[v], &wide.normals[v], sizeof(glm::vec3)), 0) << v;
        }
    }
}

// The section table (section_table.h) too: its entries, controls and volume bulge included.
// At eight lanes an odd number of blocks runs its last block paired with the one before it,
// whose lanes the range then leaves out (section_blend.cpp): every element gets the bits four
// lanes give it, those outside [first, end) untouched, for runs of 1, 3 and 5 blocks whose range
// starts at the first vertex, inside the last block, or past the end of the run.
TEST(SectionKernels, OddBlockCountsGiveTheSameBitsAtEightLanes) {
    const Posed p = posed_character();
    detail::set_kernel_lanes(8);
    if (detail::kernel_lanes() != 8) GTEST_SKIP() << "this CPU has no AVX: only four lanes run";
    const SectionTransform* table = p.state.sections.data();
    size_t runs = 0;
    for (const SweepRig::Binding& b : p.rig->primitives) {
        if (b.swept.size() < 6 || b.seams.size() < 6) continue;
        uint32_t n = 0;
        for (const auto& block : b.swept) n = std::max(n, block.local[3] + 1);
        for (const auto& block : b.seams) n = std::max(n, block.bound.local[3] + 1);
        for (size_t count : {1, 3, 5}) {
            const uint32_t last_swept = b.swept[count - 1].local[1],
                           last_seam = b.seams[count - 1].bound.local[1];
            for (uint32_t first : {0u, std::min(last_swept, last_seam), n}) {
                // What the skinning left: distinct, the same for both widths.
                const auto run = [&](int lanes) {
                    Output o;
                    o.positions.resize(n), o.normals.resize(n);
                    for (uint32_t v = 0; v < n; ++v)
                        o.positions[v] = glm::vec3(0.01f * float(v), 0.5f, -0.25f),
                        o.normals[v] = glm::normalize(glm::vec3(1.0f, 0.001f * float(v), 0.0f));
                    detail::set_kernel_lanes(lanes);
                    detail::blend_sections(table, b.swept.data(), count, first, n,
                                           {&o.positions[0].x}, {&o.normals[0].x});
                    detail::blend_seams(table, b.seams.data(), count, first, n, {&o.positions[0].x},
                                        {&o.normals[0].x});
                    detail::set_kernel_lanes(8);
                    return o;
                };
                const Output wide = run(8), narrow = run(4);
                ASSERT_EQ(std::memcmp(wide.positions.data(), narrow.positions.data(),
                                      n * sizeof(glm::vec3)),
                          0)
                    << count << " blocks from " << first;
                ASSERT_EQ(
                    std::memcmp(wide.normals.data(), narrow.normals.data(), n * sizeof(glm::vec3)),
                    0)
                    << count << " blocks from " << first;
                ++runs;
            }
        }
    }
    EXPECT_GT(runs, 0u) << "no primitive has six swept and six seam blocks";
}

TEST(SectionKernels, TableGetsTheSameBitsAtEveryWidth) {
    Posed p = posed_character();
    // A fresh shape per width, so that each computes its bind-pose volume target too.
    const auto table = [&](int lanes) {
        detail::set_kernel_lanes(lanes);
        SweepShape shape = make_sweep_shape(p.asset);
        SweepState state = *make_sweep_state(p.asset);
        shape.keep_volume = true;
        shape.controls = p.shape.controls;
        update_sweep(p.asset, *p.rig, p.pose, shape, state);
        bool bulged = false;
        for (float g : state.bulge) bulged |= g > 0.0f;
        EXPECT_TRUE(bulged);
        return state.sections;
    };
    const std::vector<SectionTransform> narrow = table(4), wide = table(8);
    const bool avx = detail::kernel_lanes() == 8;
    detail::set_kernel_lanes(8);
    if (!avx) GTEST_SKIP() << "this CPU has no AVX: only four lanes run";
    ASSERT_EQ(wide.size(), narrow.size());
    EXPECT_EQ(std::memcmp(wide.data(), narrow.data(), wide.size() * sizeof(wide[0])), 0);
}

TEST(SectionKernels, ScalarFormulasAgreeWithTheKernels) {
    const Posed p = posed_character();
    const Output kernels = deform(p, 1);
    std::vector<size_t> offsets;  // per binding (instance, primitive): its first output vertex
    size_t total = 0;
    for (const MeshInstance& inst : p.asset.scene.instances)
        for (const Primitive& prim : p.asset.scene.meshes[inst.mesh].primitives)
            offsets.push_back(total), total += prim.positions.size();
    // Where the contact plane presses flesh, what crossed it moves back a gap behind it (its unit:
    // 1 / |contact|), so a vertex within rounding of the plane may be pressed by one and not by
    // the other, and the two then differ by about the gap.
    const auto on_contact_plane = [](const SectionTransform& t, const SweepRig::BoundVertex& v) {
        const glm::vec3 q = detail::lifted(t, v).q;
        const float stretch =
            std::max(t.stretch0 + t.stretch_x * q.x + t.stretch_y * q.y, detail::kMinStretch);
        const glm::vec3 at = t.origin + q.x * t.x + q.y * t.y + (q.z * stretch) * t.normal;
        return glm::length(glm::vec3(t.contact)) > 0.0f &&
               std::abs(glm::dot(glm::vec3(t.contact), at) + t.contact.w) < 1e-3f;
    };
    size_t compared = 0, flipped = 0;
    for (size_t b = 0; b < p.rig->primitives.size(); ++b) {
        const SweepRig::Binding& binding = p.rig->primitives[b];
        for (uint32_t i = 0; i < binding.swept_count; ++i) {
            uint32_t local;
            const SweepRig::BoundVertex v = swept_vertex(binding, i, &local);
            glm::vec3 position, normal;
            const SectionTransform t = detail::interpolate_section(p.state.sections.data(), v);
            detail::blend_section(t, v, &position, &normal);
            const size_t out = offsets[b] + local;
            const float apart = glm::distance(position, kernels.positions[out]);
            if (apart >= 1e-6f * p.asset.height && on_contact_plane(t, v)) {
                EXPECT_LT(apart, 1.5f / glm::length(glm::vec3(t.contact))) << i;
                ++flipped;
                continue;
            }
            ASSERT_LT(apart, 1e-6f * p.asset.height) << i;
            ASSERT_LT(glm::distance(normal, kernels.normals[out]), 1e-5f) << i;
            ++compared;
        }
    }
    EXPECT_GT(compared, 1000u);
    EXPECT_LE(flipped, 2u);
}

// Flesh pushed past the contact plane comes back behind it in the order it crossed: deeper is
// further back, none of it on the plane itself, which the other bone's flesh keeps to the far side
// of.
TEST(SectionKernels, PressedFleshKeepsItsLayersApart) {
    SectionTransform t[2];
    for (SectionTransform& s : t) {
        s.x = {1, 0, 0}, s.y = {0, 1, 0}, s.normal = {0, 0, 1}, s.origin = {0, 0, 0};
        s.stretch0 = 1.0f, s.stretch_x = s.stretch_y = 0.0f;
        s.contact = glm::vec4(0, 0, 1, -0.5f) / 0.01f;  // the plane z = 0.5, a gap of 0.01
        s.extras = 1.0f;
        s.lift = s.detail = glm::vec4(0.0f);
    }
    float last = 0.5f;
    for (float z : {0.4f, 0.55f, 0.7f, 0.9f}) {
        SweepRig::BoundVertex v{{0.1f, 0.2f, z}, 0.0f, {0, 0, 1}, 0, {0, 0}};
        bool pressed;
        const glm::vec3 p = detail::point_on(t[0], v, &pressed);
        EXPECT_EQ(pressed, z > 0.5f);
        if (!pressed) continue;
        EXPECT_NEAR(p.z, 0.5f - 0.01f - 0.3f * (z - 0.5f), 1e-6f) << z;
        EXPECT_LT(p.z, last) << z;
        last = p.z;
        EXPECT_EQ(glm::vec2(p), glm::vec2(0.1f, 0.2f));
        // The kernels do the same.
        SweepRig::Binding b;
        b.swept.emplace_back();
        for (uint32_t lane = 0; lane < 4; ++lane) {
            for (int c = 0; c < 3; ++c) b.swept[0].q[c][lane] = v.q[c];
            b.swept[0].normal[0][lane] = b.swept[0].normal[1][lane] = 0.0f;
            b.swept[0].normal[2][lane] = 1.0f;
            b.swept[0].weight[lane] = 0.0f, b.swept[0].section[lane] = 0,
            b.swept[0].local[lane] = 0;
        }
        glm::vec3 out_p, out_n;
        detail::blend_sections(t, b.swept.data(), 1, 0, 1, {&out_p.x}, {&out_n.x});
        EXPECT_LT(glm::distance(out_p, p), 1e-6f) << z;
        EXPECT_EQ(out_n, glm::vec3(0, 0, 1)) << z;  // facing the plane, and the other side
    }
    EXPECT_LT(last, 0.5f - 0.01f - 0.1f);
}

// The flesh near a hinge line is lifted off it in order (nearer stays nearer, none reaches the
// line), the binding's inverses undo the lift, and the kernels lift as the scalar formulas do.
TEST(SectionKernels, LiftKeepsTheFleshOffTheHingeLineInOrder) {
    for (float weight : {1.0f, 0.4f}) {
        SectionTransform t;
        t.x = {1, 0, 0}, t.y = {0, 1, 0}, t.normal = {0, 0, 1}, t.origin = {0, 0, 0};
        t.stretch0 = 1.0f, t.stretch_x = t.stretch_y = 0.0f;
        t.contact = glm::vec4(0.0f), t.extras = 1.0f;
        // The hinge line is x = 2: the skeleton (q = 0) one unit from it.
        t.lift = {1.0f, -0.5f, 0.0f, weight};
        const glm::vec3 rest_normal = glm::normalize(glm::vec3(0.6f, 0.3f, 0.2f));
        float last = -1.0f;
        for (float x : {3.0f, 2.5f, 1.9f, 1.0f, 0.0f, -1.0f}) {
            SweepRig::BoundVertex v{{x, 0.3f, 0.1f}, 0.0f, {0, 0, 1}, 0, {0, 0}};
            const detail::Lifted l = detail::lifted(t, v);
            const float rho = 1.0f - 0.5f * l.q.x;
            if (weight == 1.0f) {
                EXPECT_GT(rho, 0.0f) << x;
            }
            EXPECT_GT(rho, last) << x;  // in order
            last = rho;
            EXPECT_EQ(l.q.y, 0.3f);
            if (x <= 0.0f) {
                EXPECT_EQ(l.q.x, x);  // at and beyond kLiftStart: not lifted
            }
            const glm::vec2 back = detail::unlifted(t, glm::vec2(l.q));
            EXPECT_NEAR(back.x, x, 1e-5f) << x;
            EXPECT_NEAR(back.y, 0.3f, 1e-6f) << x;
            // The binding's rest normal comes back through the lift.
            const glm::vec3 bound = detail::unlifted_normal(t, glm::vec2(x, 0.3f), rest_normal);
            for (int c = 0; c < 3; ++c) v.normal[c] = bound[c];
            const glm::vec3 n = detail::lifted(t, v).normal;
            EXPECT_LT(glm::distance(n, rest_normal), 1e-6f) << x;
            // The kernels agree.
            glm::vec3 p, normal;
            detail::blend_section(t, v, &p, &normal);
            SweepRig::Binding b;
            b.swept.emplace_back();
            for (uint32_t lane = 0; lane < 4; ++lane) {
                for (int c = 0; c < 3; ++c)
                    b.swept[0].q[c][lane] = v.q[c], b.swept[0].normal[c][lane] = v.normal[c];
                b.swept[0].weight[lane] = 0.0f, b.swept[0].section[lane] = 0;
                b.swept[0].local[lane] = 0;
            }
            SectionTransform table[2] = {t, t};
            glm::vec3 out_p, out_n;
            detail::blend_sections(table, b.swept.data(), 1, 0, 1, {&out_p.x}, {&out_n.x});
            EXPECT_LT(glm::distance(out_p, p), 1e-6f) << x;
            EXPECT_LT(glm::distance(out_n, normal), 1e-6f) << x;
        }
    }
}

}  // namespace
}  // namespace sweepskin
