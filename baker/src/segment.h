// Paper §4.1 segmentation: the vertices of each limb, cut from the torso at the armpit or crotch
// and from the hand or foot at the wrist or ankle. Skin weights say which bones a vertex follows;
// the geometry says where the limb stops being a tube: the cut plane lies beyond the last torso
// vertex (or before the first hand/foot vertex) that comes close to the limb's axis.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bind_mesh.h"
#include "cross_section.h"
#include "skeleton.h"

namespace sweepskin::baker {

// Vertex sets of one limb chain, from skin weights alone.
struct LimbInfluence {
    std::vector<uint32_t> limb;  // vertices whose weights mostly follow the limb's two bones
    std::vector<uint32_t> end;   // vertices that mostly follow the hand or foot
};
LimbInfluence limb_influence(const Skeleton& skeleton, const BindMesh& mesh,
                             const LimbChain& chain);

struct LimbSegment {
    std::vector<uint32_t> vertices;  // limb vertices between the cuts, ascending
    std::vector<float> s;            // rest arc length of each
    float s_begin = 0, s_end = 0;    // the cut planes
    size_t behind_hinge = 0;         // vertices no rest plane holds (left to skinning)
};

LimbSegment segment_limb(const BindMesh& mesh, const RestSections& rest,
                         const LimbInfluence& influence);

// Leaves the segment's vertices of rigid pieces (BindMesh::rigid_node) to skinning, which moves
// them rigidly with their bone as the hard surface they are; the sweep serves the soft parts.
// Returns how many it took out.
size_t drop_rigid_pieces(const BindMesh& mesh, LimbSegment& segment);

}  // namespace sweepskin::baker
