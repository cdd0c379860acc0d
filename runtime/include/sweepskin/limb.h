// An ellipsoidal-sweep limb (Hyun, Yoon, Kim, Jüttler, "Modeling and Deformation of Arms and Legs
// Based on Ellipsoidal Sweeping", §3-4): a three-joint chain (shoulder/hip, elbow/knee,
// wrist/ankle), the cross-sectional ellipse of the moving key ellipsoid as C2 splines over the
// rest arc length s, and a displacement lattice over (u, v).
//
// Cross-section planes are perpendicular to the bones on straight parts. Around the middle
// joint the skeleton is filleted by a circular arc about a hinge line parallel to the bend axis
// and `hinge_offset` away on the inner side, and the planes fan about that line, so two planes
// meet only outside the limb (docs/design.md §5). With bend angle theta the fan spans the rest arc
// lengths within hinge_offset * tan(theta / 2) of the joint; a straight limb has no fan.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sweepskin/export.h"
#include "sweepskin/lattice.h"
#include "sweepskin/span.h"
#include "sweepskin/spline.h"

namespace sweepskin {

enum class LimbKind : uint8_t { arm, leg };
enum class Side : uint8_t { left, right };

// The moving ellipse: center offset (x, y) from the skeleton in the plane's frame and semi-axes
// (a along the frame's x, b along its y), each a spline over the rest arc length s.
struct EllipseProfile {
    CubicSpline center_x, center_y, semi_x, semi_y;
};

// A key ellipsoid in the limb's rest frame at arc length s: the ellipse above plus the half
// length along the limb of the subvolume it was fitted to.
struct KeyEllipsoid {
    float s, center_x, center_y, semi_x, semi_y, half_length;
};

// A vertex bound to the limb: the plane of rest arc length s, the polar angle u (turns) on it,
// and what its layer's lattice misses of its displacement (zero in lattice-only assets).
struct LimbVertex {
    uint32_t vertex;          // index in the asset's vertex order (instance, primitive, vertex)
    uint32_t layer;           // index in Limb::layers
    float s, v, u, residual;  // v = layers[layer].v_of(s), cached
};

// The displacement map D(u, v) of one source surface (mesh primitive) over the limb. Surfaces
// are kept apart because layered clothing puts two of them on one ray, which a single-valued
// map cannot hold (docs/design.md §5).
struct SWEEPSKIN_RUNTIME_API DisplacementLayer {
    uint32_t instance = 0, primitive = 0;  // the source surface
    float s_begin = 0, s_end = 0;          // rest arc-length range of its vertices (v = 0..1)
    // v at evenly spaced s from s_begin to s_end: increasing from 0 to 1, denser where the
    // vertices are, so lattice rows follow the sampling interval (empty: v linear in s).
    std::vector<float> v_table;
    Lattice lattice;              // collapsed lattice: the sum of all levels
    std::vector<Lattice> levels;  // the multilevel hierarchy, coarse to fine (for editing)

