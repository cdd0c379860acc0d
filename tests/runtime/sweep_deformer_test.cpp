// The sweep deformer on baked characters: the bind pose reproduces the source, bends and twists
// keep the limb's cross-sections, controls scale the ellipse, and the seams meet the skinning.
#include "sweepskin/sweep_deformer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "cpu_frame.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/closed_surface.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/internal/sweep_rig.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

SweepAsset bake(const Scene& scene) {
    SweepAsset asset;
    baker::BakeReport report;
    std::string error;
    EXPECT_TRUE(baker::bake(scene, {}, &asset, &report, &error)) << error;
    return asset;
}

// Every vertex of the character, world space, deformed by the sweep or by skinning alone.
// A fixture from tests/data, or (with a test failure) an empty scene.
Scene load_fixture(const std::string& file) {
    Scene scene;
    std::string error;
    EXPECT_TRUE(gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/" + file, &scene, &error)) << error;
    return scene;
}

using Frame = testing::Vertices;

Frame deform(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose,
             const SweepState* state) {
    return testing::deform_on_cpu(
        testing::character_in(asset, &rig, pose, state ? Deformer::sweep : Deformer::lbs), state);
}

struct Posed {
    ScenePose pose;
    SweepShape shape;
    SweepState state;
};

// Every skin at its own bind (set_bind_pose_per_skin), as the source models each mesh.
Posed bind_pose(const SweepAsset& asset, const SweepRig& rig) {
    Posed p{make_pose(asset.scene), make_sweep_shape(asset), *make_sweep_state(asset)};
    set_bind_pose_per_skin(asset.scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    return p;
}

void rotate_joint(const Scene& scene, Posed& p, const char* joint, glm::vec3 axis, float degrees) {
    Transform& t = p.pose.locals[scene.skeleton.find(joint)];
    t.rotation = t.rotation * glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
}

double arm_volume(const Scene& scene, const SweepAsset& asset, const Frame& f);

class BindPose : public ::testing::TestWithParam<const char*> {};

// The humanoids the deformer's checks run on: the regular one, and the chibi with two rings of
// six vertices per bone.
class Humanoid : public ::testing::TestWithParam<const char*> {
  protected:
    static Scene character() {
        return std::string(GetParam()) == "chibi" ? testing::make_chibi_character()
                                                  : testing::make_character();
    }
};
INSTANTIATE_TEST_SUITE_P(Proportions, Humanoid, ::testing::Values("regular", "chibi"));

// Exact mode: the bind pose reproduces the source mesh to 1e-5 of the character's height.
void expect_exact_bind_pose(const Scene& scene, const char* name) {
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    const Frame skinned = deform(asset, rig, p.pose, nullptr),
                swept = deform(asset, rig, p.pose, &p.state);
    double worst = 0, worst_normal = 0;
    for (size_t v = 0; v < swept.positions.size(); ++v) {
        worst = std::max(worst, double(glm::distance(swept.positions[v], skinned.positions[v])));
        worst_normal =
            std::max(worst_normal, double(glm::distance(swept.normals[v], skinned.normals[v])));
    }
    std::printf("%s: bind pose max |sweep - source| = %.3g (%.3g of height), normals %.3g\n", name,
                worst, worst / asset.height, worst_normal);
    EXPECT_LE(worst, 1e-5 * asset.height);
    EXPECT_LE(worst_normal, 1e-3);
}

TEST_P(BindPose, ReproducesTheSourceMesh) {
    const Scene scene = load_fixture(GetParam());
    ASSERT_FALSE(scene.meshes.empty());
    expect_exact_bind_pose(scene, GetParam());
}

TEST_P(Humanoid, BindPoseReproducesTheSourceMesh) {
    expect_exact_bind_pose(character(), GetParam());
}

const glm::mat4 kSleeveOffset = glm::translate(glm::mat4(1.0f), glm::vec3(0.01f, 0.03f, -0.02f));

// Hard surfaces ride their bones: bent 90 degrees at the elbows and 120 at the knees, the robot's
// arm plates are where linear blend skinning puts them (rigidly on their bone), while its soft
// elbow boots and legs are swept.
TEST(SweepDeformer, RigidPlatesMoveAsSkinningMovesThem) {
    const Scene scene = testing::make_robot_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    for (const char* elbow : {"lowerarm.l", "lowerarm.r"})
        rotate_joint(scene, p, elbow, {0, 0, 1}, 90.0f);
    for (const char* knee : {"calf.l", "calf.r"}) rotate_joint(scene, p, knee, {1, 0, 0}, 120.0f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    const Frame swept = deform(asset, rig, p.pose, &p.state),
                skinned = deform(asset, rig, p.pose, nullptr);
    // Plates are the vertices wholly on one arm bone; the boots blend two.
    const Primitive& prim = scene.meshes[0].primitives[0];
    const std::vector<int32_t> arm_bones = {
        scene.skeleton.find("upperarm.l"), scene.skeleton.find("lowerarm.l"),
        scene.skeleton.find("upperarm.r"), scene.skeleton.find("lowerarm.r")};
    double plates = 0, soft = 0;
    size_t plate_vertices = 0;
    for (size_t v = 0; v < prim.positions.size(); ++v) {
        const double d = glm::distance(swept.positions[v], skinned.positions[v]);
        const bool plate =
            prim.weights[v * 4] == 1.0f &&
            std::count(arm_bones.begin(), arm_bones.end(), int32_t(prim.joints[v * 4]));
        if (plate)
            plates = std::max(plates, d), ++plate_vertices;
        else
            soft = std::max(soft, d);
    }
    EXPECT_EQ(plate_vertices, 4u * 13u * 16u);
    EXPECT_LT(plates, 1e-5 * asset.height);
    EXPECT_GT(soft, 1e-3 * asset.height);  // the sweep does move the soft parts
}

// Skins that disagree on the bind pose: each mesh is bound where its own skin puts it in the
// shared skeleton, and swept by its own skin's section table, so every mesh keeps its own bind.
TEST(SweepDeformer, SkinsThatDisagreeEachKeepTheirBind) {
    expect_exact_bind_pose(testing::make_character_with_disagreeing_skins(kSleeveOffset),
                           "synthetic humanoid with disagreeing skins");
}

// The sleeve's vertices (instance 2) and the body's (instance 1) it copies, by global index.
std::vector<std::pair<size_t, size_t>> sleeve_on_body(const Scene& scene, const glm::mat4& offset) {
    const std::vector<glm::vec3>& body = scene.meshes[1].primitives[0].positions;
    const std::vector<glm::vec3>& sleeve = scene.meshes[2].primitives[0].positions;
    const size_t body_first = scene.meshes[0].primitives[0].positions.size(),
                 sleeve_first = body_first + body.size();
    std::vector<std::pair<size_t, size_t>> out;
    for (size_t k = 0; k < sleeve.size(); ++k)
        for (size_t v = 0; v < body.size(); ++v)
            if (glm::distance(glm::vec3(offset * glm::vec4(body[v], 1.0f)), sleeve[k]) < 1e-6f)
                out.push_back({sleeve_first + k, body_first + v});
    return out;
}

// Bent in one shared skeleton (a clip), the sleeve rides on the body's arm as skinning puts it
// there; bent from each skin's own bind (pose --bind --rotate), it rides its offset's arm.
TEST(SweepDeformer, DisagreeingSkinsFollowOneSkeletonOrTheirOwn) {
    const Scene scene = testing::make_character_with_disagreeing_skins(kSleeveOffset);
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    const auto pairs = sleeve_on_body(scene, kSleeveOffset);
    ASSERT_GT(pairs.size(), 50u);
    EXPECT_GT(rig.primitives[rig.first_primitive[2]].swept_count, 50u);  // the sweep moves it
    for (const bool own : {false, true}) {
        Posed p{make_pose(scene), make_sweep_shape(asset), *make_sweep_state(asset)};
        own ? set_bind_pose_per_skin(scene, p.pose) : set_bind_pose(scene, p.pose);
        rotate_joint(scene, p, "lowerarm.l", {0, 0, 1}, 90.0f);
        update_matrices(scene, p.pose);
        update_sweep(asset, rig, p.pose, p.shape, p.state);
        const Frame swept = deform(asset, rig, p.pose, &p.state);
        double worst = 0;
        for (const auto& [sleeve, body] : pairs) {
            const glm::vec3 expected =
                own ? glm::vec3(kSleeveOffset * glm::vec4(swept.positions[body], 1.0f))
                    : swept.positions[body];
            worst = std::max(worst, double(glm::distance(swept.positions[sleeve], expected)));
        }
        EXPECT_LT(worst, 1e-5 * asset.height) << (own ? "own skeletons" : "one skeleton");
    }
}

INSTANTIATE_TEST_SUITE_P(Characters, BindPose,
                         ::testing::Values("mannequiny.glb", "quaternius_men_casual.glb",
                                           "CesiumMan.glb", "RobotExpressive.glb",
                                           "RiggedFigure.glb"),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                             const std::string name = param.param;
                             return name.substr(0, name.find('.'));
                         });

// The synthetic humanoid's left arm runs along +x; its forearm is the second 0.28 of it.
struct Forearm {
    glm::vec3 elbow, axis;
    float length;
};
Forearm forearm(const Scene& scene, const ScenePose& pose) {
    const glm::vec3 elbow(pose.models[scene.skeleton.find("lowerarm.l")][3]);
    const glm::vec3 wrist(pose.models[scene.skeleton.find("hand.l")][3]);
    return {elbow, glm::normalize(wrist - elbow), glm::distance(wrist, elbow)};
}

// The forearm's vertices at the bind pose between `from` past the elbow and 0.82 of the forearm
// (short of the wrist's seam band), within 0.6 of its length from its axis.
std::vector<size_t> mid_forearm(const Frame& rest, const Forearm& arm, float from) {
    std::vector<size_t> ids;
    for (size_t v = 0; v < rest.positions.size(); ++v) {
        const glm::vec3 q = rest.positions[v] - arm.elbow;
        const float along = glm::dot(q, arm.axis);
        if (along > from && along < 0.82f * arm.length &&
            glm::length(q - along * arm.axis) < 0.6f * arm.length)
            ids.push_back(v);
    }
    return ids;
}
std::vector<size_t> mid_forearm(const Frame& rest, const Forearm& arm) {
    return mid_forearm(rest, arm, 0.29f * arm.length);
}

// Their distances from the forearm's axis.
std::vector<float> radii(const Frame& f, const Forearm& arm, const std::vector<size_t>& ids) {
    std::vector<float> out;
    for (size_t v : ids) {
        const glm::vec3 q = f.positions[v] - arm.elbow;
        out.push_back(glm::length(q - glm::dot(q, arm.axis) * arm.axis));
    }
    return out;
}

TEST_P(Humanoid, TwistedForearmKeepsItsCrossSection) {
    const Scene scene = character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    const Forearm arm = forearm(scene, p.pose);
    const Frame at_rest = deform(asset, rig, p.pose, &p.state);
    const std::vector<size_t> ids = mid_forearm(at_rest, arm);
    ASSERT_GE(ids.size(), 6u);  // a ring at least
    const std::vector<float> rest = radii(at_rest, arm, ids);
    rotate_joint(scene, p, "hand.l", glm::vec3(1, 0, 0), 179.0f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    EXPECT_NEAR(std::abs(p.state.limbs[0].twist), glm::radians(179.0f), 1e-3f);
    const Frame twisted = deform(asset, rig, p.pose, &p.state);
    const std::vector<float> r = radii(twisted, forearm(scene, p.pose), ids);
    // The chibi's forearm is two spans of six-vertex rings: each turns 90 degrees, its chords
    // pass 0.7 of the radius from the bone halfway, and the table widens its rings by a fifth
    // (SweepRig::TwistChords) to keep their mean area; even so its arm keeps only 0.87 of its
    // volume (the regular arm 0.997).
    const bool coarse = std::string(GetParam()) == "chibi";
    for (size_t i = 0; i < ids.size(); ++i) {
        EXPECT_GT(r[i], 0.9f * rest[i]);
        EXPECT_LT(r[i], (coarse ? 1.25f : 1.1f) * rest[i]);
    }
    EXPECT_NEAR(arm_volume(scene, asset, twisted) / arm_volume(scene, asset, at_rest), 1.0,
                coarse ? 0.14 : 0.01);
}

TEST(SweepDeformer, BentElbowStaysFiniteAndFollowsTheForearm) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    for (float degrees : {30.0f, 90.0f, 150.0f}) {
        Posed p = bind_pose(asset, rig);
        rotate_joint(scene, p, "lowerarm.l", glm::vec3(0, 0, 1), degrees);
        update_matrices(scene, p.pose);
        update_sweep(asset, rig, p.pose, p.shape, p.state);
        EXPECT_NEAR(p.state.limbs[0].bend_angle, glm::radians(degrees), 1e-3f);
        const Frame f = deform(asset, rig, p.pose, &p.state);
        for (const glm::vec3& v : f.positions) ASSERT_TRUE(std::isfinite(v.x + v.y + v.z));
        for (const glm::vec3& n : f.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-4f);
        // Forearm vertices past the bend fan keep their distance from the forearm's axis.
        Posed rest = bind_pose(asset, rig);
        const Frame rest_frame = deform(asset, rig, rest.pose, &rest.state);
        const float fan = p.state.limbs[0].fan_half_length;
        const std::vector<size_t> ids =
            mid_forearm(rest_frame, forearm(scene, rest.pose), fan + 0.005f);
        EXPECT_FALSE(ids.empty()) << degrees;
        const std::vector<float> r0 = radii(rest_frame, forearm(scene, rest.pose), ids);
        const std::vector<float> r1 = radii(f, forearm(scene, p.pose), ids);
        for (size_t i = 0; i < r0.size(); ++i) EXPECT_NEAR(r1[i], r0[i], 0.02f * r0[i]) << degrees;
    }
}

// The base surface posed through the section table is the sweep's own base surface
// (tessellate_surface under the posed limb): exactly at the bind pose, and within the chords of
// the table's 64 sections in a bend, twisted or not. Its normals are the grid's within 8 degrees,
// and within 14 where the bend fan twists: the table's normals take the stretch across the planes
// but not the twist's shear around the limb, which the compressed flesh inside the fan feels most.
TEST(SweepDeformer, PosedBaseSurfaceIsTheSweepsBaseSurface) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    for (const auto& [degrees, twist] :
         {std::pair(0.0f, 0.0f), std::pair(90.0f, 0.0f), std::pair(90.0f, 90.0f)}) {
        Posed p = bind_pose(asset, rig);
        rotate_joint(scene, p, "lowerarm.l", glm::vec3(0, 0, 1), degrees);
        rotate_joint(scene, p, "hand.l", glm::vec3(1, 0, 0), twist);
        update_matrices(scene, p.pose);
        p.shape.keep_volume = false;  // tessellate_surface has no volume bulge
        update_sweep(asset, rig, p.pose, p.shape, p.state);
        TriangleMesh posed, sweep;
        tessellate_posed_base(asset, rig, p.state, 0, 48, 16, posed);
        tessellate_surface(asset.limbs[0], p.state.limbs[0], nullptr, 48, 16, sweep);
        ASSERT_EQ(posed.positions.size(), sweep.positions.size());
        ASSERT_EQ(posed.indices, sweep.indices);
        const float tolerance = (degrees == 0.0f ? 1e-5f : 5e-4f) * asset.height;
        for (size_t i = 0; i < posed.positions.size(); ++i) {
            ASSERT_LT(glm::distance(posed.positions[i], sweep.positions[i]), tolerance)
                << degrees << " degrees, grid point " << i;
            ASSERT_NEAR(glm::length(posed.normals[i]), 1.0f, 1e-4f);
            EXPECT_GT(glm::dot(posed.normals[i], sweep.normals[i]), twist == 0.0f ? 0.99f : 0.97f)
                << degrees << " degrees, twist " << twist << ", grid point " << i;
        }
    }
}

// Between two rings of edges that a twist turns apart, the straight edges pass nearer the bone
// than their ends, and the diagonals that split the quads nearer still; the table widens the
// rings so that the surface between them keeps its section's area on average (SweepRig::
// twist_chords, twist_diagonals). On the synthetic forearm (rings of 24 every 0.014) a twist of
// 179 degrees turns each span by 9 degrees, which without the widening loses 1.3 % of the mean
// area (the rings' edges 0.6 %, with the table's own chords between entries); with it the mean
// stays within 0.5 % (the volume option off: it measures the widening alone). The section a
// fraction f along a span is the loop through its edges there, the rings' edges and the
// diagonals (synthetic_character.cpp's add_tube: from vertex k to vertex k + 1 of the next ring).
TEST(SweepDeformer, TwistWideningKeepsTheMeanAreaBetweenRings) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    p.shape.keep_volume = false;
    // The left arm's ring r, vertex k (synthetic_character.cpp: 64 torso vertices, then rings of
    // 24 from the shoulder, 20 rings to a bone).
    const auto ring_vertex = [](int r, int k) { return size_t(64 + r * 24 + k); };
    // The area across `axis` of the section a fraction f from ring r to ring r + 1.
    const auto area = [&](const Frame& f, const Forearm& arm, int r, float at) {
        glm::vec3 sum(0.0f), previous(0.0f);
        for (int k = 0; k <= 48; ++k) {
            const int around = k / 2 % 24, next = (k / 2 + k % 2) % 24;
            const glm::vec3 q = glm::mix(f.positions[ring_vertex(r, around)],
                                         f.positions[ring_vertex(r + 1, next)], at) -
                                arm.elbow;
            if (k > 0) sum += glm::cross(previous, q);
            previous = q;
        }
        return 0.5f * std::abs(glm::dot(sum, arm.axis));
    };
    const auto mean_area = [&](const Frame& f, const Forearm& arm, int r) {
        float sum = 0.0f;
        for (int i = 0; i <= 8; ++i)
            sum += (i == 0 || i == 8 ? 0.5f : 1.0f) * area(f, arm, r, float(i) / 8.0f);
        return sum / 8.0f;
    };
    const Forearm rest_arm = forearm(scene, p.pose);
    const Frame rest = deform(asset, rig, p.pose, &p.state);
    rotate_joint(scene, p, "hand.l", glm::vec3(1, 0, 0), 179.0f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    const Frame twisted = deform(asset, rig, p.pose, &p.state);
    const Forearm arm = forearm(scene, p.pose);
    float least_turn = 180.0f;
    for (int r = 22; r < 38; ++r) {  // clear of the elbow's blend and of the hand
        const glm::vec3 a = twisted.positions[ring_vertex(r, 0)] - arm.elbow,
                        b = twisted.positions[ring_vertex(r + 1, 0)] - arm.elbow;
        const float turn = glm::degrees(std::acos(glm::dot(
            glm::normalize(glm::cross(arm.axis, a)), glm::normalize(glm::cross(arm.axis, b)))));
        least_turn = std::min(least_turn, turn);
        const float ratio = mean_area(twisted, arm, r) / mean_area(rest, rest_arm, r);
        EXPECT_NEAR(ratio, 1.0f, 0.005f) << "span " << r << ", turned " << turn << " degrees";
    }
    EXPECT_GT(least_turn, 5.0f);  // the spans do turn: the widening is what keeps them
}

// Where quaternius' forearm hands over to the hand, its skinned vertices blend the two bones:
// with the hand turned 180 degrees about the forearm, linear blend skinning collapses them onto
// the bone. The sweep skins them with the forearm as its twisted end sees it (SweepRig::Binding::
// joints), so they keep their distance from the bone as the hand's own vertices do.
TEST(SweepDeformer, TwistedWristKeepsTheHandsBlendedRing) {
    const Scene scene = load_fixture("quaternius_men_casual.glb");
    ASSERT_FALSE(scene.meshes.empty());
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    const int32_t lower = scene.skeleton.find("LowerArm.L"), hand = scene.skeleton.find("Hand.L");
    ASSERT_GE(lower, 0);
    ASSERT_GE(hand, 0);
    const auto axis_at = [&](const ScenePose& pose) {
        const glm::vec3 elbow(pose.models[lower][3]), wrist(pose.models[hand][3]);
        return Forearm{elbow, glm::normalize(wrist - elbow), glm::distance(wrist, elbow)};
    };
    const Forearm rest_arm = axis_at(p.pose);
    const Frame rest = deform(asset, rig, p.pose, &p.state);
    // The hand turned about the forearm: the axis in the hand's own frame.
    const glm::vec3 local_axis =
        glm::normalize(glm::inverse(glm::mat3(p.pose.models[hand])) * rest_arm.axis);
    rotate_joint(scene, p, "Hand.L", local_axis, 180.0f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    EXPECT_NEAR(std::abs(p.state.limbs[0].end_twist), glm::radians(180.0f), 1e-3f);
    const Frame swept = deform(asset, rig, p.pose, &p.state),
                skinned = deform(asset, rig, p.pose, nullptr);
    const Forearm arm = axis_at(p.pose);
    const auto radius = [](const Frame& f, const Forearm& a, size_t v) {
        const glm::vec3 q = f.positions[v] - a.elbow;
        return glm::length(q - glm::dot(q, a.axis) * a.axis);
    };
    // The remapped vertices, in the asset's vertex order.
    size_t first = 0, remapped = 0;
    float least_sweep = 1e9f, least_lbs = 1e9f;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const Mesh& mesh = scene.meshes[scene.instances[i].mesh];
        for (size_t k = 0; k < mesh.primitives.size(); ++k) {
            const Primitive& prim = mesh.primitives[k];
            const SweepRig::Binding& b = rig.primitives[rig.first_primitive[i] + k];
            for (size_t v = 0; v < prim.positions.size() && !b.joints.empty(); ++v) {
                if (std::equal(b.joints.begin() + v * prim.influences,
                               b.joints.begin() + (v + 1) * prim.influences,
                               prim.joints.begin() + v * prim.influences))
                    continue;
                ++remapped;
                const float r0 = radius(rest, rest_arm, first + v);
                least_sweep = std::min(least_sweep, radius(swept, arm, first + v) / r0);
                least_lbs = std::min(least_lbs, radius(skinned, arm, first + v) / r0);
            }
            first += prim.positions.size();
        }
    }
    std::printf("%zu wrist vertices: least radius over rest sweep %.3f, lbs %.3f\n", remapped,
                least_sweep, least_lbs);
    EXPECT_GT(remapped, 10u);
    EXPECT_LT(least_lbs, 0.5f);
    EXPECT_GT(least_sweep, 0.95f);
}

// A SweepState lasts one frame: two characters, posed and shaped apart (one volume-keeping and
// fatter, with a bent elbow; one bent at the knee), deformed in turn through one state get every
// bit their own states give them, frame after frame.
TEST(SweepDeformer, OneStateServesCharactersInTurn) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed a = bind_pose(asset, rig), b = bind_pose(asset, rig);
    a.shape.keep_volume = true;
    a.shape.controls[0] = {1.2f, 1.0f, 0.9f, 0.3f};
    SweepState shared = *make_sweep_state(asset);
    for (int frame = 1; frame <= 3; ++frame) {
        rotate_joint(scene, a, "lowerarm.l", glm::vec3(0, 0, 1), 30.0f);
        rotate_joint(scene, b, "calf.l", glm::vec3(1, 0, 0), -25.0f);
        for (Posed* p : {&a, &b}) update_matrices(scene, p->pose);
        std::vector<Frame> in_turn;
        for (Posed* p : {&a, &b}) {
            update_sweep(asset, rig, p->pose, p->shape, shared);
            in_turn.push_back(deform(asset, rig, p->pose, &shared));
        }
        for (Posed* p : {&a, &b}) update_sweep(asset, rig, p->pose, p->shape, p->state);
        const Frame own[2] = {deform(asset, rig, a.pose, &a.state),
                              deform(asset, rig, b.pose, &b.state)};
        EXPECT_GT(a.state.bulge[0], 0.0f) << "the volume option should work on the bent elbow";
        for (int c = 0; c < 2; ++c) {
            EXPECT_EQ(in_turn[c].positions, own[c].positions)
                << "character " << c << ", frame " << frame;
            EXPECT_EQ(in_turn[c].normals, own[c].normals)
                << "character " << c << ", frame " << frame;
        }
        EXPECT_NE(own[0].positions, own[1].positions);
    }
}

