// Anatomical motions of a baked character's limbs, for tools and procedural edits that know a
// limb but not its rig's local axes: bend the elbow or knee, bend it until its bones make an
// angle, twist the wrist or ankle.
#pragma once

#include <cstddef>

#include "sweepskin/asset.h"
#include "sweepskin/export.h"
#include "sweepskin/scene.h"

namespace sweepskin {

enum class LimbMotion {
    bend,   // the middle joint flexes by the angle: an elbow bends forward, a knee backward
    flex,   // the same until the angle lies between the two bones (0 to 180)
    twist,  // the end joint (wrist, ankle) turns about the lower bone, right-handed
};

// Turns the joint's local rotation in `pose` by `degrees` as `motion` says, under the pose's
// current matrices. The body's axes come from the skeleton: left from the right hip (or shoulder)
// to the left one, up against the legs, forward = left x up (glTF characters face +z with their
// left at +x). Calls update_matrices first (so it costs one per call) and leaves the matrices
// stale. False, changing nothing, for a limb the asset lacks or a non-finite angle; false for a
// flex that bending cannot bring to its angle (the pose then bent as near as it came). No
// allocation.
SWEEPSKIN_RUNTIME_API bool apply_limb_motion(const SweepAsset& asset, size_t limb,
                                             LimbMotion motion, float degrees, ScenePose& pose);

}  // namespace sweepskin
