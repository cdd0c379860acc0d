// The sweep's vertex kernels at their widths: eight lanes (AVX) and four (SSE2) give the same bits,
// and the scalar formulas (sweep_math.h: the fallback without SSE2, and sweep.comp's) agree with
// them, on a synthetic character bent far enough that the contact plane presses its elbows,
// twisted, scaled and volume-keeping, and on random sections.
#include "section_kernels.h"
#include "section_blend.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/internal/sweep_math.h"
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

// What the kernels write for one binding's vertices (by their index in the primitive), the seams
// blended from `skinned`'s positions and normals, at `lanes`.
Output kernels_on(const SectionTransform* table, const SweepRig::Binding& b, const Output& skinned,
                  int lanes) {
    Output o = skinned;
    const uint32_t n = uint32_t(o.positions.size());
    detail::set_kernel_lanes(lanes);
    detail::blend_sections(table, b.swept.data(), b.swept.size(), 0, n, {&o.positions[0].x},
                           {&o.normals[0].x});
    detail::blend_seams(table, b.seams.data(), b.seams.size(), 0, n, {&o.positions[0].x},
                        {&o.normals[0].x});
    detail::set_kernel_lanes(8);
    return o;
}

// The lanes that the kernels run here: 4, and 8 where the CPU has AVX.
std::vector<int> kernel_widths() {
    detail::set_kernel_lanes(8);
    return detail::kernel_lanes() == 8 ? std::vector<int>{4, 8} : std::vector<int>{4};
}

// Which parts of the formulas move a vertex on its interpolated section t.
struct Features {
    bool detail = false, lifted = false, pressed = false, floored = false;
};
Features features(const SectionTransform& t, const SweepRig::BoundVertex& v) {
    Features f;
    f.detail =
        (t.detail.x != 0.0f && v.detail[0] != 0.0f) || (t.detail.y != 0.0f && v.detail[1] != 0.0f);
    const glm::vec2 kept(v.q[0] + t.detail.x * v.detail[0], v.q[1] + t.detail.y * v.detail[1]);
    f.lifted = sweep_math::lift_at(t.lift, kept).lifting;
    const glm::vec3 q = detail::lifted(t, v).q;
    f.floored = t.stretch0 + t.stretch_x * q.x + t.stretch_y * q.y < sweep_math::kMinStretch;
    detail::point_on(t, v, &f.pressed);
    return f;
}

// Where the contact plane presses flesh, what crossed it moves back a gap behind it (its unit:
// 1 / |contact|), so a vertex within rounding of the plane may be pressed by one and not by the
// other, and the two then differ by about the gap.
bool on_contact_plane(const SectionTransform& t, const SweepRig::BoundVertex& v) {
    SectionTransform unpressed = t;
    unpressed.contact = glm::vec4(0.0f);
    const glm::vec3 at = detail::point_on(unpressed, v);
    return glm::length(glm::vec3(t.contact)) > 0.0f &&
           std::abs(glm::dot(glm::vec3(t.contact), at) + t.contact.w) < 1e-3f;
}

// Vertices compared, those the contact plane flipped, those apart (and the first of them), and
// how many of the compared each part of the formulas moved.
struct Agreement {
    size_t compared = 0, flipped = 0, apart = 0, seams = 0;
    std::string first_apart;
    size_t detail = 0, lifted = 0, pressed_upper = 0, pressed_lower = 0, floored = 0;

    void count(const Features& f, bool lower_bone) {
        ++compared;
        detail += f.detail, lifted += f.lifted, floored += f.floored;
        (lower_bone ? pressed_lower : pressed_upper) += f.pressed;
    }
};

