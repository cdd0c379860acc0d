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

#ifdef TANGENTS
struct OutVertex {
    float px, py, pz, nx, ny, nz, tx, ty, tz, tw;
};
#else
struct OutVertex {
    float px, py, pz, nx, ny, nz;
};
#endif

layout(std430, binding = 0) readonly buffer SweepVertexBuffer {
    SweepVertex vertices[];
};
layout(std430, binding = 1) readonly buffer SectionBuffer {  // per frame
    Section sections[];
};
layout(std430, binding = 2) buffer OutBuffer {
    OutVertex out_vertices[];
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

// Without TANGENTS every tangent is zero and goes unwritten, so its arithmetic compiles away.
#ifdef TANGENTS
layout(std430, binding = 5) readonly buffer SweepTangentBuffer {  // per entry of `vertices`
    vec4 rest_tangents[];
};

vec4 rest_tangent(const uint i) {
    return rest_tangents[i];
}

vec3 skinned_tangent(const OutVertex o) {
    return vec3(o.tx, o.ty, o.tz);
}

void store(const uint i, const vec3 p, const vec3 n, const vec4 t) {
    out_vertices[i] = OutVertex(p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y, t.z, t.w);
}
#else
vec4 rest_tangent(const uint i) {
    return vec4(0.0);
}

vec3 skinned_tangent(const OutVertex o) {
    return vec3(0.0);
}

void store(const uint i, const vec3 p, const vec3 n, const vec4 t) {
    out_vertices[i] = OutVertex(p.x, p.y, p.z, n.x, n.y, n.z);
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
        const OutVertex o = out_vertices[v.index];
        p = seam_point(t, vec2(v.center_x, v.center_y), v.seam, vec3(o.px, o.py, o.pz), p);
        n = seam_normal(vec3(o.nx, o.ny, o.nz), n, v.seam);
        skinned_t = skinned_tangent(o);
    }
    // Made perpendicular to the normal written, as on the CPU.
    vec4 tangent = swept_tangent(t, bound, d * ray.xy, rest_tangent(i), n);
    if (v.seam < 1.0f) tangent = seam_tangent(skinned_t, tangent, v.seam, n);
    store(v.index, p, n, tangent);
}
