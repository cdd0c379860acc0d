// Paper §4.1 "data points arranged so that they form cross-sections along the skeleton": the
// limb's rest skeleton, the frames of its cross-section planes and the hinge line of the bend
// region (docs/design.md §5), and the rest arc length s of the plane through each vertex.
#pragma once

#include <vector>

#include "bind_mesh.h"
#include "skeleton.h"
#include "sweepskin/limb.h"

namespace sweepskin::baker {

struct RestSections {
    Limb limb;      // name, joints, bone lengths, plane frames and hinge offset filled in
    LimbPose pose;  // the limb at the bind pose
};

// `nearby` are vertices that mostly follow the limb's bones; they size the hinge offset (the
// hinge line must lie outside the limb on the inner side of the bend).
RestSections make_rest_sections(const LimbChain& chain, const BindMesh& mesh, const BodyFrame& body,
                                const std::vector<uint32_t>& nearby);

// In-plane coordinates of p in the rest plane of arc length s, relative to the skeleton point.
glm::vec2 plane_coordinates(const RestSections& rest, float s, const glm::vec3& p);

}  // namespace sweepskin::baker
