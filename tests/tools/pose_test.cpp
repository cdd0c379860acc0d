// `sweepskin pose` on baked assets: the sweep at the bind pose gives the skinned source back, the
// shape controls change only their limb, bad arguments fail with one sentence and no output,
// and the .glb output passes the Khronos glTF validator; `sweepskin quality` on a bent elbow.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "process.h"
#include "sweepskin/asset.h"

namespace {

namespace fs = std::filesystem;
using sweepskin::testing::run;
using sweepskin::testing::shell_word;
using sweepskin::testing::sweepskin;

class Pose : public sweepskin::testing::TempDirTest {
  protected:
    nlohmann::json left_arm_quality(const std::string& options);

    void SetUp() override {
        TempDirTest::SetUp();
        asset_ = (dir_ / "q.sweep").string();
        std::string log;
        ASSERT_EQ(sweepskin::testing::bake_fixture("quaternius_men_casual.glb", asset_, &log), 0)
            << log;
    }

    nlohmann::json pose(const std::string& args) {
        const fs::path out = dir_ / "pose.json";
        std::string log;
        EXPECT_EQ(sweepskin("pose " + shell_word(asset_) + " " + args + " --out " +
                                shell_word(out.string()),
                            &log),
                  0)
            << log;
        nlohmann::json j;
        std::ifstream(out) >> j;
        return j;
    }

