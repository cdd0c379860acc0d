// The posed sweep of one limb (Hyun et al., §4.4 and §4.6; docs/design.md §5 for the bend region).
#include "sweepskin/limb.h"

#include "section_frames.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

namespace sweepskin {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kStraight = 1e-4f;  // bend angles below this have no fan
constexpr float kMaxBend = 3.0f;    // radians; keeps tan(theta / 2) finite
constexpr float kFanReach = 0.7f;   // the most of the shorter bone the fan covers on each side

glm::vec3 perpendicular_unit(const glm::vec3& v, const glm::vec3& axis, const glm::vec3& fallback) {
    const glm::vec3 p = v - glm::dot(v, axis) * axis;
    const float len = glm::length(p);
    return len > 1e-6f ? p / len : fallback;
}

// Rotation part of a model matrix relative to its bind matrix, as a unit quaternion, robust to
// joints scaled to (nearly) nothing, as animations hide parts: a flattened axis is rebuilt from
// the others, and a joint of no size at all has no rotation, so that its limb collapses as
// skinning collapses it rather than turning to NaN.
glm::quat delta_rotation(const glm::mat4& model, const glm::mat4& bind) {
    const glm::mat3 d = glm::mat3(model) * glm::inverse(glm::mat3(bind));
    const float size = std::max({glm::length(d[0]), glm::length(d[1]), glm::length(d[2])});
    if (!(size > 1e-20f)) return glm::quat(1, 0, 0, 0);
    const auto usable = [&](const glm::vec3& v) { return glm::length(v) > 1e-4f * size; };
    const int first = usable(d[0]) ? 0 : usable(d[1]) ? 1 : 2;
    const glm::vec3 a = glm::normalize(d[first]);
    const glm::vec3 b = d[(first + 1) % 3] - glm::dot(d[(first + 1) % 3], a) * a;
    const glm::vec3 c = d[(first + 2) % 3] - glm::dot(d[(first + 2) % 3], a) * a;
    glm::mat3 r;
    r[first] = a;
    if (usable(b)) {
        r[(first + 1) % 3] = glm::normalize(b);
        r[(first + 2) % 3] = glm::cross(a, r[(first + 1) % 3]);
    } else if (usable(c)) {
        r[(first + 2) % 3] = glm::normalize(c);
        r[(first + 1) % 3] = glm::cross(r[(first + 2) % 3], a);
    } else {  // one axis left: the shortest turn onto it
        glm::vec3 axis(0.0f);
        axis[first] = 1.0f;
        return glm::quat(axis, a);
    }
    return glm::normalize(glm::quat_cast(r));
}

// Signed twist angle of q about the unit axis (swing-twist decomposition), in (-pi, pi].
float twist_about(const glm::quat& q, const glm::vec3& axis) {
    float angle = 2.0f * std::atan2(glm::dot(glm::vec3(q.x, q.y, q.z), axis), q.w);
    if (angle > kPi) angle -= 2 * kPi;
    if (angle <= -kPi) angle += 2 * kPi;
    return angle;
}

// Rest arc length of posed arc length sp along the unbent chain.
float rest_length(const Limb& limb, const LimbPose& pose, float sp) {
    return sp <= pose.length[0]
               ? sp * limb.rest_length[0] / pose.length[0]
               : limb.rest_length[0] + (sp - pose.length[0]) * limb.rest_length[1] / pose.length[1];
}

// The piecewise linear function through `table` at evenly spaced x in [0, 1] (x itself where the
// table is empty), at x clamped to [0, 1].
float evenly_spaced(const std::vector<float>& table, float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    if (table.size() < 2) return x;
    const float at = x * float(table.size() - 1);
    const size_t i = std::min(size_t(at), table.size() - 2);
    return table[i] + (at - float(i)) * (table[i + 1] - table[i]);
}

}  // namespace

float DisplacementLayer::v_of(float s) const {
    return evenly_spaced(v_table, (s - s_begin) / (s_end - s_begin));
}

float DisplacementLayer::s_of(float v) const {
    v = std::clamp(v, 0.0f, 1.0f);
    float x = v;
    if (v_table.size() >= 2) {
        const size_t i =
            std::min(size_t(std::upper_bound(v_table.begin(), v_table.end(), v) - v_table.begin()),
                     v_table.size() - 1);
        const size_t k = std::max<size_t>(i, 1) - 1;
        const float span = v_table[k + 1] - v_table[k];
        x = (float(k) + (span > 0.0f ? (v - v_table[k]) / span : 0.0f)) / float(v_table.size() - 1);
    }
    return s_begin + x * (s_end - s_begin);
}

