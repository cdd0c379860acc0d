// Numbers in and out of the sweepskin tool: every numeric option and control refuses NaN,
// infinities and values out of its range with one sentence naming it and writes nothing, and no
// output carries a non-finite number: a writer refuses one naming the output and the field, and
// `quality` reports a section it cannot measure as n/a (null in JSON) rather than nan.
#include "numbers.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "process.h"

namespace sweepskin::cli {
namespace {

namespace fs = std::filesystem;
using testing::shell_word;
using testing::sweepskin;

TEST(Numbers, ParseNumberTakesOnlyFiniteNumbersInTheRange) {
    double v = 0.0;
    for (const char* bad : {"nan", "NAN", "-nan", "inf", "-inf", "infinity", "1e400", "", " 1",
                            "1 ", "1x", "0x", "2", "-2", "1,5"})
        EXPECT_FALSE(parse_number(bad, -1.0, 1.0, &v)) << "'" << bad << "'";
    for (const auto& [text, value] :
         {std::pair{"-1", -1.0}, {"1", 1.0}, {"0.25", 0.25}, {"-5e-1", -0.5}}) {
        ASSERT_TRUE(parse_number(text, -1.0, 1.0, &v)) << text;
        EXPECT_EQ(v, value);
    }
    EXPECT_FALSE(parse_number("3.5e38", -kMaxFloat, kMaxFloat, &v));  // infinite as a float
}

TEST(Numbers, RequireFiniteNamesTheOutputAndTheField) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    nlohmann::ordered_json j = {{"limbs", {{{"name", "a"}, {"ratio", 1.0}}, {{"ratio", nan}}}}};
    try {
        require_finite(j, "out.json");
        ADD_FAILURE() << "a NaN went through";
    } catch (const CommandError& e) {
        EXPECT_STREQ(e.what(),
                     "out.json: limbs[1].ratio is not a finite number, so nothing is written.");
    }
    j["limbs"][1]["ratio"] = nullptr;  // a measure that does not exist, in a document of ours
    EXPECT_NO_THROW(require_finite(j, "out.json"));
    // Dumped elsewhere, NaN became that null; only the key that may be null is let through.
    const std::string text = j.dump();
    EXPECT_THROW(require_finite_text(text, "report.json"), CommandError);
    EXPECT_NO_THROW(require_finite_text(text, "rig.json", "ratio"));
    EXPECT_THROW(require_finite_text(R"({"parent": null, "at": [1, null]})", "rig.json", "parent"),
                 CommandError);
}

class RefusedNumbers : public testing::TempDirTest {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        asset_ = (dir_ / "q.sweep").string();
        std::string log;
        ASSERT_EQ(testing::bake_fixture("quaternius_men_casual.glb", asset_, &log), 0) << log;
        out_ = dir_ / "out";
        std::ofstream(out_) << kPrevious;
    }
    // Runs `args` (OUT in them stands for the output file) and expects a failure whose message
    // holds `message`, with the output file as it was.
    void expect_refused(std::string args, const std::string& message) {
        SCOPED_TRACE(args);
        const size_t at = args.find("OUT");
        if (at != std::string::npos) args.replace(at, 3, shell_word(out_.string()));
        std::string log;
        EXPECT_NE(sweepskin(args, &log), 0);
        EXPECT_NE(log.find(message), std::string::npos) << log;
        std::ifstream in(out_);
        EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), kPrevious);
    }

    static constexpr const char* kPrevious = "the previous output\n";
    std::string asset_;
    fs::path out_;
};

TEST_F(RefusedNumbers, PoseOptionsAndShapeControls) {
    const std::string pose = "pose " + shell_word(asset_) + " --mode sweep -o OUT ";
    for (const char* value : {"nan", "inf", "1e30", "0", "11", "1,muscle=nan", "1,muscle=-1",
                              "1,muscle=1e30", "1,muscle=0.5,x"})
        expect_refused(pose + "--scale arm_left=" + value, "--scale 'arm_left=");
    for (const char* value : {"nan", "inf", "-1", "11", "1,residual=nan", "1,residual=inf"})
        expect_refused(pose + "--detail arm_left=" + value, "--detail 'arm_left=");
    for (const char* value : {"nan", "inf", "-inf", "1e30", "361"}) {
        expect_refused(pose + "--bend arm_left=" + value, "--bend 'arm_left=");
        expect_refused(pose + "--twist arm_left=" + value, "--twist 'arm_left=");
    }
    for (const char* value : {"nan", "-1", "181", "inf"})
        expect_refused(pose + "--flex arm_left=" + value, "--flex 'arm_left=");
    for (const char* value : {"1,0,0,nan", "nan,0,0,90", "1,0,0,inf", "1,0,0,361", "1e30,1e30,0,90",
                              "4e38,0,0,90", "0,0,0,90"})
        expect_refused(pose + "--rotate LowerArm.L=" + value, "--rotate 'LowerArm.L=");
    for (const char* value : {"nan", "inf", "-inf", "1e39"})
        expect_refused(pose + "--time " + value, "--time: '");
}

