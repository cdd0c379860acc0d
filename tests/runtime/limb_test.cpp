// The posed sweep geometry of limb.h on a hand-built limb: planes, the bend fan, twist; and
// section_frames.h, which computes them for the section table four at a time.
#include "sweepskin/limb.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "section_frames.h"

#include <glm/gtc/matrix_transform.hpp>

namespace sweepskin {
namespace {

constexpr float kPi = 3.14159265f;

// A limb along +x: joints at x = 0, 1, 2; planes' x axis is +z; a round radius-0.2 profile.
Limb make_limb() {
    Limb l;
    l.joints[0] = 0, l.joints[1] = 1, l.joints[2] = 2;
    l.frame_x[0] = l.frame_x[1] = glm::vec3(0, 0, 1);
    l.rest_length[0] = l.rest_length[1] = 1.0f;
    l.hinge_offset = 0.25f;
    l.s_begin = 0.1f, l.s_end = 1.9f;
    const CubicSpline zero = make_natural_spline({0, 2}, {0, 0}),
                      radius = make_natural_spline({0, 2}, {0.2f, 0.2f});
    l.profile = {zero, zero, radius, radius};
    return l;
}

struct Chain {
    glm::mat4 bind[3], models[3];
};

// Bends the middle joint by `degrees` about +z (toward +y) and twists the end joint about the
// lower bone by `twist_degrees`.
Chain bend(float degrees, float twist_degrees = 0.0f) {
    Chain c;
    for (int i = 0; i < 3; ++i) c.bind[i] = glm::translate(glm::mat4(1), glm::vec3(float(i), 0, 0));
    c.models[0] = c.bind[0];
    const glm::mat4 elbow = glm::rotate(glm::translate(glm::mat4(1), glm::vec3(1, 0, 0)),
                                        glm::radians(degrees), glm::vec3(0, 0, 1));
    c.models[1] = elbow;
    c.models[2] = elbow * glm::rotate(glm::translate(glm::mat4(1), glm::vec3(1, 0, 0)),
                                      glm::radians(twist_degrees), glm::vec3(1, 0, 0));
    return c;
}

TEST(Limb, StraightLimbHasPerpendicularPlanes) {
    const Limb limb = make_limb();
    const Chain c = bend(0);
    const LimbPose pose = pose_limb(limb, c.models, c.bind);
    EXPECT_EQ(pose.fan_half_length, 0.0f);
    const SectionFrame f = section_at(limb, pose, 1.5f);
    EXPECT_NEAR(glm::distance(f.origin, glm::vec3(1.5f, 0, 0)), 0, 1e-6f);
    EXPECT_NEAR(glm::distance(f.normal, glm::vec3(1, 0, 0)), 0, 1e-6f);
    EXPECT_NEAR(glm::distance(f.x, glm::vec3(0, 0, 1)), 0, 1e-6f);
    EXPECT_NEAR(section_of(limb, pose, glm::vec3(0.7f, 0.1f, -0.1f)), 0.7f, 1e-6f);
}

TEST(Limb, BendFanPivotsAboutAnInnerHingeAndInverts) {
    const Limb limb = make_limb();
    for (float degrees : {30.0f, 90.0f, 150.0f}) {
        const Chain c = bend(degrees);
        const LimbPose pose = pose_limb(limb, c.models, c.bind);
        EXPECT_NEAR(pose.bend_angle, glm::radians(degrees), 1e-4f);
        // The fan fits on 0.7 of the shorter bone (length 1 here): the hinge line moves in
        // from hinge_offset where it would not.
        const float tangent = std::tan(0.5f * pose.bend_angle);
        const float offset = std::min(0.25f, 0.7f / tangent);
        EXPECT_NEAR(pose.fan_half_length, offset * tangent, 1e-4f);
        // Every fan plane passes through the hinge line, at that offset from the skeleton arc.
        for (float s = 1.0f - pose.fan_half_length + 1e-3f; s < 1.0f + pose.fan_half_length;
             s += 0.01f) {
            const SectionFrame f = section_at(limb, pose, s);
            EXPECT_NEAR(glm::dot(pose.hinge - f.origin, f.normal), 0.0f, 1e-4f);
            EXPECT_NEAR(glm::distance(pose.hinge, f.origin), offset, 1e-4f);
            // A surface point of this plane maps back to the same arc length.
            const glm::vec3 p = sweep_point(limb, f, s, 0.3f, 0.0f);
            EXPECT_NEAR(section_of(limb, pose, p), s, 1e-3f) << degrees << " deg, s=" << s;
        }
        // Continuous where the fan meets the straight parts, and the lower part follows the bone.
        const float t = pose.fan_half_length;
        EXPECT_NEAR(glm::distance(section_at(limb, pose, 1.0f - t - 1e-5f).origin,
                                  section_at(limb, pose, 1.0f - t + 1e-5f).origin),
                    0, 1e-3f);
        const SectionFrame end = section_at(limb, pose, 1.99f);
        EXPECT_NEAR(glm::distance(end.origin, glm::vec3(c.models[1] * glm::vec4(0.99f, 0, 0, 1))),
                    0, 1e-4f);
        EXPECT_NEAR(glm::distance(end.normal, pose.dir[1]), 0, 1e-5f);
    }
}

TEST(Limb, WristTwistSpreadsAlongTheLowerBone) {
    const Limb limb = make_limb();
    const Chain c = bend(0, 180.0f - 1e-3f);
    const LimbPose pose = pose_limb(limb, c.models, c.bind);
    EXPECT_NEAR(std::abs(pose.twist), kPi, 1e-3f);
    // Without a profile in proportion to the arc length: none at the elbow, a quarter of the
    // lower bone along an eighth turn, half way a quarter, all of it at the end.
    EXPECT_NEAR(glm::distance(section_at(limb, pose, 1.0f).x, glm::vec3(0, 0, 1)), 0, 1e-6f);
    EXPECT_NEAR(glm::dot(section_at(limb, pose, 1.25f).x, glm::vec3(0, 0, 1)),
                std::cos(0.25f * kPi), 1e-3f);
    EXPECT_NEAR(std::abs(glm::dot(section_at(limb, pose, 1.5f).x, glm::vec3(0, 0, 1))), 0.0f,
                1e-3f);
    EXPECT_NEAR(glm::distance(section_at(limb, pose, 2.0f).x, glm::vec3(0, 0, -1)), 0, 1e-3f);
}

// A baked profile (the baker's twist_profile.cpp) moves the twist along the lower bone: each
// plane turns by the share the profile gives its arc length, linearly between the knots.
TEST(Limb, WristTwistFollowsTheTwistProfile) {
    Limb limb = make_limb();
    EXPECT_FLOAT_EQ(twist_share(limb, 0.5f), 0.0f);  // no profile: the arc length's share
    EXPECT_FLOAT_EQ(twist_share(limb, 1.25f), 0.25f);
    EXPECT_FLOAT_EQ(twist_share(limb, 2.5f), 1.0f);
    limb.twist_profile = {0.0f, 0.5f, 0.75f, 1.0f};
    EXPECT_FLOAT_EQ(twist_share(limb, 1.0f + 1.0f / 6.0f), 0.25f);
    EXPECT_FLOAT_EQ(twist_share(limb, 1.5f), 0.625f);
    const Chain c = bend(0, 180.0f - 1e-3f);
    const LimbPose pose = pose_limb(limb, c.models, c.bind);
    // A third of the way along the lower bone half the twist: a quarter turn (x along y).
    EXPECT_NEAR(
        std::abs(glm::dot(section_at(limb, pose, 1.0f + 1.0f / 3.0f).x, glm::vec3(0, 1, 0))), 1.0f,
        1e-3f);
    // Two thirds: three quarters of it, 135 degrees from +z.
    EXPECT_NEAR(glm::dot(section_at(limb, pose, 1.0f + 2.0f / 3.0f).x, glm::vec3(0, 0, 1)),
                std::cos(0.75f * kPi), 1e-3f);
}

// A twist that reaches back over the upper bone (Limb::twist_reach) turns the planes there while
// the limb is straight; a bend takes the middle joint's share back (all of it from 45 degrees),
// so that the plane at a bent joint, and the crease there, keeps its untwisted frame.
TEST(Limb, BendTakesTheUpperBonesTwistBack) {
    Limb limb = make_limb();
    limb.twist_reach = 0.5f;  // the share rises from s = 0.5 to 2: a third at the middle joint
    EXPECT_FLOAT_EQ(twist_share(limb, 1.0f), 1.0f / 3.0f);
    EXPECT_FLOAT_EQ(twist_share_taken_back(limb, 0.0f), 0.0f);
    EXPECT_FLOAT_EQ(twist_share_taken_back(limb, 0.5f * kTwistBend), 1.0f / 6.0f);
    EXPECT_FLOAT_EQ(twist_share_taken_back(limb, 2.0f * kTwistBend), 1.0f / 3.0f);
    const auto x_at = [&](const Chain& c, float s) {
        return section_at(limb, pose_limb(limb, c.models, c.bind), s).x;
    };
    // Straight and twisted 90 degrees: the upper bone's plane half way into the reach turns by
    // a sixth of it.
    EXPECT_NEAR(glm::dot(x_at(bend(0.0f, 90.0f), 0.75f), x_at(bend(0.0f), 0.75f)),
                std::cos(kPi / 12.0f), 1e-4f);
    // Bent 90 degrees: the plane at the middle joint and the upper bone's stay as without the
    // twist, and the lower bone takes all of it by the end joint.
    for (float s : {0.75f, 1.0f})
        EXPECT_NEAR(glm::distance(x_at(bend(90.0f, 90.0f), s), x_at(bend(90.0f), s)), 0.0f, 1e-5f)
            << s;
    EXPECT_NEAR(glm::dot(x_at(bend(90.0f, 90.0f), 2.0f), x_at(bend(90.0f), 2.0f)), 0.0f, 1e-4f);
}

TEST(Limb, SineAndCosineAreWithin1e7) {
    float worst = 0.0f;
    for (float x = -20.0f; x <= 20.0f; x += 1e-3f) {
        float sine, cosine;
        detail::sin_cos<detail::Scalar>(x, &sine, &cosine);
        worst = std::max({worst, std::abs(sine - float(std::sin(double(x)))),
                          std::abs(cosine - float(std::cos(double(x))))});
    }
    EXPECT_LT(worst, 1e-7f);
}

#if defined(__SSE2__)
// The table's four lanes give each plane the bits section_at gives it (the same arithmetic per
// lane), across the fan's ends and the joint, bent acutely and twisted.
TEST(Limb, FourLanesGiveSectionAtsBits) {
    Limb limb = make_limb();
    limb.twist_profile = {0.0f, 0.1f, 0.7f, 1.0f};
    const Chain c = bend(150.0f, 170.0f);
    const LimbPose pose = pose_limb(limb, c.models, c.bind);
    const detail::SectionBasis<detail::Sse> basis(detail::plane_basis(limb, pose));
    const float t = pose.fan_half_length;
    std::vector<float> arcs = {0.1f, 1.0f - t, 1.0f, 1.0f + t, 1.9f, 2.0f, 1.0f - t - 1e-6f};
    for (float s = 0.1f; s < 1.9f; s += 0.0137f) arcs.push_back(s);
    while (arcs.size() % 4) arcs.push_back(1.5f);
    const auto same = [](float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    for (size_t i = 0; i < arcs.size(); i += 4) {
        float shares[4];
        for (int k = 0; k < 4; ++k) shares[k] = twist_share(limb, arcs[i + k]);
        const detail::Frames<detail::Sse> f = detail::section_frames<detail::Sse>(
            basis, _mm_loadu_ps(&arcs[i]), _mm_loadu_ps(shares));
        const auto lanes = [](__m128 v) {
            std::array<float, 4> a;
            _mm_storeu_ps(a.data(), v);
            return a;
        };
        const auto lanes3 = [&](const detail::Vec3<detail::Sse>& v, int k) {
            return glm::vec3(lanes(v.x)[k], lanes(v.y)[k], lanes(v.z)[k]);
        };
        for (int k = 0; k < 4; ++k) {
            const SectionFrame one = section_at(limb, pose, arcs[i + k]);
            const glm::vec3 four[4] = {lanes3(f.origin, k), lanes3(f.x, k), lanes3(f.y, k),
                                       lanes3(f.normal, k)};
            const glm::vec3 single[4] = {one.origin, one.x, one.y, one.normal};
            for (int v = 0; v < 4; ++v)
                for (int e = 0; e < 3; ++e)
                    EXPECT_TRUE(same(four[v][e], single[v][e])) << "s=" << arcs[i + k];
            EXPECT_TRUE(same(lanes(f.along)[k], one.along));
            EXPECT_TRUE(same(lanes(f.turn_rate)[k], one.turn_rate));
        }
    }
}
#endif

TEST(Limb, EllipseRadius) {
    EXPECT_NEAR(ellipse_radius(2, 1, 0), 2, 1e-6f);
    EXPECT_NEAR(ellipse_radius(2, 1, kPi / 2), 1, 1e-6f);
    const float phi = 0.7f, r = ellipse_radius(2, 1, phi);
    const float x = r * std::cos(phi), y = r * std::sin(phi);
    EXPECT_NEAR(x * x / 4 + y * y, 1.0f, 1e-5f);
}

}  // namespace
}  // namespace sweepskin