TEST(SweepDeformer, ScaleControlsScaleTheCrossSections) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    const Forearm arm = forearm(scene, p.pose);
    const std::vector<size_t> ids = mid_forearm(deform(asset, rig, p.pose, &p.state), arm);
    const std::vector<float> r0 = radii(deform(asset, rig, p.pose, &p.state), arm, ids);
    p.shape.controls[0].scale = 1.2f;
    update_sweep(asset, rig, p.pose, p.shape, p.state);  // which reads the controls
    const std::vector<float> r1 = radii(deform(asset, rig, p.pose, &p.state), arm, ids);
    // Each section grows by 20 % about its ellipse's center, near the bone on this forearm.
    for (size_t i = 0; i < r0.size(); ++i) {
        EXPECT_GT(r1[i], 1.15f * r0[i]);
        EXPECT_LT(r1[i], 1.25f * r0[i]);
    }
    // The other limbs are untouched.
    p.shape.controls[0].scale = 1.0f;
    p.shape.controls[1].scale = 0.8f;
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    const std::vector<float> r2 = radii(deform(asset, rig, p.pose, &p.state), arm, ids);
    EXPECT_EQ(r2, r0);
}

// A scaled armature (quaternius' is scaled by 100 at its stored pose) scales the cross-sections
// with the bones: an unbent, scaled character is its skinned self.
TEST(SweepDeformer, ScaledSkeletonScalesTheSections) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    p.pose.locals[scene.skeleton.find("pelvis")].scale = glm::vec3(3.0f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    const Frame swept = deform(asset, rig, p.pose, &p.state);
    const Frame skinned = deform(asset, rig, p.pose, nullptr);
    for (size_t v = 0; v < swept.positions.size(); ++v)
        ASSERT_LT(glm::distance(swept.positions[v], skinned.positions[v]), 3e-5f) << v;
}

