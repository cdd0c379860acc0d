// The .sweep reader (runtime/src/asset.cpp). In fuzz builds its CRC check is off
// (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION), so that mutations reach the section parsers. Every
// input loads or gets one sentence naming it; a loaded asset makes its rig (or says why), and a
// character of it deforms at its stored pose to finite positions and normals.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/sweep_deformer.h"

using namespace sweepskin;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string name = "fuzz.sweep";
    SweepAsset asset;
    std::string error;
    if (!deserialize_asset(std::vector<uint8_t>(data, data + size), name, &asset, &error)) {
        SWEEPSKIN_FUZZ_CHECK(fuzz::one_sentence(error, name), "the error names the file");
        return 0;
    }
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    SWEEPSKIN_FUZZ_CHECK(rig || fuzz::one_sentence(error, name), "a rig's error names the file");
    Character character;
    if (!make_character(asset, rig, rig ? Deformer::sweep : Deformer::lbs, &character, &error))
        return 0;
    const SweepStatePtr frame = make_sweep_state(asset);
    SWEEPSKIN_FUZZ_CHECK(update_character(character, frame.get()), "the stored pose updates");
    const size_t vertices = vertex_count(asset.scene);
    std::vector<float> out(6 * vertices);
    SWEEPSKIN_FUZZ_CHECK(deform_character(character, frame.get(), interleaved_layout(asset.scene),
                                          out.data(), out.size() * sizeof(float)),
                         "a loaded asset deforms");
    for (const float f : out) SWEEPSKIN_FUZZ_CHECK(std::isfinite(f), "the deformation is finite");
    return 0;
}
