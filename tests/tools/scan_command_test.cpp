// `sweepskin rig` and `sweepskin bake` on scans: the rig file's schema, a corrected rig baked
// back, point clouds, poses of the result, and bad input failing with one sentence and no output.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "scan_samples.h"
#include "sweepskin/gltf/load.h"

namespace {

namespace fs = std::filesystem;
using sweepskin::testing::shell_word;
using sweepskin::testing::sweepskin;

const std::string kQuaternius = std::string(SWEEPSKIN_TEST_DATA) + "/quaternius_men_casual.glb";

class ScanCommand : public sweepskin::testing::TempDirTest {
  protected:
    std::string path(const char* name) const { return (dir_ / name).string(); }
    nlohmann::json read_json(const std::string& p) const {
        nlohmann::json j;
        std::ifstream(p) >> j;
        return j;
    }
    void ok(const std::string& args) {
        std::string log;
        ASSERT_EQ(sweepskin(args, &log), 0) << args << "\n" << log;
    }
    // Fails with one sentence on stderr and writes nothing at `output`.
    void fails(const std::string& args, const std::string& output, const std::string& expect) {
        std::string log;
        EXPECT_EQ(sweepskin(args, &log), 1) << args << "\n" << log;
        EXPECT_NE(log.find(expect), std::string::npos) << log;
        EXPECT_FALSE(fs::exists(output)) << output;
        // Progress lines aside, one line: the error.
        size_t errors = 0;
        std::istringstream lines(log);
        for (std::string line; std::getline(lines, line);)
            if (line.rfind("bake: ", 0) != 0) {
                ++errors;
                EXPECT_EQ(line.back(), '.') << line;
            }
        EXPECT_EQ(errors, 1u) << log;
    }
};

TEST_F(ScanCommand, RigFileHasTheDocumentedSchema) {
    ok("rig " + shell_word(kQuaternius) + " -o " + shell_word(path("rig.json")));
    const nlohmann::json rig = read_json(path("rig.json"));
    EXPECT_TRUE(rig["units"].is_string());
    EXPECT_EQ(rig["up"], nlohmann::json({0.0, 0.0, 1.0}));
    for (const char* f :
         {"crotch", "armpit_left", "armpit_right", "shoulder_left", "shoulder_right"})
        EXPECT_EQ(rig["feature_points"][f].size(), 3u) << f;
    std::vector<std::string> names;
    for (const auto& j : rig["joints"]) {
        names.push_back(j["name"]);
        EXPECT_EQ(j["position"].size(), 3u);
        EXPECT_TRUE(j["parent"].is_null() || j["parent"].is_string());
        EXPECT_TRUE(j["rule"].is_string()) << j["name"];
    }
    for (const char* side : {"_left", "_right"})
        for (const char* joint : {"shoulder", "elbow", "wrist", "hip", "knee", "ankle"})
            EXPECT_NE(std::find(names.begin(), names.end(), std::string(joint) + side), names.end())
                << joint << side;
    for (const auto& [name, point] : rig["feature_points"].items())
        EXPECT_TRUE(rig["feature_point_rules"][name].is_string()) << name;
    ASSERT_TRUE(rig["disagreements"].is_array());
    for (const auto& d : rig["disagreements"]) {
        for (const char* key : {"name", "kept", "other", "why"}) EXPECT_TRUE(d[key].is_string());
        EXPECT_EQ(d["other_position"].size(), 3u);
        EXPECT_GT(d["apart"].get<double>(), 0.0);
    }
}

// Thighs that touch down to the knees (quaternius posed by the runtime with its legs together,
// written as a PLY mesh): `rig` says which rule placed each point and joint, in the file and on
// the terminal, and that the legs, followed up, merge far below the crotch the pelvis gives.
TEST_F(ScanCommand, RigSaysWhichRulePlacedEachJointAndWhereRulesDisagree) {
    sweepskin::Scene scene;
    std::string error;
    ASSERT_TRUE(sweepskin::gltf::load(kQuaternius, &scene, &error)) << error;
    sweepskin::ScenePose pose;
    ASSERT_TRUE(sweepskin::testing::write_ply(
        path("together.ply"),
        sweepskin::testing::quaternius_with_legs_together(scene, 9.0f, &pose)));
    std::string log;
    ASSERT_EQ(
        sweepskin("rig " + shell_word(path("together.ply")) + " -o " + shell_word(path("rig.json")),
                  &log),
        0)
        << log;
    const nlohmann::json rig = read_json(path("rig.json"));
    EXPECT_EQ(rig["feature_point_rules"]["crotch"], "pelvis_sections");
    EXPECT_EQ(rig["feature_point_rules"]["armpit_left"], "torso_widens");
    for (const auto& j : rig["joints"])
        if (j["name"] == "hip_left" || j["name"] == "knee_right") {
            EXPECT_EQ(j["rule"], j["name"] == "hip_left" ? "thigh_axis_torso_proportion"
                                                         : "hip_ankle_proportion");
        }
    ASSERT_EQ(rig["disagreements"].size(), 1u);
    const nlohmann::json& d = rig["disagreements"][0];
    EXPECT_EQ(d["name"], "crotch");
    EXPECT_EQ(d["kept"], "pelvis_sections");
    EXPECT_EQ(d["other"], "legs_merge");
    EXPECT_GT(d["apart"].get<double>(), 0.2);
    EXPECT_NE(log.find("feature points by rule: pelvis_sections: crotch; torso_widens: "
                       "armpit_left, armpit_right"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("hip_ankle_proportion: knee_left, knee_right"), std::string::npos) << log;
    EXPECT_NE(log.find("disagreement on crotch: kept pelvis_sections; legs_merge puts it "),
              std::string::npos)
        << log;
    // The legs bake from the crotch down: thighs and all, not the shins alone.
    ok("bake " + shell_word(path("together.ply")) + " -o " + shell_word(path("t.sweep")) +
       " --report " + shell_word(path("report.json")));
    const nlohmann::json report = read_json(path("report.json"));
    for (const auto& l : report["limbs"]) {
        EXPECT_TRUE(l["modelled"].get<bool>()) << l["name"];
        EXPECT_LT(l["error_lattice_only"]["max_relative"].get<double>(), 0.005) << l["name"];
        if (l["name"].get<std::string>().rfind("leg", 0) == 0) {
            EXPECT_GT(l["length"].get<double>(), 0.4 * report["height"].get<double>());
        }
    }
}

TEST_F(ScanCommand, CorrectedRigBakesAndPoses) {
    ok("rig " + shell_word(kQuaternius) + " -o " + shell_word(path("rig.json")));
    nlohmann::json rig = read_json(path("rig.json"));
    // The user moves the left elbow and keeps only the joints they care about.
    nlohmann::json joints = nlohmann::json::array();
    for (auto j : rig["joints"])
        if (j["name"] == "elbow_left") {
            j["position"][0] = 0.0034;
            joints.push_back(j);
        }
    rig["joints"] = joints;
    std::ofstream(path("fixed.json")) << rig.dump();
    ok("rig " + shell_word(kQuaternius) + " --rig " + shell_word(path("fixed.json")) + " -o " +
       shell_word(path("again.json")));
    const nlohmann::json again = read_json(path("again.json"));  // outlives the loop
    for (const auto& j : again["joints"])
        if (j["name"] == "elbow_left") {
            EXPECT_FLOAT_EQ(j["position"][0].get<float>(), 0.0034f);
        }
    ok("bake " + shell_word(kQuaternius) + " --rig " + shell_word(path("fixed.json")) + " -o " +
       shell_word(path("q.sweep")) + " --report " + shell_word(path("report.json")));
    const nlohmann::json report = read_json(path("report.json"));
    ASSERT_EQ(report["limbs"].size(), 4u);
    for (const auto& l : report["limbs"]) EXPECT_TRUE(l["modelled"].get<bool>()) << l["name"];
    EXPECT_EQ(report["limbs"][0]["joints"][1], "elbow_left");
    EXPECT_TRUE(report["stage_seconds"].contains("scan_rig"));
    // The bake held at least the scan's mesh and the asset it wrote.
    EXPECT_GT(report["peak_memory_bytes"].get<size_t>(),
              std::filesystem::file_size(path("q.sweep")));
    ok("inspect " + shell_word(path("q.sweep")));
    ok("pose " + shell_word(path("q.sweep")) +
       " --mode sweep --rotate elbow_left=1,0,0,80 --rotate knee_right=1,0,0,60 --out " +
       shell_word(path("pose.json")));
    EXPECT_EQ(read_json(path("pose.json"))["meshes"][0]["positions"].size(), 3u * 12516u);
}

TEST_F(ScanCommand, PoseFileIsManyRotatesAndClipsComeRetargeted) {
    ok("bake " + shell_word(kQuaternius) + " --scan --clips-from " +
       shell_word(std::string(SWEEPSKIN_TEST_DATA) + "/mannequiny.glb") + " -o " +
       shell_word(path("q.sweep")));
    std::ofstream(path("pose.json"))
        << R"({"rotations": [{"joint": "elbow_left", "axis": [1, 0, 0], "degrees": 90},
                             {"joint": "knee_right", "axis": [1, 0, 0], "degrees": 45},
                             {"joint": "elbow_left", "axis": [0, 1, 0], "degrees": 30}]})";
    const std::string asset = shell_word(path("q.sweep")) + " --mode sweep";
    ok("pose " + asset + " --pose-file " + shell_word(path("pose.json")) + " -o " +
       shell_word(path("a.json")));
    ok("pose " + asset +
       " --rotate elbow_left=1,0,0,90 --rotate knee_right=1,0,0,45 --rotate elbow_left=0,1,0,30 "
       "-o " +
       shell_word(path("b.json")));
    EXPECT_EQ(read_json(path("a.json")), read_json(path("b.json")));
    ok("pose " + asset + " --clip walk --time 0.5 -o " + shell_word(path("walk.json")));
    EXPECT_NE(read_json(path("walk.json")), read_json(path("a.json")));
    std::ofstream(path("bad.json"))
        << R"({"rotations": [{"joint": "elbow_left", "axis": [1, 0]}]})";
    fails("pose " + asset + " --pose-file " + shell_word(path("bad.json")) + " -o " +
              shell_word(path("c.json")),
          path("c.json"), "bad.json: rotation 0 is not");
}

