// `sweepskin quality` on twisted limbs meshed with 3, 5 and 8 spans of faces per bone (built in
// code, baked here): the sweep spreads a wrist's or ankle's twist over the lower bone's rings (and
// where it has only three spans, the upper bone's last one too: the bake's twist_reach), and widens
// them for what the split quads' diagonals lose, so the smallest cross-section from the middle
// joint to the end joint's plane keeps 0.9 of its rest area where skinning pinches, and the volume
// stays within 3 %; a bend and a twist together keep the bend's section and volume.
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "sweepskin/asset.h"
#include "sweepskin/baker/bake.h"
#include "synthetic_character.h"

namespace sweepskin {
namespace {

using testing::shell_word;

class Twist : public testing::TempDirTest, public ::testing::WithParamInterface<int> {
  protected:
    void SetUp() override {
        TempDirTest::SetUp();
        SweepAsset asset;
        baker::BakeReport report;
        std::string error;
        ASSERT_TRUE(baker::bake(testing::make_ringed_character(GetParam()), baker::BakeOptions(),
                                &asset, &report, &error))
            << error;
        asset_ = (dir_ / "ringed.sweep").string();
        const std::vector<uint8_t> bytes = serialize_asset(asset);
        std::ofstream(asset_, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    }

    // `quality` of the left arm and leg under `pose`: each limb's measures by mode.
    nlohmann::json quality(const std::string& pose) {
        std::string out;
        EXPECT_EQ(testing::sweepskin("quality " + shell_word(asset_) + " --json " + pose, &out), 0)
            << out;
        nlohmann::json limbs;
        const nlohmann::json report = nlohmann::json::parse(out);
        for (const nlohmann::json& limb : report["limbs"])
            limbs[limb["name"].get<std::string>()] = limb["modes"];
        return limbs;
    }

    static double section(const nlohmann::json& limbs, const char* limb, const char* mode) {
        return limbs[limb][mode]["min_section_ratio"].get<double>();
    }
    static double volume(const nlohmann::json& limbs, const char* limb) {
        return limbs[limb]["sweep"]["volume_ratio"].get<double>();
    }

    std::string asset_;
};

TEST_P(Twist, WholeLimbCarriesIt) {
    const nlohmann::json twisted = quality("--twist arm_left=180 --twist leg_left=90");
    EXPECT_GE(section(twisted, "arm_left", "sweep"), 0.9);
    EXPECT_GE(section(twisted, "leg_left", "sweep"), 0.9);
    EXPECT_LT(section(twisted, "arm_left", "lbs"), 0.5);  // skinning pinches the wrist
    EXPECT_NEAR(volume(twisted, "arm_left"), 1.0, 0.03);
    EXPECT_NEAR(volume(twisted, "leg_left"), 1.0, 0.03);

    const nlohmann::json bent = quality("--bend arm_left=90 --bend leg_left=90");
    const nlohmann::json both =
        quality("--bend arm_left=90 --bend leg_left=90 --twist arm_left=180 --twist leg_left=90");
    for (const char* limb : {"arm_left", "leg_left"}) {
        EXPECT_NEAR(volume(bent, limb), 1.0, 0.03) << limb;
        EXPECT_NEAR(volume(both, limb), 1.0, 0.03) << limb;
        EXPECT_GE(section(both, limb, "sweep"), std::min(0.9, section(bent, limb, "sweep")))
            << limb;
    }
}

INSTANTIATE_TEST_SUITE_P(RingsPerBone, Twist, ::testing::Values(3, 5, 8));

}  // namespace
}  // namespace sweepskin
