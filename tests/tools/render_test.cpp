// `sweepskin render` end to end on baked mannequiny: pictures of the requested size that show
// the character, differ between poses, agree between the CPU and GPU backends; frame
// directories and contact sheets; overlays; a point-cloud scan (points, z up); and bad
// arguments failing with one sentence, a non-zero exit and no file. Skips, saying why, where no
// OpenGL 4.3 context can be created.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "picture.h"
#include "process.h"
#include "scan_samples.h"

namespace {

namespace fs = std::filesystem;
using sweepskin::testing::character_pixels;
using sweepskin::testing::differing_pixels;
using sweepskin::testing::load_png;
using sweepskin::testing::Picture;
using sweepskin::testing::shell_word;
using sweepskin::testing::sweepskin;

class Render : public sweepskin::testing::TempDirTest {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        asset_ = (dir_ / "m.sweep").string();
        std::string log;
        ASSERT_EQ(sweepskin("bake " + shell_word(SWEEPSKIN_TEST_DATA "/mannequiny.glb") + " -o " +
                                shell_word(asset_),
                            &log),
                  0)
            << log;
        // Without a GL 4.3 context every render fails the same way: skip, giving the reason.
        if (sweepskin(
                "render " + shell_word(asset_) + " -o " + shell_word((dir_ / "probe.png").string()),
                &log) != 0 &&
            log.find("OpenGL 4.3 context") != std::string::npos)
            GTEST_SKIP() << log;
        fs::remove(dir_ / "probe.png");
    }

    // `sweepskin render ASSET ARGS`, expected to succeed. Mesa's driver is preloaded, as in the
    // viewer's test, so that it stays loaded until LeakSanitizer runs: unloaded first, its
    // threads' state crashed LeakSanitizer's tracer at exit (GPU sweep frames of a clip).
    void render(const std::string& args) {
        std::string log;
        const std::string driver = SWEEPSKIN_MESA_DRIVER;
        const std::string keep_driver =
            driver.empty() ? ""
                           : "env LD_PRELOAD=" + shell_word(driver) +
                                 " ASAN_OPTIONS=\"$ASAN_OPTIONS:verify_asan_link_order=0\" ";
        ASSERT_EQ(sweepskin::testing::run(keep_driver + shell_word(SWEEPSKIN_BINARY) + " render " +
                                              shell_word(asset_) + " " + args,
                                          &log),
                  0)
            << log;
    }
    Picture render_png(const std::string& args) {
        const fs::path out = dir_ / "out.png";
        render(args + " -o " + shell_word(out.string()));
        return load_png(out);
    }

    std::string asset_;
};

TEST_F(Render, PictureHasTheSizeAndShowsTheCharacter) {
    const Picture p = render_png("--mode sweep --clip walk --time 0.3 --size 200x300");
    ASSERT_EQ(p.width, 200);
    ASSERT_EQ(p.height, 300);
    const size_t character = character_pixels(p);
    EXPECT_GT(character, size_t(200 * 300) / 20) << "character pixels: " << character;
    EXPECT_LT(character, size_t(200 * 300) / 2) << "character pixels: " << character;
}

TEST_F(Render, PosesGiveDifferentPictures) {
    const Picture a = render_png("--mode sweep --clip walk --time 0.1 --size 120x180");
    const Picture b = render_png("--mode sweep --clip walk --time 0.6 --size 120x180");
    EXPECT_GT(differing_pixels(a, b, 8), size_t(120 * 180) / 50);
    const Picture bent = render_png("--bind --rotate lowerarm.l=0.785,0,-0.619,90 --size 120x180");
    EXPECT_GT(differing_pixels(bent, render_png("--bind --size 120x180"), 8), size_t(50));
}

TEST_F(Render, CpuAndGpuBackendsGiveTheSamePicture) {
    for (const char* mode : {"sweep", "lbs"}) {
        const std::string args = std::string("--mode ") + mode + " --clip walk --time 0.45";
        const Picture cpu = render_png(args + " --backend cpu");
        const Picture gpu = render_png(args + " --backend gpu");
        EXPECT_LE(differing_pixels(cpu, gpu, 2), size_t(cpu.width * cpu.height) / 1000) << mode;
    }
}

TEST_F(Render, FramesGoToADirectoryAndAContactSheet) {
    const fs::path frames = dir_ / "frames", sheet = dir_ / "sheet.png";
    render("--clip walk --frames 0.0333:0.72:0.1 --size 64x96 -o " + shell_word(frames.string()) +
           " --contact-sheet " + shell_word(sheet.string()));
    for (int k = 0; k < 7; ++k) {
        const Picture p = load_png(frames / ("frame_00" + std::to_string(k) + ".png"));
        EXPECT_EQ(p.width, 64) << k;
        EXPECT_EQ(p.height, 96) << k;
    }
    EXPECT_FALSE(fs::exists(frames / "frame_007.png"));
    // Seven frames: six across, two rows.
    const Picture s = load_png(sheet);
    EXPECT_EQ(s.width, 6 * 64);
    EXPECT_EQ(s.height, 2 * 96);
}

