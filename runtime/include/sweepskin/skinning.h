// Linear blend skinning of positions and normals over caller-owned vertex buffers.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/mat4x4.hpp>

#include "sweepskin/export.h"
#include "sweepskin/span.h"

namespace sweepskin {

// Three floats per vertex at `data + i * stride` (stride in bytes, at least 12). `size`, where
// given, is how many bytes from `data` the stream spans, and the jobs' validate() then checks
// that their vertices lie inside it; 0 leaves that to the caller.
struct VertexInput {
    const float* data = nullptr;
    size_t stride = 3 * sizeof(float);
    size_t size = 0;
};
struct VertexOutput {
    float* data = nullptr;
    size_t stride = 3 * sizeof(float);
    size_t size = 0;
};

// Vertices [begin, end) of a primitive.
struct VertexRange {
    uint32_t begin, end;
};

// out = sum_k w_k * M[j_k] * in for positions; normals use the blended matrix's cofactor (the
// inverse transpose up to scale) and are renormalized, so non-uniform scale and mirroring keep
// them perpendicular and outward; tangents go through the blended matrix itself, which keeps
// them perpendicular to those normals, and mirroring flips their w. Validate once, then run per
// frame: run() never allocates or throws (it uses about 12 KB of stack), and many jobs may run
// concurrently on one shared mesh. Split a mesh across threads by offsetting the vertex streams and
// weight spans by the first vertex of each range; the results are bit-identical to one job over the
// whole mesh.
struct SWEEPSKIN_RUNTIME_API SkinningJob {
    Span<const glm::mat4> joint_matrices;  // world(joint) * inverse bind, per skin joint
    // Influences per vertex (1..8), or 0: every vertex follows joint_matrices[0] rigidly.
    uint32_t influences = 4;
    Span<const uint16_t> joint_indices;  // vertex_count * influences, each < joint_matrices.size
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
