// Internal to the runtime: the volume option (SweepShape::keep_volume), which keeps each limb's
// closed surface at its bind-pose volume by bulging a bent limb's fan or easing a twisted limb's
// widening back.
#pragma once

#include <cstddef>

#include "section_table.h"
#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin {

// Limb l's table in `state` (just filled from `inputs`) moved along the line toward its bulge or
// toward less twist widening until the limb's surface encloses the volume it has at the bind
// pose with the same controls (kept in `shape`), and its gain in state.bulge[l]. Nothing where
// the limb is neither bent nor twisted. No allocation.
void keep_volume(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose, size_t l,
                 detail::TableLimb& inputs, SweepShape& shape, SweepState& state);

}  // namespace sweepskin