TEST_F(ScanCommand, PointCloudBakes) {
    sweepskin::baker::ScanGeometry mesh;
    std::string error;
    ASSERT_TRUE(sweepskin::baker::load_scan(kQuaternius, &mesh, &error)) << error;
    ASSERT_TRUE(sweepskin::testing::write_ply(path("cloud.ply"),
                                              sweepskin::testing::point_cloud(mesh, 100000)));
    ok("bake " + shell_word(path("cloud.ply")) + " -o " + shell_word(path("c.sweep")) +
       " --report " + shell_word(path("report.json")));
    const nlohmann::json report = read_json(path("report.json"));  // outlives the loop
    for (const auto& l : report["limbs"]) EXPECT_TRUE(l["modelled"].get<bool>()) << l["name"];
    // Posed, the points and the reconstruction surface as glTF: valid for the Khronos validator.
    ok("pose " + shell_word(path("c.sweep")) + " --mode sweep --rotate knee_left=1,0,0,90 --out " +
       shell_word(path("pose.glb")));
    ASSERT_TRUE(fs::exists(fs::path(SWEEPSKIN_REFERENCE_DIR) / "node_modules" / "gltf-validator"))
        << "the Khronos glTF validator is not installed: run `npm ci --prefix tests/reference`";
    std::string log;
    EXPECT_EQ(
        sweepskin::testing::run(
            "node " + shell_word(std::string(SWEEPSKIN_REFERENCE_DIR) + "/validate_gltf.mjs") +
                " " + shell_word(path("pose.glb")),
            &log),
        0)
        << log;
    EXPECT_NE(log.find(": 0 errors, 0 warnings"), std::string::npos) << log;
}

