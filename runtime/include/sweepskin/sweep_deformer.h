// Per-frame deformation of a baked character (Hyun et al. §4.6): limb vertices ride the posed
// sweep — bent by the skeleton, twisted, scaled, optionally volume-keeping — everything else
// follows linear blend skinning. A band at the torso cut (shoulder, hip) blends the two so
// positions and normals stay continuous; at the wrist and ankle the sweep's end already turns
// with the hand or foot (their twist is spread along the lower bone), and blending toward the
// forearm's skinning there would undo the twist and pinch the limb.
//
// Data flow: make_sweep_rig once per asset (shared by every character using it), make_sweep_shape
// once per character, make_sweep_state once per thread (its contents last one frame), then per
// frame update_sweep after update_matrices, and the vertices deformed by a CharacterJob
// (character.h, which wraps all of this). The per-frame calls never allocate or throw.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sweepskin/asset.h"
#include "sweepskin/export.h"
#include "sweepskin/limb.h"
#include "sweepskin/scene.h"
#include "sweepskin/span.h"
#include "sweepskin/tessellate.h"

namespace sweepskin {

// Shape controls of one limb's moving ellipse (the paper's Figure 7): they scale the ellipse
// about its center and keep the surface detail, so a vertex at polar angle phi with displacement
// D lands at C + (scale r(phi) + D) along its ray (per axis: each axis of the ray scaled apart).
struct LimbControls {
    float scale = 1.0f;                    // uniform: 1.2 is 20 % fatter, 0.8 thinner
    float scale_x = 1.0f, scale_y = 1.0f;  // per axis of the plane frame
    float muscle = 0.0f;  // extra scale in the middle of each bone, fading to none at the joints
};

// What the runtime precomputes from an asset: every limb vertex bound to its sweep (the lattices
// evaluated once), the limbs' closed surfaces for the volume option, the seam bands. Opaque.
// Read-only during frames, so any number of characters on any number of threads share one;
// set_detail is the one call that changes it.
struct SweepRig;
// One frame's posed limbs (the section tables the vertices blend, about 30-60 KB for a
// character; the exact size grows with its limbs and triangles). Opaque. update_sweep writes it,
// the deforming jobs read it: one per thread, reused by character after character, stays in cache.
struct SweepState;
struct SWEEPSKIN_RUNTIME_API SweepStateDelete {
    void operator()(SweepState* state) const noexcept;
};
using SweepStatePtr = std::unique_ptr<SweepState, SweepStateDelete>;

// Binds every limb vertex to its sweep from the asset's representation (ellipse, displacement
// lattices through OpenSubdiv, residuals), every detail weight 1. Null with one sentence in
// `error` where OpenSubdiv cannot evaluate a lattice; the asset is then not drawable. Allocates.
SWEEPSKIN_RUNTIME_API std::shared_ptr<SweepRig> make_sweep_rig(const SweepAsset& asset,
                                                               std::string* error);

// Multi-resolution editing (the paper's §4.5 hierarchy): redraws one limb with each lattice
// level's detail scaled by level_weights[l] (missing weights are 1) and its residuals by
// residual_weight, re-evaluating only that limb's lattices through OpenSubdiv (the patch tables
// stay); all weights 0 draw the base sweep. An edit, not a per-frame call: it allocates, and no
// frame may be deformed with `rig` while it runs. False with `error` on failure.
SWEEPSKIN_RUNTIME_API bool set_detail(const SweepAsset& asset, SweepRig& rig, size_t limb,
                                      Span<const float> level_weights, float residual_weight,
                                      std::string* error);

// A character's shape: its limbs' controls and the volume option, which update_sweep reads, and
// the bind-pose volume of each limb under the controls it was last computed for, which
// update_sweep keeps. One per character.
struct SweepShape {
    std::vector<LimbControls> controls;  // one per limb
    // Bulge the bend region (stretch its sections by 1 + g times a bump over the fan, along x
    // about their centroid and away from the hinge line, so that the flesh widens and its path
    // around the joint lengthens: a fan of planes about an inner hinge line shortens it) with
    // the gain g that gives each limb's closed surface the volume it has
    // at the bind pose with the same controls: the surface's volume is a cubic in g, solved per
    // frame (one extra pass over the limb's vertices while a limb is bent). On by default: without
    // it a bent sweep loses more volume than the skinning it replaces; false draws the plain
    // sweep.
    bool keep_volume = true;
    // Kept by update_sweep: each limb's target volume and the controls and detail edit it was
    // computed for.
    std::vector<double> target_volume;
    std::vector<LimbControls> target_controls;
    std::vector<uint32_t> target_edits;
};

SWEEPSKIN_RUNTIME_API SweepShape make_sweep_shape(const SweepAsset& asset);

// A frame's scratch for `asset`'s characters. Allocates.
SWEEPSKIN_RUNTIME_API SweepStatePtr make_sweep_state(const SweepAsset& asset);

// How many section tables a frame has: the shared skeleton's, and where the scene has several
// skins one more per skin, by which that skin's limb vertices are swept. Each skin's table is
// the shared one, but under set_bind_pose_per_skin moved with the limb's root joint from the
// shared skeleton to the skin's own, so that every mesh keeps its own bind as skinning does.
// (A limb vertex is bound at its position skinned into the shared bind pose, which is where its
// own skin puts it for skins that differ by a rigid move, as exports' do.)
SWEEPSKIN_RUNTIME_API size_t section_tables(const Scene& scene);

// Poses every limb from the joints' model matrices in `pose` (after update_matrices), shaped by
// `shape`, into `state`; nothing where either was made for another asset. No allocation.
SWEEPSKIN_RUNTIME_API void update_sweep(const SweepAsset& asset, const SweepRig& rig,
                                        const ScenePose& pose, SweepShape& shape,
                                        SweepState& state);

// Each limb as the last update_sweep into `state` posed it (limb.h), one per limb of the asset.
SWEEPSKIN_RUNTIME_API Span<const LimbPose> posed_limbs(const SweepState& state);

// Limb `limb`'s base surface (the ellipse sweep without its displacements) as the current
// table `state` poses it: tessellate_surface's rows x columns grid at the bind pose, each point
// bound like a limb vertex and moved by the same two-section blend, so that it shows what the
// sweep does under the detail (the contact plane of an acute bend included). For inspection,
// not per frame: it allocates. Appends nothing for a limb the asset, rig or state lacks, or with
// rows < 1 or columns < 3.
SWEEPSKIN_RUNTIME_API void tessellate_posed_base(const SweepAsset& asset, const SweepRig& rig,
                                                 const SweepState& state, size_t limb,
                                                 uint32_t rows, uint32_t columns,
                                                 TriangleMesh& out);

}  // namespace sweepskin
