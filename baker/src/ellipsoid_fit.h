// Paper §4.2-4.3: key ellipsoids fitted tightly inside the subvolumes of a limb, with axes fixed
// in the limb frame (translated and scaled copies of each other), and their centers and semi-axes
// interpolated by C2 splines along the skeleton. One key sits on the elbow or knee (the joint
// ellipsoid), the others spread evenly over the two bones.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bind_mesh.h"
#include "cross_section.h"
#include "segment.h"

namespace sweepskin::baker {

// Fits up to keys_per_bone keys on each bone (fewer, wider ones on a bone whose vertices fill none
// of that many cross-sections) plus the joint key, and sets limb.keys and limb.profile. Returns why
// not where a bone cannot hold one key; empty on success.
std::string fit_key_ellipsoids(const BindMesh& mesh, const LimbSegment& segment,
                               uint32_t keys_per_bone, RestSections& rest);

}  // namespace sweepskin::baker
