// Reading the SWEEPSKIN_ellipsoidal_sweep extension while a glTF file loads (load.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "sweepskin/asset.h"

namespace sweepskin::gltf {

// The sweep the file (`bytes`, parsed into `model`) carries, read into `asset`, whose scene is
// the one loaded from it: `*found` false (and true returned) when there is none. False with one
// sentence naming `name` when the extension is malformed, its payload damaged, or the file's
// nodes or vertex data differ from those it was bound to.
bool read_sweep_extension(const std::vector<uint8_t>& bytes, const tinygltf::Model& model,
                          const std::string& name, SweepAsset* asset, bool* found,
                          std::string* error);

}  // namespace sweepskin::gltf
