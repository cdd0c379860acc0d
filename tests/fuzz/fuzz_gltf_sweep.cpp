// A glTF carrying the sweep in SWEEPSKIN_ellipsoidal_sweep (runtime/gltf/src/sweep_extension.cpp),
// read as the tools, the viewer and the C API read a character (gltf::load_character_from_memory).
// Every input loads or gets one sentence naming it; a character that loads with its sweep makes
// its rig (or says why) and deforms at its stored pose to finite positions and normals.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/sweep_deformer.h"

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
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    SWEEPSKIN_FUZZ_CHECK(rig || fuzz::one_sentence(error, name), "a rig's error names the file");
    Character character;
    if (!make_character(asset, rig, rig ? Deformer::sweep : Deformer::lbs, &character, &error))
        return 0;
    const SweepStatePtr frame = make_sweep_state(asset);
    SWEEPSKIN_FUZZ_CHECK(update_character(character, frame.get()), "the stored pose updates");
    std::vector<float> out(6 * vertex_count(asset.scene));
    SWEEPSKIN_FUZZ_CHECK(deform_character(character, frame.get(), interleaved_layout(asset.scene),
                                          out.data(), out.size() * sizeof(float)),
                         "a character with its sweep deforms");
    for (const float f : out) SWEEPSKIN_FUZZ_CHECK(std::isfinite(f), "the deformation is finite");
    return 0;
}
