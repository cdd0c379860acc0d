// The README's "Using the runtime" example, compiled from the README itself (tests/runtime/
// CMakeLists.txt extracts it), run on a baked character: it plays, and its last frame is what
// the character API gives for that pose.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"

bool play(const char* path, std::vector<float>& vertices);  // README.md

namespace sweepskin {
namespace {

TEST(ReadmeExample, PlaysABakedCharacterIntoAnInterleavedBuffer) {
    Scene scene;
    std::string error;
    ASSERT_TRUE(gltf::load(SWEEPSKIN_TEST_DATA "/mannequiny.glb", &scene, &error)) << error;
    SweepAsset asset;
    baker::BakeReport report;
    ASSERT_TRUE(baker::bake(scene, {}, &asset, &report, &error)) << error;
    const std::filesystem::path file =
        std::filesystem::temp_directory_path() / "sweepskin_readme_example.sweep";
    const std::vector<uint8_t> bytes = serialize_asset(asset);
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));

    std::vector<float> vertices;
    ASSERT_TRUE(play(file.c_str(), vertices));
    std::filesystem::remove(file);
    ASSERT_EQ(vertices.size(), 8 * vertex_count(asset.scene));

    // The last frame, drawn here: the same positions and normals; the engine's bytes untouched.
    Character character;
    ASSERT_TRUE(
        make_character(asset, make_sweep_rig(asset, &error), Deformer::sweep, &character, &error))
        << error;
    const SweepStatePtr frame = make_sweep_state(asset);
    pose_clip(character, 0, 29.0f / 30.0f);
    ASSERT_TRUE(update_character(character, frame.get()));
    std::vector<float> expected(vertices.size(), 0.0f);
    ASSERT_TRUE(deform_character(character, frame.get(), interleaved_layout(asset.scene, 32, 0, 12),
                                 expected.data(), 4 * expected.size()));
    for (size_t v = 0; v < vertex_count(asset.scene); ++v) {
        for (size_t c = 0; c < 8; ++c) ASSERT_EQ(vertices[8 * v + c], expected[8 * v + c]) << v;
        EXPECT_NEAR(std::hypot(vertices[8 * v + 3], vertices[8 * v + 4], vertices[8 * v + 5]), 1.0f,
                    1e-4f);
    }
}

}  // namespace
}  // namespace sweepskin