    std::string asset_;
};

// Largest distance between corresponding vertices of two pose outputs, and the diagonal of the
// first one's bounding box.
std::pair<double, double> difference(const nlohmann::json& a, const nlohmann::json& b) {
    double worst = 0;
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (size_t m = 0; m < a["meshes"].size(); ++m) {
        const auto &pa = a["meshes"][m]["positions"], &pb = b["meshes"][m]["positions"];
        for (size_t i = 0; i + 2 < pa.size(); i += 3) {
            const glm::vec3 x(pa[i].get<float>(), pa[i + 1].get<float>(), pa[i + 2].get<float>());
            const glm::vec3 y(pb[i].get<float>(), pb[i + 1].get<float>(), pb[i + 2].get<float>());
            worst = std::max(worst, double(glm::distance(x, y)));
            lo = glm::min(lo, x), hi = glm::max(hi, x);
        }
    }
    return {worst, double(glm::distance(lo, hi))};
}

// Every vertex of a pose output, in the asset's vertex order (its meshes one after another).
std::vector<glm::vec3> positions_of(const nlohmann::json& posed) {
    std::vector<glm::vec3> out;
    for (const auto& mesh : posed["meshes"]) {
        const auto& p = mesh["positions"];
        for (size_t i = 0; i + 2 < p.size(); i += 3)
            out.emplace_back(p[i].get<float>(), p[i + 1].get<float>(), p[i + 2].get<float>());
    }
    return out;
}

TEST_F(Pose, SweepAtTheBindPoseIsTheSkinnedSource) {
    const auto [worst, extent] = difference(pose("--bind --mode lbs"), pose("--bind --mode sweep"));
    EXPECT_LT(worst, 1e-5 * extent);
}

TEST_F(Pose, GpuBackendGivesTheCpuPositions) {
    std::string log;
    if (sweepskin("pose " + shell_word(asset_) + " --backend gpu --out " +
                      shell_word((dir_ / "probe.json").string()),
                  &log) != 0 &&
        log.find("OpenGL 4.3 context") != std::string::npos)
        GTEST_SKIP() << log;
    for (const char* args :
         {"--mode sweep --bind --rotate LowerLeg.L=1,0,0,90 --scale arm_left=1.2",
          "--mode lbs --bind --rotate LowerArm.L=0,0,1,-90",
          "--mode dqs --bind --rotate LowerArm.L=0,0,1,-90 --twist arm_left=120"}) {
        const auto [worst, extent] = difference(pose(std::string(args) + " --backend cpu"),
                                                pose(std::string(args) + " --backend gpu"));
        EXPECT_LT(worst, 1e-5 * extent) << args;
    }
    // A glTF character: both skinnings, morph targets included (CesiumMan has none,
    // RobotExpressive has).
    for (const char* character : {"CesiumMan.glb", "RobotExpressive.glb"})
        for (const char* mode : {"lbs", "dqs"}) {
            nlohmann::json out[2];
            for (int gpu = 0; gpu < 2; ++gpu) {
                const fs::path file = dir_ / "gltf.json";
                ASSERT_EQ(
                    sweepskin("pose " +
                                  shell_word(std::string(SWEEPSKIN_TEST_DATA "/") + character) +
                                  " --clip 0 --time 0.5 --mode " + mode + " --backend " +
                                  (gpu ? "gpu" : "cpu") + " --out " + shell_word(file.string()),
                              &log),
                    0)
                    << log;
                std::ifstream(file) >> out[gpu];
            }
            const auto [worst, extent] = difference(out[0], out[1]);
            EXPECT_LT(worst, 1e-5 * extent) << character << " " << mode;
        }
}

TEST_F(Pose, ScaleChangesOnlyItsLimbAndVolumeOnlyBentLimbs) {
    const nlohmann::json rest = pose("--bind --mode sweep");
    const nlohmann::json fat = pose("--bind --mode sweep --scale arm_left=1.2");
    EXPECT_GT(difference(rest, fat).first, 0.0);
    // Every vertex off the left arm stays put, to the bit.
    sweepskin::SweepAsset asset;
    std::string log;
    ASSERT_TRUE(sweepskin::load_asset(asset_, &asset, &log)) << log;
    std::vector<bool> on_arm(sweepskin::vertex_count(asset.scene), false);
    for (const sweepskin::Limb& limb : asset.limbs)
        if (limb.name == "arm_left")
            for (const sweepskin::LimbVertex& v : limb.vertices) on_arm[v.vertex] = true;
    const std::vector<glm::vec3> before = positions_of(rest), after = positions_of(fat);
    ASSERT_EQ(before.size(), on_arm.size());
    size_t moved = 0;
    for (size_t v = 0; v < before.size(); ++v) {
        if (!on_arm[v]) {
            ASSERT_EQ(after[v], before[v]) << v;
        }
        moved += after[v] != before[v];
    }
    EXPECT_GT(moved, 300u);
    EXPECT_LT(difference(rest, pose("--bind --mode sweep --no-volume")).first, 1e-9);
    // Volume keeping is the default, and --volume says so.
    const nlohmann::json bent = pose("--bind --mode sweep --rotate LowerArm.L=0,0,1,100");
    EXPECT_EQ(
        difference(bent, pose("--bind --mode sweep --volume --rotate LowerArm.L=0,0,1,100")).first,
        0.0);
    EXPECT_GT(
        difference(bent, pose("--bind --mode sweep --no-volume --rotate LowerArm.L=0,0,1,100"))
            .first,
        0.0);
}

// --detail: a weight stands for every later level too, so LIMB=0 turns all of them off; the
// base sweep differs from the baked surface, and unit weights give that back.
TEST_F(Pose, DetailWeighsTheLatticeLevels) {
    const nlohmann::json baked = pose("--bind --mode sweep");
    const nlohmann::json base = pose("--bind --mode sweep --detail all=0,residual=0");
    EXPECT_EQ(difference(base, pose("--bind --mode sweep --detail "
                                    "all=0,0,0,0,0,0,0,0,0,0,0,0,residual=0"))
                  .first,
              0.0);
    EXPECT_GT(difference(base, baked).first, 0.0);
    const auto [worst, extent] = difference(baked, pose("--bind --mode sweep --detail all=1"));
    EXPECT_LT(worst, 1e-6 * extent);  // the levels summed again: rounding only
}

// --bend and --twist find the anatomical axes themselves: on quaternius they are the local axes
// found by hand (elbow about -z, knee about +x).
TEST_F(Pose, BendAndTwistMatchTheRigsOwnAxes) {
    const std::pair<std::string, std::string> same[] = {
        {"--bend arm_left=90", "--rotate LowerArm.L=0,0,1,-90"},
        {"--bend leg_left=60", "--rotate LowerLeg.L=1,0,0,60"},
        {"--twist arm_left=360", ""},  // a full turn of the wrist is no turn
        {"--rotate '#0=0,1,0,30'", "--rotate RootNode=0,1,0,30"},  // nodes by index too
    };
    for (const auto& [motion, rotation] : same) {
        const auto [worst, extent] = difference(pose("--bind --mode sweep " + motion),
                                                pose("--bind --mode sweep " + rotation));
        EXPECT_LT(worst, 0.005 * extent) << motion;  // the hand-found axes are a little off
    }
}

// `sweepskin quality --json` of the fixture under `options`: its left arm's entry (null, with a
// test failure, if it has none).
nlohmann::json Pose::left_arm_quality(const std::string& options) {
    std::string out;
    EXPECT_EQ(sweepskin("quality " + shell_word(asset_) + " " + options + " --json", &out), 0)
        << out;
    const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
    if (j.is_object() && j.contains("limbs"))
        for (const nlohmann::json& limb : j["limbs"])
            if (limb["name"] == "arm_left") return limb;
    ADD_FAILURE() << "no arm_left in " << out;
    return nullptr;
}

// At 90 degrees the sweep (keeping volume by default) keeps the arm's volume where skinning loses
// some, and neither the mesh nor the base surface under it crosses itself.
TEST_F(Pose, QualityOfABentElbow) {
    const nlohmann::json limb = left_arm_quality("--bend arm_left=90");
    ASSERT_FALSE(limb.is_null());
    const nlohmann::json& modes = limb["modes"];
    EXPECT_NEAR(modes["sweep"]["volume_ratio"].get<double>(), 1.0, 0.005);
    EXPECT_LT(modes["lbs"]["volume_ratio"].get<double>(), 0.97);
    EXPECT_EQ(modes["sweep"]["self_intersections"].get<int>(), 0);
    EXPECT_GT(modes["lbs"]["self_intersections"].get<int>(), 0);
    EXPECT_EQ(limb["base_surface"]["self_intersections"].get<int>(), 0);
    EXPECT_GT(limb["base_surface"]["rows"].get<int>(), 0);
}

// At 150 degrees between the bones the hinge line is inside the arm; the base surface still does
// not cross itself, the volume option keeps the volume, the mesh crosses itself no more than
// skinning's does, and the seams' normals jump no more than skinning's.
TEST_F(Pose, QualityOfAnAcuteElbow) {
    const nlohmann::json limb = left_arm_quality("--flex arm_left=150");
    ASSERT_FALSE(limb.is_null());
    EXPECT_NEAR(limb["bend_deg"]["posed"].get<double>(), 150.0, 0.5);
    const nlohmann::json& modes = limb["modes"];
    EXPECT_NEAR(modes["sweep"]["volume_ratio"].get<double>(), 1.0, 0.005);
    EXPECT_LE(modes["sweep"]["self_intersections"].get<int>(),
              modes["lbs"]["self_intersections"].get<int>());
    EXPECT_EQ(limb["base_surface"]["self_intersections"].get<int>(), 0);
    EXPECT_LT(modes["sweep"]["normal_jump_seam_deg"].get<double>(),
              modes["lbs"]["normal_jump_seam_deg"].get<double>() + 0.5);
}

// Twisted 180 degrees at the wrist, quaternius' sleeve turns across its spans of faces between the
// elbow and the hand as evenly as the baked twist profile can spread it (half way along a span of
// a fifth of the twist cos^2 of 18 degrees, 0.905, of the rings' area, less where its quads'
// diagonals turn further), and the twist widening keeps each span's mean area: 0.924 of the
// section is left at the thinnest place (from the elbow to the wrist's plane), and the volume is
// within the 2 % the widening may overshoot it. Without the widening 0.895; with the twist in
// proportion to the arc length after a smoothstep, 0.70.
TEST_F(Pose, QualityOfATwistedForearm) {
    const nlohmann::json limb = left_arm_quality("--twist arm_left=180");
    ASSERT_FALSE(limb.is_null());
    const nlohmann::json& sweep = limb["modes"]["sweep"];
    EXPECT_GE(sweep["min_section_ratio"].get<double>(), 0.9);
    EXPECT_NEAR(sweep["volume_ratio"].get<double>(), 1.0, 0.03);
    // The hand's vertices blended with the forearm turn with the sweep's end instead of
    // collapsing as skinning's do (34.6 degrees across the seam against LBS's 173.6).
    EXPECT_LT(sweep["normal_jump_seam_deg"].get<double>(), 45.0);
    EXPECT_EQ(sweep["self_intersections"].get<int>(), 0);
}

// --flex bends until the bones are that far apart, whatever the bind pose's bend (quaternius'
// elbow rests at 8 degrees), and prints the angle it reached.
TEST_F(Pose, FlexBendsToTheAngleBetweenTheBones) {
    for (const char* degrees : {"20", "120", "150"}) {
        std::string out;
        ASSERT_EQ(sweepskin("quality " + shell_word(asset_) + " --flex arm_left=" + degrees +
                                " --flex leg_left=" + degrees + " --json",
                            &out),
                  0)
            << out;
        const nlohmann::json j = nlohmann::json::parse(out);
        for (const nlohmann::json& limb : j["limbs"]) {
            const double rest = limb["bend_deg"]["rest"], posed = limb["bend_deg"]["posed"];
            const bool flexed = limb["name"] == "arm_left" || limb["name"] == "leg_left";
            EXPECT_NEAR(posed, flexed ? std::stod(degrees) : rest, flexed ? 0.01 : 1e-4)
                << limb["name"] << " " << degrees;
        }
    }
}

TEST_F(Pose, BadArgumentsFailWithOneSentenceAndNoOutput) {
    const fs::path out = dir_ / "never.json";
    const std::string glb = std::string(SWEEPSKIN_TEST_DATA) + "/quaternius_men_casual.glb";
    const std::pair<std::string, std::string> cases[] = {
        {shell_word(glb) + " --mode sweep", "needs a baked .sweep asset"},
        {shell_word(asset_) + " --mode sweep --scale elbow=2", "has no sweep limb 'elbow'"},
        {shell_word(asset_) + " --mode sweep --scale arm_left=-1", "with a factor from 0.01 to 10"},
        {shell_word(asset_) + " --scale arm_left=1.2", "with --mode sweep"},
        {shell_word(asset_) + " --mode sweep --rotate Nope=0,0,1,90", "has no joint named 'Nope'"},
        {shell_word(asset_) + " --rotate '#9999=0,0,1,90'", "has no joint named '#9999'"},
        {shell_word(asset_) + " --bend elbow=90", "has no limb named 'elbow' (limbs: arm_left"},
        {shell_word(asset_) + " --twist arm_left=x", "is not of the form LIMB=DEGREES"},
        {shell_word(asset_) + " --flex arm_left=200", "from 0 to 180 degrees"},
        {shell_word(glb) + " --bend arm_left=90", "no limbs: bake it first"},
    };
    for (const auto& [args, message] : cases) {
        std::string log;
        EXPECT_NE(sweepskin("pose " + args + " --out " + shell_word(out.string()), &log), 0)
            << args;
        EXPECT_NE(log.find(message), std::string::npos) << log;
        EXPECT_FALSE(fs::exists(out)) << args;
    }
}

TEST_F(Pose, GlbOutputIsValidGltf) {
    ASSERT_TRUE(fs::exists(fs::path(SWEEPSKIN_REFERENCE_DIR) / "node_modules" / "gltf-validator"))
        << "the Khronos glTF validator is not installed: run `npm ci --prefix tests/reference`";
    const fs::path out = dir_ / "posed.glb";
    std::string log;
    ASSERT_EQ(sweepskin("pose " + shell_word(asset_) +
                            " --bind --mode sweep --rotate LowerLeg.L=1,0,0,90 --out " +
                            shell_word(out.string()),
                        &log),
              0)
        << log;
    EXPECT_EQ(
        run("node " +
                shell_word((fs::path(SWEEPSKIN_REFERENCE_DIR) / "validate_gltf.mjs").string()) +
                " " + shell_word(out.string()),
            &log),
        0)
        << log;
}

// A lattice-only asset draws its lattices: at --bind each limb is off the skinned source by the
// bake report's lattice-only error (RMS and max within 1 %), which is most of the lattices' own
// fit error at the vertices (drawing the source instead would give none), for either fit that
// --lattice-fit names (the report says which was used: least squares at --levels 3, where the
// automatic choice is MBA); three MBA levels draw closer than one.
class LatticeOnly : public sweepskin::testing::TempDirTest,
                    public ::testing::WithParamInterface<const char*> {};

TEST_P(LatticeOnly, BindPoseShowsTheReportedError) {
    const std::string source = std::string(SWEEPSKIN_TEST_DATA) + "/" + GetParam();
    std::map<std::string, double> rms_by_levels[2];
    struct Bake {
        const char* options;
        const char* fit;  // as the report names it
        int levels;
    };
    for (const Bake& bake : {Bake{"--lattice-fit mba --levels 1", "mba", 1},
                             Bake{"--lattice-fit mba --levels 3", "mba", 3},
                             Bake{"--lattice-fit least_squares --levels 3", "least_squares", 0}}) {
        SCOPED_TRACE(bake.options);
        const int levels = bake.levels;
        const fs::path asset = dir_ / "a.sweep", report = dir_ / "report.json";
        const fs::path lbs = dir_ / "lbs.json", sweep = dir_ / "sweep.json";
        std::string log;
        ASSERT_EQ(
            sweepskin("bake " + shell_word(source) + " --lattice-only " + bake.options + " -o " +
                          shell_word(asset.string()) + " --report " + shell_word(report.string()),
                      &log),
            0)
            << log;
        for (const auto& [mode, out] : {std::pair{"lbs", lbs}, std::pair{"sweep", sweep}})
            ASSERT_EQ(sweepskin("pose " + shell_word(asset.string()) + " --bind --mode " + mode +
                                    " --out " + shell_word(out.string()),
                                &log),
                      0)
                << log;
        nlohmann::json j;
        std::ifstream(report) >> j;
        EXPECT_EQ(j["lattice_fit"], bake.fit);
        std::ifstream lbs_in(lbs), sweep_in(sweep);
        nlohmann::json lbs_json, sweep_json;
        lbs_in >> lbs_json, sweep_in >> sweep_json;
        const std::vector<glm::vec3> skinned = positions_of(lbs_json),
                                     drawn = positions_of(sweep_json);
        sweepskin::SweepAsset loaded;
        ASSERT_TRUE(sweepskin::load_asset(asset.string(), &loaded, &log)) << log;
        ASSERT_EQ(skinned.size(), sweepskin::vertex_count(loaded.scene));
        ASSERT_EQ(drawn.size(), skinned.size());
        for (const sweepskin::Limb& limb : loaded.limbs) {
            double sum = 0, worst = 0;
            for (const sweepskin::LimbVertex& v : limb.vertices) {
                const double e = glm::distance(drawn[v.vertex], skinned[v.vertex]);
                sum += e * e, worst = std::max(worst, e);
            }
            const double rms = std::sqrt(sum / double(limb.vertices.size()));
            const nlohmann::json* reported = nullptr;
            for (const auto& l : j["limbs"])
                if (l["name"] == limb.name) reported = &l;
            ASSERT_NE(reported, nullptr) << limb.name;
            const auto& as_drawn = (*reported)["error_lattice_only"];
            const auto& fit = (*reported)["error_lattice_fit"];
            std::printf(
                "%s %s, %d levels: drawn RMS %.4g, max %.4g (report %.4g, %.4g; fit %.4g, "
                "%.4g)\n",
                GetParam(), limb.name.c_str(), levels, rms, worst, as_drawn["rms"].get<double>(),
                as_drawn["max"].get<double>(), fit["rms"].get<double>(), fit["max"].get<double>());
            // Within 1 %, or float rounding (the JSON's nine digits, the runtime's float
            // arithmetic) where least squares fits a limb to 1e-7 of the height.
            const double rounding = 1e-6 * j["height"].get<double>();
            EXPECT_NEAR(rms, as_drawn["rms"].get<double>(), std::max(0.01 * rms, rounding))
                << limb.name;
            EXPECT_NEAR(worst, as_drawn["max"].get<double>(), std::max(0.01 * worst, rounding))
                << limb.name;
            // Not the source drawn again (which would be ~0): the seam band, blended into the
            // skinning, is drawn closer than the fit, so the drawn RMS may be well below it
            // (CesiumMan's arm with 3 MBA levels: 0.46 of it; mannequiny's short legs by least
            // squares: 0.17).
            EXPECT_GT(rms, 0.1 * fit["rms"].get<double>()) << limb.name;
            EXPECT_LE(worst, 1.01 * fit["max"].get<double>() + rounding) << limb.name;
            if (levels > 0) rms_by_levels[levels == 3][limb.name] = rms;
        }
    }
    for (const auto& [name, coarse] : rms_by_levels[0])
        EXPECT_LT(rms_by_levels[1][name], coarse) << name;
}

INSTANTIATE_TEST_SUITE_P(Characters, LatticeOnly,
                         ::testing::Values("mannequiny.glb", "quaternius_men_casual.glb",
                                           "CesiumMan.glb", "RobotExpressive.glb"),
                         [](const auto& param_info) {
                             std::string name = param_info.param;
                             return name.substr(0, name.find('.'));
                         });

}  // namespace
