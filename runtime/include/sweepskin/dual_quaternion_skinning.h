// Dual quaternion skinning (Kavan, Collins, Žára, O'Sullivan: "Geometric Skinning with
// Approximate Dual Quaternion Blending", ACM TOG 27(4), 2008) over caller-owned vertex buffers:
// the baseline that, unlike linear blend skinning, does not collapse twisted or bent joints.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "sweepskin/export.h"
#include "sweepskin/skinning.h"
#include "sweepskin/span.h"

namespace sweepskin {

// One joint matrix M split as M = [R | t] * S: the unit dual quaternion real + eps * dual of the
// rigid motion (real = R, dual = 1/2 * (0, t) * real) and the scale/shear S that acts first, in
// bind space. Dual quaternions cannot hold scale, so the paper blends S linearly and the rigid
// part with dual quaternions ("two-phase skinning"); S is the identity for rigid joints.
struct DualQuaternion {
    glm::quat real{1.0f, 0.0f, 0.0f, 0.0f};
    glm::quat dual{0.0f, 0.0f, 0.0f, 0.0f};
    glm::mat3 scale_shear{1.0f};
};

// Converts joint matrices (affine, world(joint) * inverse bind) for DualQuaternionSkinningJob;
// call once per frame into a buffer the caller owns. R is the rotation of the polar
// decomposition M3 = R * S (S symmetric: a pure stretch, so no rotation hides in S); a mirroring
// matrix puts its reflection into S (det S < 0), and a singular one (a joint scaled to nothing)
// keeps R = identity and S = M3. Returns false, writing nothing, if out holds fewer entries than
// matrices. Never allocates or throws.
SWEEPSKIN_RUNTIME_API bool to_dual_quaternions(Span<const glm::mat4> matrices,
                                               Span<DualQuaternion> out);

// Per vertex: S_b = sum_k w_k S[j_k] and the dual quaternion blend b = sum_k +-w_k q[j_k],
// normalized, then out = b(S_b * in). Each q[j_k] whose rotation lies in the other hemisphere
// from the vertex's heaviest influence is negated first, because q and -q are the same motion
// and blending across the hemispheres takes the long way round. Normals: the cofactor of S_b (as
// SkinningJob, so non-uniform scale and mirroring keep them perpendicular and outward), then the
// rotation of b, renormalized; tangents S_b then the rotation of b (w flipped where S_b mirrors).
//
// The fields and the contract are SkinningJob's, with joint dual quaternions in place of joint
// matrices: validate once, then run per frame; run() never allocates or throws, and many jobs
// may run concurrently on one shared mesh. Split a mesh across threads by offsetting the vertex
// streams and weight spans by the first vertex of each range.
struct SWEEPSKIN_RUNTIME_API DualQuaternionSkinningJob {
    Span<const DualQuaternion> joint_dual_quaternions;  // to_dual_quaternions of the joint matrices
    // Influences per vertex (1..8), or 0: every vertex follows joint_dual_quaternions[0] rigidly.
    uint32_t influences = 4;
    Span<const uint16_t> joint_indices;  // vertex_count * influences, each < joints' size
    Span<const float> joint_weights;     // vertex_count * influences
    size_t vertex_count = 0;
    VertexInput in_positions;
    VertexInput in_normals;  // optional (data may be null, then out_normals must be too)
    VertexOutput out_positions;
    VertexOutput out_normals;  // optional; may alias in_normals only if strides match
    // Optional, with normals: four floats per vertex, xyz and w the bitangent's sign (glTF's
    // TANGENT), written unit and perpendicular to the normal; may alias like the normals.
    VertexInput in_tangents;
    VertexOutput out_tangents;

    // Checks sizes (the streams' too, where they give theirs), strides and that every joint
    // index is in range.
    bool validate() const;
    // Skins all vertices. Returns false (writing nothing) if validate() fails.
    bool run() const;
};

}  // namespace sweepskin
