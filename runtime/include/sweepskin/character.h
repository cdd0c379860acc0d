// A character instance over a shared asset, and the calls an engine makes for it per frame: pose
// it (a clip, or joint locals of its own), update its joints and limbs, and deform every vertex,
// or a range of them on each thread, into the caller's vertex buffer in the caller's layout.
//
//   SweepAsset asset;                                   // load_asset (asset.h) or gltf::load
//   std::shared_ptr<SweepRig> rig = make_sweep_rig(asset, &error);     // once, shared
//   Character character;
//   make_character(asset, rig, Deformer::sweep, &character, &error);  // per character
//   SweepStatePtr frame = make_sweep_state(asset);                    // per thread
//   std::vector<OutputPrimitive> layout = interleaved_layout(asset.scene, 32, 0, 12);
//   per frame: pose_clip(character, clip, t);
//              update_character(character, frame.get());
//              deform_character(character, frame.get(), layout, buffer, bytes);
//
// Threads: an asset and its rig are read-only while frames run, so any number of characters
// share them; one character is posed and updated on one thread, after which any number of
// CharacterJobs over disjoint vertex ranges may run on it at once. None of the per-frame calls
// allocates, throws or locks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sweepskin/asset.h"
#include "sweepskin/export.h"
#include "sweepskin/scene.h"
#include "sweepskin/span.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin {

// One character as the caller's engine sees it: which asset and rig it draws, how, and the state
// it keeps from frame to frame. Edit `pose.locals` / `pose.weights` and `shape` between frames.
struct Character {
    const SweepAsset* asset = nullptr;    // must outlive the character
    std::shared_ptr<const SweepRig> rig;  // null: skinning only (no sweep)
    Deformer deformer = Deformer::lbs;
    ScenePose pose;
    SweepShape shape;  // the sweep's limb controls and volume option
};

// A character of `asset` at its stored pose. `rig` is make_sweep_rig(asset), or null for a
// character that only skins (a glTF scene wrapped in an asset, say). False with one sentence in
// `error` for Deformer::sweep without a rig. Allocates.
SWEEPSKIN_RUNTIME_API bool make_character(const SweepAsset& asset,
                                          std::shared_ptr<const SweepRig> rig, Deformer deformer,
                                          Character* out, std::string* error);
// Switches how the character deforms from the next update_character on; false (unchanged) for
// the sweep without a rig.
SWEEPSKIN_RUNTIME_API bool set_deformer(Character& character, Deformer deformer);

// The stored pose (locals and default morph weights) with clip `clip` of the scene sampled at
// `time` seconds over it (clamped to the clip's range); a clip out of range leaves the stored
// pose. No allocation.
SWEEPSKIN_RUNTIME_API void pose_clip(Character& character, int32_t clip, float time);
// The joint matrices from the character's locals (and for Deformer::dqs their dual quaternions),
// then for the sweep its posed limbs into `frame` (make_sweep_state(*asset); null for skinning).
// False for the sweep without a frame or rig. No allocation.
SWEEPSKIN_RUNTIME_API bool update_character(Character& character, SweepState* frame);

// Where one primitive's deformed vertices go in the caller's buffer: vertex v's position (three
// floats) at byte offset + v * stride + position, its normal (three floats, unit length) at
// offset + v * stride + normal, its tangent (four floats: xyz unit and perpendicular to the
// normal, w the bitangent's sign, as glTF's TANGENT) at offset + v * stride + tangent. Tangents
// need normals, and are written only for primitives whose mesh has them (Primitive::tangents);
// the bytes of the others are left as they are. Every float must be 4-byte aligned in memory,
// and no two written floats may overlap (the job does not check it).
constexpr size_t kNoAttribute = ~size_t(0);
struct OutputPrimitive {
    size_t offset = 0;
    size_t stride = 24;
    size_t position = 0;
    size_t normal = 12;             // kNoAttribute: positions only
    size_t tangent = kNoAttribute;  // kNoAttribute: no tangents
};

// One OutputPrimitive per (instance, primitive) in the asset's vertex order (instance by instance,
// primitive by primitive, as vertex_count counts them), packed one after another into one buffer
// of vertex_count(scene) * stride bytes: an interleaved vertex buffer. Allocates.
SWEEPSKIN_RUNTIME_API std::vector<OutputPrimitive> interleaved_layout(
    const Scene& scene, size_t stride = 24, size_t position = 0, size_t normal = 12,
    size_t tangent = kNoAttribute);

// The same with every position first, then every normal: one buffer of 2 vertex_count(scene)
// three-float entries, as two planar streams. Allocates.
SWEEPSKIN_RUNTIME_API std::vector<OutputPrimitive> planar_layout(const Scene& scene);

// World-space positions, normals and tangents of the character's vertices [first, first + count) in
// the asset's vertex order (across primitives, so that threads split a character or a crowd evenly)
// into `output` as `layout` places them. The sweep moves its limb vertices, skinning (with morph
// targets) the rest; Deformer::lbs and dqs skin every vertex. Jobs over ranges on threads write
// exactly what one job over every vertex writes.
struct SWEEPSKIN_RUNTIME_API CharacterJob {
    const Character* character = nullptr;  // after update_character
    const SweepState* frame = nullptr;     // the sweep's, after update_character; else unused
    size_t first = 0, count = 0;
    Span<const OutputPrimitive> layout;  // one per (instance, primitive) of the scene
    void* output = nullptr;              // may be null for an empty range
    size_t output_size = 0;              // bytes

    // Checks the character (and for the sweep its frame) against its asset, the range against
    // its vertices, and that every float the range writes lies aligned inside the output.
    bool validate() const;
    // Deforms the range; false (writing nothing) if validate() fails. No allocation.
    bool run() const;
};

// One CharacterJob over all the character's vertices.
SWEEPSKIN_RUNTIME_API bool deform_character(const Character& character, const SweepState* frame,
                                            Span<const OutputPrimitive> layout, void* output,
                                            size_t output_size);

}  // namespace sweepskin
