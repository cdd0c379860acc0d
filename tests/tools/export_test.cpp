// `sweepskin export` end to end: bake real characters, export every kind of model, and have the
// Khronos glTF validator (tests/reference/validate_gltf.mjs) accept each file with no errors.
// The files are read back with sweepskin's own glTF loader to check that the base surface of
// every limb lies on that limb and that triangles face the way their normals do.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "cpu_frame.h"
#include "process.h"
#include "sweepskin/asset.h"
#include "sweepskin/gltf/load.h"

namespace {

namespace fs = std::filesystem;

const char* const kKinds[] = {"base", "displaced", "ellipsoids", "skeleton"};

using sweepskin::testing::run;
using sweepskin::testing::shell_word;
using sweepskin::testing::sweepskin;

struct Box {
    glm::vec3 lo{INFINITY}, hi{-INFINITY};
    void add(const glm::vec3& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
    bool contains(const glm::vec3& p, float margin) const {
        const glm::vec3 grow = margin * (hi - lo);
        return glm::all(glm::greaterThanEqual(p, lo - grow)) &&
               glm::all(glm::lessThanEqual(p, hi + grow));
    }
};

// Bounding boxes at bind of the source vertices bound to each limb, by limb name.
std::map<std::string, Box> limb_boxes(const sweepskin::SweepAsset& asset) {
    using namespace sweepskin;
    const Scene& scene = asset.scene;
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    const std::vector<glm::vec3> positions =
        sweepskin::testing::deform_on_cpu(
            sweepskin::testing::character_in(asset, nullptr, pose, Deformer::lbs), nullptr)
            .positions;
    std::map<std::string, Box> boxes;
    for (const Limb& limb : asset.limbs)
        for (const LimbVertex& v : limb.vertices) boxes[limb.name].add(positions[v.vertex]);
    return boxes;
}

using ExportFiles = sweepskin::testing::TempDirTest;

class Export : public ExportFiles, public ::testing::WithParamInterface<const char*> {
  protected:
    void SetUp() override {
        ASSERT_TRUE(
            fs::exists(fs::path(SWEEPSKIN_REFERENCE_DIR) / "node_modules" / "gltf-validator"))
            << "the Khronos glTF validator is not installed: run `npm ci --prefix tests/reference`";
        ExportFiles::SetUp();
    }
};

TEST_P(Export, EveryKindIsValidGltfAndTheBaseSurfaceFollowsTheLimbs) {
    const fs::path input = fs::path(SWEEPSKIN_TEST_DATA) / GetParam(),
                   asset_path = dir_ / "a.sweep";
    std::string log;
    int status = sweepskin(
        "bake " + shell_word(input.string()) + " -o " + shell_word(asset_path.string()), &log);
    ASSERT_EQ(status, 0) << log;
    sweepskin::SweepAsset asset;
    std::string error;
    ASSERT_TRUE(sweepskin::load_asset(asset_path.string(), &asset, &error)) << error;
    ASSERT_FALSE(asset.limbs.empty());

    for (const char* kind : kKinds) {
        const fs::path glb = dir_ / (std::string(kind) + ".glb");
        status = sweepskin("export " + shell_word(asset_path.string()) + " --what " + kind +
                               " -o " + shell_word(glb.string()),
                           &log);
        ASSERT_EQ(status, 0) << log;
        const fs::path validator = fs::path(SWEEPSKIN_REFERENCE_DIR) / "validate_gltf.mjs";
        status =
            run("node " + shell_word(validator.string()) + " " + shell_word(glb.string()), &log);
        size_t errors = 1, warnings = 0, infos = 0, hints = 0;
        const size_t counts = log.find(": ", glb.string().size());
        ASSERT_NE(counts, std::string::npos) << log;
        ASSERT_EQ(
            std::sscanf(log.c_str() + counts, ": %zu errors, %zu warnings, %zu infos, %zu hints",
                        &errors, &warnings, &infos, &hints),
            4)
            << log;
        std::printf("%s --what %s: %zu errors, %zu warnings, %zu infos, %zu hints\n", GetParam(),
                    kind, errors, warnings, infos, hints);
        EXPECT_EQ(errors, 0u) << log;
        EXPECT_EQ(status, 0) << log;

        sweepskin::Scene scene;
        ASSERT_TRUE(sweepskin::gltf::load(glb.string(), &scene, &error)) << error;
        size_t triangles = 0, facing = 0;
        for (const sweepskin::MeshInstance& inst : scene.instances)
            for (const sweepskin::Primitive& prim : scene.meshes[inst.mesh].primitives)
                for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
                    const uint32_t* i = &prim.indices[t];
                    const glm::vec3 face = glm::cross(prim.positions[i[1]] - prim.positions[i[0]],
                                                      prim.positions[i[2]] - prim.positions[i[0]]);
                    ++triangles;
                    facing += glm::dot(face, prim.normals[i[0]] + prim.normals[i[1]] +
                                                 prim.normals[i[2]]) > 0.0f;
                }
        EXPECT_GE(double(facing), 0.99 * double(triangles)) << kind;
    }

    // The base surface is the limb's fitted ellipse sweep, so it stays within the limb.
    const std::map<std::string, Box> boxes = limb_boxes(asset);
    sweepskin::Scene base;
    ASSERT_TRUE(sweepskin::gltf::load((dir_ / "base.glb").string(), &base, &error)) << error;
    ASSERT_EQ(base.instances.size(), asset.limbs.size());
    for (const sweepskin::MeshInstance& inst : base.instances) {
        const std::string& name = base.skeleton.names[inst.node];
        ASSERT_TRUE(boxes.count(name)) << "node " << name << " is no limb";
        const Box& box = boxes.at(name);
        size_t outside = 0, vertices = 0;
        for (const sweepskin::Primitive& prim : base.meshes[inst.mesh].primitives)
            for (const glm::vec3& p : prim.positions) outside += !box.contains(p, 0.1f), ++vertices;
        EXPECT_EQ(outside, 0u) << name << ": " << outside << " of " << vertices
                               << " base-surface vertices outside the limb's box grown by 10%";
    }
}

INSTANTIATE_TEST_SUITE_P(Characters, Export,
                         ::testing::Values("mannequiny.glb", "quaternius_men_casual.glb"),
                         [](const ::testing::TestParamInfo<const char*>& param) {
                             const std::string file = param.param;
                             return file.substr(0, file.find('.'));
                         });

// A damaged asset or an unwritable target: one sentence naming the file, no output at all.
TEST_F(ExportFiles, ErrorsNameTheFileAndLeaveNoOutput) {
    const fs::path damaged = dir_ / "damaged.sweep", out = dir_ / "out.glb";
    std::FILE* f = std::fopen(damaged.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("not a sweep asset", f);
    std::fclose(f);
    std::string log;
    EXPECT_NE(
        sweepskin("export " + shell_word(damaged.string()) + " -o " + shell_word(out.string()),
                  &log),
        0);
    EXPECT_NE(log.find(damaged.string()), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out));

    const fs::path asset = dir_ / "a.sweep", missing = dir_ / "no" / "such" / "dir.glb";
    ASSERT_EQ(
        sweepskin("bake " +
                      shell_word((fs::path(SWEEPSKIN_TEST_DATA) / "mannequiny.glb").string()) +
                      " -o " + shell_word(asset.string()),
                  &log),
        0)
        << log;
    EXPECT_NE(
        sweepskin("export " + shell_word(asset.string()) + " -o " + shell_word(missing.string()),
                  &log),
        0);
    EXPECT_NE(log.find(missing.string()), std::string::npos) << log;
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 2)
        << "only the two inputs are left";
}

}  // namespace
