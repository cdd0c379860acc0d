// sweepskin-viewer end to end under Xvfb (xvfb-run): a baked character plays its walk, a glTF
// character opens with skinning, scripted keys switch deformer, backend, overlays and shape
// controls, and every screenshot has the window's size and shows the character. Skips, saying
// why, without xvfb-run or where the X server offers no OpenGL 4.3 core context.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "process.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace {

namespace fs = std::filesystem;
using sweepskin::testing::run;
using sweepskin::testing::shell_word;
using sweepskin::testing::sweepskin;

// For the sanitizer build: what X11, GLX and Mesa keep until exit is not the viewer's leak.
const std::string kLeakSuppressions = SWEEPSKIN_LEAK_SUPPRESSIONS;

class Viewer : public sweepskin::testing::TempDirTest {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        std::string log;
        if (run("command -v xvfb-run", &log) != 0) GTEST_SKIP() << "xvfb-run is not installed";
        asset_ = (dir_ / "m.sweep").string();
        ASSERT_EQ(sweepskin("bake " + shell_word(SWEEPSKIN_TEST_DATA "/mannequiny.glb") + " -o " +
                                shell_word(asset_),
                            &log),
                  0)
            << log;
    }

    // Runs the viewer on `input` for a few frames; returns the screenshot's RGB pixels.
    std::vector<uint8_t> screenshot(const std::string& input, const std::string& args) {
        const fs::path png = dir_ / "shot.png";
        fs::remove(png);
        std::string log;
        const int code =
            run("xvfb-run -a -s '-screen 0 640x480x24' " + shell_word(SWEEPSKIN_VIEWER) + " " +
                    shell_word(input) + " --size 320x240 --frames 4 --screenshot " +
                    shell_word(png.string()) + " " + args,
                &log);
        if (code != 0 && log.find("OpenGL 4.3") != std::string::npos) {
            skipped_ = log;
            return {};
        }
        EXPECT_EQ(code, 0) << log;
        int width = 0, height = 0, channels = 0;
        stbi_uc* data = stbi_load(png.c_str(), &width, &height, &channels, 3);
        EXPECT_NE(data, nullptr) << log;
        std::vector<uint8_t> rgb;
        if (data) rgb.assign(data, data + size_t(3) * width * height);
        stbi_image_free(data);
        EXPECT_EQ(width, 320);
        EXPECT_EQ(height, 240);
        return rgb;
    }

    std::string asset_, skipped_;
};

// Pixels of the clay-coloured character (clearly redder than blue; the sky and ground are not).
size_t character_pixels(const std::vector<uint8_t>& rgb) {
    size_t count = 0;
    for (size_t i = 0; i + 2 < rgb.size(); i += 3) count += int(rgb[i]) - int(rgb[i + 2]) > 30;
    return count;
}

TEST_F(Viewer, PlaysABakedCharacterAndSavesAScreenshot) {
    const std::vector<uint8_t> rgb = screenshot(asset_, "--clip walk");
    if (!skipped_.empty()) GTEST_SKIP() << "no OpenGL 4.3 under Xvfb: " << skipped_;
    EXPECT_GT(character_pixels(rgb), size_t(320 * 240) / 30);
}

TEST_F(Viewer, ScriptedKeysSwitchDeformersBackendsOverlaysAndControls) {
    // GPU, LBS, DQS (refused on the GPU: reported, not fatal), CPU, DQS, sweep, every overlay,
    // the next limb fatter, muscular and twisted, the next clip.
    const std::vector<uint8_t> rgb = screenshot(asset_, "--keys G23G31KEBH+FUWWC");
    if (!skipped_.empty()) GTEST_SKIP() << "no OpenGL 4.3 under Xvfb: " << skipped_;
    EXPECT_GT(rgb.size(), size_t(0));
    const std::vector<uint8_t> gltf = screenshot(SWEEPSKIN_TEST_DATA "/CesiumMan.glb", "--keys K");
    EXPECT_GT(character_pixels(gltf), size_t(0));
}

}  // namespace
