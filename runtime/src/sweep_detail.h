// Internal to the runtime: a limb vertex's detail as the rig draws it (the paper's §4.5
// displacement: its layer's lattice through OpenSubdiv, and its residual), shared by the rig's
// building and set_detail.
#pragma once

#include <string>
#include <vector>

#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin {

// The representation of limb vertex `lv` bound as `v` (its section and weight set) in the rest
// table `rest`, its lattice's value there `lattice`: where the interpolated rest frame takes its
// point on the sweep as its displacement d (lattice plus residual) varies. The frame is affine in
// the plane, so q is linear in d (but for a bind pose bent enough to lift or stretch it, where this
// is the tangent at d).
SweepRig::DetailPoint detail_point(const Limb& limb, const LimbPose& rest_limb,
                                   const SectionTransform* rest, const LimbVertex& lv,
                                   float lattice, SweepRig::BoundVertex v);

// v's coordinates drawn from its representation.
void bind_detail(const SweepRig::DetailPoint& p, SweepRig::BoundVertex& v);

// Each layer's lattice of `limb` located at its vertices by OpenSubdiv, and their values
// (`values`, per LimbVertex) under every detail weight 1.
bool detail_layers(const Limb& limb, std::vector<SweepRig::DetailLayer>* out,
                   std::vector<float>* values, std::string* error);

}  // namespace sweepskin