    // Lattice parameter v of rest arc length s (clamped to [0, 1]), and its inverse.
    float v_of(float s) const;
    float s_of(float v) const;
};

struct Limb {
    std::string name;  // "arm_left", "leg_right", ...
    LimbKind kind = LimbKind::arm;
    Side side = Side::left;
    int32_t joints[3] = {-1, -1, -1};  // skeleton nodes: root, middle, end
    // The plane frame's x axis on the upper and the lower bone in bind (model) space, unit and
    // perpendicular to the bone; the lower one is the upper one carried across the rest bend.
    // A plane's y axis is normal x x, so (x, y, normal) is right-handed.
    glm::vec3 frame_x[2] = {glm::vec3(1, 0, 0), glm::vec3(1, 0, 0)};
    float rest_length[2] = {0, 0};  // |joint1 - joint0|, |joint2 - joint1| at bind
    float hinge_offset = 0;         // distance of the hinge line from the skeleton
    float s_begin = 0, s_end = 0;   // rest arc-length range of all the limb's vertices
    EllipseProfile profile;
    std::vector<KeyEllipsoid> keys;
    std::vector<DisplacementLayer> layers;
    std::vector<LimbVertex> vertices;
    // The twist's share at evenly spaced rest arc lengths from `twist_reach` before the middle
    // joint (0: from the middle joint) to the end joint, from 0 to 1, increasing (empty: in
    // proportion to the arc length). A lower bone of few rings shares its twist with the upper
    // bone's last span, which the runtime gives back to the lower bone as the elbow or knee bends
    // (PlaneBasis), so that the crease at the joint stays where it is.
    std::vector<float> twist_profile;
    float twist_reach = 0;
};

// A posed cross-section plane: origin on the skeleton, frame (x, y) in the plane, normal n.
// How planes move with s gives the stretch across them: on straight parts a unit of rest arc
// length becomes `along` posed units; in the bend fan the plane turns `turn_rate` radians per
// unit of rest arc length about the hinge line, so a point at distance rho from that line moves
// rho * turn_rate.
struct SectionFrame {
    glm::vec3 origin, x, y, normal;
    float along = 1.0f;
    float turn_rate = 0.0f;
};

// The limb's skeleton under a pose, computed once per frame from the joints' model matrices
// relative to their bind matrices.
struct LimbPose {
    glm::vec3 joint[3];
    glm::vec3 dir[2];      // unit bone directions
    glm::vec3 frame_x[2];  // plane x axes: the upper bone's, and it carried across the bend
    float length[2];       // posed bone lengths
    // The bones' scale relative to the bind pose (from the joints' model matrices, e.g. a scaled
    // armature), which the cross-sections take on.
    float scale[2];
    float bend_angle;       // between dir[0] and dir[1], radians
    glm::vec3 bend_axis;    // unit, dir[0] x dir[1] (or frame_x[0] when straight)
    glm::vec3 hinge;        // a point of the hinge line
    float fan_half_length;  // hinge_offset * tan(bend_angle / 2), in posed units
    // The fan did not fit on the bones and its hinge moved in, inside the limb: flesh behind the
    // hinge line would cross over to the other bone's side.
    bool hinge_inside;
    // Twist of the lower bone and of the end joint about the lower bone, relative to the frame
    // carried across the bend; spread along the lower bone so its end turns by all of it.
    float twist;
    // The end joint's part of it (relative to the lower bone), which the lower bone's own
    // transform, and so linear blend skinning by it, does not have.
    float end_twist;
};

// `models` are the joints' current model matrices; `bind_models` their bind model matrices.
SWEEPSKIN_RUNTIME_API LimbPose pose_limb(const Limb& limb, const glm::mat4 models[3],
                                         const glm::mat4 bind_models[3]);

// How much of the lower bone's twist the plane at rest arc length s turns by, with no bend.
SWEEPSKIN_RUNTIME_API float twist_share(const Limb& limb, float s);

// What a bend of `bend_angle` (radians) takes back of the share the upper bone has (twist_reach):
// none while straight, all of the middle joint's share from kTwistBend on, eased between, so that
// the crease at a bent joint stays; a plane then turns by (share - taken) / (1 - taken) of the
// twist, no less than none.
constexpr float kTwistBend = 0.7853982f;  // 45 degrees
SWEEPSKIN_RUNTIME_API float twist_share_taken_back(const Limb& limb, float bend_angle);

// The cross-section plane of rest arc length s under `pose`.
SWEEPSKIN_RUNTIME_API SectionFrame section_at(const Limb& limb, const LimbPose& pose, float s);

// Radius of the axis-aligned ellipse (a, b) in direction phi: ab / sqrt((b cos)^2 + (a sin)^2).
SWEEPSKIN_RUNTIME_API float ellipse_radius(float a, float b, float phi);

// A point of the detailed surface: section(s) origin + ellipse center + (r(phi) + d) along the
// ray at polar angle phi = 2 pi u.
SWEEPSKIN_RUNTIME_API glm::vec3 sweep_point(const Limb& limb, const SectionFrame& frame, float s,
                                            float u, float d);

// The rest arc length s whose plane holds `p` in `pose`, or NaN if none does (a point behind
// the hinge line).
SWEEPSKIN_RUNTIME_API float section_of(const Limb& limb, const LimbPose& pose, const glm::vec3& p);

}  // namespace sweepskin