TEST_F(Render, OverlaysChangeThePicture) {
    const Picture plain = render_png("--bind --mode sweep --size 120x180");
    for (const char* overlay : {"skeleton", "ellipsoids", "base", "heat"}) {
        const Picture p =
            render_png(std::string("--bind --mode sweep --size 120x180 --overlay ") + overlay);
        EXPECT_GT(differing_pixels(plain, p, 8), size_t(100)) << overlay;
    }
    const Picture close =
        render_png("--bind --size 120x180 --camera yaw=0,zoom=4,joint=lowerarm.l");
    EXPECT_GT(differing_pixels(plain, close, 8), size_t(120 * 180) / 4);
}

// Rows of the picture that show some of the character.
int character_rows(const Picture& p) {
    int rows = 0;
    for (int y = 0; y < p.height; ++y) {
        Picture row{p.width, 1, {}};
        row.rgb.assign(p.rgb.begin() + 3 * y * p.width, p.rgb.begin() + 3 * (y + 1) * p.width);
        rows += character_pixels(row) > 0;
    }
    return rows;
}

TEST_F(Render, PointCloudScanIsDrawnUprightOnBothBackends) {
    // A point-cloud bake: the torso is points (no triangles), the limbs reconstructed surfaces,
    // all in the cloud's own z-up coordinates.
    sweepskin::baker::ScanGeometry mesh;
    std::string error;
    ASSERT_TRUE(sweepskin::baker::load_scan(SWEEPSKIN_TEST_DATA "/quaternius_men_casual.glb", &mesh,
                                            &error))
        << error;
    const std::string cloud = (dir_ / "cloud.ply").string();
    ASSERT_TRUE(
        sweepskin::testing::write_ply(cloud, sweepskin::testing::point_cloud(mesh, 100000)));
    asset_ = (dir_ / "cloud.sweep").string();
    std::string log;
    ASSERT_EQ(sweepskin("bake " + shell_word(cloud) + " -o " + shell_word(asset_), &log), 0) << log;
    const std::string args = "--bind --mode sweep --size 120x180 --camera up=z";
    const Picture cpu = render_png(args + " --backend cpu"), gpu = render_png(args);
    const size_t shown = character_pixels(cpu);
    EXPECT_GT(shown, size_t(120 * 180) / 20) << "character pixels: " << shown;
    EXPECT_LE(differing_pixels(cpu, gpu, 2), size_t(120 * 180) / 1000);
    // Seen as if y were up, the scan lies on its back: far fewer rows.
    const int upright = character_rows(cpu),
              lying = character_rows(render_png("--bind --mode sweep --size 120x180"));
    EXPECT_GT(upright, 2 * lying) << upright << " rows upright, " << lying << " lying";
}

TEST_F(Render, BadArgumentsFailWithOneSentenceAndNoFile) {
    const std::string out = shell_word((dir_ / "bad.png").string());
    const std::string asset = shell_word(asset_);
    const struct {
        std::string args, says;
    } cases[] = {
        {shell_word((dir_ / "missing.glb").string()) + " -o " + out, "missing.glb"},
        {asset + " --clip nope -o " + out, "no clip named or numbered 'nope'"},
        {asset + " --clip walk --frames 1:0:0.1 -o " + out, "--frames '1:0:0.1'"},
        {asset + " --clip walk --frames a:b -o " + out, "--frames 'a:b'"},
        {asset + " --clip walk --frames 0:1:0.5 -o " + out, "names one picture"},
        {asset + " --overlay bones -o " + out, "--overlay 'bones'"},
        {asset + " --size 10x10000 -o " + out, "--size '10x10000'"},
        {asset + " --camera zoom=0 -o " + out, "--camera 'zoom=0'"},
        {asset + " --camera up=w -o " + out, "up=AXIS (x, y or z, signed)"},
        {asset + " --clip walk --frames 0:1:0.001 --contact-sheet " + out,
         "make a sheet over 16384 pixels"},
        {asset + " --camera joint=elbow -o " + out, "no joint named 'elbow'"},
        {asset + " -o " + shell_word((dir_ / "m.sweep" / "x.png").string()), "x.png"},
        {asset + " --clip walk --frames 0:0.2:0.1 -o " + shell_word(asset_), "output directory"},
    };
    for (const auto& c : cases) {
        std::string log;
        EXPECT_NE(sweepskin("render " + c.args, &log), 0) << c.args;
        EXPECT_NE(log.find(c.says), std::string::npos) << c.args << ": " << log;
        // One sentence on one line.
        ASSERT_FALSE(log.empty()) << c.args;
        EXPECT_EQ(log.find('\n'), log.size() - 1) << log;
        EXPECT_EQ(log[log.size() - 2], '.') << log;
    }
    for (const auto& entry : fs::directory_iterator(dir_))
        EXPECT_EQ(entry.path().filename(), "m.sweep") << "left behind: " << entry.path();
}

}  // namespace