TEST_F(RefusedNumbers, PoseFileAngles) {
    const fs::path file = dir_ / "pose.json";
    std::ofstream(file)
        << R"({"rotations": [{"joint": "LowerArm.L", "axis": [1, 0, 0], "degrees": 1e39}]})";
    expect_refused(
        "pose " + shell_word(asset_) + " --pose-file " + shell_word(file.string()) + " -o OUT",
        "pose.json: rotation 0 needs a non-zero axis and an angle from -360 to 360");
}

TEST_F(RefusedNumbers, RenderBakeExportAndQualityOptions) {
    const std::string render = "render " + shell_word(asset_) + " -o OUT ";
    for (const char* frames : {"nan:1:0.1", "0:inf:0.1", "0:1:nan", "0:1:0", "0:1:-1", "1:0:0.1"})
        expect_refused(render + "--frames " + frames, "--frames '");
    for (const char* camera :
         {"yaw=nan", "yaw=361", "pitch=90", "pitch=-inf", "zoom=0", "zoom=inf", "zoom=1e30"})
        expect_refused(render + "--camera " + camera, "--camera '");
    expect_refused(render + "--time nan", "--time: 'nan'");

    const std::string bake =
        "bake " + shell_word(std::string(SWEEPSKIN_TEST_DATA) + "/mannequiny.glb") + " -o OUT ";
    for (const char* tolerance : {"nan", "inf", "-0.1", "2"})
        expect_refused(bake + "--tolerance " + tolerance, "--tolerance: '");
    expect_refused(bake + "--keys nan", "--keys");

    expect_refused("export " + shell_word(asset_) + " -o OUT --rows nan", "--rows");

    const std::string quality = "quality " + shell_word(asset_) + " ";
    expect_refused(quality + "--bend arm_left=nan", "--bend 'arm_left=nan'");
    expect_refused(quality + "--twist leg_left=1e30", "--twist 'leg_left=1e30'");
    expect_refused(quality + "--flex arm_left=inf", "--flex 'arm_left=inf'");
    expect_refused(quality + "--rotate LowerArm.L=inf,0,0,90", "--rotate 'LowerArm.L=inf");
}

// A pose that leaves float range (a vertex at 3e38 under a node scaled by 2) reaches the writer,
// which refuses it naming the output and the number.
TEST_F(RefusedNumbers, PoseWritesNoNonFiniteNumber) {
    const fs::path gltf = dir_ / "huge.gltf";
    // Three vertices, (3e38, 0, 0), (0, 3e38, 0) and the origin, as little-endian floats.
    std::ofstream(gltf) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "huge", "mesh": 0, "scale": [2, 2, 2]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,5rFhfwAAAAAAAAAAAAAAAOaxYX8AAAAAAAAAAAAAAAAAAAAA"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [3e38, 3e38, 0]}]})";
    const std::string pose = "pose " + shell_word(gltf.string());
    expect_refused(pose + " -o OUT",
                   out_.string() +
                       ": meshes[0].positions[0] is not a finite number, so nothing "
                       "is written.");
    expect_refused(pose, "the JSON on standard output: meshes[0].positions[0] is not a finite");
}

// At 150 degrees between the bones the knee's bisector plane runs along thigh and shin, so it
// cuts no closed section: the table says n/a, the JSON null, and every number is finite.
TEST_F(RefusedNumbers, QualityReportsASectionItCannotMeasureAsNotAvailable) {
    const std::string quality = "quality " + shell_word(asset_) + " --flex leg_left=150";
    std::string table, json;
    ASSERT_EQ(sweepskin(quality, &table), 0) << table;
    EXPECT_EQ(table.find("nan"), std::string::npos) << table;
    EXPECT_NE(table.find("n/a"), std::string::npos) << table;
    ASSERT_EQ(sweepskin(quality + " --json", &json), 0) << json;
    const nlohmann::json j = nlohmann::json::parse(json);
    for (const nlohmann::json& limb : j["limbs"])
        if (limb["name"] == "leg_left")
            for (const auto& [mode, m] : limb["modes"].items()) {
                EXPECT_TRUE(m["joint_section_ratio"].is_null()) << mode;
                EXPECT_GT(m["min_section_ratio"].get<double>(), 0.5) << mode;
            }
}

}  // namespace
}  // namespace sweepskin::cli
