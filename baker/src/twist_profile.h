// How a limb's twist spreads along its lower bone (Limb::twist_profile; paper §4.6 distributes it
// "smoothly along the segment", docs/design.md §5). A mesh turns only at its vertices, so the
// profile is fitted to the mesh: the edges across the most twist get as little of it as they can.
#pragma once

#include <vector>

#include "bind_mesh.h"
#include "sweepskin/export.h"
#include "sweepskin/limb.h"

namespace sweepskin::baker {

struct TwistProfile {
    std::vector<float> shares;      // Limb::twist_profile
    float reach = 0;                // Limb::twist_reach
    double largest_edge_share = 0;  // of the twist, across any one edge under `shares`
};

// The twist profile of `limb` (its rest lengths and vertices set) over the edges of `mesh`'s
// triangles between its vertices, and from its lower bone's vertices to the blended ring past its
// end: the vertices weighted to the end joint or a node below it in `skeleton`, which the runtime
// turns with the end joint (all of the twist); no shares where no edge crosses the lower bone (a
// point cloud). Where the lower bone has too few rings for it (one edge would turn more than
// kFewRingsShare of the twist), the twist reaches back over the upper bone's last span of rings
// too, if that lowers the most any edge turns.
SWEEPSKIN_BAKER_API TwistProfile fit_twist_profile(const Limb& limb, const BindMesh& mesh,
                                                   const Skeleton& skeleton);

}  // namespace sweepskin::baker
