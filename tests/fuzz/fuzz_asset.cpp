// The .sweep reader (runtime/src/asset.cpp). In fuzz builds its CRC check is off
// (FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION), so that mutations reach the section parsers. Every
// input loads or gets one sentence naming it; a loaded asset makes its rig (or says why), and a
// character of it deforms at its stored pose to finite positions and normals.
#include <string>
#include <vector>

#include "deform_check.h"
#include "fuzz_target.h"
#include "sweepskin/asset.h"

using namespace sweepskin;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string name = "fuzz.sweep";
    SweepAsset asset;
    std::string error;
    if (!deserialize_asset(std::vector<uint8_t>(data, data + size), name, &asset, &error)) {
        SWEEPSKIN_FUZZ_CHECK(fuzz::one_sentence(error, name), "the error names the file");
        return 0;
    }
    fuzz::check_baked_character_deforms(asset, name);
    return 0;
}
