#include "sweepskin/baker/bake.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "sweepskin/gltf/load.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

using testing::CharacterNames;
using testing::make_character;

baker::BakeReport bake_ok(const Scene& scene, SweepAsset* asset, baker::BakeOptions options = {}) {
    baker::BakeReport report;
    std::string error;
    EXPECT_TRUE(baker::bake(scene, options, asset, &report, &error)) << error;
    return report;
}

TEST(Bake, SyntheticCharacterReconstructsItsLimbs) {
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(make_character(), &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    const char* expected[4][2] = {{"arm_left", "upperarm.l"},
                                  {"arm_right", "upperarm.r"},
                                  {"leg_left", "thigh.l"},
                                  {"leg_right", "thigh.r"}};
    for (size_t i = 0; i < 4; ++i) {
        const baker::LimbReport& l = report.limbs[i];
        EXPECT_EQ(l.name, expected[i][0]);
        EXPECT_EQ(l.joints[0], expected[i][1]);
        EXPECT_TRUE(l.modelled) << l.problem;
        EXPECT_GT(l.vertices, 600u);
        EXPECT_EQ(l.keys, 9u);
        // A smooth tube: the lattice alone is well inside the paper-level accuracy.
        EXPECT_LT(l.lattice_only.rms / l.length, 0.002) << l.name;
        EXPECT_LT(l.lattice_only.max / l.length, 0.01) << l.name;
        EXPECT_LT(l.with_residuals.max, 1e-5 * report.height) << l.name;
        // Evenly spaced rings along the lower bone: the twist spreads over many of them.
        EXPECT_GT(l.largest_edge_twist, 0.0) << l.name;
        EXPECT_LT(l.largest_edge_twist, 0.1) << l.name;
    }
    EXPECT_EQ(asset.limbs.size(), 4u);
    for (const Limb& limb : asset.limbs) EXPECT_EQ(limb.twist_profile.size(), 65u);
}

// Skins that disagree on the bind pose: the report says by how much and in which skin's bind
// pose each limb was fitted (the body's, whose meshes weight the most, not the hat's that comes
// first); with one skin it says nothing of the kind.
TEST(Bake, ReportSaysWhenSkinsDisagree) {
    SweepAsset asset;
    const baker::BakeReport plain = bake_ok(make_character(), &asset);
    EXPECT_EQ(plain.skin_disagreement, 0.0f);
    EXPECT_EQ(baker::report_table(plain).find("disagree"), std::string::npos);
    for (const baker::LimbReport& l : plain.limbs) EXPECT_TRUE(l.fitted_in_skin.empty());

    const Scene scene = testing::make_character_with_disagreeing_skins(
        glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.02f, 0)));
    const baker::BakeReport report = bake_ok(scene, &asset);
    EXPECT_NEAR(report.skin_disagreement, 0.02f, 1e-5f);
    EXPECT_NE(baker::report_table(report).find("disagree on the bind pose by up to"),
              std::string::npos);
    EXPECT_NE(baker::report_json(report).find("\"skin_disagreement\""), std::string::npos);
    ASSERT_EQ(report.limbs.size(), 4u);
    for (const baker::LimbReport& l : report.limbs) EXPECT_EQ(l.fitted_in_skin, "'skin'") << l.name;
}