float ellipse_radius(float a, float b, float phi) {
    const float bc = b * std::cos(phi), as = a * std::sin(phi);
    const float denom = std::sqrt(bc * bc + as * as);
    return denom > 0.0f ? a * b / denom : 0.0f;
}

LimbPose pose_limb(const Limb& limb, const glm::mat4 models[3], const glm::mat4 bind_models[3]) {
    LimbPose p;
    for (int i = 0; i < 3; ++i) p.joint[i] = glm::vec3(models[i][3]);
    for (int k = 0; k < 2; ++k) {
        const glm::vec3 bone = p.joint[k + 1] - p.joint[k];
        p.length[k] = glm::length(bone);
        p.dir[k] = p.length[k] > 0.0f ? bone / p.length[k] : glm::vec3(0, 1, 0);
    }
    for (int k = 0; k < 2; ++k)  // det(M B^-1) = det M / det B
        p.scale[k] = std::cbrt(std::abs(glm::determinant(glm::mat3(models[k])) /
                                        glm::determinant(glm::mat3(bind_models[k]))));
    const glm::quat upper = delta_rotation(models[0], bind_models[0]);
    const glm::quat lower = delta_rotation(models[1], bind_models[1]);
    const glm::quat end = delta_rotation(models[2], bind_models[2]);
    p.frame_x[0] =
        perpendicular_unit(upper * limb.frame_x[0], p.dir[0],
                           perpendicular_unit(glm::vec3(1, 0, 0), p.dir[0], glm::vec3(0, 0, 1)));

    const float c = std::clamp(glm::dot(p.dir[0], p.dir[1]), -1.0f, 1.0f);
    const float angle = std::acos(c);
    p.bend_angle = std::min(angle, kMaxBend);
    const glm::vec3 axis = glm::cross(p.dir[0], p.dir[1]);
    const float axis_len = glm::length(axis);
    // Swing: the shortest rotation taking the upper bone's direction to the lower one's.
    glm::quat swing(1, 0, 0, 0);
    if (p.bend_angle > kStraight && axis_len > 1e-7f) {
        p.bend_axis = axis / axis_len;
        swing = glm::angleAxis(angle, p.bend_axis);
        const float scale =
            0.5f * (p.length[0] / limb.rest_length[0] + p.length[1] / limb.rest_length[1]);
        // The fan must fit on the bones: at acute bends the hinge moves in toward the joint
        // (a tighter arc) rather than the planes leaving the hinge line. It keeps to kFanReach
        // of the shorter bone, out of the seam band at the torso cut, which blends straight
        // sections into the skinning (turned ones made creases there).
        const float tangent = std::tan(0.5f * p.bend_angle);
        const float offset = std::min(limb.hinge_offset * scale,
                                      kFanReach * std::min(p.length[0], p.length[1]) / tangent);
        const glm::vec3 inner = glm::normalize(p.dir[1] - p.dir[0]);
        p.hinge = p.joint[1] + inner * (offset / std::cos(0.5f * p.bend_angle));
        p.fan_half_length = offset * tangent;
        p.hinge_inside = offset < limb.hinge_offset * scale;
    } else {
        p.bend_angle = 0.0f;
        p.bend_axis = p.frame_x[0];
        p.hinge = p.joint[1];
        p.fan_half_length = 0.0f;
        p.hinge_inside = false;
    }
    p.frame_x[1] = perpendicular_unit(swing * p.frame_x[0], p.dir[1], p.frame_x[0]);
    // Twist of the lower bone: its own x axis against the swing-carried one, about the bone.
    const glm::vec3 own_x = perpendicular_unit(lower * limb.frame_x[1], p.dir[1], p.frame_x[1]);
    const float elbow_twist = std::atan2(glm::dot(p.dir[1], glm::cross(p.frame_x[1], own_x)),
                                         glm::dot(p.frame_x[1], own_x));
    p.end_twist = twist_about(end * glm::inverse(lower), p.dir[1]);
    p.twist = elbow_twist + p.end_twist;
    return p;
}