// The sweep keeps volume by default; keep_volume false draws the plain sweep.
TEST(SweepDeformer, VolumeOptionBulgesTheBendRegion) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    EXPECT_TRUE(p.shape.keep_volume);
    rotate_joint(scene, p, "lowerarm.l", glm::vec3(0, 0, 1), 120.0f);
    update_matrices(scene, p.pose);
    p.shape.keep_volume = false;
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    EXPECT_EQ(p.state.bulge[0], 0.0f);
    p.shape.keep_volume = true;
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    // Pappus: a fan of planes about a hinge at the limb's radius keeps theta / (2 tan(theta/2))
    // of its volume (0.60 at 120 degrees), so the bulge must add roughly the rest back (its
    // sections grow by 1 + g in two directions).
    EXPECT_GT(p.state.bulge[0], 0.3f);
    EXPECT_LT(p.state.bulge[0], 2.0f);
    EXPECT_EQ(p.state.bulge[1], 0.0f);  // the straight right arm needs none
}

// The volume the left arm's triangles enclose (welded and closed), measured on the output.
double arm_volume(const Scene& scene, const SweepAsset& asset, const Frame& f) {
    std::vector<bool> on_arm(f.positions.size(), false);
    for (const LimbVertex& v : asset.limbs[0].vertices) on_arm[v.vertex] = true;
    const std::vector<uint32_t> weld = weld_positions(f.positions);
    std::vector<Triangle> triangles;
    uint32_t first = 0;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& prim : scene.meshes[inst.mesh].primitives) {
            for (size_t k = 0; k + 2 < prim.indices.size(); k += 3) {
                const Triangle t = {first + prim.indices[k], first + prim.indices[k + 1],
                                    first + prim.indices[k + 2]};
                if (on_arm[t[0]] && on_arm[t[1]] && on_arm[t[2]])
                    triangles.push_back({weld[t[0]], weld[t[1]], weld[t[2]]});
            }
            first += uint32_t(prim.positions.size());
        }
    return enclosed_volume(f.positions, {}, close_surface(triangles), glm::vec3(0.0f))[0];
}

