// A glTF carrying the sweep in SWEEPSKIN_ellipsoidal_sweep (runtime/gltf/src/sweep_extension.cpp),
// read as the tools, the viewer and the C API read a character (gltf::load_character_from_memory).
// Every input loads or gets one sentence naming it; a character that loads with its sweep makes
// its rig (or says why) and deforms at its stored pose to finite positions and normals.
#include <string>

#include "deform_check.h"
#include "fuzz_target.h"
#include "sweepskin/asset.h"
#include "sweepskin/gltf/load.h"

using namespace sweepskin;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string name = "fuzz.glb";
    SweepAsset asset;
    bool baked = false;
    std::string error;
    if (!gltf::load_character_from_memory({data, size}, name, &asset, &baked, &error)) {
        SWEEPSKIN_FUZZ_CHECK(fuzz::one_sentence(error, name), "the error names the file");
        return 0;
    }
    if (!baked) return 0;  // a plain glTF character: fuzz_gltf's
    fuzz::check_baked_character_deforms(asset, name);
    return 0;
}
