// The baked character (`.sweep`, docs/design.md §4): everything the runtime needs to draw and
// deform it without the source file. Binary, little-endian, versioned; a header, a section table
// (tag, offset, size, CRC-32) and sections aligned to 16 bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweepskin/export.h"
#include "sweepskin/limb.h"
#include "sweepskin/scene.h"
#include "sweepskin/span.h"

namespace sweepskin {

// The format version written, and the oldest one read. 4 added the meshes' tangents (TANGENT),
// 5 deflated sections, 6 stores lattice levels in 16 bits with a per-level step (their collapsed
// sum rebuilt on reading).
constexpr uint32_t kAssetVersion = 6;
constexpr uint32_t kOldestAssetVersion = 3;

struct SweepAsset {
    Scene scene;              // nodes, meshes, skins, instances, clips (the skinning data)
    std::vector<Limb> limbs;  // sweep limbs; their vertices index the scene's vertex order
    float height = 0;         // the character's size (largest bounding-box extent at bind)
    std::string metadata;     // JSON: source, bake options, fit statistics
};

// Total vertices of all instances' primitives, the range of LimbVertex::vertex.
SWEEPSKIN_RUNTIME_API size_t vertex_count(const Scene& scene);

// The file's bytes: the same asset always gives the same bytes.
SWEEPSKIN_RUNTIME_API std::vector<uint8_t> serialize_asset(const SweepAsset& asset);

// Checks magic, version, every offset, count and index against the data, CRCs and NaN/Inf, and
// never reads past the end. On failure returns false with one sentence naming `name`; on
// success the scene's `source` is `name`. Reads `bytes` in place (a std::vector converts).
SWEEPSKIN_RUNTIME_API bool deserialize_asset(Span<const uint8_t> bytes, const std::string& name,
                                             SweepAsset* asset, std::string* error);
SWEEPSKIN_RUNTIME_API bool load_asset(const std::string& path, SweepAsset* asset,
                                      std::string* error);

// The sweep alone (limbs, lattices, bindings, metadata; no scene), as a glTF file that holds the
// scene carries it (docs/gltf_extension.md): the same container and version, flag bit 0 set.
SWEEPSKIN_RUNTIME_API std::vector<uint8_t> serialize_sweep(const SweepAsset& asset);
// Reads serialize_sweep's bytes into `asset`, whose scene must be the one the sweep was baked
// for: every index is checked against it, and it is kept (also on failure). Errors as
// deserialize_asset's.
SWEEPSKIN_RUNTIME_API bool deserialize_sweep(Span<const uint8_t> bytes, const std::string& name,
                                             SweepAsset* asset, std::string* error);

// Size in bytes of each section of serialize_asset(asset), by tag, for reports.
SWEEPSKIN_RUNTIME_API std::vector<std::pair<std::string, size_t>> asset_section_sizes(
    const std::vector<uint8_t>& bytes);

}  // namespace sweepskin