// Chibi proportions, two rings of six vertices per bone: every limb is modelled, with fewer,
// wider key ellipsoids than the default four per bone and one on the joint.
TEST(Bake, ChibiLimbsAreModelled) {
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(testing::make_chibi_character(), &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    for (const baker::LimbReport& l : report.limbs) {
        EXPECT_TRUE(l.modelled) << l.name << ": " << l.problem;
        EXPECT_GE(l.keys, 2u) << l.name;
        EXPECT_LT(l.keys, 9u) << l.name;
        EXPECT_LT(l.lattice_only.max / l.length, 0.01) << l.name;
    }
    EXPECT_EQ(asset.limbs.size(), 4u);
}

// Rigid pieces (every vertex of a connected piece wholly on one bone) ride their bone: the
// robot's arm plates are left to skinning and its soft elbow boot is swept; soft limbs keep every
// vertex.
TEST(Bake, RigidPiecesAreLeftToTheirBones) {
    SweepAsset asset;
    for (const baker::LimbReport& l : bake_ok(make_character(), &asset).limbs)
        EXPECT_EQ(l.rigid_vertices, 0u) << l.name;
    const baker::BakeReport report = bake_ok(testing::make_robot_character(), &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    for (const baker::LimbReport& l : report.limbs) {
        EXPECT_TRUE(l.modelled) << l.name << ": " << l.problem;
        const bool arm = l.name.rfind("arm", 0) == 0;
        EXPECT_EQ(l.rigid_vertices, arm ? 2u * 13u * 16u : 0u) << l.name;
        if (arm) {
            EXPECT_EQ(l.vertices, 9u * 16u) << l.name;  // the boot
        }
    }
}

// RobotExpressive's limbs are rigid shells (and a few soft pieces on one bone only): none is
// swept, and the report says why.
TEST(Bake, RobotExpressiveRidesItsShells) {
    Scene scene;
    std::string error;
    ASSERT_TRUE(
        gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/RobotExpressive.glb", &scene, &error))
        << error;
    SweepAsset asset;
    baker::BakeReport report;
    ASSERT_TRUE(baker::bake(scene, {}, &asset, &report, &error)) << error;
    EXPECT_TRUE(asset.limbs.empty());
    ASSERT_EQ(report.limbs.size(), 4u);
    for (const baker::LimbReport& l : report.limbs) {
        EXPECT_FALSE(l.modelled) << l.name;
        EXPECT_GT(l.rigid_vertices, 300u) << l.name;
        EXPECT_TRUE(l.problem.find("rigid") != std::string::npos ||
                    l.problem.find("ring") != std::string::npos)
            << l.name << ": " << l.problem;
    }
}

// RiggedFigure's limbs are 16 to 22 vertices, a few rings to a bone: each is modelled.
TEST(Bake, RiggedFigureModelsItsShortLimbs) {
    Scene scene;
    std::string error;
    ASSERT_TRUE(gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/RiggedFigure.glb", &scene, &error))
        << error;
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(scene, &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    for (const baker::LimbReport& l : report.limbs) {
        EXPECT_TRUE(l.modelled) << l.name << ": " << l.problem;
        EXPECT_LE(l.vertices, 22u) << l.name;
    }
}

// Below two rings a bone is a disc, not a limb: the chibi's left upper arm with its shoulder and
// middle rings pressed into its elbow's falls back to skinning, and the report says which rule
// it misses.
TEST(Bake, ABoneOfOneRingFallsBackSayingWhy) {
    Scene scene = testing::make_chibi_character();
    const int32_t shoulder = scene.skeleton.find("upperarm.l"),
                  elbow = scene.skeleton.find("lowerarm.l");
    const float x0 = glm::inverse(scene.skins[0].inverse_binds[size_t(shoulder)])[3].x,
                x1 = glm::inverse(scene.skins[0].inverse_binds[size_t(elbow)])[3].x;
    size_t pressed = 0;
    for (glm::vec3& p : scene.meshes[0].primitives[0].positions)
        if ((std::abs(p.x - x0) < 1e-4f || std::abs(p.x - 0.5f * (x0 + x1)) < 1e-4f) && p.y > 1.3f)
            p.x = x1, ++pressed;
    ASSERT_EQ(pressed, 12u);
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(scene, &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    EXPECT_FALSE(report.limbs[0].modelled);
    EXPECT_EQ(report.limbs[0].problem,
              "its upper bone spans only one ring of the mesh (two are needed)");
    for (size_t l = 1; l < 4; ++l) EXPECT_TRUE(report.limbs[l].modelled) << report.limbs[l].problem;
}

TEST(Bake, SameInputGivesTheSameBytes) {
    SweepAsset a, b;
    bake_ok(make_character(), &a);
    bake_ok(make_character(), &b);
    EXPECT_EQ(serialize_asset(a), serialize_asset(b));
}

TEST(Bake, LatticeOnlyStoresNoResiduals) {
    SweepAsset asset;
    baker::BakeOptions options;
    options.residuals = false;
    const baker::BakeReport report = bake_ok(make_character(), &asset, options);
    for (const Limb& l : asset.limbs)
        for (const LimbVertex& v : l.vertices) ASSERT_EQ(v.residual, 0.0f);
    EXPECT_EQ(report.limbs[0].with_residuals.max, report.limbs[0].lattice_only.max);
}

TEST(Bake, LimbsFromSkeletonTopologyWhenNamesSayNothing) {
    CharacterNames names;
    for (size_t l = 0; l < 4; ++l)
        for (size_t j = 0; j < 3; ++j) names.limbs[l][j] = "bone" + std::to_string(l * 3 + j);
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(make_character(names), &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    // The character faces +z with +y up, so its left is +x: the first arm in the spec list.
    EXPECT_EQ(report.limbs[0].name, "arm_left");
    EXPECT_EQ(report.limbs[0].joints[0], "bone0");
    EXPECT_EQ(report.limbs[2].name, "leg_left");
    EXPECT_EQ(report.limbs[2].joints[0], "bone6");
    EXPECT_NE(report.limbs[0].reason.find("topology"), std::string::npos);
}

class NamingConvention : public ::testing::TestWithParam<CharacterNames> {};

TEST_P(NamingConvention, FindsAllFourLimbsByName) {
    SweepAsset asset;
    const CharacterNames names = GetParam();
    const baker::BakeReport report = bake_ok(make_character(names), &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    for (size_t l = 0; l < 4; ++l) {
        EXPECT_EQ(report.limbs[l].joints[0], names.limbs[l][0]);
        EXPECT_EQ(report.limbs[l].joints[2], names.limbs[l][2]);
        EXPECT_NE(report.limbs[l].reason.find("names"), std::string::npos);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Conventions, NamingConvention,
    ::testing::Values(
        CharacterNames{{{{"UpperArm.L", "LowerArm.L", "Hand.L"},
                         {"UpperArm.R", "LowerArm.R", "Hand.R"},
                         {"UpperLeg.L", "LowerLeg.L", "Foot.L"},
                         {"UpperLeg.R", "LowerLeg.R", "Foot.R"}}}},
        CharacterNames{{{{"UpperArmL", "LowerArmL", "HandL"},
                         {"UpperArmR", "LowerArmR", "HandR"},
                         {"UpperLegL", "LowerLegL", "FootL"},
                         {"UpperLegR", "LowerLegR", "FootR"}}}},
        CharacterNames{{{{"mixamorig:LeftArm", "mixamorig:LeftForeArm", "mixamorig:LeftHand"},
                         {"mixamorig:RightArm", "mixamorig:RightForeArm", "mixamorig:RightHand"},
                         {"mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot"},
                         {"mixamorig:RightUpLeg", "mixamorig:RightLeg", "mixamorig:RightFoot"}}}},
        CharacterNames{{{{"upperarm_l", "lowerarm_l", "hand_l"},
                         {"upperarm_r", "lowerarm_r", "hand_r"},
                         {"thigh_l", "calf_l", "foot_l"},
                         {"thigh_r", "calf_r", "foot_r"}}}},
        CharacterNames{{{{"leftUpperArm", "leftLowerArm", "leftHand"},
                         {"rightUpperArm", "rightLowerArm", "rightHand"},
                         {"leftUpperLeg", "leftLowerLeg", "leftFoot"},
                         {"rightUpperLeg", "rightLowerLeg", "rightFoot"}}}},
        CharacterNames{{{{"L_UpperArm", "L_Forearm", "L_Hand"},
                         {"R_UpperArm", "R_Forearm", "R_Hand"},
                         {"L_Thigh", "L_Calf", "L_Foot"},
                         {"R_Thigh", "R_Calf", "R_Foot"}}}}));

TEST(Bake, ZeroLengthBoneFallsBackToSkinningUnlessStrict) {
    Scene scene = make_character();
    const int32_t hand = scene.skeleton.find("hand.l");
    scene.skeleton.rest[hand].translation = glm::vec3(0.0f);
    scene.skins[0].inverse_binds[hand] =
        scene.skins[0].inverse_binds[scene.skeleton.find("lowerarm.l")];
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(scene, &asset);
    EXPECT_EQ(asset.limbs.size(), 3u);
    printf("cross %zu s %g..%g len %g\n", report.limbs[0].cross_sections, report.limbs[0].s_begin,
           report.limbs[0].s_end, report.limbs[0].length);
    EXPECT_FALSE(report.limbs[0].modelled);
    ASSERT_FALSE(report.warnings.empty());
    EXPECT_NE(report.warnings.back().find(
                  "synthetic.glb: arm_left cannot be modelled (the lower bone has zero length)"),
              std::string::npos)
        << report.warnings.back();
    baker::BakeOptions strict;
    strict.strict = true;
    baker::BakeReport r;
    std::string error;
    EXPECT_FALSE(baker::bake(scene, strict, &asset, &r, &error));
    EXPECT_NE(error.find("arm_left"), std::string::npos) << error;
}

TEST(Bake, CharacterWithoutLimbsIsAnError) {
    Scene scene;
    scene.source = "rock.glb";
    scene.skeleton.parents = {-1};
    scene.skeleton.names = {"rock"};
    scene.skeleton.rest.resize(1);
    scene.source_nodes = {0};
    Primitive p;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    p.normals.assign(3, glm::vec3(0, 0, 1));
    p.indices = {0, 1, 2};
    scene.meshes = {{"rock", {p}, {}}};
    scene.instances = {{0, 0, -1, 0, 0}};
    SweepAsset asset;
    baker::BakeReport report;
    std::string error;
    EXPECT_FALSE(baker::bake(scene, {}, &asset, &report, &error));
    EXPECT_EQ(error,
              "rock.glb: no limbs found (the file has no skin and no joints are named or shaped "
              "like arms and legs).");
}

// The real fixtures: every one bakes with four limbs named in the report, and with residuals the
// rest pose is exact.
struct Fixture {
    const char* file;
    const char* joints[4];  // root joint of arm_left, arm_right, leg_left, leg_right
};

class FixtureBake : public ::testing::TestWithParam<Fixture> {};

TEST_P(FixtureBake, FindsFourLimbsAndIsExactWithResiduals) {
    const Fixture f = GetParam();
    Scene scene;
    std::string error;
    ASSERT_TRUE(gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/" + f.file, &scene, &error))
        << error;
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(scene, &asset);
    ASSERT_EQ(report.limbs.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        const baker::LimbReport& l = report.limbs[i];
        EXPECT_TRUE(l.modelled) << l.name << ": " << l.problem;
        EXPECT_EQ(l.joints[0], f.joints[i]) << l.name;
        EXPECT_LT(l.with_residuals.max, 1e-5 * report.height) << l.name;
        std::printf("%s %s: %zu vertices, lattice-only rms %.3f%% max %.3f%% of limb length\n",
                    f.file, l.name.c_str(), l.vertices, 100 * l.lattice_only.rms / l.length,
                    100 * l.lattice_only.max / l.length);
    }
    SweepAsset loaded;
    ASSERT_TRUE(deserialize_asset(serialize_asset(asset), f.file, &loaded, &error)) << error;
}

INSTANTIATE_TEST_SUITE_P(
    Characters, FixtureBake,
    ::testing::Values(Fixture{"mannequiny.glb", {"upperarm.l", "upperarm.r", "thigh.l", "thigh.r"}},
                      Fixture{"quaternius_men_casual.glb",
                              {"UpperArm.L", "UpperArm.R", "UpperLeg.L", "UpperLeg.R"}},
                      Fixture{"CesiumMan.glb", {"#16", "#13", "#7", "#3"}}),
    [](const ::testing::TestParamInfo<Fixture>& param) {
        std::string name = param.param.file;
        return name.substr(0, name.find('.'));
    });

// The accuracy target with the lattices alone: RMS <= 0.2 %, max <= 1 % of the limb's length.
class LatticeAccuracy : public ::testing::TestWithParam<const char*> {};

TEST_P(LatticeAccuracy, MeetsTheTarget) {
    Scene scene;
    std::string error;
    ASSERT_TRUE(gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/" + GetParam(), &scene, &error))
        << error;
    SweepAsset asset;
    const baker::BakeReport report = bake_ok(scene, &asset);
    for (const baker::LimbReport& l : report.limbs) {
        EXPECT_LE(l.lattice_only.rms / l.length, 0.002) << l.name;
        EXPECT_LE(l.lattice_only.max / l.length, 0.01) << l.name;
    }
}

INSTANTIATE_TEST_SUITE_P(Characters, LatticeAccuracy,
                         ::testing::Values("mannequiny.glb", "quaternius_men_casual.glb"));

}  // namespace
}  // namespace sweepskin
