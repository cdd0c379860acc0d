// The runtime turns the plane at rest arc length s by twist * twist_share(s) (limb.h), the share
// growing from 0 at the middle joint to 1 at the end joint. An edge from s_a to s_b turns its
// ends against each other by twist * (share(s_b) - share(s_a)), and the faces between two rings
// turned by theta cut inside the limb: a section half way keeps about cos^2(theta / 2) of its
// area. A share in proportion to the arc length (or a smoothstep of it) is right only for evenly
// spaced rings; where a low-poly sleeve spans a long stretch with one row of faces, that row
// takes most of the twist and collapses (quaternius' forearm: 0.70 of its area at 180 degrees
// with a smoothstep, 0.77 evenly). So the share is fitted to minimize the largest turn of any
// edge: on kIntervals even intervals of the lower bone, each interval's increment is reweighted
// by how far the worst edge across it turns short of the worst edge of all, until every interval
// is held by an edge as bad as the worst (the share the mesh can take) or by kMaxRate.
#include "twist_profile.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace sweepskin::baker {
namespace {

constexpr int kIntervals = 64;
// At most this many times the even share per unit length: the runtime's section table has a
// plane every 1/64 of the limb and lerps between them, which shortens the axes by
// cos(turn between planes / 2).
constexpr double kMaxRate = 3.0;
constexpr int kIterations = 200;
// A lower bone whose edges turn by more than this share of the twist (fewer than about four spans
// of faces) shares the twist with the upper bone's last span.
constexpr double kFewRingsShare = 0.26;
// Rings within this fraction of the upper bone from the middle joint are the joint's own.
constexpr float kJointClearance = 0.05f;

struct Edge {
    double lo, hi;  // in intervals
};

// Share of the twist across edge e under increments d.
double turn(const std::vector<double>& d, const Edge& e) {
    double sum = 0.0;
    for (int i = int(e.lo); i < kIntervals && i < e.hi; ++i)
        sum += d[i] * (std::min(e.hi, i + 1.0) - std::max(e.lo, double(i)));
    return sum;
}

// Scales d to sum to 1 with no increment above kMaxRate / kIntervals: those at the cap stay
// there and the rest share what remains, until none is over.
void cap_and_normalize(std::vector<double>& d) {
    const double cap = kMaxRate / kIntervals;
    std::vector<bool> capped(d.size(), false);
    for (bool changed = true; changed;) {
        double free_sum = 0.0, left = 1.0;
        for (size_t i = 0; i < d.size(); ++i) {
            if (capped[i])
                left -= cap;
            else
                free_sum += d[i];
        }
        changed = false;
        for (size_t i = 0; i < d.size(); ++i) {
            if (capped[i]) continue;
            d[i] *= left / free_sum;
            if (d[i] > cap) d[i] = cap, capped[i] = true, changed = true;
        }
    }
}

// The profile over the rest arc lengths from `reach` before the middle joint to the end joint.
TwistProfile fit_over(const Limb& limb, const BindMesh& mesh, const Skeleton& skeleton,
                      float reach) {
    // Each limb vertex's position along the lower bone, in intervals (clamped to the bone).
    std::vector<double> at(mesh.positions.size(), -1.0);
    const double from = double(limb.rest_length[0]) - reach,
                 length = double(limb.rest_length[1]) + reach;
    for (const LimbVertex& v : limb.vertices)
        at[v.vertex] = kIntervals * std::clamp((double(v.s) - from) / length, 0.0, 1.0);
    // The blended ring: vertices off the limb that turn with the end joint, at the whole twist.
    std::vector<char> past_end(skeleton.size(), 0);
    for (size_t n = 0; n < skeleton.size(); ++n)
        past_end[n] = int32_t(n) == limb.joints[2] ||
                      (skeleton.parents[n] >= 0 && past_end[size_t(skeleton.parents[n])]);
    const auto turns_with_end = [&](uint32_t v) {
        return at[v] < 0.0 && mesh.weight_on(v, past_end) > 0.0f;
    };
    std::vector<Edge> edges;
    for (const auto& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            const uint32_t u = t[k], w = t[(k + 1) % 3];
            const double a = at[u], b = at[w];
            if (a >= 0.0 && b >= 0.0 && a != b) edges.push_back({std::min(a, b), std::max(a, b)});
            if (a > 0.0 && a < kIntervals && turns_with_end(w)) edges.push_back({a, kIntervals});
            if (b > 0.0 && b < kIntervals && turns_with_end(u)) edges.push_back({b, kIntervals});
        }
    if (edges.empty()) return {};
    // Each edge inside the surface borders two triangles.
    const auto key = [](const Edge& e) { return std::make_pair(e.lo, e.hi); };
    std::sort(edges.begin(), edges.end(),
              [&](const Edge& a, const Edge& b) { return key(a) < key(b); });
    edges.erase(std::unique(edges.begin(), edges.end(),
                            [&](const Edge& a, const Edge& b) { return key(a) == key(b); }),
                edges.end());

    std::vector<double> d(kIntervals, 1.0 / kIntervals);
    for (int iteration = 0; iteration < kIterations; ++iteration) {
        std::vector<double> worst(kIntervals, 0.0);
        double worst_of_all = 0.0;
        for (const Edge& e : edges) {
            const double share = turn(d, e);
            worst_of_all = std::max(worst_of_all, share);
            for (int i = int(e.lo); i < kIntervals && i < e.hi; ++i)
                worst[i] = std::max(worst[i], share);
        }
        // Intervals whose edges all turn less than the worst take more; the square root and the
        // floor keep each step small.
        for (int i = 0; i < kIntervals; ++i)
            d[i] *= std::sqrt(worst_of_all / std::max(worst[i], worst_of_all / 8.0));
        cap_and_normalize(d);
    }
    TwistProfile profile;
    profile.shares.assign(kIntervals + 1, 0.0f);
    double sum = 0.0;
    for (int i = 0; i < kIntervals; ++i) sum += d[i], profile.shares[i + 1] = float(sum);
    profile.shares.back() = 1.0f;
    for (const Edge& e : edges)
        profile.largest_edge_share = std::max(profile.largest_edge_share, turn(d, e));
    profile.reach = reach;
    return profile;
}

}  // namespace

TwistProfile fit_twist_profile(const Limb& limb, const BindMesh& mesh, const Skeleton& skeleton) {
    const TwistProfile lower = fit_over(limb, mesh, skeleton, 0.0f);
    if (!(lower.largest_edge_share > kFewRingsShare)) return lower;
    // The upper bone's last span: back to its nearest ring clear of the middle joint's (a ring
    // on the joint is where the twist starts anyway), at most half the bone.
    const float joint = limb.rest_length[0], clear = kJointClearance * joint;
    float ring = -1.0f;
    for (const LimbVertex& v : limb.vertices)
        if (v.s < joint - clear) ring = std::max(ring, v.s);
    if (!(ring >= 0.5f * joint)) return lower;
    const TwistProfile reaching = fit_over(limb, mesh, skeleton, joint - ring);
    return reaching.largest_edge_share < lower.largest_edge_share ? reaching : lower;
}

}  // namespace sweepskin::baker
