// Scans (paper §3, §4.1): the readers, the rig file, the detected feature points and joints
// against quaternius_men_casual's own skeleton (mesh and point cloud, as modelled and posed with
// its legs together), synthetic bodies whose thighs are apart, touch or are fused at any scale
// and up axis, the joints checked against each other, the fixtures against their own skeletons,
// bad input, and the bake of a scan through its built skeleton and skin.
#include "sweepskin/baker/scan.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bind_mesh.h"
#include "scan_samples.h"
#include "skeleton.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/baker/retarget.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/lattice_evaluator.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin {
namespace {

namespace fs = std::filesystem;
using testing::point_cloud;

const std::string kQuaternius = std::string(SWEEPSKIN_TEST_DATA) + "/quaternius_men_casual.glb";

class ScanFiles : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ =
            fs::temp_directory_path() /
            ("sweepskin_scan_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string write(const std::string& name, const std::string& bytes) {
        const std::string path = (dir_ / name).string();
        std::ofstream(path, std::ios::binary) << bytes;
        return path;
    }
    fs::path dir_;
};

// A unit square as two triangles (OBJ, OFF: one quad fanned) or as a quad plus a point.
const char* kObj = "# square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
const char* kOff = "OFF\n# square\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
const char* kPlyAscii =
    "ply\nformat ascii 1.0\ncomment square\nelement vertex 4\nproperty float x\nproperty float "
    "y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 "
    "0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

