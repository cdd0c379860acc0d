// The sweep's per-vertex formulas, written once: how a bound limb vertex moves with the posed
// section interpolated at its rest plane (the detail kept at its size, the lift off the hinge
// line, the stretch across the planes, the contact plane, the normal through the cofactor, the
// seam blend into the skinning), and their constants. This file is compiled both as C++ (the
// scalar reference of section_blend.cpp) and as GLSL (runtime/gpu embeds it and compiles it in
// front of shaders/sweep.comp, with SWEEPSKIN_GLSL defined), as OpenSubdiv's osd/patchBasis.h
// is, so that the two run one text. The SIMD kernels (section_kernels.h) take its constants and
// arrange its formulas for their lanes, rounding differently; section_kernels_test holds them to
// the formulas here.
//
// The shared part keeps to what both languages mean alike: functions of float, bool, vec2, vec3,
// vec4 and the structs below, passed and returned by value (GLSL has no references or
// templates); float literals with an f suffix (unsuffixed ones are double in C++); glm's dot,
// cross, length, max, mix and abs, which compute GLSL's built-ins' formulas; struct members set
// one by one (GLSL has no default member initializers); no GLSL keywords as names (`active`,
// `sample`, `shared`, ...). An include guard rather than #pragma once, which GLSL has not.
#ifndef SWEEPSKIN_INTERNAL_SWEEP_MATH_H
#define SWEEPSKIN_INTERNAL_SWEEP_MATH_H

#if defined(SWEEPSKIN_GLSL)
#define SWEEPSKIN_MATH_CONSTANT const
#define SWEEPSKIN_MATH_FUNCTION
#define SWEEPSKIN_MATH_BEGIN
#define SWEEPSKIN_MATH_END
#else
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#define SWEEPSKIN_MATH_CONSTANT constexpr
#define SWEEPSKIN_MATH_FUNCTION inline
#define SWEEPSKIN_MATH_BEGIN namespace sweepskin::sweep_math {
#define SWEEPSKIN_MATH_END }
#endif

SWEEPSKIN_MATH_BEGIN

#if !defined(SWEEPSKIN_GLSL)
using glm::abs;
using glm::cross;
using glm::dot;
using glm::length;
using glm::max;
using glm::mix;
using glm::vec2;
using glm::vec3;
using glm::vec4;
#endif

// A point behind the hinge line has no stretch to speak of: the stretch never falls below this.
SWEEPSKIN_MATH_CONSTANT float kMinStretch = 1e-4f;
// Flesh pressed a depth d past the contact plane ends up the gap + kSquash d behind it: what
// crossed the plane is mirrored back and squashed, so its layers keep their order (moved onto the
// plane itself they would overlap).
SWEEPSKIN_MATH_CONSTANT float kSquash = 0.3f;
// A fan's planes all meet on its hinge line, and where the surface reaches the line they all cross
// it there (the line is inside the flesh once an acute bend's fan no longer fits on the bones):
// the flesh nearer the line than kLiftStart (of the skeleton's distance) is lifted off it, in
// order, all of it inside the fan and eased in over kLiftRamp of the fan at each end and over
// kLiftBends of bend: a fan that appears as a limb leaves straight must start without it, or the
// flesh would jump, and up to 120 degrees the surfaces measured do not cross without it. The
// easing is the section table's (section_table.h), on the CPU only: the GPU reads the table.
SWEEPSKIN_MATH_CONSTANT float kLiftStart = 1.0f;
#if !defined(SWEEPSKIN_GLSL)
constexpr float kLiftRamp = 0.1f;
constexpr float kLiftBends[2] = {1.5707964f, 2.443461f};  // 90 and 140 degrees
#endif
// A lift row without a gradient (no hinge line in the plane) divides by this instead of zero.
SWEEPSKIN_MATH_CONSTANT float kLiftGradientFloor = 1e-30f;
// The binding's inverse of the lift: below what a full lift can reach (rho' <= 0) the nearest
// reachable, this much of kLiftStart; Newton's steps until one is below kUnliftTolerance of it.
SWEEPSKIN_MATH_CONSTANT float kUnliftReach = 1e-3f;
SWEEPSKIN_MATH_CONSTANT float kUnliftTolerance = 1e-7f;
SWEEPSKIN_MATH_CONSTANT int kUnliftSteps = 32;
// The seam blend's directions from the ellipse's center: a radius below kSeamRadiusFloor divides
// by it instead (the point is on the axis, any direction will do); where the two directions
// cancel (below kSeamTurnFloor) the point stays on the axis.
SWEEPSKIN_MATH_CONSTANT float kSeamRadiusFloor = 1e-20f;
SWEEPSKIN_MATH_CONSTANT float kSeamTurnFloor = 1e-6f;
// A blended normal shorter than this keeps the sweep's.
SWEEPSKIN_MATH_CONSTANT float kSeamNormalFloor = 1e-20f;
// A tangent that has (almost) nothing left across the normal keeps what it had before.
SWEEPSKIN_MATH_CONSTANT float kTangentFloor = 1e-20f;

