// Opening what the commands take as INPUT: a glTF character (.glb/.gltf) or a baked .sweep
// asset, told apart by the file's first bytes.
#pragma once

#include <string>

#include "sweepskin/asset.h"

namespace sweepskin::cli {

struct CharacterFile {
    SweepAsset asset;    // for glTF input: the scene only, no limbs
    bool baked = false;  // the input was a .sweep asset
};

// Loads `path`; glTF warnings go to stderr. Throws CommandError with one sentence on failure.
CharacterFile load_character(const std::string& path);

}  // namespace sweepskin::cli
