// The sweep carried inside the character's own glTF binary (docs/gltf_extension.md): the vendor
// extension SWEEPSKIN_ellipsoidal_sweep at the root `extensions`, in extensionsUsed only, whose
// payload (serialize_sweep) lies in a buffer view of the binary chunk. Viewers that do not know
// it play the file as before; gltf::load_character reads it with the scene and deforms with the
// sweep. It records the nodes and vertex data it was bound to, and a file changed since is
// refused, naming what changed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweepskin/asset.h"
#include "sweepskin/export.h"

namespace sweepskin::gltf {

constexpr char kSweepExtension[] = "SWEEPSKIN_ellipsoidal_sweep";
constexpr int kSweepExtensionVersion = 1;

// `glb` (a .glb file's bytes; `name` in messages) with `asset`'s sweep added as the extension:
// the payload appended to the binary chunk as a new buffer view (buffer 0 grows), the JSON
// otherwise kept, the binary chunk's bytes unchanged. An extension `glb` already carries is
// replaced when its buffer view is the binary chunk's last. `asset` must have been baked from
// the scene gltf::load reads from `glb`. On failure returns false with one sentence naming
// `name`.
SWEEPSKIN_GLTF_API bool add_sweep_extension(const std::vector<uint8_t>& glb,
                                            const std::string& name, const SweepAsset& asset,
                                            std::vector<uint8_t>* out, std::string* error);

}  // namespace sweepskin::gltf