TEST_P(Humanoid, VolumeOptionKeepsTheLimbsVolume) {
    const Scene scene = character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    // The target is the bind pose's volume with the same controls.
    Posed rest = bind_pose(asset, rig);
    rest.shape.controls[0].scale = 1.1f;
    update_sweep(asset, rig, rest.pose, rest.shape, rest.state);
    const double v0 = arm_volume(scene, asset, deform(asset, rig, rest.pose, &rest.state));
    for (float degrees : {30.0f, 60.0f, 90.0f, 120.0f, 150.0f}) {
        Posed p = bind_pose(asset, rig);
        p.shape.keep_volume = true;
        p.shape.controls[0].scale = 1.1f;
        rotate_joint(scene, p, "lowerarm.l", glm::vec3(0, 0, 1), degrees);
        update_matrices(scene, p.pose);
        update_sweep(asset, rig, p.pose, p.shape, p.state);
        EXPECT_GT(p.state.bulge[0], 0.0f) << degrees;
        const double v = arm_volume(scene, asset, deform(asset, rig, p.pose, &p.state));
        // Exact up to 120 degrees; at 150 the flesh pressed onto the bisector plane moves
        // non-linearly with the gain, which the volume's cubic leaves out.
        EXPECT_NEAR(v / v0, 1.0, degrees < 150.0f ? 0.005 : 0.03) << degrees;
    }
}

