// The twist profile on hand-built tubes: rings spaced unevenly along the lower bone share the
// twist so that the longest span turns no more than the short ones.
#include "twist_profile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace sweepskin::baker {
namespace {

constexpr uint32_t kAround = 8;

// A tube over a limb whose bones are 1 long (skeleton nodes 0, 1, 2, then a finger below the end
// joint), with rings of kAround vertices at `rings` (positions along the lower bone, 0 at the
// middle joint, 1 at the end joint) on the limb, then `blended` rings off it, weighted half to the
// lower bone and half to the finger as a wrist's are; quads split in two.
struct Tube {
    Limb limb;
    BindMesh mesh;
    Skeleton skeleton;
};

Tube make_tube(const std::vector<float>& rings, const std::vector<float>& blended = {}) {
    Tube t;
    t.skeleton.parents = {-1, 0, 1, 2};
    t.skeleton.names = {"upper", "lower", "end", "finger"};
    t.skeleton.rest.resize(4);
    t.limb.joints[0] = 0, t.limb.joints[1] = 1, t.limb.joints[2] = 2;
    t.limb.rest_length[0] = t.limb.rest_length[1] = 1.0f;
    std::vector<float> all = rings;
    all.insert(all.end(), blended.begin(), blended.end());
    for (size_t r = 0; r < all.size(); ++r)
        for (uint32_t k = 0; k < kAround; ++k) {
            const float phi = 6.2831853f * float(k) / float(kAround);
            const uint32_t v = uint32_t(t.mesh.positions.size());
            t.mesh.positions.push_back({1.0f + all[r], 0.1f * std::cos(phi), 0.1f * std::sin(phi)});
            std::array<int32_t, kMaxInfluences> nodes;
            std::array<float, kMaxInfluences> weights{};
            nodes.fill(-1);
            nodes[0] = 1, weights[0] = 1.0f;
            if (r < rings.size())
                t.limb.vertices.push_back({v, 0, 1.0f + all[r], 0, 0, 0});
            else
                nodes[1] = 3, weights[0] = weights[1] = 0.5f;
            t.mesh.nodes.push_back(nodes), t.mesh.weights.push_back(weights);
        }
    for (uint32_t r = 0; r + 1 < all.size(); ++r)
        for (uint32_t k = 0; k < kAround; ++k) {
            const uint32_t a = r * kAround + k, b = r * kAround + (k + 1) % kAround;
            t.mesh.triangles.push_back({a, b, b + kAround});
            t.mesh.triangles.push_back({a, b + kAround, a + kAround});
        }
    return t;
}

// The share the runtime gives position x along the lower bone under `profile`.
float share_at(const std::vector<float>& profile, float x) {
    Limb limb;
    limb.rest_length[0] = limb.rest_length[1] = 1.0f;
    limb.twist_profile = profile;
    return twist_share(limb, 1.0f + x);
}

TEST(TwistProfile, EveryRingSpanTurnsAlike) {
    // Five spans, 0.1 to 0.4 long: in proportion to the length the last would take 0.4 of the
    // twist; fitted, each takes a fifth.
    const std::vector<float> rings = {0.0f, 0.1f, 0.2f, 0.3f, 0.6f, 1.0f};
    const Tube t = make_tube(rings);
    const TwistProfile fitted = fit_twist_profile(t.limb, t.mesh, t.skeleton);
    const std::vector<float>& profile = fitted.shares;
    ASSERT_EQ(profile.size(), 65u);
    EXPECT_EQ(profile.front(), 0.0f);
    EXPECT_EQ(profile.back(), 1.0f);
    EXPECT_TRUE(std::is_sorted(profile.begin(), profile.end()));
    for (size_t r = 0; r + 1 < rings.size(); ++r)
        EXPECT_NEAR(share_at(profile, rings[r + 1]) - share_at(profile, rings[r]), 0.2f, 0.01f)
            << "span " << r;
    EXPECT_NEAR(fitted.largest_edge_share, 0.2, 0.01);
}

TEST(TwistProfile, ShortSpansTakeAtMostThreeTimesTheEvenRate) {
    // Four spans of 0.05 and one of 0.8: the short ones stop at three times the even rate (0.15
    // each, less the interval that the long one shares at 0.2), which leaves the long one about
    // 0.43 of the twist instead of 0.8.
    const std::vector<float> rings = {0.0f, 0.05f, 0.1f, 0.15f, 0.2f, 1.0f};
    const Tube t = make_tube(rings);
    const TwistProfile fitted = fit_twist_profile(t.limb, t.mesh, t.skeleton);
    const std::vector<float>& profile = fitted.shares;
    for (size_t r = 0; r + 2 < rings.size(); ++r)
        EXPECT_LE(share_at(profile, rings[r + 1]) - share_at(profile, rings[r]), 0.15f + 1e-5f);
    EXPECT_LT(share_at(profile, 1.0f) - share_at(profile, 0.2f), 0.45f);
}

// The ring past the limb's end that blends the lower bone with the hand turns with the end joint,
// by all of the twist: its span takes a third like the limb's own two, where without it the
// limb's last ring would turn by only 0.6 of the twist and that span by the remaining 0.4.
TEST(TwistProfile, TheBlendedRingPastTheEndTakesItsShare) {
    const Tube t = make_tube({0.0f, 0.3f, 0.6f}, {1.0f});
    const TwistProfile fitted = fit_twist_profile(t.limb, t.mesh, t.skeleton);
    const std::vector<float>& profile = fitted.shares;
    EXPECT_NEAR(share_at(profile, 0.3f), 1.0f / 3.0f, 0.02f);
    EXPECT_NEAR(share_at(profile, 0.6f), 2.0f / 3.0f, 0.02f);
    EXPECT_NEAR(fitted.largest_edge_share, 1.0 / 3.0, 0.02);
}

// A lower bone of two spans would turn each by half the twist; the twist then reaches back over
// the upper bone's last span (from its ring 0.4 before the middle joint), and each of the three
// spans takes a third.
TEST(TwistProfile, FewRingsShareTheTwistWithTheUpperBone) {
    const Tube t = make_tube({-0.8f, -0.4f, 0.0f, 0.5f, 1.0f});
    const TwistProfile fitted = fit_twist_profile(t.limb, t.mesh, t.skeleton);
    EXPECT_NEAR(fitted.reach, 0.4f, 1e-5f);
    EXPECT_NEAR(fitted.largest_edge_share, 1.0 / 3.0, 0.02);
    Limb limb = t.limb;
    limb.twist_profile = fitted.shares, limb.twist_reach = fitted.reach;
    EXPECT_EQ(twist_share(limb, 0.6f), 0.0f);  // the upper ring where the twist starts
    EXPECT_NEAR(twist_share(limb, 1.0f), 1.0f / 3.0f, 0.02f);
    EXPECT_NEAR(twist_share(limb, 1.5f), 2.0f / 3.0f, 0.02f);
    // Four spans on the lower bone need no reach.
    const Tube dense = make_tube({-0.4f, 0.0f, 0.25f, 0.5f, 0.75f, 1.0f});
    EXPECT_EQ(fit_twist_profile(dense.limb, dense.mesh, dense.skeleton).reach, 0.0f);
}

TEST(TwistProfile, NoEdgesGiveNoProfile) {
    Tube t = make_tube({0.0f, 0.5f, 1.0f});
    t.mesh.triangles.clear();  // a point cloud
    EXPECT_TRUE(fit_twist_profile(t.limb, t.mesh, t.skeleton).shares.empty());
}

}  // namespace
}  // namespace sweepskin::baker