namespace detail {

PlaneBasis plane_basis(const Limb& limb, const LimbPose& pose) {
    const auto turning = [](const glm::vec3& v, const glm::vec3& axis) {
        const glm::vec3 along = glm::dot(v, axis) * axis;
        return Turning{along, v - along, glm::cross(axis, v)};
    };
    const float t = pose.fan_half_length;
    PlaneBasis b;
    b.rest_upper = limb.rest_length[0];
    b.upper_along = pose.length[0] / limb.rest_length[0];
    b.lower_along = pose.length[1] / limb.rest_length[1];
    b.middle = pose.length[0];
    b.fan_start = pose.length[0] - t, b.fan_end = pose.length[0] + t;
    b.fan_rate = t > 0.0f ? 0.5f / t : 0.0f;
    b.share_from = twist_share_taken_back(limb, pose.bend_angle);
    b.share_rate = 1.0f / std::max(1.0f - b.share_from, 1e-6f);
    b.bend = pose.bend_angle, b.twist = pose.twist;
    for (int i = 0; i < 2; ++i) b.joint[i] = pose.joint[i], b.dir[i] = pose.dir[i];
    b.upper_x = pose.frame_x[0];
    b.upper_y = glm::cross(pose.dir[0], pose.frame_x[0]);
    b.hinge = pose.hinge;
    b.fan_offset = turning(pose.joint[1] - t * pose.dir[0] - pose.hinge, pose.bend_axis);
    b.fan_normal = turning(pose.dir[0], pose.bend_axis);
    b.fan_x = turning(b.upper_x, pose.bend_axis);
    b.fan_y = turning(b.upper_y, pose.bend_axis);
    b.lower_x = pose.frame_x[1];
    b.lower_y = glm::cross(pose.dir[1], pose.frame_x[1]);
    return b;
}

}  // namespace detail

float twist_share(const Limb& limb, float s) {
    return evenly_spaced(limb.twist_profile, (s - limb.rest_length[0] + limb.twist_reach) /
                                                 (limb.rest_length[1] + limb.twist_reach));
}

float twist_share_taken_back(const Limb& limb, float bend_angle) {
    if (!(limb.twist_reach > 0.0f)) return 0.0f;
    const float x = std::clamp(bend_angle / kTwistBend, 0.0f, 1.0f);
    return twist_share(limb, limb.rest_length[0]) * x * x * (3.0f - 2.0f * x);
}

SectionFrame section_at(const Limb& limb, const LimbPose& pose, float s) {
    const detail::Frames<detail::Scalar> f = detail::section_frames<detail::Scalar>(
        detail::SectionBasis<detail::Scalar>(detail::plane_basis(limb, pose)), s,
        twist_share(limb, s));
    SectionFrame frame;
    frame.origin = {f.origin.x, f.origin.y, f.origin.z};
    frame.x = {f.x.x, f.x.y, f.x.z};
    frame.y = {f.y.x, f.y.y, f.y.z};
    frame.normal = {f.normal.x, f.normal.y, f.normal.z};
    frame.along = f.along, frame.turn_rate = f.turn_rate;
    return frame;
}

glm::vec3 sweep_point(const Limb& limb, const SectionFrame& frame, float s, float u, float d) {
    const EllipseProfile& e = limb.profile;
    const float phi = 2.0f * kPi * u;
    const float r = ellipse_radius(e.semi_x(s), e.semi_y(s), phi);
    return frame.origin + e.center_x(s) * frame.x + e.center_y(s) * frame.y +
           (r + d) * (std::cos(phi) * frame.x + std::sin(phi) * frame.y);
}

float section_of(const Limb& limb, const LimbPose& pose, const glm::vec3& p) {
    const float a = pose.length[0], t = pose.fan_half_length;
    float sp;
    if (t <= 0.0f) {
        sp = glm::dot(p - pose.joint[1], pose.dir[0]) <= 0.0f
                 ? glm::dot(p - pose.joint[0], pose.dir[0])
                 : a + glm::dot(p - pose.joint[1], pose.dir[1]);
        return rest_length(limb, pose, sp);
    }
    const glm::vec3 from_hinge = p - pose.hinge;
    const glm::vec3 start = pose.joint[1] - t * pose.dir[0] - pose.hinge;
    const float alpha = std::atan2(glm::dot(pose.bend_axis, glm::cross(start, from_hinge)),
                                   glm::dot(start, from_hinge));
    const float tolerance = 1e-4f * (a + pose.length[1]);
    if (alpha <= 0.0f) {
        sp = glm::dot(p - pose.joint[0], pose.dir[0]);
        if (sp > a - t + tolerance) return std::nanf("");
    } else if (alpha >= pose.bend_angle) {
        sp = a + glm::dot(p - pose.joint[1], pose.dir[1]);
        if (sp < a + t - tolerance) return std::nanf("");
    } else {
        sp = a - t + 2.0f * t * alpha / pose.bend_angle;
    }
    return rest_length(limb, pose, sp);
}

}  // namespace sweepskin