// The volume option restores an acute elbow's volume without flattening it into a disc: the flesh
// widens and stretches away from the hinge line together, so no arm vertex gets much further from
// the skeleton than the farthest one at rest.
TEST(SweepDeformer, VolumeOptionKeepsAnAcuteElbowRound) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    const Limb& arm = asset.limbs[0];
    const auto farthest = [&](const Posed& p, const Frame& f) {
        glm::vec3 joint[3];
        for (int j = 0; j < 3; ++j) joint[j] = glm::vec3(p.pose.models[arm.joints[j]][3]);
        float largest = 0.0f;
        for (const LimbVertex& v : arm.vertices) {
            float nearest = HUGE_VALF;
            for (int b = 0; b < 2; ++b) {
                const glm::vec3 d = joint[b + 1] - joint[b], q = f.positions[v.vertex] - joint[b];
                const float t = glm::clamp(glm::dot(q, d) / glm::dot(d, d), 0.0f, 1.0f);
                nearest = std::min(nearest, glm::length(q - t * d));
            }
            largest = std::max(largest, nearest);
        }
        return largest;
    };
    const Posed rest = bind_pose(asset, rig);
    const float at_rest = farthest(rest, deform(asset, rig, rest.pose, &rest.state));
    Posed p = bind_pose(asset, rig);
    p.shape.keep_volume = true;
    rotate_joint(scene, p, "lowerarm.l", glm::vec3(0, 0, 1), 150.0f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    ASSERT_GT(p.state.bulge[0], 0.0f);
    const float bent = farthest(p, deform(asset, rig, p.pose, &p.state));
    // 1.58 (a bulky elbow); widening the sections alone needed a gain of 3.7 and reached 2.8.
    EXPECT_LT(bent, 1.7f * at_rest);
}

