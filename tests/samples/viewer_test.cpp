// sweepskin-viewer end to end under Xvfb (xvfb-run): a baked character plays its walk, a glTF
// character opens with skinning, scripted keys switch deformer, backend, overlays and shape
// controls and volume keeping, and every screenshot has the window's size and shows the character.
// Skips, saying why, without xvfb-run or where the X server offers no OpenGL 4.3 core context.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "picture.h"
#include "process.h"

namespace {

namespace fs = std::filesystem;
using sweepskin::testing::character_pixels;
using sweepskin::testing::load_png;
using sweepskin::testing::Picture;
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

    // Runs the viewer on `input` for a few frames; returns the screenshot. In the sanitizer build
    // its leaks are checked, less what X11, GLX and Mesa keep (x11_leaks.supp). Mesa's driver is
    // preloaded so that it stays loaded until the leak check: GLX unloads it when the window
    // closes, and what it (and the LLVM it compiles shaders with) keeps could then be neither
    // attributed nor suppressed. ASan wants to come first among preloads; here it need not.
    Picture screenshot(const std::string& input, const std::string& args) {
        const fs::path png = dir_ / "shot.png";
        fs::remove(png);
        std::string log;
        const std::string driver = SWEEPSKIN_MESA_DRIVER;
        const std::string keep_driver =
            driver.empty() ? ""
                           : "LD_PRELOAD=" + shell_word(driver) +
                                 " ASAN_OPTIONS=\"$ASAN_OPTIONS:verify_asan_link_order=0\" ";
        const int code = run("xvfb-run -a -s '-screen 0 640x480x24' env " + keep_driver +
                                 "LSAN_OPTIONS=suppressions=" + shell_word(kLeakSuppressions) +
                                 " " + shell_word(SWEEPSKIN_VIEWER) + " " + shell_word(input) +
                                 " --size 320x240 --frames 4 --screenshot " +
                                 shell_word(png.string()) + " " + args,
                             &log);
        if (code != 0 && log.find("OpenGL 4.3") != std::string::npos) {
            skipped_ = log;
            return {};
        }
        EXPECT_EQ(code, 0) << log;
        const Picture p = load_png(png);
        EXPECT_EQ(p.width, 320) << log;
        EXPECT_EQ(p.height, 240) << log;
        return p;
    }

    std::string asset_, skipped_;
};

TEST_F(Viewer, PlaysABakedCharacterAndSavesAScreenshot) {
    const Picture p = screenshot(asset_, "--clip walk");
    if (!skipped_.empty()) GTEST_SKIP() << "no OpenGL 4.3 under Xvfb: " << skipped_;
    EXPECT_GT(character_pixels(p), size_t(320 * 240) / 30);
}

TEST_F(Viewer, ScriptedKeysSwitchDeformersBackendsOverlaysAndControls) {
    // GPU, LBS, DQS, CPU, DQS, back to the GPU with DQS, sweep, every overlay, the next limb
    // fatter, muscular and twisted, the next clip.
    const Picture keyed = screenshot(asset_, "--keys G23G3G1KEBH+FUWWC");
    if (!skipped_.empty()) GTEST_SKIP() << "no OpenGL 4.3 under Xvfb: " << skipped_;
    EXPECT_GT(keyed.rgb.size(), size_t(0));
    const Picture gltf = screenshot(SWEEPSKIN_TEST_DATA "/CesiumMan.glb", "--keys K");
    EXPECT_GT(character_pixels(gltf), size_t(0));
}

// The detail keys draw the lattices: every level and the residuals of the first limb turned
// down to 0 (its base sweep) changes the picture, and turned up again gives it back.
TEST_F(Viewer, DetailKeysRedrawTheLimbsLattices) {
    std::string all_off;
    for (int entry = 0; entry < 8; ++entry) all_off += "----L";
    const Picture baked = screenshot(asset_, "--keys 1");
    if (!skipped_.empty()) GTEST_SKIP() << "no OpenGL 4.3 under Xvfb: " << skipped_;
    const Picture base = screenshot(asset_, "--keys 1" + all_off);
    const Picture back = screenshot(asset_, "--keys 1" + all_off + "R");
    EXPECT_NE(base.rgb, baked.rgb);
    EXPECT_EQ(back.rgb, baked.rgb);
}

// V turns the sweep's volume keeping (on by default) off and back on: a knee bent 120 degrees
// loses its bulge and gets it back.
TEST_F(Viewer, VolumeKeyTogglesVolumeKeeping) {
    // Tab twice selects mannequiny's left leg; eight N bend its knee 120 degrees.
    const std::string bent = "--bind --keys 1++NNNNNNNN";
    const Picture kept = screenshot(asset_, bent);
    if (!skipped_.empty()) GTEST_SKIP() << "no OpenGL 4.3 under Xvfb: " << skipped_;
    const Picture free = screenshot(asset_, bent + "V");
    const Picture again = screenshot(asset_, bent + "VV");
    EXPECT_NE(free.rgb, kept.rgb);
    EXPECT_EQ(again.rgb, kept.rgb);
}

}  // namespace
