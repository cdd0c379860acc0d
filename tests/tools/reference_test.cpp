// `sweepskin pose` against an independent glTF implementation: three.js, driven by
// tests/reference/pose_reference.mjs, poses the same files and the world-space positions must agree
// to 1e-4 of the character's bounding-box diagonal. Every case prints its worst error.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kTolerance = 1e-4;        // of the bounding-box diagonal
constexpr double kNormalTolerance = 1e-4;  // |difference| of unit normals, about radians
// gltfpack stores normals in 8 bits through meshopt's octahedral filter, which sweepskin's
// meshoptimizer (0.18) and the newer one built into three's MeshoptDecoder round differently by
// up to a step (1/127).
constexpr double kOctahedralNormalTolerance = 1.0 / 127.0;

struct Case {
    // In SWEEPSKIN_TEST_DATA; NAME.draco.glb or NAME.meshopt.glb in SWEEPSKIN_COMPRESSED_DATA; or
    // written by write_interpolation_fixture().
    std::string file;
    std::string clip;  // empty: the stored node pose
    std::string time;
    double normal_tolerance = kNormalTolerance;
};

std::string describe(const Case& c) {
    return c.file + (c.clip.empty() ? " stored pose" : " clip " + c.clip + " t=" + c.time);
}

// Readable names in gtest and ctest output (the default dumps the struct's bytes).
void PrintTo(const Case& c, std::ostream* os) {
    *os << describe(c);
}

