// The std430 buffer layouts shared with shaders/skin.comp and shaders/sweep.comp, struct for
// struct: only 4-byte scalars and 16-byte vectors, so C++ and GLSL agree on every offset (the
// dual quaternions, read as a float array, excepted).
#pragma once

#include <cstddef>
#include <cstdint>

#include "sweepskin/dual_quaternion_skinning.h"

namespace sweepskin::gpu::layout {

// skin.comp, binding 0: the rest mesh, one entry per vertex of the whole character.
struct RestVertex {
    float position[3];
    uint32_t primitive;  // index in the PrimitiveInfo buffer
    float normal[3];
    float unused;
};

// skin.comp, binding 1: one entry per (instance, primitive).
struct PrimitiveInfo {
    uint32_t first_vertex, vertex_count;
    uint32_t influences;       // 0: rigid, follows the matrix at `matrix`
    uint32_t first_influence;  // of the primitive's vertex 0 in the Influence buffer
    uint32_t matrix;           // in the matrix buffer: the skin's first joint, or the node's model
    uint32_t first_delta;      // morph target t of vertex i at first_delta + t * vertex_count + i
    uint32_t targets;
    uint32_t first_weight;  // the instance's morph weights in ScenePose::weights
    // With tangents: target t's tangent delta of vertex i at first_tangent_delta + t *
    // vertex_count + i in binding 9, or kNoTangentDeltas where none of its targets has any.
    uint32_t first_tangent_delta;
};
constexpr uint32_t kNoTangentDeltas = ~0u;

// skin.comp, binding 2.
struct Influence {
    uint32_t joint;
    float weight;
};

// skin.comp, binding 3: a morph target's position and normal deltas of one vertex.
struct Delta {
    float position[3], normal[3];
};

// skin.comp with TANGENTS, binding 8: the rest tangent of every vertex (zero in the primitives
// without tangents, which every formula keeps zero), and binding 9: a morph target's tangent delta
// of one vertex.
struct TangentDelta {
    float tangent[3];
};

// The record each vertex gets in the output (skin.comp binding 6, sweep.comp binding 2), and the
// same with TANGENTS: the kernels write its floats from out_first + i * out_stride of the bound
// range (ComputeDeformer::bind_output), so a caller's longer record keeps its other bytes.
struct OutVertex {
    float position[3], normal[3];
};
struct TangentOutVertex {
    float position[3], normal[3], tangent[4];
};

// sweep.comp, binding 0: SweepRig::BoundVertex made on the GPU from its representation
// (SweepRig::DetailPoint: q = base + d ray, d its lattice value in binding 3 at `displacement`
// plus `residual` times its limb's residual weight in binding 4), with its vertex's index in the
// output and, for a SeamVertex, its seam weight and ellipse center (seam 1 for the others).
// Binding 1 holds the frame's SectionTransform table as it is on the CPU (112 bytes an entry,
// std430 vec4 rows); with TANGENTS binding 5 each entry's rest tangent in the frame of `base`
// (SweepRig::Binding::swept_tangents or seam_tangents, zero where its primitive has none).
struct SweepVertex {
    float base[3], weight;
    float normal[3];
    uint32_t section;
    float ray[3];
    uint32_t index;
    float seam, center_x, center_y;
    float residual;
    uint32_t displacement;
};

// skin.comp with DUAL_QUATERNIONS, binding 7: ScenePose::skin_dual_quaternions uploaded as they
// are, so the kernel reads 17 floats a joint (real xyzw, dual xyzw, scale_shear column-major).
static_assert(sizeof(DualQuaternion) == 17 * sizeof(float) &&
                  offsetof(DualQuaternion, dual) == 4 * sizeof(float) &&
                  offsetof(DualQuaternion, scale_shear) == 8 * sizeof(float),
              "skin.comp reads DualQuaternion as 17 packed floats");
#ifdef GLM_FORCE_QUAT_DATA_WXYZ
#error "skin.comp reads glm::quat as x, y, z, w"
#endif

static_assert(sizeof(RestVertex) == 32 && sizeof(PrimitiveInfo) == 36 && sizeof(Influence) == 8 &&
              sizeof(Delta) == 24 && sizeof(TangentDelta) == 12 && sizeof(OutVertex) == 24 &&
              sizeof(TangentOutVertex) == 40 && sizeof(SweepVertex) == 68);

}  // namespace sweepskin::gpu::layout