// A posed section as GLSL reads it from the table (SectionTransform, whose layout this is): x (w:
// stretch0), y (w: stretch_x), normal (w: stretch_y), origin (w: extras), contact, lift, detail.
struct Section {
    vec4 x;
    vec4 y;
    vec4 normal;
    vec4 origin;
    vec4 contact;
    vec4 lift;
    vec4 detail;
};

// The section a vertex's weight puts between table entries a and b.
SWEEPSKIN_MATH_FUNCTION vec4 interpolated_row(vec4 a, vec4 b, float weight) {
    return a + weight * (b - a);
}
SWEEPSKIN_MATH_FUNCTION Section interpolated(Section a, Section b, float weight) {
    Section t;
    t.x = interpolated_row(a.x, b.x, weight);
    t.y = interpolated_row(a.y, b.y, weight);
    t.normal = interpolated_row(a.normal, b.normal, weight);
    t.origin = interpolated_row(a.origin, b.origin, weight);
    t.contact = interpolated_row(a.contact, b.contact, weight);
    t.lift = interpolated_row(a.lift, b.lift, weight);
    t.detail = interpolated_row(a.detail, b.detail, weight);
    return t;
}

// a / |a| where |a| > min_length, else `otherwise`.
SWEEPSKIN_MATH_FUNCTION vec3 unit_or(vec3 a, float min_length, vec3 otherwise) {
    const float len = length(a);
    return len > min_length ? a / len : otherwise;
}

// The normal n through the matrix of columns a0, a1, a2 by its cofactor (det times the inverse
// transpose), negated where the matrix mirrors so that it stays outward; not unit.
SWEEPSKIN_MATH_FUNCTION vec3 cofactor_normal(vec3 a0, vec3 a1, vec3 a2, vec3 n) {
    const vec3 c0 = cross(a1, a2);
    const vec3 c1 = cross(a2, a0);
    const vec3 c2 = cross(a0, a1);
    const vec3 r = c0 * n.x + c1 * n.y + c2 * n.z;
    return dot(a0, c0) < 0.0f ? -r : r;
}

// The lift of plane coordinates q (SectionTransform::lift): the distance rho from the hinge line
// below kLiftStart becomes kLiftStart^2 / (2 kLiftStart - rho), which keeps the value and slope
// at kLiftStart and stays positive, eased in by the lift's weight w; q moves along rho's
// gradient. rho' = rho + w (lifted - rho) rises with rho (its slope 1 + w (lifted' - 1) > 0).
// Where it does not lift (`lifting` false) only rho is set, the rest as if rho' = 0 and slope 1,
// which unlifted's Newton steps read where a step leaves the lift.
struct Lift {
    bool lifting;
    vec2 gradient;
    float g2;
    float rho;
    float lifted;  // rho'
    float slope;   // of rho' in rho
};

SWEEPSKIN_MATH_FUNCTION Lift lift_at(vec4 lift, vec2 q) {
    Lift l;
    l.rho = lift.x + lift.y * q.x + lift.z * q.y;
    l.lifting = lift.w > 0.0f && l.rho < kLiftStart;
    l.gradient = vec2(0.0f);
    l.g2 = 1.0f;
    l.lifted = 0.0f;
    l.slope = 1.0f;
    if (!l.lifting) return l;
    l.gradient = vec2(lift.y, lift.z);
    l.g2 = max(l.gradient.x * l.gradient.x + l.gradient.y * l.gradient.y, kLiftGradientFloor);
    l.lifted = l.rho + lift.w * (kLiftStart * kLiftStart / (2.0f * kLiftStart - l.rho) - l.rho);
    const float f = kLiftStart / (2.0f * kLiftStart - l.rho);
    l.slope = 1.0f + lift.w * (f * f - 1.0f);
    return l;
}

// A bound vertex's plane coordinates q and rest normal as the section moves them before placing
// it: the detail kept at its size under the shape controls first (SectionTransform::detail, the
// vertex's displacement offset BoundVertex::detail), then the lift.
struct Lifted {
    vec3 q;
    vec3 normal;
};

