// The glTF / GLB reader (runtime/gltf, tinygltf underneath). Every input loads or gets one
// sentence naming it; a loaded scene poses at its rest pose and skins through the character job.
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"

using namespace sweepskin;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string name = "fuzz.glb";
    SweepAsset asset;
    std::string error;
    // No base folder: a .gltf's external buffers are not read, only what the bytes hold.
    if (!gltf::load_from_memory(std::vector<uint8_t>(data, data + size), name, "", &asset.scene,
                                &error)) {
        SWEEPSKIN_FUZZ_CHECK(fuzz::one_sentence(error, name), "the error names the file");
        return 0;
    }
    Character character;
    if (!make_character(asset, nullptr, Deformer::lbs, &character, &error)) return 0;
    SWEEPSKIN_FUZZ_CHECK(update_character(character, nullptr), "the rest pose updates");
    std::vector<float> out(6 * vertex_count(asset.scene));
    SWEEPSKIN_FUZZ_CHECK(deform_character(character, nullptr, interleaved_layout(asset.scene),
                                          out.data(), out.size() * sizeof(float)),
                         "a loaded scene skins");
    return 0;
}
