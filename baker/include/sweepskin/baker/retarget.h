// Clips of another humanoid played on a character by limb correspondence (the paper's "scan in
// many poses", Figs. 10-11): each limb joint and the hips and chest of the target turn in world
// space as their counterparts in the source turn from its bind pose, with the two bodies'
// up/forward/left frames aligned; the hips move as the source's do, scaled by leg length.
#pragma once

#include <string>
#include <vector>

#include "sweepskin/export.h"
#include "sweepskin/scene.h"

namespace sweepskin::baker {

// Appends every clip of `source`, resampled at `fps` keys per second (linear), to `target`
// (both need four limbs found by joint names or topology, as bake() finds them). False with one
// sentence naming the file whose limbs are missing, or `source` when it has no clips.
SWEEPSKIN_BAKER_API bool retarget_clips(const Scene& source, Scene* target, float fps,
                                        std::string* error);

}  // namespace sweepskin::baker