SWEEPSKIN_MATH_FUNCTION Lifted lifted(vec4 lift, vec4 detail, vec3 q, vec2 detail_offset,
                                      vec3 rest_normal) {
    Lifted moved;
    moved.q = vec3(q.x + detail.x * detail_offset.x, q.y + detail.y * detail_offset.y, q.z);
    moved.normal = rest_normal;
    const Lift l = lift_at(lift, vec2(moved.q));
    if (!l.lifting) return moved;
    const vec2 move = ((l.lifted - l.rho) / l.g2) * l.gradient;
    moved.q.x += move.x;
    moved.q.y += move.y;
    // The normal through the inverse transpose of I + (slope - 1) g g^T / |g|^2.
    const vec2 turn = ((1.0f / l.slope - 1.0f) *
                       (l.gradient.x * moved.normal.x + l.gradient.y * moved.normal.y) / l.g2) *
                      l.gradient;
    moved.normal.x += turn.x;
    moved.normal.y += turn.y;
    return moved;
}

// The binding's inverses of the lift: the coordinates that it takes to c, and the rest normal at
// coordinates q that it takes to n.
SWEEPSKIN_MATH_FUNCTION vec2 unlifted(vec4 lift, vec2 c) {
    const Lift l = lift_at(lift, c);
    if (!l.lifting) return c;
    // rho' is convex in rho and at least rho: Newton's steps from rho' itself descend onto
    // the root.
    const float target = lift.w < 1.0f ? l.rho : max(l.rho, kUnliftReach * kLiftStart);
    float rho = target;
    for (int i = 0; i < kUnliftSteps; ++i) {
        const vec2 q = c + ((rho - l.rho) / l.g2) * l.gradient;
        const Lift at = lift_at(lift, q);
        const float newton_step = (at.lifted - target) / at.slope;
        rho -= newton_step;
        if (!(abs(newton_step) > kUnliftTolerance * kLiftStart)) break;
    }
    return c + ((rho - l.rho) / l.g2) * l.gradient;
}

SWEEPSKIN_MATH_FUNCTION vec3 unlifted_normal(vec4 lift, vec2 q, vec3 n) {
    const Lift l = lift_at(lift, q);
    if (!l.lifting) return n;
    const vec2 turn =
        ((l.slope - 1.0f) * (l.gradient.x * n.x + l.gradient.y * n.y) / l.g2) * l.gradient;
    return vec3(n.x + turn.x, n.y + turn.y, n.z);
}

// And of a tangent m (in the frame of q) that the lift's Jacobian takes to the given one.
SWEEPSKIN_MATH_FUNCTION vec3 unlifted_tangent(vec4 lift, vec2 q, vec3 m) {
    const Lift l = lift_at(lift, q);
    if (!l.lifting) return m;
    const vec2 turn =
        ((1.0f / l.slope - 1.0f) * (l.gradient.x * m.x + l.gradient.y * m.y) / l.g2) * l.gradient;
    return vec3(m.x + turn.x, m.y + turn.y, m.z);
}

// The stretch across the planes at (lifted) coordinates q: the bone's on straight parts, in the
// bend fan the planes' turn times the distance from the hinge line.
SWEEPSKIN_MATH_FUNCTION float stretch_at(Section t, vec3 q) {
    return max(t.x.w + t.y.w * q.x + t.normal.w * q.y, kMinStretch);
}

// The contact plane a vertex keeps behind: the upper bone's side, or the lower bone's (the plane
// turned around), in units of the gap.
SWEEPSKIN_MATH_FUNCTION vec4 contact_side(vec4 contact, bool lower_bone) {
    return (lower_bone ? -1.0f : 1.0f) * contact;
}

// The posed point at (lifted) coordinates q, and whether the contact plane pressed it: flesh past
// the plane is mirrored back behind it and squashed (kSquash), then the gap further back.
struct Placed {
    vec3 p;
    bool pressed;
};

SWEEPSKIN_MATH_FUNCTION Placed placed(Section t, vec3 q, bool lower_bone) {
    const float stretch = stretch_at(t, q);
    const vec3 p =
        vec3(t.origin) + q.x * vec3(t.x) + q.y * vec3(t.y) + (q.z * stretch) * vec3(t.normal);
    const vec4 side = contact_side(t.contact, lower_bone);
    const vec3 n = vec3(side);
    const float depth = dot(n, p) + side.w;
    const float n2 = dot(n, n);
    Placed at;
    at.pressed = depth > 0.0f && n2 > 0.0f;
    at.p = at.pressed ? p - (((1.0f + kSquash) * depth + 1.0f) / n2) * n : p;
    return at;
}

// A bound vertex posed on section t: its point and unit normal, the normal through the cofactor
// of (x, y, stretch normal) and, where the contact plane pressed it, along the plane.
struct Swept {
    vec3 p;
    vec3 n;
};

