// The C API's load from memory (capi/, sweepskin_asset_load_memory over the .sweep and glTF
// readers). Every input loads or is FORMAT_ERROR with one sentence naming it; a loaded asset's
// default instance updates and deforms to finite positions and normals through the C calls.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "sweepskin/sweepskin.h"

using sweepskin_c::Owned;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // In a folder that does not exist, so that a .gltf's relative buffers resolve to nothing.
    const std::string name = "no-such-folder/fuzz.bin";
    sweepskin_asset* raw = nullptr;
    const sweepskin_status loaded = sweepskin_asset_load_memory(data, size, name.c_str(), &raw);
    if (loaded != SWEEPSKIN_OK) {
        SWEEPSKIN_FUZZ_CHECK(loaded == SWEEPSKIN_FORMAT_ERROR && !raw,
                             "a refusal is a format error");
        SWEEPSKIN_FUZZ_CHECK(sweepskin::fuzz::one_sentence(sweepskin_last_error(), name),
                             "the error names the input");
        return 0;
    }
    const Owned<sweepskin_asset> asset(raw);
    sweepskin_asset_info info;
    sweepskin_asset_info_init(&info);
    SWEEPSKIN_FUZZ_CHECK(sweepskin_asset_get_info(asset.get(), &info) == SWEEPSKIN_OK, "its info");
    sweepskin_instance* instance_raw = nullptr;
    sweepskin_scratch* scratch_raw = nullptr;
    SWEEPSKIN_FUZZ_CHECK(
        sweepskin_instance_create(asset.get(), nullptr, &instance_raw) == SWEEPSKIN_OK &&
            sweepskin_scratch_create(asset.get(), &scratch_raw) == SWEEPSKIN_OK,
        "a loaded asset makes an instance and a scratch");
    const Owned<sweepskin_instance> instance(instance_raw);
    const Owned<sweepskin_scratch> scratch(scratch_raw);
    SWEEPSKIN_FUZZ_CHECK(sweepskin_instance_update(instance.get(), scratch.get()) == SWEEPSKIN_OK,
                         "the stored pose updates");
    std::vector<float> out(6 * info.vertex_count);
    SWEEPSKIN_FUZZ_CHECK(
        sweepskin_instance_deform(instance.get(), scratch.get(), out.data(),
                                  out.size() * sizeof(float), 0, info.vertex_count) == SWEEPSKIN_OK,
        "a loaded asset deforms");
    for (const float f : out) SWEEPSKIN_FUZZ_CHECK(std::isfinite(f), "the deformation is finite");
    return 0;
}