// The scalar reference (section_blend.h: sweep_math.h's formulas, which sweep.comp runs) against
// the kernels' output `kernel` for one binding's swept and seam vertices, `skinned` holding what
// the seams blend from: positions within `position_tolerance`, unit normals within
// `normal_tolerance`, but for vertices on the contact plane (on_contact_plane).
void compare_scalar(const SectionTransform* table, const SweepRig::Binding& b,
                    const Output& skinned, const Output& kernel, float position_tolerance,
                    float normal_tolerance, Agreement* agreement) {
    const auto check = [&](const SectionTransform& t, const SweepRig::BoundVertex& v,
                           uint32_t local, const glm::vec3& p, const glm::vec3& n) {
        const float apart = glm::distance(p, kernel.positions[local]);
        if (apart >= position_tolerance && on_contact_plane(t, v)) {
            EXPECT_LT(apart, 1.5f / glm::length(glm::vec3(t.contact))) << local;
            ++agreement->flipped;
            return;
        }
        const float turned = glm::distance(n, kernel.normals[local]);
        if (!(apart < position_tolerance && turned < normal_tolerance) && agreement->apart++ == 0)
            agreement->first_apart = "vertex " + std::to_string(local) + ": positions " +
                                     std::to_string(apart) + " apart, normals " +
                                     std::to_string(turned);
        agreement->count(features(t, v), v.section & SweepRig::kLowerBone);
    };
    for (uint32_t i = 0; i < b.swept_count; ++i) {
        uint32_t local;
        const SweepRig::BoundVertex v = swept_vertex(b, i, &local);
        const SectionTransform t = detail::interpolate_section(table, v);
        glm::vec3 p, n;
        detail::blend_section(t, v, &p, &n);
        check(t, v, local, p, n);
    }
    for (uint32_t i = 0; i < b.seam_count; ++i) {
        const SweepRig::SeamVertex s = seam_vertex(b, i);
        const SectionTransform t = detail::interpolate_section(table, s.bound);
        glm::vec3 p, n;
        detail::blend_section(t, s.bound, &p, &n);
        p = detail::seam_point(t, s.center_x, s.center_y, s.seam, skinned.positions[s.local], p);
        n = sweep_math::seam_normal(skinned.normals[s.local], n, s.seam);
        check(t, s.bound, s.local, p, n);
        agreement->seams += s.seam < 1.0f;
    }
}

// The scalar reference and the kernels at both widths agree on the posed character, whose bent
// elbows press flesh against their contact planes from both bones and lift it off their hinge
// lines, whose scaled arm keeps its detail at its size, and whose seam bands blend into the
// skinning: a change to one of the two (a constant written into the kernels, a formula edited
// in sweep_math.h only) moves the vertices that it reaches by far more than their roundings do.
TEST(SectionKernels, ScalarFormulasAgreeWithTheKernels) {
    const Posed p = posed_character();
    const Output everything = deform(p, 1);
    const SectionTransform* table = p.state.sections.data();
    for (int lanes : kernel_widths()) {
        Agreement agreement;
        const Scene& scene = p.asset.scene;
        size_t first = 0;  // the primitive's first vertex in `everything`
        for (size_t instance = 0; instance < scene.instances.size(); ++instance) {
            const std::vector<Primitive>& primitives =
                scene.meshes[scene.instances[instance].mesh].primitives;
            for (size_t k = 0; k < primitives.size(); ++k) {
                // What the skinning left, to blend the seams from: the sweep's own output will do.
                const auto begin = ptrdiff_t(first);
                first += primitives[k].positions.size();
                Output skinned;
                skinned.positions.assign(everything.positions.begin() + begin,
                                         everything.positions.begin() + ptrdiff_t(first));
                skinned.normals.assign(everything.normals.begin() + begin,
                                       everything.normals.begin() + ptrdiff_t(first));
                const SweepRig::Binding& binding =
                    p.rig->primitives[p.rig->first_primitive[instance] + k];
                if (binding.swept.empty() && binding.seams.empty()) continue;
                compare_scalar(table, binding, skinned, kernels_on(table, binding, skinned, lanes),
                               1e-6f * p.asset.height, 1e-5f, &agreement);
            }
        }
        EXPECT_EQ(agreement.apart, 0u) << lanes << " lanes, " << agreement.first_apart;
        EXPECT_GT(agreement.compared, 1000u) << lanes;
        EXPECT_LE(agreement.flipped, 2u) << lanes;
        EXPECT_GT(agreement.seams, 100u) << lanes;
        EXPECT_GT(agreement.detail, 100u) << lanes;
        EXPECT_GT(agreement.lifted, 10u) << lanes;
        EXPECT_GT(agreement.pressed_upper, 10u) << lanes;
        EXPECT_GT(agreement.pressed_lower, 10u) << lanes;
    }
}