SWEEPSKIN_MATH_FUNCTION Swept swept(Section t, vec3 q, vec2 detail_offset, vec3 rest_normal,
                                    bool lower_bone) {
    const Lifted l = lifted(t.lift, t.detail, q, detail_offset, rest_normal);
    const vec3 across = stretch_at(t, l.q) * vec3(t.normal);
    const Placed at = placed(t, l.q, lower_bone);
    Swept posed;
    posed.p = at.p;
    posed.n = unit_or(cofactor_normal(vec3(t.x), vec3(t.y), across, l.normal), 0.0f, l.normal);
    if (at.pressed) posed.n = unit_or(vec3(contact_side(t.contact, lower_bone)), 0.0f, posed.n);
    return posed;
}

// A bound vertex's tangent (xyz in the frame of BoundVertex::q, w the bitangent's sign) posed on
// section t, where `posed_normal` is its swept() normal: through the lift's Jacobian
// I + (slope - 1) g g^T / |g|^2 and then (x, y, stretch normal), the matrix whose cofactor takes
// the normal, so that it stays perpendicular to that normal; made perpendicular to posed_normal
// itself (which the contact plane may have turned) and unit. The frame never mirrors.
SWEEPSKIN_MATH_FUNCTION vec4 swept_tangent(Section t, vec3 q, vec2 detail_offset, vec4 rest_tangent,
                                           vec3 posed_normal) {
    vec3 m = vec3(rest_tangent);
    const vec3 moved =
        vec3(q.x + t.detail.x * detail_offset.x, q.y + t.detail.y * detail_offset.y, q.z);
    const Lift l = lift_at(t.lift, vec2(moved));
    if (l.lifting) {
        const vec2 turn =
            ((l.slope - 1.0f) * (l.gradient.x * m.x + l.gradient.y * m.y) / l.g2) * l.gradient;
        m.x += turn.x;
        m.y += turn.y;
    }
    const Lifted at = lifted(t.lift, t.detail, q, detail_offset, vec3(0.0f));
    const vec3 r = m.x * vec3(t.x) + m.y * vec3(t.y) + (m.z * stretch_at(t, at.q)) * vec3(t.normal);
    const vec3 along = r - dot(r, posed_normal) * posed_normal;
    return vec4(unit_or(along, kTangentFloor, unit_or(r, 0.0f, vec3(rest_tangent))),
                rest_tangent.w);
}

// A seam vertex's point between its skinned point and its swept point on section t, by its seam
// weight, about the ellipse's center (`center` in t's plane): along the axis and the radius
// linearly, around by the shorter turn, so that the surface keeps its girth across the band.
SWEEPSKIN_MATH_FUNCTION vec3 seam_point(Section t, vec2 center, float seam, vec3 skinned,
                                        vec3 swept_point) {
    const vec3 c = vec3(t.origin) + center.x * vec3(t.x) + center.y * vec3(t.y);
    const vec3 axis = unit_or(vec3(t.normal), 0.0f, vec3(0.0f));
    const vec3 from = skinned - c;
    const vec3 to = swept_point - c;
    const float a0 = dot(from, axis);
    const float a1 = dot(to, axis);
    const vec3 e0 = from - a0 * axis;
    const vec3 e1 = to - a1 * axis;
    const float r0 = length(e0);
    const float r1 = length(e1);
    const vec3 around =
        unit_or(mix(e0 / max(r0, kSeamRadiusFloor), e1 / max(r1, kSeamRadiusFloor), seam),
                kSeamTurnFloor, vec3(0.0f));
    return c + mix(a0, a1, seam) * axis + mix(r0, r1, seam) * around;
}

// Its normal: the skinned one blended into the sweep's by the seam weight.
SWEEPSKIN_MATH_FUNCTION vec3 seam_normal(vec3 skinned, vec3 swept_normal, float seam) {
    return unit_or(mix(skinned, swept_normal, seam), kSeamNormalFloor, swept_normal);
}

// And its tangent: the skinned one blended into the sweep's, perpendicular to the blended
// normal, with the sweep's handedness.
SWEEPSKIN_MATH_FUNCTION vec4 seam_tangent(vec3 skinned, vec4 swept, float seam, vec3 normal) {
    const vec3 blend = mix(skinned, vec3(swept), seam);
    return vec4(unit_or(blend - dot(blend, normal) * normal, kTangentFloor, vec3(swept)), swept.w);
}

SWEEPSKIN_MATH_END

#endif  // SWEEPSKIN_INTERNAL_SWEEP_MATH_H
