// What the targets that load a baked character check past loading (fuzz_asset, fuzz_gltf_sweep):
// its rig is made or refused with one sentence naming `name`, and a character of it deforms at
// its stored pose to finite positions and normals.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "sweepskin/asset.h"
#include "sweepskin/character.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::fuzz {

inline void check_baked_character_deforms(const SweepAsset& asset, const std::string& name) {
    std::string error;
    const std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);
    SWEEPSKIN_FUZZ_CHECK(rig || one_sentence(error, name), "a rig's error names the file");
    Character character;
    if (!make_character(asset, rig, rig ? Deformer::sweep : Deformer::lbs, &character, &error))
        return;
    const SweepStatePtr frame = make_sweep_state(asset);
    SWEEPSKIN_FUZZ_CHECK(update_character(character, frame.get()), "the stored pose updates");
    std::vector<float> out(6 * vertex_count(asset.scene));
    SWEEPSKIN_FUZZ_CHECK(deform_character(character, frame.get(), interleaved_layout(asset.scene),
                                          out.data(), out.size() * sizeof(float)),
                         "a loaded character deforms");
    for (const float f : out) SWEEPSKIN_FUZZ_CHECK(std::isfinite(f), "the deformation is finite");
}

}  // namespace sweepskin::fuzz