// At 150 degrees the fan's hinge line moves inside the flesh (the fan must fit on the bones), and
// every plane of the fan crosses the surface on it unless the flesh near it is lifted off: each
// point of the posed base surface in the fan lies in the fan's wedge, none behind the hinge line.
TEST(SweepDeformer, AcuteBendKeepsTheBaseSurfaceOffTheHingeLine) {
    const Scene scene = load_fixture("quaternius_men_casual.glb");
    ASSERT_FALSE(scene.meshes.empty());
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    // The bind pose bends the elbow 8.4 degrees forward already.
    rotate_joint(scene, p, "LowerArm.L", glm::vec3(0, 0, 1), -141.6f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    const Limb& arm = asset.limbs[0];
    const LimbPose& pose = p.state.limbs[0];
    ASSERT_EQ(arm.name, "arm_left");
    ASSERT_NEAR(glm::degrees(pose.bend_angle), 150.0f, 0.5f);
    ASSERT_TRUE(pose.hinge_inside);
    TriangleMesh base;
    const uint32_t rows = 256;
    tessellate_posed_base(asset, rig, p.state, 0, rows, 16, base);
    const glm::vec3 axis = pose.bend_axis;
    const auto across = [&](const glm::vec3& v) { return v - glm::dot(v, axis) * axis; };
    // The wedge's first side: from the hinge line to the skeleton at the fan's start.
    const glm::vec3 first =
        glm::normalize(across(pose.joint[1] - pose.fan_half_length * pose.dir[0] - pose.hinge));
    const float scale[2] = {pose.length[0] / arm.rest_length[0],
                            pose.length[1] / arm.rest_length[1]};
    size_t in_fan = 0, behind = 0;
    for (size_t i = 0; i < base.positions.size(); ++i) {
        const float s = arm.s_begin + base.uvs[i].y * (arm.s_end - arm.s_begin);
        const float along = (s - arm.rest_length[0]) * scale[s < arm.rest_length[0] ? 0 : 1];
        // Clear of the fan's ends, where the lift eases in over a tenth of the fan.
        if (std::abs(along) >= 0.8f * pose.fan_half_length) continue;
        ++in_fan;
        const glm::vec3 r = across(base.positions[i] - pose.hinge);
        const float angle =
            std::atan2(glm::dot(axis, glm::cross(first, r)), glm::dot(first, r));  // from `first`
        if (angle < -0.01f || angle > pose.bend_angle + 0.01f) ++behind;
    }
    EXPECT_GT(in_fan, 500u);
    EXPECT_EQ(behind, 0u) << "of " << in_fan;
}

// Jobs over vertex ranges on several threads give exactly what one call per primitive gives,
// morph targets included (RobotExpressive's head, with its face weights set).
TEST(SweepJob, RangesOnThreadsMatchTheWholePrimitive) {
    const Scene scene = load_fixture("RobotExpressive.glb");
    ASSERT_FALSE(scene.meshes.empty());
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    for (float& w : p.pose.weights) w = 0.7f;
    rotate_joint(asset.scene, p, "LowerArmL", glm::vec3(1, 0, 0), 80.0f);
    update_matrices(asset.scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    const Frame whole = deform(asset, rig, p.pose, &p.state);
    Frame split;
    split.positions.resize(whole.positions.size());
    split.normals.resize(whole.positions.size());
    size_t first_vertex = 0;
    for (size_t i = 0; i < asset.scene.instances.size(); ++i) {
        const Mesh& mesh = asset.scene.meshes[asset.scene.instances[i].mesh];
        for (size_t prim = 0; prim < mesh.primitives.size(); ++prim) {
            const size_t n = mesh.primitives[prim].positions.size();
            std::vector<std::thread> threads;
            for (size_t part = 0; part < 3; ++part)
                threads.emplace_back([&, part] {
                    SweepJob job;
                    job.asset = &asset, job.rig = &rig, job.pose = &p.pose, job.state = &p.state;
                    job.instance = i, job.primitive = prim;
                    job.first = n * part / 3, job.count = n * (part + 1) / 3 - job.first;
                    job.out_positions = {&split.positions[first_vertex].x};
                    job.out_normals = {&split.normals[first_vertex].x};
                    EXPECT_TRUE(job.run());
                });
            for (std::thread& t : threads) t.join();
            first_vertex += n;
        }
    }
    // Bit for bit: a job's range regroups the vertices into other blocks and pairs of blocks
    // (eight lanes, four, or a scalar range edge), which run the same arithmetic per lane.
    for (size_t v = 0; v < whole.positions.size(); ++v) {
        ASSERT_TRUE(split.positions[v] == whole.positions[v]) << v;
        ASSERT_TRUE(split.normals[v] == whole.normals[v]) << v;
    }
    SweepJob bad;
    EXPECT_FALSE(bad.validate());
    bad.asset = &asset, bad.rig = &rig, bad.pose = &p.pose, bad.state = &p.state;
    bad.out_positions = {&split.positions[0].x};
    bad.count = 1u << 30;
    EXPECT_FALSE(bad.run());
}

// The skinning moves exactly the vertices the sweep does not: each primitive's skinned runs are
// sorted, disjoint and merged, and hold every vertex but the swept ones (seams included), with
// no rounding out to blocks of four.
// The seam band starts on the vertices where a limb meets the rest of the mesh, however ragged
// the cut (on quaternius' hip they reach three bands past s_begin): those follow the skinning, so
// the surface stays continuous with the torso there whatever the limb does.
TEST(SweepRig, SeamBandStartsOnTheVerticesThatTouchTheTorso) {
    const Scene scene = load_fixture("quaternius_men_casual.glb");
    ASSERT_FALSE(scene.meshes.empty());
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    const Posed rest = bind_pose(asset, rig);
    const Frame at_rest = deform(asset, rig, rest.pose, nullptr);
    Posed p = bind_pose(asset, rig);
    rotate_joint(scene, p, "LowerArm.L", glm::vec3(0, 0, 1), -140.0f);
    rotate_joint(scene, p, "LowerLeg.L", glm::vec3(1, 0, 0), 140.0f);
    update_matrices(scene, p.pose);
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    for (size_t l : {size_t(0), size_t(2)}) EXPECT_GT(p.state.limbs[l].bend_angle, 2.4f);
    const Frame sweep = deform(asset, rig, p.pose, &p.state);
    const Frame skinned = deform(asset, rig, p.pose, nullptr);
    std::vector<Triangle> triangles;
    size_t first = 0;
    for (const MeshInstance& inst : asset.scene.instances)
        for (const Primitive& prim : asset.scene.meshes[inst.mesh].primitives) {
            for (size_t k = 0; k + 2 < prim.indices.size(); k += 3)
                triangles.push_back({uint32_t(first + prim.indices[k]),
                                     uint32_t(first + prim.indices[k + 1]),
                                     uint32_t(first + prim.indices[k + 2])});
            first += prim.positions.size();
        }
    const std::vector<uint32_t> weld = weld_positions(at_rest.positions);
    for (const Limb& limb : asset.limbs) {
        if (limb.name != "arm_left" && limb.name != "leg_left") continue;
        SCOPED_TRACE(limb.name);
        std::vector<float> s(weld.size(), std::nanf(""));
        for (const LimbVertex& v : limb.vertices) s[weld[v.vertex]] = v.s;
        const float band = 0.08f * (limb.rest_length[0] + limb.rest_length[1]);
        std::vector<bool> ring(weld.size(), false);
        for (const Triangle& t : triangles)
            for (int e = 0; e < 3; ++e) {
                const uint32_t a = weld[t[e]], b = weld[t[(e + 1) % 3]];
                if (std::isnan(s[a]) == std::isnan(s[b])) continue;
                const uint32_t inside = std::isnan(s[a]) ? b : a;
                if (s[inside] < limb.rest_length[0]) ring[inside] = true;
            }
        size_t count = 0, past_one_band = 0;
        for (const LimbVertex& v : limb.vertices) {
            if (!ring[weld[v.vertex]]) continue;
            ++count, past_one_band += v.s > limb.s_begin + band;
            EXPECT_LT(glm::distance(sweep.positions[v.vertex], skinned.positions[v.vertex]),
                      1e-6f * asset.height);
        }
        EXPECT_GT(count, 20u);
        if (limb.name == "leg_left") {
            EXPECT_GT(past_one_band, 0u);
        }
    }
}

TEST(SweepRig, SkinnedRunsAreExactlyTheVerticesOffTheSweep) {
    for (const char* file : {"mannequiny.glb", "quaternius_men_casual.glb"}) {
        SCOPED_TRACE(file);
        const Scene scene = load_fixture(file);
        ASSERT_FALSE(scene.meshes.empty());
        const SweepAsset asset = bake(scene);
        const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
        const SweepRig& rig = *shared_rig;
        size_t primitive = 0, swept_total = 0, unaligned = 0;
        for (size_t i = 0; i < asset.scene.instances.size(); ++i)
            for (const Primitive& prim :
                 asset.scene.meshes[asset.scene.instances[i].mesh].primitives) {
                const SweepRig::Binding& b = rig.primitives[primitive++];
                const size_t n = prim.positions.size();
                std::vector<bool> swept(n, false), skinned(n, false);
                for (uint32_t k = 0; k < b.swept_count; ++k) {
                    uint32_t local;
                    swept_vertex(b, k, &local);
                    swept[local] = true;
                }
                for (size_t r = 0; r < b.skinned.size(); ++r) {
                    const VertexRange& run = b.skinned[r];
                    ASSERT_LT(run.begin, run.end);
                    ASSERT_LE(run.end, n);
                    if (r > 0) {
                        ASSERT_LT(b.skinned[r - 1].end, run.begin);  // touching runs are merged
                    }
                    unaligned += run.begin % 4 != 0 || (run.end % 4 != 0 && run.end != n);
                    for (uint32_t v = run.begin; v < run.end; ++v) skinned[v] = true;
                }
                for (size_t v = 0; v < n; ++v)
                    ASSERT_NE(skinned[v], swept[v])
                        << "primitive " << primitive - 1 << ", vertex " << v;
                swept_total += b.swept_count;
            }
        EXPECT_GT(swept_total, 0u);
        EXPECT_GT(unaligned, 0u);  // runs that blocks of four would have rounded out
    }
}

// The limb vertices that the sweep alone moves (outside the seam bands), per limb.
std::vector<std::vector<bool>> swept_alone(const SweepAsset& asset, const SweepRig& rig) {
    std::vector<std::vector<bool>> out;
    for (size_t l = 0; l < asset.limbs.size(); ++l) {
        out.emplace_back();
        for (const SweepRig::Slot& slot : rig.slots[l])
            out.back().push_back(slot.primitive != SweepRig::kUnboundSlot &&
                                 !(slot.index & SweepRig::kSeamSlot));
    }
    return out;
}

// Multi-resolution editing draws the lattices: changing one control value of the finest level
// moves exactly the vertices in its support, each by the value times the bicubic B-spline basis
// there (sweepskin::evaluate of a lattice holding only that control, not OpenSubdiv), along
// its ray; nothing else moves by a single bit.
TEST(SweepDeformer, OneControlValueMovesItsSupportByItsBasis) {
    const Scene scene = testing::make_character();
    SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    SweepRig& rig = *shared_rig;
    std::string error;
    // Both frames through set_detail's evaluation (the baked one is rounded otherwise).
    ASSERT_TRUE(set_detail(asset, rig, 0, {}, 1.0f, &error)) << error;
    Posed p = bind_pose(asset, rig);
    const Frame before = deform(asset, rig, p.pose, &p.state);
    const Limb& limb = asset.limbs[0];
    ASSERT_FALSE(limb.layers.empty());
    Lattice& finest = asset.limbs[0].layers[0].levels.back();
    const size_t row = finest.rows() / 2, column = 1;
    const float delta = 0.004f * asset.height;
    Lattice unit{finest.columns, finest.cells, std::vector<float>(finest.control.size(), 0.0f)};
    unit.at(row, column) = 1.0f;
    finest.at(row, column) += delta;
    ASSERT_TRUE(set_detail(asset, rig, 0, {}, 1.0f, &error)) << error;
    update_sweep(asset, rig, p.pose, p.shape, p.state);
    const Frame after = deform(asset, rig, p.pose, &p.state);
    const std::vector<bool> alone = swept_alone(asset, rig)[0];
    std::vector<float> basis(before.positions.size(), 0.0f);
    std::vector<bool> on_layer(before.positions.size(), false);
    for (const LimbVertex& v : limb.vertices)
        if (v.layer == 0) basis[v.vertex] = evaluate(unit, v.u, v.v), on_layer[v.vertex] = true;
    size_t moved = 0;
    double worst = 0;
    for (size_t i = 0; i < limb.vertices.size(); ++i) {
        const LimbVertex& v = limb.vertices[i];
        const glm::vec3 d = after.positions[v.vertex] - before.positions[v.vertex];
        const float expected = delta * basis[v.vertex];
        if (!alone[i] || expected == 0.0f) continue;
        worst = std::max(worst, std::abs(double(glm::length(d)) - double(expected)));
        if (expected > 0.1f * delta) {
            ++moved;
            // Along the ray from the ellipse's center at the vertex's polar angle.
            const SectionFrame f = section_at(limb, rig.rest_limbs[0], v.s);
            const float phi = 6.2831853f * v.u;
            const glm::vec3 ray = std::cos(phi) * f.x + std::sin(phi) * f.y;
            EXPECT_GT(glm::dot(glm::normalize(d), ray), 0.9999f) << v.vertex;
        }
    }
    EXPECT_GT(moved, 3u);
    EXPECT_LT(worst, 1e-6 * asset.height);
    for (size_t v = 0; v < before.positions.size(); ++v) {
        if (basis[v] != 0.0f) {  // a seam vertex moves by at most its basis' share
            EXPECT_LE(glm::distance(after.positions[v], before.positions[v]),
                      delta * basis[v] + 1e-6f * asset.height);
            continue;
        }
        ASSERT_EQ(after.positions[v], before.positions[v]) << v << (on_layer[v] ? " (layer)" : "");
    }
}

// Unit weights give back the baked surface; all weights 0 draw the base sweep, each swept
// vertex on its ellipse (the sweep point of displacement 0); dropping the finest level moves a
// vertex by no more than that level's largest control value (the basis sums to 1).
TEST(SweepDeformer, DetailWeightsScaleEachLevel) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    const Frame baked = deform(asset, rig, p.pose, &p.state);
    std::string error;
    const std::vector<float> ones(10, 1.0f);
    ASSERT_TRUE(set_detail(asset, rig, 0, ones, 1.0f, &error)) << error;
    const Frame same = deform(asset, rig, p.pose, &p.state);
    for (size_t v = 0; v < baked.positions.size(); ++v)
        ASSERT_LT(glm::distance(same.positions[v], baked.positions[v]), 1e-6f * asset.height);

    const Limb& limb = asset.limbs[0];
    std::vector<float> no_finest(limb.layers[0].levels.size(), 1.0f);
    no_finest.back() = 0.0f;
    float largest = 0.0f;
    for (const DisplacementLayer& layer : limb.layers)
        for (float c : layer.levels.back().control) largest = std::max(largest, std::abs(c));
    ASSERT_TRUE(set_detail(asset, rig, 0, no_finest, 1.0f, &error)) << error;
    const Frame coarser = deform(asset, rig, p.pose, &p.state);
    double moved = 0;
    for (size_t v = 0; v < baked.positions.size(); ++v)
        moved = std::max(moved, double(glm::distance(coarser.positions[v], baked.positions[v])));
    EXPECT_GT(moved, 0.1 * largest);
    EXPECT_LE(moved, largest + 1e-6 * asset.height);

    const std::vector<float> zeros(10, 0.0f);
    ASSERT_TRUE(set_detail(asset, rig, 0, zeros, 0.0f, &error)) << error;
    const Frame base = deform(asset, rig, p.pose, &p.state);
    const std::vector<bool> alone = swept_alone(asset, rig)[0];
    double off_ellipse = 0, detail = 0;
    for (size_t i = 0; i < limb.vertices.size(); ++i) {
        if (!alone[i]) continue;
        const LimbVertex& v = limb.vertices[i];
        const SectionFrame f = section_at(limb, rig.rest_limbs[0], v.s);
        off_ellipse = std::max(
            off_ellipse,
            double(glm::distance(base.positions[v.vertex], sweep_point(limb, f, v.s, v.u, 0.0f))));
        detail = std::max(
            detail, double(glm::distance(baked.positions[v.vertex], base.positions[v.vertex])));
    }
    EXPECT_LT(off_ellipse, 1e-6 * asset.height);
    EXPECT_GT(detail, 1e-3 * asset.height);  // the character has detail to lose
}

// The paper's scaling (Fig. 7): scale 1.2 moves a vertex 0.2 r(phi) along its ray, the moving
// ellipse grown and the displacement D kept, not 0.2 (r + D); per axis and muscle likewise.
TEST(SweepDeformer, ScaleGrowsTheEllipseAndKeepsTheDetail) {
    const Scene scene = testing::make_character();
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    Posed p = bind_pose(asset, rig);
    const Frame rest = deform(asset, rig, p.pose, &p.state);
    const Limb& limb = asset.limbs[0];
    const std::vector<bool> alone = swept_alone(asset, rig)[0];
    for (const LimbControls controls :
         {LimbControls{1.2f, 1.0f, 1.0f, 0.0f}, LimbControls{0.8f, 1.0f, 1.0f, 0.0f},
          LimbControls{1.0f, 1.3f, 0.9f, 0.0f}}) {
        p.shape.controls[0] = controls;
        update_sweep(asset, rig, p.pose, p.shape, p.state);
        const Frame scaled = deform(asset, rig, p.pose, &p.state);
        double worst = 0, worst_with_detail = 0, largest_detail = 0;
        for (size_t i = 0; i < limb.vertices.size(); ++i) {
            if (!alone[i]) continue;
            const LimbVertex& v = limb.vertices[i];
            const SectionFrame f = section_at(limb, rig.rest_limbs[0], v.s);
            const float phi = 6.2831853f * v.u;
            const float r = ellipse_radius(limb.profile.semi_x(v.s), limb.profile.semi_y(v.s), phi);
            const glm::vec3 d = rest.positions[v.vertex] - sweep_point(limb, f, v.s, v.u, 0.0f);
            const float big_d = glm::dot(d, std::cos(phi) * f.x + std::sin(phi) * f.y);
            const float kx = controls.scale * controls.scale_x - 1.0f,
                        ky = controls.scale * controls.scale_y - 1.0f;
            const auto moved = [&](float radius) {
                return kx * radius * std::cos(phi) * f.x + ky * radius * std::sin(phi) * f.y;
            };
            const glm::vec3 actual = scaled.positions[v.vertex] - rest.positions[v.vertex];
            worst = std::max(worst, double(glm::distance(actual, moved(r))));
            worst_with_detail =
                std::max(worst_with_detail, double(glm::distance(actual, moved(r + big_d))));
            largest_detail = std::max(largest_detail, double(std::abs(big_d)));
        }
        SCOPED_TRACE(controls.scale);
        // The table samples the ellipse's center at 64 planes: its interpolation is all the
        // error there is.
        EXPECT_LT(worst, 2e-4 * asset.height);
        EXPECT_GT(worst_with_detail, 0.05 * largest_detail);
        EXPECT_LT(worst, 0.2 * worst_with_detail);
    }
}

// Playing a clip, the sweep never pops. A jump of size d between two frames shows as a second
// difference of about d whatever the frame rate; sampled four times as often, a change of
// velocity (a LINEAR clip's keyframes) shrinks it 4x and smooth motion 16x. So at 120 fps the
// largest second difference must be well under half of that at 30 fps. The largest per-frame
// displacement against skinning's is checked too: the sweep moves the outside of a bending joint
// along an arc, so it may move a few percent more than skinning, never much more.
struct ClipCase {
    const char* file;
    const char* clip;
    bool keep_volume;
};

class ClipPlayback : public ::testing::TestWithParam<ClipCase> {
  protected:
    struct Motion {
        double step = 0, second = 0;  // largest per-frame displacement and second difference
        double step_vs_skinning = 0;  // largest ratio of the sweep's step to skinning's
        double second_skinning = 0;   // skinning's largest second difference
    };

    // Over the limbs' own vertices (elsewhere both deformers are the same skinning).
    Motion play(const SweepAsset& asset, const SweepRig& rig, const Clip& clip, float fps) {
        std::vector<uint32_t> limb_vertices;
        for (const Limb& limb : asset.limbs)
            for (const LimbVertex& v : limb.vertices) limb_vertices.push_back(v.vertex);
        Posed p{make_pose(asset.scene), make_sweep_shape(asset), *make_sweep_state(asset)};
        p.shape.keep_volume = GetParam().keep_volume;
        std::vector<Frame> sweep, lbs;  // the last three frames
        Motion m;
        const int frames = int(clip.duration * fps) + 1;
        for (int i = 0; i < frames; ++i) {
            set_rest_pose(asset.scene, p.pose);
            sample(clip, clip.start + float(i) / fps, p.pose.locals, p.pose.weights);
            update_matrices(asset.scene, p.pose);
            update_sweep(asset, rig, p.pose, p.shape, p.state);
            sweep.push_back(deform(asset, rig, p.pose, &p.state));
            lbs.push_back(deform(asset, rig, p.pose, nullptr));
            if (sweep.size() > 3) sweep.erase(sweep.begin()), lbs.erase(lbs.begin());
            if (sweep.size() < 2) continue;
            const size_t last = sweep.size() - 1;
            double step_sweep = 0, step_lbs = 0;
            for (uint32_t v : limb_vertices) {
                step_sweep = std::max(
                    step_sweep,
                    double(glm::distance(sweep[last].positions[v], sweep[last - 1].positions[v])));
                step_lbs = std::max(step_lbs, double(glm::distance(lbs[last].positions[v],
                                                                   lbs[last - 1].positions[v])));
                const auto second = [v](const std::vector<Frame>& f) {
                    return double(glm::length(f[2].positions[v] - 2.0f * f[1].positions[v] +
                                              f[0].positions[v]));
                };
                if (sweep.size() == 3)
                    m.second = std::max(m.second, second(sweep)),
                    m.second_skinning = std::max(m.second_skinning, second(lbs));
            }
            m.step = std::max(m.step, step_sweep);
            m.step_vs_skinning =
                std::max(m.step_vs_skinning, step_sweep / std::max(step_lbs, 1e-12));
        }
        return m;
    }
};

TEST_P(ClipPlayback, NeverPops) {
    const Scene scene = load_fixture(GetParam().file);
    ASSERT_FALSE(scene.meshes.empty());
    const SweepAsset asset = bake(scene);
    const std::shared_ptr<SweepRig> shared_rig = testing::rig_of(asset);
    const SweepRig& rig = *shared_rig;
    const int32_t index = asset.scene.find_clip(GetParam().clip);
    ASSERT_GE(index, 0);
    const Clip& clip = asset.scene.clips[size_t(index)];
    const Motion at30 = play(asset, rig, clip, 30.0f), at120 = play(asset, rig, clip, 120.0f);
    std::printf(
        "%s %s%s: largest second difference %.3g at 30 fps (%.3f x skinning's), %.3g at 120 fps "
        "(ratio %.1f); per-frame displacement up to %.3f x skinning's\n",
        GetParam().file, GetParam().clip, GetParam().keep_volume ? "" : " (volume free)",
        at30.second, at30.second / at30.second_skinning, at120.second, at30.second / at120.second,
        at30.step_vs_skinning);
    EXPECT_LT(at120.second, 0.5 * at30.second);
    // A pop is a jump off the motion's smooth path: the sweep's largest is skinning's at most
    // (the outside of a volume-keeping knee moves on a longer arc, so its steps may be larger).
    EXPECT_LT(at30.second, 1.05 * at30.second_skinning);
    EXPECT_LT(at30.step_vs_skinning, 1.2);
}

INSTANTIATE_TEST_SUITE_P(Clips, ClipPlayback,
                         ::testing::Values(ClipCase{"mannequiny.glb", "walk", false},
                                           ClipCase{"mannequiny.glb", "run", false},
                                           ClipCase{"CesiumMan.glb", "0", false},
                                           ClipCase{"mannequiny.glb", "walk", true},
                                           ClipCase{"mannequiny.glb", "run", true},
                                           ClipCase{"CesiumMan.glb", "0", true}),
                         [](const ::testing::TestParamInfo<ClipCase>& param) {
                             const std::string file = param.param.file;
                             return file.substr(0, file.find('.')) + "_" +
                                    (std::string(param.param.clip) == "0" ? "clip0"
                                                                          : param.param.clip) +
                                    (param.param.keep_volume ? "" : "_no_volume");
                         });

}  // namespace
}  // namespace sweepskin
