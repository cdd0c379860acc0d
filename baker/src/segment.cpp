#include "segment.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace sweepskin::baker {
namespace {

std::vector<char> subtree(const Skeleton& sk, int32_t root) {
    std::vector<char> in(sk.size(), 0);
    in[root] = 1;
    for (size_t i = size_t(root) + 1; i < sk.size(); ++i)
        if (sk.parents[i] >= 0 && in[sk.parents[i]]) in[i] = 1;
    return in;
}

float median(std::vector<float> v) {
    if (v.empty()) return 0.0f;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

}  // namespace

LimbInfluence limb_influence(const Skeleton& skeleton, const BindMesh& mesh,
                             const LimbChain& chain) {
    std::vector<char> bones = subtree(skeleton, chain.joints[0]);
    const std::vector<char> end = subtree(skeleton, chain.joints[2]);
    for (size_t i = 0; i < bones.size(); ++i) bones[i] = bones[i] && !end[i];
    LimbInfluence out;
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        if (mesh.weight_on(v, bones) >= 0.5f)
            out.limb.push_back(v);
        else if (mesh.weight_on(v, end) >= 0.5f)
            out.end.push_back(v);
    }
    return out;
}

LimbSegment segment_limb(const BindMesh& mesh, const RestSections& rest,
                         const LimbInfluence& influence) {
    const Limb& limb = rest.limb;
    const float l0 = limb.rest_length[0], length = l0 + limb.rest_length[1];
    auto s_of = [&](uint32_t v) { return section_of(limb, rest.pose, mesh.positions[v]); };
    auto radius = [&](uint32_t v, float s) {
        return glm::length(plane_coordinates(rest, s, mesh.positions[v]));
    };

    // The limb's typical radius in the middle of each bone.
    std::vector<float> upper_r, lower_r;
    for (uint32_t v : influence.limb) {
        const float s = s_of(v);
        if (s > 0.3f * l0 && s < 0.7f * l0) upper_r.push_back(radius(v, s));
        if (s > l0 + 0.3f * limb.rest_length[1] && s < l0 + 0.7f * limb.rest_length[1])
            lower_r.push_back(radius(v, s));
    }
    const float near_upper = 1.25f * median(upper_r), near_lower = 1.25f * median(lower_r);

    LimbSegment seg;
    seg.s_begin = -0.25f * l0;
    seg.s_end = length + 0.25f * limb.rest_length[1];
    // Torso cut: beyond every vertex that follows neither the limb nor its end and still lies
    // near the limb's axis (armpit, crotch).
    std::vector<char> is_limb(mesh.positions.size(), 0), is_end(mesh.positions.size(), 0);
    for (uint32_t v : influence.limb) is_limb[v] = 1;
    for (uint32_t v : influence.end) is_end[v] = 1;
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        if (is_limb[v] || is_end[v]) continue;
        const float s = s_of(v);
        if (std::isfinite(s) && s > seg.s_begin && s < 0.6f * l0 && radius(v, s) < near_upper)
            seg.s_begin = s;
    }
    // Wrist/ankle cut: before the first hand/foot vertex near the axis of the lower bone.
    for (uint32_t v : influence.end) {
        const float s = s_of(v);
        if (std::isfinite(s) && s > l0 + 0.5f * limb.rest_length[1] && s < seg.s_end &&
            radius(v, s) < near_lower)
            seg.s_end = s;
    }
    float lo = INFINITY, hi = -INFINITY;
    for (uint32_t v : influence.limb) {
        const float s = s_of(v);
        if (!std::isfinite(s)) {
            ++seg.behind_hinge;
            continue;
        }
        if (s < seg.s_begin || s > seg.s_end) continue;
        seg.vertices.push_back(v);
        seg.s.push_back(s);
        lo = std::min(lo, s), hi = std::max(hi, s);
    }
    if (!seg.vertices.empty()) seg.s_begin = lo, seg.s_end = hi;
    return seg;
}

size_t drop_rigid_pieces(const BindMesh& mesh, LimbSegment& segment) {
    LimbSegment soft;
    soft.behind_hinge = segment.behind_hinge;
    soft.s_begin = INFINITY, soft.s_end = -INFINITY;
    for (size_t i = 0; i < segment.vertices.size(); ++i) {
        if (mesh.rigid_node[segment.vertices[i]] >= 0) continue;
        soft.vertices.push_back(segment.vertices[i]), soft.s.push_back(segment.s[i]);
        soft.s_begin = std::min(soft.s_begin, segment.s[i]);
        soft.s_end = std::max(soft.s_end, segment.s[i]);
    }
    const size_t dropped = segment.vertices.size() - soft.vertices.size();
    if (soft.vertices.empty()) soft.s_begin = segment.s_begin, soft.s_end = segment.s_end;
    segment = std::move(soft);
    return dropped;
}

}  // namespace sweepskin::baker