std::string quoted(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

// Runs a shell command with its output in `log`; returns the exit status and fills `output`.
int run(const std::string& command, const fs::path& log, std::string* output) {
    const int status = std::system((command + " >" + quoted(log.string()) + " 2>&1").c_str());
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    *output = text.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Entry {
    std::string node;
    std::vector<double> positions;
    std::vector<double> normals;
};
using Key = std::tuple<int, int, int>;  // glTF node, mesh, primitive

std::map<Key, Entry> read_posed(const fs::path& path) {
    std::ifstream in(path);
    const json doc = json::parse(in);
    std::map<Key, Entry> out;
    for (const json& m : doc.at("meshes")) {
        Entry e;
        e.node = m.at("node").get<std::string>();
        e.positions = m.at("positions").get<std::vector<double>>();
        if (m.contains("normals")) e.normals = m.at("normals").get<std::vector<double>>();
        out[{m.at("node_index").get<int>(), m.at("mesh").get<int>(),
             m.at("primitive").get<int>()}] = std::move(e);
    }
    return out;
}

std::string describe(const Key& k) {
    return "node " + std::to_string(std::get<0>(k)) + " mesh " + std::to_string(std::get<1>(k)) +
           " primitive " + std::to_string(std::get<2>(k));
}

double distance(const double* a, const double* b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
}

// A two-joint strip (the geometry of Khronos' SimpleSkin) whose clips use the interpolations no
// fixture has: STEP, CUBICSPLINE with unequal key intervals, and LINEAR rotations whose keys lie
// in opposite hemispheres (the short path must be taken).
void write_interpolation_fixture(const fs::path& dir) {
    std::vector<uint8_t> bin;
    json views = json::array(), accessors = json::array();
    auto add = [&](const auto& values, int component_type, const char* type, size_t count) {
        while (bin.size() % 4) bin.push_back(0);
        const size_t offset = bin.size(), bytes = values.size() * sizeof(values[0]);
        bin.resize(offset + bytes);
        std::memcpy(bin.data() + offset, values.data(), bytes);
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
        accessors.push_back({{"bufferView", views.size() - 1},
                             {"componentType", component_type},
                             {"count", count},
                             {"type", type}});
        return accessors.size() - 1;
    };
    constexpr int kFloat = 5126, kUShort = 5123;
    std::vector<float> positions, weights;
    std::vector<uint16_t> joints, indices;
    for (int row = 0; row < 5; ++row)
        for (float x : {-0.5f, 0.5f}) {
            const float y = 0.5f * float(row);
            const float w = std::clamp(y - 0.5f, 0.0f, 1.0f);
            positions.insert(positions.end(), {x, y, 0.0f});
            joints.insert(joints.end(), {0, 1, 0, 0});
            weights.insert(weights.end(), {1.0f - w, w, 0.0f, 0.0f});
        }
    for (uint16_t r = 0; r < 4; ++r) {
        const uint16_t a = uint16_t(2 * r);
        indices.insert(indices.end(),
                       {a, uint16_t(a + 1), uint16_t(a + 3), a, uint16_t(a + 3), uint16_t(a + 2)});
    }
    const std::vector<float> inverse_binds = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  0, 1,
                                              1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1};
    const size_t index_acc = add(indices, kUShort, "SCALAR", indices.size());
    const size_t position_acc = add(positions, kFloat, "VEC3", 10);
    accessors[position_acc]["min"] = {-0.5, 0, 0};  // required on POSITION
    accessors[position_acc]["max"] = {0.5, 2, 0};
    const size_t joint_acc = add(joints, kUShort, "VEC4", 10);
    const size_t weight_acc = add(weights, kFloat, "VEC4", 10);
    const size_t ibm_acc = add(inverse_binds, kFloat, "MAT4", 2);

    // One row per key: its value, or for CUBICSPLINE (in-tangent, value, out-tangent).
    auto channel = [&](json& anim, int node, const char* path, const char* interpolation,
                       const std::vector<float>& times,
                       const std::vector<std::vector<float>>& keys) {
        const size_t input = add(times, kFloat, "SCALAR", times.size());
        const bool rotation = std::string(path) == "rotation";
        std::vector<float> values;
        for (const std::vector<float>& key : keys)
            values.insert(values.end(), key.begin(), key.end());
        const size_t output =
            add(values, kFloat, rotation ? "VEC4" : "VEC3", values.size() / (rotation ? 4 : 3));
        anim["samplers"].push_back(
            {{"input", input}, {"output", output}, {"interpolation", interpolation}});
        anim["channels"].push_back({{"sampler", anim["samplers"].size() - 1},
                                    {"target", {{"node", node}, {"path", path}}}});
    };
    json step = {{"name", "step"}}, cubic = {{"name", "cubic"}}, linear = {{"name", "far_keys"}};
    // Unit quaternions (x y z w): 30 degrees about z, 60 about x, -45 about (1, 1, 0)/sqrt 2.
    channel(step, 2, "rotation", "STEP", {0.25f, 0.625f, 1.0f},
            {
                {0, 0, 0.258819f, 0.965926f},
                {0.5f, 0, 0, 0.866025f},
                {-0.270598f, -0.270598f, 0, 0.92388f},
            });
    channel(step, 1, "translation", "STEP", {0.375f, 0.75f}, {{0.1f, 0, 0}, {0, 0.2f, 0.3f}});
    // Tangents are per second; the key intervals differ, so their scaling by the interval shows.
    channel(cubic, 2, "rotation", "CUBICSPLINE", {0.25f, 0.75f, 1.5f},
            {
                {0, 0, 0, 0, 0, 0, 0, 1, 0.4f, 0.1f, 0.9f, -0.2f},
                {0.3f, -0.5f, 0.2f, 0.1f, 0.5f, 0, 0, 0.866025f, -0.6f, 0.2f, 0.1f, 0.3f},
                {0.1f, 0.2f, -0.3f, 0.2f, 0, 0.382683f, 0, 0.92388f, 0, 0, 0, 0},
            });
    channel(cubic, 1, "translation", "CUBICSPLINE", {0.1f, 0.5f, 1.3f},
            {
                {0, 0, 0, 0, 0, 0, 1, 0.5f, -0.5f},
                {-0.8f, 0.2f, 0.4f, 0.3f, 0.1f, 0, 0.6f, -1, 0.2f},
                {0.2f, 0.4f, -0.6f, 0, 0.4f, 0.2f, 0, 0, 0},
            });
    channel(cubic, 2, "scale", "CUBICSPLINE", {0.3f, 1.1f},
            {
                {0, 0, 0, 1, 1, 1, 1.5f, -0.5f, 0.2f},
                {0.3f, 0.2f, -0.4f, 1.5f, 0.8f, 1.2f, 0, 0, 0},
            });
    // dot < 0: slerp must turn 120 degrees about z, not 240.
    channel(linear, 2, "rotation", "LINEAR", {0.0f, 1.0f},
            {{0, 0, 0, 1}, {0, 0, -0.866025f, -0.5f}});

    json gltf;
    gltf["asset"] = {{"version", "2.0"}};
    gltf["scene"] = 0;
    gltf["scenes"] = json::array({{{"nodes", {0, 1}}}});
    gltf["nodes"] = json::array({{{"name", "strip"}, {"mesh", 0}, {"skin", 0}},
                                 {{"name", "root"}, {"children", {2}}},
                                 {{"name", "tip"}, {"translation", {0, 1, 0}}}});
    json primitive;
    primitive["attributes"] = {
        {"POSITION", position_acc}, {"JOINTS_0", joint_acc}, {"WEIGHTS_0", weight_acc}};
    primitive["indices"] = index_acc;
    gltf["meshes"] = json::array({{{"primitives", json::array({primitive})}}});
    gltf["skins"] = json::array({{{"joints", {1, 2}}, {"inverseBindMatrices", ibm_acc}}});
    gltf["animations"] = json::array({step, cubic, linear});
    gltf["buffers"] = json::array({{{"uri", "interpolation.bin"}, {"byteLength", bin.size()}}});
    gltf["bufferViews"] = views;
    gltf["accessors"] = accessors;
    std::ofstream(dir / "interpolation.gltf") << gltf.dump(1);
    std::ofstream(dir / "interpolation.bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
}

class PoseReference : public ::testing::TestWithParam<Case> {
  protected:
    void SetUp() override {
        ASSERT_TRUE(fs::exists(fs::path(SWEEPSKIN_REFERENCE_DIR) / "node_modules" / "three"))
            << "three.js is not installed for the reference poser: run `npm ci --prefix "
               "tests/reference`";
        std::string pattern = (fs::temp_directory_path() / "sweepskin_reference_XXXXXX").string();
        ASSERT_NE(mkdtemp(pattern.data()), nullptr) << std::strerror(errno);
        dir_ = pattern;
    }
    void TearDown() override {
        std::error_code ec;
        if (!dir_.empty()) fs::remove_all(dir_, ec);
    }
    fs::path dir_;
};

TEST_P(PoseReference, PositionsMatchThreeJs) {
    const Case& c = GetParam();
    const bool compressed = c.file.find(".draco.") != std::string::npos ||
                            c.file.find(".meshopt.") != std::string::npos;
    fs::path input =
        fs::path(compressed ? SWEEPSKIN_COMPRESSED_DATA : SWEEPSKIN_TEST_DATA) / c.file;
    if (compressed) {
        ASSERT_TRUE(fs::exists(input))
            << input << " is made by the CTest fixture compress_fixtures";
    }
    if (c.file == "interpolation.gltf") {
        write_interpolation_fixture(dir_);
        input = dir_ / c.file;
    }
    std::string args = quoted(input.string());
    if (!c.clip.empty()) args += " --clip " + quoted(c.clip) + " --time " + c.time;
    const fs::path ours = dir_ / "sweepskin.json", theirs = dir_ / "three.json";
    std::string log;
    ASSERT_EQ(run(quoted(SWEEPSKIN_BINARY) + " pose " + args + " --out " + quoted(ours.string()),
                  dir_ / "sweepskin.log", &log),
              0)
        << log;
    ASSERT_EQ(
        run("node " + quoted((fs::path(SWEEPSKIN_REFERENCE_DIR) / "pose_reference.mjs").string()) +
                " " + args + " --out " + quoted(theirs.string()),
            dir_ / "three.log", &log),
        0)
        << log;
    const std::map<Key, Entry> a = read_posed(ours), b = read_posed(theirs);

    for (const auto& [key, entry] : a)
        EXPECT_TRUE(b.count(key)) << "only sweepskin posed " << describe(key);
    for (const auto& [key, entry] : b)
        EXPECT_TRUE(a.count(key)) << "only three.js posed " << describe(key);
    ASSERT_FALSE(b.empty());

    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const auto& [key, entry] : b)
        for (size_t i = 0; i < entry.positions.size(); ++i) {
            lo[i % 3] = std::min(lo[i % 3], entry.positions[i]);
            hi[i % 3] = std::max(hi[i % 3], entry.positions[i]);
        }
    const double diagonal = distance(lo, hi);
    ASSERT_GT(diagonal, 0.0);

    double worst = 0, worst_normal = 0;
    size_t vertices = 0;
    std::string worst_at = "-";
    for (const auto& [key, theirs_entry] : b) {
        const auto it = a.find(key);
        if (it == a.end()) continue;
        const Entry& mine = it->second;
        EXPECT_EQ(mine.node, theirs_entry.node) << describe(key);
        ASSERT_EQ(mine.positions.size(), theirs_entry.positions.size()) << describe(key);
        for (size_t v = 0; v < mine.positions.size(); v += 3) {
            const double d = distance(&mine.positions[v], &theirs_entry.positions[v]);
            if (d > worst) {
                worst = d;
                worst_at = describe(key) + " vertex " + std::to_string(v / 3);
            }
        }
        vertices += mine.positions.size() / 3;
        // three has no normals where the file has none (sweepskin computes them).
        if (theirs_entry.normals.empty()) continue;
        ASSERT_EQ(mine.normals.size(), theirs_entry.normals.size()) << describe(key);
        for (size_t v = 0; v < mine.normals.size(); v += 3)
            worst_normal =
                std::max(worst_normal, distance(&mine.normals[v], &theirs_entry.normals[v]));
    }
    std::printf(
        "%s: %zu vertices, max |dp| %.3g = %.3g of the diagonal %.4g (at %s); max |dn| %.2g\n",
        describe(c).c_str(), vertices, worst, worst / diagonal, diagonal, worst_at.c_str(),
        worst_normal);
    EXPECT_LE(worst, kTolerance * diagonal) << "worst at " << worst_at;
    EXPECT_LE(worst_normal, c.normal_tolerance);
}

// Stored pose, clips at interior times, before the first key and after the last of each file.
const Case kCases[] = {
    {"mannequiny.glb", "", ""},
    {"mannequiny.glb", "walk", "0"},  // keys start at 1/30 s
    {"mannequiny.glb", "walk", "0.5"},
    {"mannequiny.glb", "run", "0.3"},
    {"mannequiny.glb", "fight_kick", "0.9"},
    {"mannequiny.glb", "idle", "100"},
    {"RobotExpressive.glb", "", ""},
    {"RobotExpressive.glb", "Dance", "1.0"},
    {"RobotExpressive.glb", "Wave", "0.7"},
    {"RobotExpressive.glb", "Jump", "0.3"},
    {"RobotExpressive.glb", "Yes", "0"},
    {"RobotExpressive.glb", "Death", "5"},
    {"CesiumMan.glb", "", ""},
    {"CesiumMan.glb", "0", "0.5"},
    {"CesiumMan.glb", "0", "1.37"},
    {"CesiumMan.glb", "0", "10"},
    {"RiggedFigure.glb", "", ""},
    {"RiggedFigure.glb", "0", "0.4"},
    {"RiggedFigure.glb", "0", "0.9"},
    {"RiggedFigure.glb", "0", "5"},
    {"RiggedSimple.glb", "", ""},
    {"RiggedSimple.glb", "0", "0"},  // keys start at 1/24 s
    {"RiggedSimple.glb", "0", "1.0"},
    {"RiggedSimple.glb", "0", "1.6"},
    {"RiggedSimple.glb", "0", "9"},
    {"kenney_character.glb", "", ""},
    {"kenney_character.glb", "static", "0"},
    {"kenney_character.glb", "idle", "0.3"},
    {"kenney_character.glb", "walk", "0.2"},
    {"kenney_character.glb", "jump", "0.45"},
    {"kenney_character.glb", "walk", "7"},
    {"quaternius_men_casual.glb", "", ""},
    {"SimpleSkin.gltf", "", ""},
    {"SimpleSkin.gltf", "0", "1.25"},  // between two keys of |q| = 0.99985
    {"SimpleSkin.gltf", "0", "2.2"},
    {"SimpleSkin.gltf", "0", "4.9"},
    {"SimpleSkin.gltf", "0", "9"},
    {"interpolation.gltf", "step", "0.1"},
    {"interpolation.gltf", "step", "0.5"},
    // On a key: its value. Key times here are exact binary fractions, since a decimal time within
    // half a float ulp of a key is on it for sweepskin (float time) but before it for three.
    {"interpolation.gltf", "step", "0.625"},
    {"interpolation.gltf", "step", "0.99"},
    {"interpolation.gltf", "step", "2"},
    {"interpolation.gltf", "cubic", "0.05"},
    {"interpolation.gltf", "cubic", "0.4"},
    {"interpolation.gltf", "cubic", "0.9"},
    {"interpolation.gltf", "cubic", "1.4"},
    {"interpolation.gltf", "cubic", "3"},
    {"interpolation.gltf", "far_keys", "0.3"},
    {"interpolation.gltf", "far_keys", "0.7"},
    // Compressed copies (tests/reference/compress_fixtures.mjs): three decodes them with its
    // MeshoptDecoder and the draco3d package, sweepskin with meshoptimizer and Draco.
    {"mannequiny.draco.glb", "walk", "0.5"},
    {"mannequiny.meshopt.glb", "walk", "0.5", kOctahedralNormalTolerance},
    {"mannequiny.meshopt.glb", "fight_kick", "0.9", kOctahedralNormalTolerance},
    {"RobotExpressive.draco.glb", "Dance", "1.0"},
    {"RobotExpressive.meshopt.glb", "Wave", "0.7", kOctahedralNormalTolerance},
    {"CesiumMan.draco.glb", "0", "0.5"},
    {"CesiumMan.meshopt.glb", "0", "1.37", kOctahedralNormalTolerance},
    {"RiggedFigure.draco.glb", "0", "0.4"},
    {"RiggedFigure.meshopt.glb", "0", "0.9", kOctahedralNormalTolerance},
    {"kenney_character.draco.glb", "walk", "0.2"},
    {"kenney_character.meshopt.glb", "jump", "0.45", kOctahedralNormalTolerance},
    {"quaternius_men_casual.draco.glb", "", ""},
    {"quaternius_men_casual.meshopt.glb", "", "", kOctahedralNormalTolerance},
    {"SimpleSkin.draco.glb", "0", "2.2"},
    {"SimpleSkin.meshopt.gltf", "0", "1.25"},
};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
    std::string name = info.param.file.substr(0, info.param.file.rfind('.'));
    name += info.param.clip.empty() ? "_stored" : "_" + info.param.clip + "_t" + info.param.time;
    for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    return name;
}

INSTANTIATE_TEST_SUITE_P(Characters, PoseReference, ::testing::ValuesIn(kCases), case_name);

}  // namespace