TEST_F(ScanCommand, BadInputFailsWithOneSentenceAndNoOutput) {
    std::ofstream(path("broken.ply"))
        << "ply\nformat ascii 1.0\nelement vertex 5\nproperty float "
           "x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
    fails("bake " + shell_word(path("broken.ply")) + " -o " + shell_word(path("out.sweep")),
          path("out.sweep"), "broken.ply: is truncated");
    std::ofstream ball(path("ball.off"));
    ball << "OFF\n2000 0 0\n";
    for (int i = 0; i < 2000; ++i) {
        const float z = 2.0f * float(i) / 2000 - 1.0f, r = std::sqrt(1 - z * z);
        ball << r * std::cos(2.39996f * float(i)) << " " << r * std::sin(2.39996f * float(i)) << " "
             << z << "\n";
    }
    ball.close();
    fails("rig " + shell_word(path("ball.off")) + " -o " + shell_word(path("rig.json")),
          path("rig.json"), "ball.off: no two legs found");
    std::ofstream(path("bad.json")) << "{\"up\": [0, 0]}";
    fails("bake " + shell_word(kQuaternius) + " --rig " + shell_word(path("bad.json")) + " -o " +
              shell_word(path("out.sweep")),
          path("out.sweep"), "bad.json: \"up\" is not an array of three numbers");
}

}  // namespace
