// `sweepskin bake IN.glb -o OUT.glb` (the sweep inside the character's glTF,
// docs/gltf_extension.md) on the fixtures: the tools deform OUT as the .sweep baked from IN,
// three.js plays OUT as IN, the Khronos validator finds nothing in OUT that IN lacks, and a copy
// rewritten by gltfpack is refused once the extension is carried over into it; the extension
// follows its schema (docs/gltf_extension.schema.json).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"

namespace sweepskin::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

constexpr double kTolerance = 1e-6;  // of the bounding-box diagonal

std::string data(const std::string& name) {
    return std::string(SWEEPSKIN_TEST_DATA) + "/" + name;
}
std::string node_script(const std::string& script) {
    return "node " + shell_word(std::string(SWEEPSKIN_REFERENCE_DIR) + "/" + script);
}

// Every vertex position of a pose JSON (sweepskin pose or pose_reference.mjs), in file order.
std::vector<double> positions_of(const fs::path& path) {
    std::ifstream in(path);
    const json doc = json::parse(in);
    std::vector<double> all;
    for (const json& m : doc.at("meshes")) {
        const std::vector<double> p = m.at("positions").get<std::vector<double>>();
        all.insert(all.end(), p.begin(), p.end());
    }
    return all;
}

// The largest distance between corresponding positions, as a share of `a`'s diagonal.
double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
    EXPECT_EQ(a.size(), b.size());
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < a.size(); ++i)
        lo[i % 3] = std::min(lo[i % 3], a[i]), hi[i % 3] = std::max(hi[i % 3], a[i]);
    const double diagonal = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    double worst = 0;
    for (size_t v = 0; v + 2 < std::min(a.size(), b.size()); v += 3)
        worst = std::max(worst, std::hypot(a[v] - b[v], a[v + 1] - b[v + 1], a[v + 2] - b[v + 2]));
    return worst / diagonal;
}

struct Fixture {
    const char* name;
    const char* clip;  // pose arguments that play one of its clips (quaternius has none)
};
void PrintTo(const Fixture& f, std::ostream* os) {
    *os << f.name;
}

class GltfSweep : public TempDirTest, public ::testing::WithParamInterface<Fixture> {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        ASSERT_TRUE(fs::exists(fs::path(SWEEPSKIN_REFERENCE_DIR) / "node_modules" / "three"))
            << "run `npm ci --prefix tests/reference`";
        in_ = data(std::string(GetParam().name) + ".glb");
        glb_ = (dir_ / "out.glb").string(), sweep_ = (dir_ / "out.sweep").string();
        std::string log;
        const std::string fixture = std::string(GetParam().name) + ".glb";
        ASSERT_EQ(bake_fixture(fixture, glb_, &log), 0) << log;
        ASSERT_EQ(bake_fixture(fixture, sweep_, &log), 0) << log;
    }
    std::vector<double> pose(const std::string& file, const std::string& args) {
        const fs::path out = dir_ / "pose.json";
        std::string log;
        EXPECT_EQ(sweepskin("pose " + shell_word(file) + " " + args + " --out " +
                                shell_word(out.string()),
                            &log),
                  0)
            << log;
        return positions_of(out);
    }
    std::vector<double> three(const std::string& file) {
        const fs::path out = dir_ / "three.json";
        std::string log;
        EXPECT_EQ(run(node_script("pose_reference.mjs") + " " + shell_word(file) + " " +
                          GetParam().clip + " --out " + shell_word(out.string()),
                      &log),
                  0)
            << log;
        return positions_of(out);
    }
    std::string in_, glb_, sweep_;
};

TEST_P(GltfSweep, DeformsAsTheSweepBakedFromTheSameFile) {
    const std::string controls =
        "--bind --bend arm_left=70 --twist leg_right=60 --scale arm_right=1.2,muscle=0.3";
    for (const std::string& args :
         {"--mode sweep " + std::string(GetParam().clip), "--mode sweep " + controls}) {
        const double d = largest_difference(pose(sweep_, args), pose(glb_, args));
        std::printf("%s %s: OUT.glb against the .sweep %.3g of the diagonal\n", GetParam().name,
                    args.c_str(), d);
        EXPECT_LE(d, kTolerance) << args;
    }
    // The sweep is what deforms: without it the same pose is skinning's, which differs.
    const std::string bent = "--bind --bend arm_left=70";
    EXPECT_GT(largest_difference(pose(glb_, "--mode sweep " + bent), pose(glb_, bent)), 1e-4);
}

TEST_P(GltfSweep, QualityIsTheSweepAssetsQuality) {
    auto quality = [&](const std::string& file) {
        std::string log;
        EXPECT_EQ(sweepskin("quality " + shell_word(file) +
                                " --bend arm_left=90 --twist arm_right=70 --json",
                            &log),
                  0)
            << log;
        json report = json::parse(log.substr(std::min(log.find('{'), log.size())), nullptr, false);
        report.erase("input");  // the file's name
        return report;
    };
    const json a = quality(sweep_), b = quality(glb_);
    ASSERT_TRUE(b.contains("limbs")) << b;
    EXPECT_EQ(a, b);
}