std::string binary_ply(bool big_endian, size_t drop_bytes = 0) {
    std::string s = std::string("ply\nformat ") +
                    (big_endian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float "
                    "z\nproperty uchar red\nend_header\n";
    const float xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (const auto& p : xyz) {
        for (float f : p) {
            char b[4];
            std::memcpy(b, &f, 4);
            if (big_endian) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
            s.append(b, 4);
        }
        s += char(200);
    }
    return s.substr(0, s.size() - drop_bytes);
}

// The binary square with its second vertex's x (1.0f) made a NaN.
std::string nan_ply() {
    std::string s = binary_ply(false);
    const std::string one("\0\0\x80\x3f", 4), nan("\0\0\xc0\x7f", 4);
    return s.replace(s.find(one), 4, nan);
}

TEST_F(ScanFiles, ReadsObjPlyAndOffPolygonsAsTriangles) {
    for (const auto& [name, text] :
         {std::pair{"s.obj", kObj}, std::pair{"s.off", kOff}, std::pair{"s.ply", kPlyAscii}}) {
        baker::ScanGeometry scan;
        std::string error;
        ASSERT_TRUE(baker::load_scan(write(name, text), &scan, &error)) << error;
        EXPECT_EQ(scan.positions.size(), 4u) << name;
        ASSERT_EQ(scan.faces.size(), 2u) << name;
        EXPECT_EQ(scan.faces[1], (std::array<uint32_t, 3>{0, 2, 3})) << name;
        EXPECT_EQ(scan.positions[2], glm::vec3(1, 1, 0)) << name;
    }
}

TEST_F(ScanFiles, ReadsBinaryPlyPointCloudsOfEitherEndianness) {
    for (bool big : {false, true}) {
        baker::ScanGeometry scan;
        std::string error;
        ASSERT_TRUE(baker::load_scan(write("c.ply", binary_ply(big)), &scan, &error)) << error;
        ASSERT_EQ(scan.positions.size(), 4u);
        EXPECT_TRUE(scan.faces.empty());
        EXPECT_EQ(scan.positions[3], glm::vec3(0, 1, 0));
    }
}

TEST_F(ScanFiles, GltfIsReadAtItsBindPoseWithTheSkinIgnored) {
    baker::ScanGeometry scan;
    std::string error;
    ASSERT_TRUE(baker::load_scan(kQuaternius, &scan, &error)) << error;
    EXPECT_EQ(scan.positions.size(), 12516u);
    EXPECT_EQ(scan.faces.size(), 6206u);
    EXPECT_EQ(scan.normals.size(), scan.positions.size());
}

TEST_F(ScanFiles, BadInputIsOneSentenceNamingTheFile) {
    const std::pair<std::string, std::string> cases[] = {
        {"truncated.ply", binary_ply(false, 3)},
        {"index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"},
        {"short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"},
        {"nan.ply", nan_ply()},
        {"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
        {"empty.obj", ""},
        {"header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"},
        {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"},
        {"what.txt", "hello"},
    };
    for (const auto& [name, bytes] : cases) {
        baker::ScanGeometry scan;
        std::string error;
        const std::string path = write(name, bytes);
        EXPECT_FALSE(baker::load_scan(path, &scan, &error)) << name;
        EXPECT_EQ(error.find(path), 0u) << error;
        EXPECT_EQ(error.back(), '.') << error;
        EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 0) << error;
        EXPECT_TRUE(scan.positions.empty()) << name;
    }
    baker::ScanGeometry scan;
    std::string error;
    EXPECT_FALSE(baker::load_scan((dir_ / "missing.ply").string(), &scan, &error));
    EXPECT_NE(error.find("cannot be opened"), std::string::npos) << error;
}

TEST(RigFile, RoundTripsAndRejectsMalformedFiles) {
    baker::Rig rig;
    rig.up = glm::vec3(0, 0, 1);
    rig.feature_points = {{"crotch", {0, 0, 1}}, {"armpit_left", {1, 0, 2}}};
    rig.joints = {{"pelvis", "", {0, 0, 1}, ""}, {"hip_left", "pelvis", {0.5f, 0, 1}, ""}};
    baker::Rig back;
    std::string error;
    ASSERT_TRUE(baker::parse_rig(baker::rig_json(rig), "r.json", &back, &error)) << error;
    EXPECT_EQ(*back.up, *rig.up);
    ASSERT_NE(back.feature("armpit_left"), nullptr);
    EXPECT_EQ(*back.feature("armpit_left"), glm::vec3(1, 0, 2));
    ASSERT_NE(back.joint("hip_left"), nullptr);
    EXPECT_EQ(back.joint("hip_left")->parent, "pelvis");
    EXPECT_EQ(back.joint("pelvis")->parent, "");
    for (const char* bad : {"[1]", "{\"up\":[0,0]}", "{\"up\":[0,0,0]}", "{\"joints\":[{}]}",
                            "{\"feature_points\":{\"crotch\":[1,\"a\",2]}}", "{",
                            "{\"joints\":"
                            "[{\"name\":\"a\",\"position\":[0,0,0]},{\"name\":\"a\",\"position\":"
                            "[0,0,0]}]}"}) {
        EXPECT_FALSE(baker::parse_rig(bad, "r.json", &back, &error)) << bad;
        EXPECT_EQ(error.rfind("r.json: ", 0), 0u) << error;
    }
}

// quaternius' own limb joints in `pose` (after update_matrices), under the rig's names.
std::vector<std::pair<std::string, glm::vec3>> quaternius_joints(const Scene& scene,
                                                                 const ScenePose& pose) {
    const std::pair<const char*, const char*> names[] = {
        {"shoulder", "UpperArm"}, {"elbow", "LowerArm"}, {"wrist", "Hand"},
        {"hip", "UpperLeg"},      {"knee", "LowerLeg"},  {"ankle", "Foot"}};
    std::vector<std::pair<std::string, glm::vec3>> out;
    for (const auto& [ours, theirs] : names)
        for (const auto& [side, suffix] : {std::pair{"_left", ".L"}, std::pair{"_right", ".R"}}) {
            const int32_t j = scene.skeleton.find(std::string(theirs) + suffix);
            EXPECT_GE(j, 0);
            out.push_back({ours + std::string(side), glm::vec3(pose.models[j][3])});
        }
    return out;
}

float z_extent(const baker::ScanGeometry& scan) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : scan.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    return hi.z - lo.z;
}

// Every detected limb joint within 3 % of `height` of the skeleton's; returns the worst.
double expect_quaternius_rig(const baker::ScanGeometry& scan,
                             const std::vector<std::pair<std::string, glm::vec3>>& truth,
                             float height, baker::Rig* rig) {
    std::vector<std::string> notes;
    std::string error;
    EXPECT_TRUE(baker::detect_rig(scan, baker::Rig(), rig, &notes, &error)) << error;
    if (!rig->up) return INFINITY;
    EXPECT_GT(rig->up->z, 0.99f);  // the file is Z-up
    for (const char* f :
         {"crotch", "armpit_left", "armpit_right", "shoulder_left", "shoulder_right"})
        EXPECT_NE(rig->feature(f), nullptr) << f;
    // The character's left is +X (its Hand.L).
    EXPECT_GT(rig->feature("armpit_left")->x, 0.0f);
    double worst = 0;
    for (const auto& [name, position] : truth) {
        const baker::RigJoint* j = rig->joint(name);
        if (!j) {
            ADD_FAILURE() << name;
            continue;
        }
        const double e = glm::distance(j->position, position) / height;
        EXPECT_LT(e, 0.03) << name;
        worst = std::max(worst, e);
    }
    std::printf("%s: %zu points, worst joint %.2f %% of the height off the skeleton\n",
                scan.source.c_str(), scan.positions.size(), 100 * worst);
    return worst;
}

void expect_quaternius_rig(const baker::ScanGeometry& scan) {
    Scene scene;
    std::string error;
    ASSERT_TRUE(gltf::load(kQuaternius, &scene, &error)) << error;
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    update_matrices(scene, pose);
    baker::ScanGeometry mesh;
    ASSERT_TRUE(baker::load_scan(kQuaternius, &mesh, &error)) << error;
    baker::Rig rig;
    expect_quaternius_rig(scan, quaternius_joints(scene, pose), z_extent(mesh), &rig);
}

TEST(ScanRig, QuaterniusMeshJointsAreWithin3PercentOfItsSkeleton) {
    baker::ScanGeometry scan;
    std::string error;
    ASSERT_TRUE(baker::load_scan(kQuaternius, &scan, &error)) << error;
    expect_quaternius_rig(scan);
}

TEST(ScanRig, QuaterniusPointCloudJointsAreWithin3PercentOfItsSkeleton) {
    baker::ScanGeometry mesh;
    std::string error;
    ASSERT_TRUE(baker::load_scan(kQuaternius, &mesh, &error)) << error;
    // Sparse enough for the slices' cells to bridge the gap between quaternius' thighs (3 10^4
    // points), and dense.
    for (size_t count : {30000u, 100000u, 300000u, 1000000u})
        expect_quaternius_rig(point_cloud(mesh, count));
}

// quaternius posed by the runtime with its legs together (hips turned 9 degrees inwards, knees
// back out: the thighs touch from 24 % of the height up, the knees at 28 %), written out as a
// mesh and 10^5- and 10^6-point clouds in PLY files and read back as scans: every joint within
// 3 % of the posed skeleton, the crotch at the pelvis where the legs, followed up, merge at the
// knees.
TEST_F(ScanFiles, QuaterniusWithItsLegsTogetherIsWithin3PercentOfItsPosedSkeleton) {
    Scene scene;
    std::string error;
    ASSERT_TRUE(gltf::load(kQuaternius, &scene, &error)) << error;
    ScenePose pose;
    const baker::ScanGeometry posed = testing::quaternius_with_legs_together(scene, 9.0f, &pose);
    const auto truth = quaternius_joints(scene, pose);
    const float height = z_extent(posed);
    for (const auto& [name, scan] :
         {std::pair{"legs_together.ply", posed},
          std::pair{"legs_together_cloud.ply", point_cloud(posed, 100000)},
          std::pair{"legs_together_dense_cloud.ply", point_cloud(posed, 1000000)}}) {
        baker::ScanGeometry back;
        ASSERT_TRUE(testing::write_ply((dir_ / name).string(), scan));
        ASSERT_TRUE(baker::load_scan((dir_ / name).string(), &back, &error)) << error;
        EXPECT_EQ(back.positions.size(), scan.positions.size());
        EXPECT_EQ(back.faces.size(), scan.faces.size());
        baker::Rig rig;
        expect_quaternius_rig(back, truth, height, &rig);
        ASSERT_EQ(rig.feature_rules[0].first, "crotch");
        EXPECT_EQ(rig.feature_rules[0].second, "pelvis_sections");
        ASSERT_FALSE(rig.disagreements.empty());
        EXPECT_EQ(rig.disagreements[0].name, "crotch");
        EXPECT_EQ(rig.disagreements[0].other, "legs_merge");
        EXPECT_GT(rig.disagreements[0].apart, 0.2f);  // the legs merge at the knees
    }
}

// How the synthetic body's thighs meet below the torso: apart (their tops nearly touch), touching
// each other down to the knees (turned inwards, the shins back out), or fused into one round
// section down to the knees with no seam between them (a long skirt).
enum class Thighs { apart, touching, fused };

// A T-posed body of open cylinders and boxes, y up, the character's left at +x, facing +z,
// height about 1.75, the crotch where the torso ends (y 0.85); `place` maps it into the scan's
// coordinates.
baker::ScanGeometry synthetic_body(const std::function<glm::vec3(glm::vec3)>& place,
                                   Thighs thighs = Thighs::apart) {
    baker::ScanGeometry s;
    s.source = "synthetic";
    auto tube = [&](glm::vec3 a, glm::vec3 b, float r0, float r1) {
        const glm::vec3 d = glm::normalize(b - a);
        const glm::vec3 e1 = glm::normalize(
            glm::cross(d, std::abs(d.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0)));
        const glm::vec3 e2 = glm::cross(d, e1);
        const int rings = 40, around = 24;
        const uint32_t first = uint32_t(s.positions.size());
        for (int i = 0; i <= rings; ++i)
            for (int k = 0; k < around; ++k) {
                const float t = float(i) / rings, phi = 6.2831853f * float(k) / around;
                const float r = r0 + t * (r1 - r0);
                s.positions.push_back(
                    place(a + t * (b - a) + r * (std::cos(phi) * e1 + std::sin(phi) * e2)));
            }
        for (int i = 0; i < rings; ++i)
            for (int k = 0; k < around; ++k) {
                const uint32_t p = first + uint32_t(i * around + k),
                               q = first + uint32_t(i * around + (k + 1) % around);
                s.faces.push_back({p, q, q + around});
                s.faces.push_back({p, q + around, p + around});
            }
    };
    tube({0, 0.85f, 0}, {0, 1.5f, 0}, 0.16f, 0.17f);  // torso
    tube({0, 1.5f, 0}, {0, 1.75f, 0}, 0.1f, 0.1f);    // head
    if (thighs == Thighs::fused) tube({0, 0.9f, 0}, {0, 0.5f, 0}, 0.17f, 0.13f);
    for (float side : {1.0f, -1.0f}) {
        if (thighs == Thighs::apart) {
            tube({side * 0.09f, 0.9f, 0}, {side * 0.09f, 0.06f, 0}, 0.08f, 0.05f);  // leg
        } else {
            if (thighs == Thighs::touching)  // overlapping the other by 1 cm
                tube({side * 0.085f, 0.9f, 0}, {side * 0.065f, 0.5f, 0}, 0.09f, 0.07f);
            tube({side * 0.065f, 0.55f, 0}, {side * 0.09f, 0.06f, 0}, 0.06f, 0.045f);  // shin
        }
        tube({side * 0.09f, 0.03f, -0.05f}, {side * 0.09f, 0.03f, 0.2f}, 0.04f, 0.04f);  // foot
        tube({side * 0.12f, 1.4f, 0}, {side * 0.72f, 1.4f, 0}, 0.055f, 0.035f);          // arm
        tube({side * 0.72f, 1.4f, 0}, {side * 0.9f, 1.4f, 0}, 0.05f, 0.05f);             // hand
    }
    return s;
}

const std::function<glm::vec3(glm::vec3)> kPlacements[] = {
    [](glm::vec3 p) { return p; },
    [](glm::vec3 p) { return 1000.0f * glm::vec3(p.x, -p.z, p.y); },  // Z-up, millimetres
    [](glm::vec3 p) { return glm::vec3(-p.z, p.x, -p.y) * 0.01f; },   // -Z up, tiny
    [](glm::vec3 p) {  // turned 30 degrees about its up axis, off the coordinate axes
        return glm::angleAxis(0.5236f, glm::vec3(0, 1, 0)) * p + glm::vec3(3, -1, 2);
    },
};

// The synthetic body's joints detected within 3 % of its height at every placement, as a mesh
// and as a 10^5-point cloud, the crotch placed by `crotch_rule`; prints the worst joint.
void expect_synthetic_rig(Thighs thighs, const char* crotch_rule) {
    const float knee_x = thighs == Thighs::apart ? 0.09f : 0.065f;
    const std::pair<const char*, glm::vec3> expected[] = {
        {"shoulder_left", {0.16f, 1.4f, 0}}, {"wrist_right", {-0.72f, 1.4f, 0}},
        {"hip_left", {0.09f, 0.94f, 0}},     {"hip_right", {-0.09f, 0.94f, 0}},
        {"knee_left", {knee_x, 0.5f, 0}},    {"ankle_right", {-0.09f, 0.04f, 0}}};
    double worst = 0;
    for (const auto& place : kPlacements)
        for (bool cloud : {false, true}) {
            const baker::ScanGeometry mesh = synthetic_body(place, thighs);
            const baker::ScanGeometry scan = cloud ? point_cloud(mesh, 100000) : mesh;
            baker::Rig rig;
            std::vector<std::string> notes;
            std::string error;
            ASSERT_TRUE(baker::detect_rig(scan, baker::Rig(), &rig, &notes, &error)) << error;
            const float scale = glm::length(place(glm::vec3(1, 0, 0)) - place(glm::vec3(0)));
            EXPECT_LT(glm::distance(*rig.up, glm::normalize(place(glm::vec3(0, 1, 0)) - place({}))),
                      1e-5f);
            EXPECT_EQ(rig.feature_rules[0].second, crotch_rule) << (cloud ? "cloud" : "mesh");
            for (const auto& [name, body] : expected) {
                ASSERT_NE(rig.joint(name), nullptr) << name;
                const double e =
                    glm::distance(rig.joint(name)->position, place(body)) / (1.75f * scale);
                EXPECT_LT(e, 0.03) << name << (cloud ? " (cloud)" : " (mesh)");
                worst = std::max(worst, e);
            }
        }
    std::printf("synthetic body, %s thighs: worst joint %.2f %% of the height off\n",
                thighs == Thighs::apart      ? "apart"
                : thighs == Thighs::touching ? "touching"
                                             : "fused",
                100 * worst);
}

TEST(ScanRig, SyntheticBodyAtAnyScaleAndUpAxis) {
    // The legs merge a little below the torso (the gap between the thighs' tops is narrower than
    // a slice's cells); the crotch is where the pelvis' section begins.
    expect_synthetic_rig(Thighs::apart, "pelvis_sections");
}

TEST(ScanRig, SyntheticBodyWithTouchingThighsAtAnyScaleAndUpAxis) {
    expect_synthetic_rig(Thighs::touching, "pelvis_sections");
}

TEST(ScanRig, SyntheticBodyWithFusedThighsTakesTheCrotchFromTheArmpits) {
    // No seam tells the thighs from the pelvis: the legs merge at the knees, below half the
    // armpits' height, and a standing human's proportions place the crotch.
    expect_synthetic_rig(Thighs::fused, "armpit_proportions");
}

TEST(ScanRig, GivenPointsAndJointsWinOverDetection) {
    const baker::ScanGeometry scan = synthetic_body([](glm::vec3 p) { return p; });
    baker::Rig given;
    given.joints = {{"elbow_left", "", {0.4f, 1.41f, 0.01f}, ""}};
    given.feature_points = {{"crotch", {0, 0.8f, 0}}};
    baker::Rig rig;
    std::vector<std::string> notes;
    std::string error;
    ASSERT_TRUE(baker::detect_rig(scan, given, &rig, &notes, &error)) << error;
    EXPECT_EQ(rig.joint("elbow_left")->position, glm::vec3(0.4f, 1.41f, 0.01f));
    EXPECT_EQ(rig.joint("elbow_left")->parent, "shoulder_left");
    EXPECT_EQ(rig.joint("elbow_left")->rule, "given");
    EXPECT_EQ(rig.joint("elbow_right")->rule, "narrowest_near_halfway");
    EXPECT_EQ(*rig.feature("crotch"), glm::vec3(0, 0.8f, 0));
    EXPECT_EQ(rig.feature_rules[0], (std::pair<std::string, std::string>{"crotch", "given"}));
    EXPECT_EQ(rig.feature_rules[1].second, "torso_widens");
}

// The rig is checked against itself: a crotch or knee given where a human's proportions put
// neither is kept, and the disagreement says where the proportions would.
TEST(ScanRig, JointsAreCheckedAgainstEachOther) {
    const baker::ScanGeometry scan = synthetic_body([](glm::vec3 p) { return p; });
    baker::Rig given;
    given.feature_points = {{"crotch", {0, 0.6f, 0}}};
    given.joints = {{"knee_left", "", {0.09f, 0.15f, 0}, ""}};
    baker::Rig rig;
    std::vector<std::string> notes;
    std::string error;
    ASSERT_TRUE(baker::detect_rig(scan, given, &rig, &notes, &error)) << error;
    ASSERT_EQ(rig.disagreements.size(), 2u);
    const baker::RigDisagreement& crotch = rig.disagreements[0];
    EXPECT_EQ(crotch.name, "crotch");
    EXPECT_EQ(crotch.kept, "given");
    EXPECT_EQ(crotch.other, "armpit_proportions");
    EXPECT_NEAR(crotch.other_position.y, 0.85f, 0.03f * 1.75f);  // where the torso ends
    EXPECT_NEAR(crotch.apart, 0.25f / 1.75f, 0.03f);
    const baker::RigDisagreement& knee = rig.disagreements[1];
    EXPECT_EQ(knee.name, "knee_left");
    EXPECT_EQ(knee.kept, "given");
    EXPECT_EQ(knee.other, "hip_knee_ankle_ratio");
    EXPECT_NE(knee.why.find("hip-knee : knee-ankle is"), std::string::npos) << knee.why;
    EXPECT_EQ(rig.joint("knee_left")->position, glm::vec3(0.09f, 0.15f, 0));
}

TEST(ScanRig, ShapesWithoutLimbsAreOneSentence) {
    baker::ScanGeometry ball;
    ball.source = "ball.ply";
    for (int i = 0; i < 20000; ++i) {
        const float z = 2.0f * float(i) / 20000 - 1.0f, phi = 2.39996f * float(i);
        const float r = std::sqrt(1 - z * z);
        ball.positions.push_back({r * std::cos(phi), r * std::sin(phi), z});
    }
    baker::ScanGeometry flat = ball;
    for (glm::vec3& p : flat.positions) p.z = 0;
    baker::ScanGeometry dot;
    dot.source = "dot.ply";
    dot.positions.assign(10, glm::vec3(1, 2, 3));
    for (const baker::ScanGeometry* scan : {&ball, &flat, &dot}) {
        baker::Rig rig;
        std::vector<std::string> notes;
        std::string error;
        EXPECT_FALSE(baker::detect_rig(*scan, baker::Rig(), &rig, &notes, &error));
        EXPECT_EQ(error.rfind(scan->source + ": ", 0), 0u) << error;
        EXPECT_EQ(error.back(), '.') << error;
    }
}

TEST(ScanScene, RigWithoutALimbJointIsRefused) {
    const baker::ScanGeometry scan = synthetic_body([](glm::vec3 p) { return p; });
    baker::Rig rig;
    std::vector<std::string> notes;
    std::string error;
    ASSERT_TRUE(baker::detect_rig(scan, baker::Rig(), &rig, &notes, &error)) << error;
    rig.joints.erase(std::remove_if(rig.joints.begin(), rig.joints.end(),
                                    [](const baker::RigJoint& j) { return j.name == "knee_left"; }),
                     rig.joints.end());
    Scene scene;
    EXPECT_FALSE(baker::make_scan_scene(scan, rig, &scene, &error));
    EXPECT_NE(error.find("knee_left"), std::string::npos) << error;
}

// Bakes the scan through its detected rig; every limb is modelled.
baker::BakeReport bake_scan(const baker::ScanGeometry& scan, SweepAsset* asset, Scene* scene) {
    baker::Rig rig;
    std::vector<std::string> notes;
    std::string error;
    EXPECT_TRUE(baker::detect_rig(scan, baker::Rig(), &rig, &notes, &error)) << error;
    EXPECT_TRUE(baker::make_scan_scene(scan, rig, scene, &error)) << error;
    baker::BakeReport report;
    EXPECT_TRUE(baker::bake(*scene, baker::BakeOptions(), asset, &report, &error)) << error;
    EXPECT_EQ(asset->limbs.size(), 4u);
    for (const baker::LimbReport& l : report.limbs) {
        EXPECT_TRUE(l.modelled) << l.name << ": " << l.problem;
        EXPECT_LT(l.with_residuals.max, 1e-5 * report.height) << l.name;
    }
    return report;
}

TEST(ScanBake, QuaterniusAsAScanBakesFourLimbsWhoseJointsBendTheNaturalWay) {
    baker::ScanGeometry scan;
    std::string error;
    ASSERT_TRUE(baker::load_scan(kQuaternius, &scan, &error)) << error;
    SweepAsset asset;
    Scene scene;
    const baker::BakeReport report = bake_scan(scan, &asset, &scene);
    for (const baker::LimbReport& l : report.limbs) {
        EXPECT_GT(l.vertices, 300u) << l.name;
        EXPECT_LT(l.lattice_only.rms / l.length, 0.005) << l.name;
    }
    // +X of the elbow and knee frames: a positive turn brings the forearm forward (quaternius
    // faces -Y) and the shin backward.
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    for (const char* joint : {"elbow_left", "knee_right"}) {
        const int32_t j = scene.skeleton.find(joint);
        pose.locals[j].rotation =
            pose.locals[j].rotation * glm::angleAxis(1.0f, glm::vec3(1, 0, 0));
    }
    update_matrices(scene, pose);
    ScenePose bind = make_pose(scene);
    set_bind_pose(scene, bind);
    update_matrices(scene, bind);
    auto moved = [&](const char* joint) {
        const int32_t j = scene.skeleton.find(joint);
        return glm::vec3(pose.models[j][3]) - glm::vec3(bind.models[j][3]);
    };
    EXPECT_LT(moved("wrist_left").y, -0.5f * asset.limbs[0].rest_length[1]);
    EXPECT_GT(moved("ankle_right").y, 0.5f * asset.limbs[3].rest_length[1]);
}

TEST(ScanBake, PointCloudBakesOneLayerPerLimbAndItsReconstructionSurface) {
    baker::ScanGeometry mesh;
    std::string error;
    ASSERT_TRUE(baker::load_scan(kQuaternius, &mesh, &error)) << error;
    SweepAsset asset;
    Scene scene;
    bake_scan(point_cloud(mesh, 60000), &asset, &scene);
    for (const Limb& l : asset.limbs) EXPECT_EQ(l.layers.size(), 1u) << l.name;
    // The points stay points; the limbs' displaced surfaces are a second, triangle primitive
    // of 96 x 48 quads per limb whose vertices the sweep puts on the surface at bind.
    const std::vector<Primitive>& prims = asset.scene.meshes[0].primitives;
    ASSERT_EQ(prims.size(), 2u);
    EXPECT_TRUE(prims[0].indices.empty());
    EXPECT_EQ(prims[1].positions.size(), 4u * 97u * 49u);
    EXPECT_EQ(prims[1].indices.size(), 4u * 96u * 48u * 6u);
    Character character;
    ASSERT_TRUE(
        make_character(asset, make_sweep_rig(asset, &error), Deformer::sweep, &character, &error))
        << error;
    set_bind_pose(asset.scene, character.pose);
    const SweepStatePtr frame = make_sweep_state(asset);
    ASSERT_TRUE(update_character(character, frame.get()));
    std::vector<glm::vec3> drawn(vertex_count(asset.scene));
    ASSERT_TRUE(deform_character(
        character, frame.get(), interleaved_layout(asset.scene, sizeof(glm::vec3), 0, kNoAttribute),
        drawn.data(), drawn.size() * sizeof(glm::vec3)));
    const glm::vec3* p = &drawn[prims[0].positions.size()];  // the second primitive's
    const size_t n = prims[1].positions.size();
    float worst = 0;
    for (size_t i = 0; i < n; ++i)
        worst = std::max(worst, glm::distance(p[i], prims[1].positions[i]));
    EXPECT_LT(worst, 1e-5f * asset.height);
    // The grid's displacements are the lattice's function as OpenSubdiv's patches evaluate it
    // (docs/design.md §5): the arm's surface from OpenSubdiv is the grid.
    const Limb& arm = asset.limbs[0];
    const DisplacementLayer& layer = arm.layers[0];
    LatticePoints at;
    std::vector<glm::vec3> expected;
    glm::mat4 bind[3];
    for (int k = 0; k < 3; ++k) bind[k] = character.pose.models[arm.joints[k]];
    const LimbPose rest = pose_limb(arm, bind, bind);
    for (const LimbVertex& v : arm.vertices)
        if (v.vertex >= prims[0].positions.size()) {
            at.u.push_back(v.u), at.v.push_back(v.v);
            expected.push_back(prims[1].positions[v.vertex - prims[0].positions.size()]);
        }
    ASSERT_EQ(expected.size(), 97u * 49u);
    const auto patches =
        LatticeEvaluator::create(layer.lattice.columns, layer.lattice.cells, at, &error);
    ASSERT_TRUE(patches) << error;
    std::vector<float> d(at.u.size());
    ASSERT_TRUE(patches->evaluate(layer.lattice, d));
    worst = 0;
    for (size_t i = 0; i < d.size(); ++i) {
        const float s = layer.s_of(at.v[i]);
        worst = std::max(worst,
                         glm::distance(sweep_point(arm, section_at(arm, rest, s), s, at.u[i], d[i]),
                                       expected[i]));
    }
    EXPECT_LT(worst, 1e-5f * asset.height);
    // Serialized and loaded back, the asset is the same.
    SweepAsset back;
    ASSERT_TRUE(deserialize_asset(serialize_asset(asset), "cloud.sweep", &back, &error)) << error;
    EXPECT_EQ(back.scene.meshes[0].primitives.size(), 2u);
}

// Characters the detection was not tuned on, the skin ignored: RobotExpressive is a robot of
// rigid shells with a big head and long forearms; CesiumMan's arms hang lower.
class UnseenScan : public ::testing::TestWithParam<const char*> {};

TEST_P(UnseenScan, BakesFourLimbs) {
    baker::ScanGeometry scan;
    std::string error;
    ASSERT_TRUE(
        baker::load_scan(std::string(SWEEPSKIN_TEST_DATA) + "/" + GetParam(), &scan, &error))
        << error;
    SweepAsset asset;
    Scene scene;
    bake_scan(scan, &asset, &scene);
}

// Against the file's own skeleton, its joints as the bake picks them for each limb: their
// conventions differ (CesiumMan's hips sit at the crotch, mannequiny's ankles high in the foot,
// RobotExpressive's forearms are twice its upper arms), so 10 % of the height bounds them all.
TEST_P(UnseenScan, DetectedJointsAreWithin10PercentOfItsSkeleton) {
    const std::string path = std::string(SWEEPSKIN_TEST_DATA) + "/" + GetParam();
    Scene scene;
    baker::ScanGeometry scan;
    std::string error;
    ASSERT_TRUE(gltf::load(path, &scene, &error)) << error;
    ASSERT_TRUE(baker::load_scan(path, &scan, &error)) << error;
    const baker::BindMesh mesh = baker::make_bind_mesh(scene, baker::BindSkeleton::each_skin);
    std::vector<char> is_joint(scene.skeleton.names.size(), 0);
    for (const Skin& skin : scene.skins)
        for (int32_t j : skin.joints) is_joint[size_t(j)] = 1;
    const baker::LimbSearch search = baker::find_limbs(scene.skeleton, mesh, is_joint);
    ASSERT_EQ(search.limbs.size(), 4u);
    baker::Rig rig;
    std::vector<std::string> notes;
    ASSERT_TRUE(baker::detect_rig(scan, baker::Rig(), &rig, &notes, &error)) << error;
    float lo = INFINITY, hi = -INFINITY;
    for (const glm::vec3& p : scan.positions)
        lo = std::min(lo, glm::dot(p, *rig.up)), hi = std::max(hi, glm::dot(p, *rig.up));
    const char* names[2][3] = {{"shoulder", "elbow", "wrist"}, {"hip", "knee", "ankle"}};
    double worst = 0;
    for (const baker::LimbChain& limb : search.limbs)
        for (int k = 0; k < 3; ++k) {
            const std::string name = names[limb.kind == LimbKind::arm ? 0 : 1][k] +
                                     std::string(limb.side == Side::left ? "_left" : "_right");
            const glm::vec3 truth(mesh.bind_models[size_t(limb.joints[k])][3]);
            worst = std::max(
                worst, double(glm::distance(rig.joint(name)->position, truth)) / double(hi - lo));
        }
    EXPECT_LT(worst, 0.1);
    std::printf("%s: worst joint %.2f %% of the height off the skeleton\n", GetParam(),
                100 * worst);
}

INSTANTIATE_TEST_SUITE_P(Fixtures, UnseenScan,
                         ::testing::Values("RobotExpressive.glb", "mannequiny.glb",
                                           "CesiumMan.glb"));

// mannequiny's walk on quaternius treated as a scan: every clip arrives, and through the walk
// each foot is ahead when the source's same foot is, by the legs' length ratio.
TEST(Retarget, WalkFollowsTheSourceFootForFoot) {
    baker::ScanGeometry scan;
    std::string error;
    ASSERT_TRUE(baker::load_scan(kQuaternius, &scan, &error)) << error;
    baker::Rig rig;
    std::vector<std::string> notes;
    ASSERT_TRUE(baker::detect_rig(scan, baker::Rig(), &rig, &notes, &error)) << error;
    Scene target, source;
    ASSERT_TRUE(baker::make_scan_scene(scan, rig, &target, &error)) << error;
    ASSERT_TRUE(gltf::load(std::string(SWEEPSKIN_TEST_DATA) + "/mannequiny.glb", &source, &error))
        << error;
    ASSERT_TRUE(baker::retarget_clips(source, &target, 30.0f, &error)) << error;
    ASSERT_EQ(target.clips.size(), source.clips.size());
    const int32_t walk = target.find_clip("walk");
    ASSERT_GE(walk, 0);
    EXPECT_EQ(target.clips[walk].duration, source.clips[source.find_clip("walk")].duration);
    ScenePose sp = make_pose(source), tp = make_pose(target);
    auto ahead = [](const Scene& scene, ScenePose& pose, const Clip& clip, float t, const char* l,
                    const char* r, const glm::vec3& forward) {
        set_bind_pose(scene, pose);
        sample(clip, t, pose.locals, pose.weights);
        update_matrices(scene, pose);
        const glm::vec3 d = glm::vec3(pose.models[scene.skeleton.find(l)][3]) -
                            glm::vec3(pose.models[scene.skeleton.find(r)][3]);
        return glm::dot(d, forward);
    };
    const Clip& src_walk = source.clips[source.find_clip("walk")];
    float biggest = 0;
    for (float t = src_walk.start; t <= src_walk.start + src_walk.duration; t += 0.1f) {
        const float s = ahead(source, sp, src_walk, t, "foot.l", "foot.r", {0, 0, 1});
        const float d =
            ahead(target, tp, target.clips[walk], t, "ankle_left", "ankle_right", {0, -1, 0});
        biggest = std::max(biggest, std::abs(s));
        if (std::abs(s) > 0.1f) {
            EXPECT_GT(s * d, 0.0f) << "t = " << t;
        }
        for (const char* j : {"elbow_left", "knee_right"}) {
            const int32_t n = target.skeleton.find(j);
            EXPECT_NEAR(glm::distance(glm::vec3(tp.models[n][3]),
                                      glm::vec3(tp.models[target.skeleton.parents[n]][3])),
                        glm::length(target.skeleton.rest[n].translation), 1e-3f * 0.0187f);
        }
    }
    EXPECT_GT(biggest, 0.2f);  // the source strides
}

}  // namespace
}  // namespace sweepskin
