#version 430 core
// The sweep of the limb vertices (Hyun et al. §4.6), one invocation per bound vertex, after
// skin.comp has written every vertex: the GPU twin of runtime/src/section_kernels.h (blend and
// the seam blend), which it must match. The posed sections themselves come from
// the CPU (update_sweep), so the sweep's geometry lives in one place. Buffer layouts are the
// structs of runtime/gpu/src/layout.h.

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

// SectionTransform: x (w: stretch0), y (w: stretch_x), normal (w: stretch_y), origin (w: extras),
// contact (in units of the gap), lift, detail (xy: what keeps the detail's size under the controls).
struct Section {
    vec4 x, y, normal, origin, contact, lift, detail;
};

struct OutVertex {
    float px, py, pz, nx, ny, nz;
};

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

void main() {
    const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
    if (i >= vertex_count) return;
    const SweepVertex v = vertices[i];
    const uint entry = v.section & 0x7FFFFFFFu;
    const Section a = sections[entry], b = sections[entry + 1u];
    const float w = v.weight;
    const vec4 x = a.x + w * (b.x - a.x), y = a.y + w * (b.y - a.y);
    const vec4 normal = a.normal + w * (b.normal - a.normal);
    const vec4 origin = a.origin + w * (b.origin - a.origin);
    // The lower bone's vertices keep to the other side of the contact plane.
    const vec4 contact =
        (a.contact + w * (b.contact - a.contact)) * ((v.section & 0x80000000u) != 0u ? -1.0 : 1.0);
    // The flesh near the hinge line lifted off it (section_blend.cpp's `lifted`, with kLiftStart
    // of runtime/src/section_kernels.h): rho below it becomes kLiftStart^2 / (2 kLiftStart - rho).
    const float kLiftStart = 1.0;
    const vec4 lift = a.lift + w * (b.lift - a.lift);
    // The vertex's point on the sweep under its displacement (sweep_deformer.cpp's bind_detail).
    const float d = displacements[v.displacement] +
                    residual_weights[entry / sections_per_limb % limb_count] * v.residual;
    const vec3 ray = vec3(v.ray_x, v.ray_y, v.ray_z);
    const vec3 bound = vec3(v.base_x, v.base_y, v.base_z) + d * ray;
    const vec4 detail = a.detail + w * (b.detail - a.detail);
    vec2 q = bound.xy + detail.xy * (d * ray.xy);
    vec3 nl = vec3(v.nx, v.ny, v.nz);
    const float rho = lift.x + lift.y * q.x + lift.z * q.y;
    if (lift.w > 0.0 && rho < kLiftStart) {
        const float lifted = kLiftStart * kLiftStart / (2.0 * kLiftStart - rho);
        const float slope = lifted * lifted / (kLiftStart * kLiftStart);
        const vec2 gradient = lift.yz;
        const float inverse_g2 = 1.0 / max(dot(gradient, gradient), 1e-30);
        q += (lift.w * (lifted - rho) * inverse_g2) * gradient;
        const float along = 1.0 / (1.0 + lift.w * (slope - 1.0)) - 1.0;
        nl.xy += (along * dot(gradient, nl.xy) * inverse_g2) * gradient;
    }
    const float stretch = max(x.w + y.w * q.x + normal.w * q.y, 1e-4);
    const vec3 across = stretch * normal.xyz;
    vec3 p = origin.xyz + q.x * x.xyz + q.y * y.xyz + bound.z * across;
    // The cofactor of (x, y, across), outward under mirroring (vertex_stream.h's cofactor_normal).
    const vec3 c0 = cross(y.xyz, across);
    vec3 r = c0 * nl.x + cross(across, x.xyz) * nl.y + cross(x.xyz, y.xyz) * nl.z;
    if (dot(x.xyz, c0) < 0.0) r = -r;
    const float len2 = dot(r, r);
    vec3 n = len2 > 0.0 ? r / sqrt(len2) : nl;
    // Pressed against the bent joint's bisector plane: mirrored back across it and squashed
    // (kSquash of runtime/src/section_kernels.h), the gap (its unit) further, facing along it.
    const float kSquash = 0.3;
    const float depth = dot(contact.xyz, p) + contact.w;
    const float n2 = dot(contact.xyz, contact.xyz);
    if (depth > 0.0 && n2 > 0.0) {
        p -= ((1.0 + kSquash) * depth + 1.0) / max(n2, 1e-30) * contact.xyz;
        n = contact.xyz / sqrt(n2);
    }
    if (v.seam < 1.0) {  // in the torso's seam band: blend from skin.comp's skinning
        const OutVertex o = out_vertices[v.index];
        const vec3 center = origin.xyz + v.center_x * x.xyz + v.center_y * y.xyz;
        const vec3 axis = normalize(normal.xyz);
        const vec3 from = vec3(o.px, o.py, o.pz) - center, to = p - center;
        const float a0 = dot(from, axis), a1 = dot(to, axis);
        const vec3 e0 = from - a0 * axis, e1 = to - a1 * axis;
        const float r0 = length(e0), r1 = length(e1);
        vec3 around = mix(e0 / max(r0, 1e-20), e1 / max(r1, 1e-20), v.seam);
        const float around_length = length(around);
        around = around_length > 1e-6 ? around / around_length : vec3(0.0);
        p = center + mix(a0, a1, v.seam) * axis + mix(r0, r1, v.seam) * around;
        const vec3 blended = mix(vec3(o.nx, o.ny, o.nz), n, v.seam);
        const float blended_length = length(blended);
        n = blended_length > 1e-20 ? blended / blended_length : n;
    }
    out_vertices[v.index] = OutVertex(p.x, p.y, p.z, n.x, n.y, n.z);
}