TEST_P(GltfSweep, ThreeJsPlaysItAsTheInput) {
    const double d = largest_difference(three(in_), three(glb_));
    std::printf("%s: three.js OUT.glb against IN.glb %.3g of the diagonal\n", GetParam().name, d);
    EXPECT_LE(d, kTolerance);
}

TEST_P(GltfSweep, ValidatorFindsNothingTheInputLacks) {
    std::string log;
    EXPECT_EQ(
        run(node_script("validate_added.mjs") + " " + shell_word(in_) + " " + shell_word(glb_),
            &log),
        0)
        << log;
    std::printf("%s", log.c_str());
}

TEST_P(GltfSweep, ExtensionFollowsItsSchema) {
    const std::string check =
        "python3 " +
        shell_word(std::string(SWEEPSKIN_SOURCE_DIR) + "/tests/tools/check_extension_schema.py") +
        " %s " + shell_word(std::string(SWEEPSKIN_SOURCE_DIR) + "/docs/gltf_extension.schema.json");
    auto run_check = [&](const std::string& file, std::string* log) {
        std::string command = check;
        command.replace(command.find("%s"), 2, shell_word(file));
        return run(command, log);
    };
    std::string log;
    EXPECT_EQ(run_check(glb_, &log), 0) << log;
    EXPECT_EQ(run_check(in_, &log), 1) << log;
    EXPECT_THAT(log, HasSubstr("carries no SWEEPSKIN_ellipsoidal_sweep"));
}

INSTANTIATE_TEST_SUITE_P(Fixtures, GltfSweep,
                         ::testing::Values(Fixture{"RiggedFigure", "--clip 0 --time 0.4"},
                                           Fixture{"CesiumMan", "--clip 0 --time 1.37"},
                                           Fixture{"quaternius_men_casual", ""},
                                           Fixture{"mannequiny", "--clip walk --time 0.5"}),
                         [](const ::testing::TestParamInfo<Fixture>& info) {
                             return std::string(info.param.name);
                         });

class GltfSweepErrors : public TempDirTest {};

TEST_F(GltfSweepErrors, ACopyRewrittenByGltfpackIsRefusedNamingThePrimitive) {
    const std::string out = (dir_ / "out.glb").string(), packed = (dir_ / "packed.glb").string(),
                      grafted = (dir_ / "grafted.glb").string();
    std::string log;
    ASSERT_EQ(bake_fixture("RiggedFigure.glb", out, &log), 0) << log;
    ASSERT_EQ(run(shell_word(std::string(SWEEPSKIN_REFERENCE_DIR) + "/node_modules/.bin/gltfpack") +
                      " -i " + shell_word(out) + " -o " + shell_word(packed),
                  &log),
              0)
        << log;
    // gltfpack drops extensions it does not know: the copy plays as a plain glTF character.
    ASSERT_EQ(sweepskin("inspect " + shell_word(packed), &log), 0) << log;
    EXPECT_THAT(log, ::testing::Not(HasSubstr("sweep limbs")));
    // Carried over into the rewritten file, the extension no longer fits it.
    ASSERT_EQ(run(node_script("graft_sweep.mjs") + " " + shell_word(out) + " " +
                      shell_word(packed) + " " + shell_word(grafted),
                  &log),
              0)
        << log;
    EXPECT_EQ(sweepskin("pose " + shell_word(grafted) + " --mode sweep --out " +
                            shell_word((dir_ / "pose.json").string()),
                        &log),
              1);
    EXPECT_THAT(log, HasSubstr(grafted + ": draws mesh 0 ('') primitive 0 on node 0 where its "
                                         "SWEEPSKIN_ellipsoidal_sweep extension was bound to "
                                         "mesh 0 primitive 0 on node 1; bake the sweep again"));
    EXPECT_FALSE(fs::exists(dir_ / "pose.json"));
}

TEST_F(GltfSweepErrors, OnlyASkinnedGlbCanCarryTheSweep) {
    const std::string out = (dir_ / "out.glb").string();
    std::string log;
    EXPECT_EQ(
        sweepskin("bake " + shell_word(data("SimpleSkin.gltf")) + " -o " + shell_word(out), &log),
        1);
    EXPECT_THAT(log, HasSubstr("SimpleSkin.gltf: a .glb output carries the sweep in the input's "
                               "binary chunk, which a .gltf has not"));
    EXPECT_EQ(
        sweepskin("bake --scan " + shell_word(data("RiggedFigure.glb")) + " -o " + shell_word(out),
                  &log),
        1);
    EXPECT_THAT(log, HasSubstr("is baked as a scan; write a .sweep."));
    EXPECT_EQ(sweepskin("bake " + shell_word(data("RiggedFigure.glb")) + " --clips-from " +
                            shell_word(data("mannequiny.glb")) + " -o " + shell_word(out),
                        &log),
              1);
    EXPECT_THAT(log, HasSubstr("--clips-from needs a .sweep output."));
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace sweepskin::testing
