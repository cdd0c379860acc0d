#version 430 core
// The sweep of the limb vertices (Hyun et al. §4.6), one invocation per bound vertex, after
// skin.comp has written every vertex. The per-vertex formulas and the Section struct are
// runtime/internal/sweepskin/internal/sweep_math.h's, embedded with this file and compiled in
// front of it (deformer.cpp): the CPU's scalar reference runs the same code. The posed sections
// themselves come from the CPU (update_sweep), so the sweep's geometry lives in one place. With
// TANGENTS defined the output record holds tangents too: each vertex's rest tangent in its
// section frame, posed as blend_swept_tangents and blend_seam_tangents (section_blend.cpp) pose
// it. Buffer layouts are the structs of runtime/gpu/src/layout.h.

layout(local_size_x = 64) in;

struct SweepVertex {
    float base_x, base_y, base_z, weight;  // SweepRig::DetailPoint and BoundVertex
    float nx, ny, nz;
    uint section;  // top bit: the vertex is on the lower bone
    float ray_x, ray_y, ray_z;
    uint index;  // its vertex in out_vertices
    float seam;  // 1: the sweep alone; below 1: blended into the skinning about the center
    float center_x, center_y;
    float residual;
    uint displacement;  // its lattice value in displacements
};

layout(std430, binding = 0) readonly buffer SweepVertexBuffer {
    SweepVertex vertices[];
};
layout(std430, binding = 1) readonly buffer SectionBuffer {  // per frame
    Section sections[];
};
// skin.comp's output, read at the seams and written (its out_first, out_stride).
layout(std430, binding = 2) buffer OutBuffer {
    float out_floats[];
};
layout(std430, binding = 3) readonly buffer DisplacementBuffer {  // OpenSubdiv's lattice values
    float displacements[];
};
layout(std430, binding = 4) readonly buffer ResidualWeightBuffer {  // per limb
    float residual_weights[];
};
layout(location = 1) uniform uint sections_per_limb;
layout(location = 2) uniform uint limb_count;  // a table's limbs (there may be several tables)

layout(location = 0) uniform uint vertex_count;
layout(location = 3) uniform uint out_first;
layout(location = 4) uniform uint out_stride;

vec3 out_vec3(const uint b) {
    return vec3(out_floats[b], out_floats[b + 1u], out_floats[b + 2u]);
}

void store(const uint i, const vec3 p, const vec3 n, const vec4 t) {
    const uint b = out_first + i * out_stride;
    out_floats[b] = p.x, out_floats[b + 1u] = p.y, out_floats[b + 2u] = p.z;
    out_floats[b + 3u] = n.x, out_floats[b + 4u] = n.y, out_floats[b + 5u] = n.z;
#ifdef TANGENTS
    out_floats[b + 6u] = t.x, out_floats[b + 7u] = t.y, out_floats[b + 8u] = t.z;
    out_floats[b + 9u] = t.w;
#endif
}

// Without TANGENTS every tangent is zero and goes unwritten, so its arithmetic compiles away.
#ifdef TANGENTS
layout(std430, binding = 5) readonly buffer SweepTangentBuffer {  // per entry of `vertices`
    vec4 rest_tangents[];
};

vec4 rest_tangent(const uint i) {
    return rest_tangents[i];
}

vec3 skinned_tangent(const uint b) {
    return out_vec3(b + 6u);
}
#else
vec4 rest_tangent(const uint i) {
    return vec4(0.0);
}

vec3 skinned_tangent(const uint b) {
    return vec3(0.0);
}
#endif

void main() {
    const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
    if (i >= vertex_count) return;
    const SweepVertex v = vertices[i];
    const uint entry = v.section & 0x7FFFFFFFu;
    const Section t = interpolated(sections[entry], sections[entry + 1u], v.weight);
    // The vertex's point on the sweep under its displacement (sweep_detail.cpp's bind_detail).
    const float d = displacements[v.displacement] +
                    residual_weights[entry / sections_per_limb % limb_count] * v.residual;
    const vec3 ray = vec3(v.ray_x, v.ray_y, v.ray_z);
    const vec3 bound = vec3(v.base_x, v.base_y, v.base_z) + d * ray;
    const Swept posed = swept(t, bound, d * ray.xy, vec3(v.nx, v.ny, v.nz),
                              (v.section & 0x80000000u) != 0u);
    vec3 p = posed.p, n = posed.n;
    vec3 skinned_t = vec3(0.0);
    if (v.seam < 1.0f) {  // in the torso's seam band: blend from skin.comp's skinning
        const uint b = out_first + v.index * out_stride;
        p = seam_point(t, vec2(v.center_x, v.center_y), v.seam, out_vec3(b), p);
        n = seam_normal(out_vec3(b + 3u), n, v.seam);
        skinned_t = skinned_tangent(b);
    }
    // Made perpendicular to the normal written, as on the CPU.
    vec4 tangent = swept_tangent(t, bound, d * ray.xy, rest_tangent(i), n);
    if (v.seam < 1.0f) tangent = seam_tangent(skinned_t, tangent, v.seam, n);
    store(v.index, p, n, tangent);
}