// Two limbs of kEntries sections each in general position, the first with every part of the
// formulas at work (a contact plane through its flesh, lifts, detail kept under the controls,
// stretch gradients that fall to the floor), the second plain; and blocks of vertices on both,
// on either bone, between random entries (mixed in a block, or one pair of entries for all its
// lanes), half of them in seam bands with random weights and centers over skinned points and
// normals near the sweep's. Where the posed character presses or lifts a few hundred vertices,
// here most go through those branches, at magnitudes where a small change shows (a stretch floor
// twice as high, a cofactor 0.1 % off).
struct RandomSweep {
    static constexpr uint32_t kEntries = 16;
    std::vector<SectionTransform> table;
    SweepRig::Binding binding;
    Output skinned;
};

RandomSweep random_sweep(uint32_t blocks) {
    std::mt19937 random(20240611u);
    const auto uniform = [&](float lo, float hi) {
        return std::uniform_real_distribution<float>(lo, hi)(random);
    };
    const auto direction = [&](const glm::vec3& near, float spread) {
        return near + glm::vec3(uniform(-spread, spread), uniform(-spread, spread),
                                uniform(-spread, spread));
    };
    RandomSweep r;
    r.table.resize(2 * RandomSweep::kEntries);
    // The first limb's contact plane, in units of a gap of 0.05, through the middle of its flesh
    // (every section of a limb holds the same plane).
    const glm::vec3 plane_normal = glm::normalize(direction(glm::vec3(0.3f, 0.2f, 1.0f), 0.2f));
    const glm::vec4 contact = glm::vec4(plane_normal, -0.4f) / 0.05f;
    for (uint32_t e = 0; e < r.table.size(); ++e) {
        SectionTransform& t = r.table[e];
        const bool plain = e >= RandomSweep::kEntries;
        t.x = uniform(0.7f, 1.3f) * direction(glm::vec3(1, 0, 0), 0.2f);
        t.y = uniform(0.7f, 1.3f) * direction(glm::vec3(0, 1, 0), 0.2f);
        t.normal = direction(glm::vec3(0, 0, 1), 0.2f);
        t.origin = direction(glm::vec3(0.0f), 0.3f) + glm::vec3(0, 0, 0.1f * float(e));
        t.stretch0 = uniform(0.6f, 1.4f);
        t.stretch_x = uniform(-0.9f, 0.9f), t.stretch_y = uniform(-0.9f, 0.9f);
        t.contact = plain ? glm::vec4(0.0f) : contact;
        // rho = 1 at q = 0, the hinge line a unit or two off, lifting with weights up to 0.9.
        const float turn = uniform(0.0f, 6.2831855f), reach = uniform(0.5f, 1.0f);
        t.lift = plain ? glm::vec4(0.0f)
                       : glm::vec4(1.0f, reach * std::cos(turn), reach * std::sin(turn),
                                   uniform(0.2f, 0.9f));
        t.detail = plain ? glm::vec4(0.0f)
                         : glm::vec4(uniform(-0.4f, 0.4f), uniform(-0.4f, 0.4f), 0.0f, 0.0f);
        t.extras = plain ? 0.0f : 1.0f;
    }
    r.skinned.positions.resize(4 * blocks), r.skinned.normals.resize(4 * blocks);
    for (uint32_t b = 0; b < blocks; ++b) {
        SweepRig::BoundBlock block{};
        const uint32_t limb = b % 3 == 2 ? RandomSweep::kEntries : 0;  // a third plain
        const bool one_pair = b % 4 == 0;
        const uint32_t pair = limb + uint32_t(uniform(0.0f, float(RandomSweep::kEntries - 1)));
        for (uint32_t lane = 0; lane < 4; ++lane) {
            const uint32_t local = 4 * b + lane;
            const glm::vec3 q(uniform(-1.5f, 1.5f), uniform(-1.5f, 1.5f), uniform(-0.2f, 1.2f));
            const glm::vec3 normal = glm::normalize(direction(glm::vec3(0.0f), 1.0f));
            for (int c = 0; c < 3; ++c) block.q[c][lane] = q[c], block.normal[c][lane] = normal[c];
            block.weight[lane] = uniform(0.0f, 1.0f);
            const uint32_t entry =
                one_pair ? pair : limb + uint32_t(uniform(0.0f, float(RandomSweep::kEntries - 1)));
            block.section[lane] = std::min(entry, limb + RandomSweep::kEntries - 2) |
                                  (uniform(0.0f, 1.0f) < 0.5f ? SweepRig::kLowerBone : 0u);
            block.local[lane] = local;
            block.detail[0][lane] = uniform(-0.3f, 0.3f),
            block.detail[1][lane] = uniform(-0.3f, 0.3f);
        }
        if (b % 2 == 0) {
            r.binding.swept.push_back(block);
            continue;
        }
        SweepRig::SeamBlock seam;
        seam.bound = block;
        for (uint32_t lane = 0; lane < 4; ++lane) {
            seam.seam[lane] = uniform(0.0f, 1.0f), seam.center_x[lane] = uniform(-0.5f, 0.5f),
            seam.center_y[lane] = uniform(-0.5f, 0.5f);
            // Skinned near the sweep, as in a seam band.
            const SweepRig::BoundVertex v = block.vertex(lane);
            glm::vec3 p, n;
            detail::blend_section(detail::interpolate_section(r.table.data(), v), v, &p, &n);
            r.skinned.positions[block.local[lane]] = direction(p, 0.2f);
            r.skinned.normals[block.local[lane]] = glm::normalize(direction(n, 0.5f));
        }
        r.binding.seams.push_back(seam);
    }
    r.binding.swept_count = uint32_t(4 * r.binding.swept.size());
    r.binding.seam_count = uint32_t(4 * r.binding.seams.size());
    return r;
}

// The same on random sections: at both widths, every vertex of every kind within 3e-6 (of the
// unit of the sections) of the scalar reference and its normal within 2e-6, where the roundings
// part them by 7e-7 and 3e-7 at most.
TEST(SectionKernels, ScalarFormulasAgreeWithTheKernelsOnRandomSections) {
    const RandomSweep r = random_sweep(600);
    for (int lanes : kernel_widths()) {
        Agreement agreement;
        compare_scalar(r.table.data(), r.binding, r.skinned,
                       kernels_on(r.table.data(), r.binding, r.skinned, lanes), 3e-6f, 2e-6f,
                       &agreement);
        EXPECT_EQ(agreement.apart, 0u) << lanes << " lanes, " << agreement.first_apart;
        EXPECT_EQ(agreement.compared + agreement.flipped, 2400u);
        EXPECT_LE(agreement.flipped, 2u);
        EXPECT_GT(agreement.seams, 1000u);
        EXPECT_GT(agreement.detail, 1000u);
        EXPECT_GT(agreement.lifted, 300u);
        EXPECT_GT(agreement.pressed_upper, 100u);
        EXPECT_GT(agreement.pressed_lower, 50u);
        EXPECT_GT(agreement.floored, 20u);
    }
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
