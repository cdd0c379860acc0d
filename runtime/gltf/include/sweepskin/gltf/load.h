// Loading characters from glTF 2.0 files (.glb or .gltf, told apart by their first bytes).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweepskin/asset.h"
#include "sweepskin/export.h"
#include "sweepskin/scene.h"
#include "sweepskin/span.h"

namespace sweepskin::gltf {

// Extensions a file may require and still load: mesh quantization, Draco and meshopt
// compression, and those that only change materials or textures (sweepskin reads geometry, skins
// and clips, not shading).
SWEEPSKIN_GLTF_API const std::vector<std::string>& supported_required_extensions();

// Reads a whole character: nodes, meshes (skinned and rigid), skins, clips, morph targets.
// Sparse accessors are densified, skin weights renormalized, missing normals computed from the
// triangles. On failure returns false and sets `error` to one sentence naming the file and the
// problem; `warnings` (optional) receives recoverable oddities, one sentence each.
SWEEPSKIN_GLTF_API bool load(const std::string& path, Scene* scene, std::string* error,
                             std::vector<std::string>* warnings = nullptr);

// The same from bytes already in memory; `name` is used in messages and `base_dir` resolves
// external buffers of a .gltf.
SWEEPSKIN_GLTF_API bool load_from_memory(const std::vector<uint8_t>& bytes, const std::string& name,
                                         const std::string& base_dir, Scene* scene,
                                         std::string* error,
                                         std::vector<std::string>* warnings = nullptr);

// A character from either kind of file a tool or a viewer opens, told apart by the first bytes:
// a baked .sweep asset (`*baked` true), a glTF character carrying the sweep in its
// SWEEPSKIN_ellipsoidal_sweep extension (`*baked` true; sweep_extension.h), or any other glTF
// character (the asset's scene only, no limbs).
// Errors and warnings as load's.
SWEEPSKIN_GLTF_API bool load_character(const std::string& path, SweepAsset* asset, bool* baked,
                                       std::string* error,
                                       std::vector<std::string>* warnings = nullptr);
// The same from bytes in memory, read during the call only (a .sweep in place; a glTF file is
// copied for tinygltf). `name` is used in messages, and its folder resolves a .gltf's external
// buffers.
SWEEPSKIN_GLTF_API bool load_character_from_memory(Span<const uint8_t> bytes,
                                                   const std::string& name, SweepAsset* asset,
                                                   bool* baked, std::string* error,
                                                   std::vector<std::string>* warnings = nullptr);

}  // namespace sweepskin::gltf
