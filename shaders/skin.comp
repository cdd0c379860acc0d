#version 430 core
// Skinning of every vertex of a character, one invocation per vertex: morph targets first, then
// the blended joint matrix; the GPU twin of morph_into (runtime/src/morph.cpp) and
// SkinningJob (runtime/src/skinning.cpp), which it must match. Compiled with DUAL_QUATERNIONS
// defined, skinned vertices blend their joints' dual quaternions instead, as
// DualQuaternionSkinningJob (runtime/src/dual_quaternion_skinning.cpp) does; rigid instances still
// follow their node's matrix. Compiled with TANGENTS defined, it carries each vertex's tangent
// (xyz, w the bitangent's sign) along through the same morph and matrix, into a 40-byte output
// record. Buffer layouts are the structs of runtime/gpu/src/layout.h, binding for binding.

layout(local_size_x = 64) in;

struct RestVertex {
    float px, py, pz;
    uint primitive;  // index in `primitives`
    float nx, ny, nz;
    float unused;
};

struct PrimitiveInfo {
    uint first_vertex, vertex_count;
    uint influences;       // 0: rigid, follows matrices[matrix]
    uint first_influence;  // of the primitive's vertex 0
    uint matrix;           // first joint matrix of its skin, or its node's model matrix
    uint first_delta;      // target t of vertex i at first_delta + t * vertex_count + i
    uint targets;
    uint first_weight;     // its instance's morph weights in `weights`
    uint first_tangent_delta;  // as first_delta in `tangent_deltas`, or ~0u: none
};

struct Influence {
    uint joint;
    float weight;
};

struct Delta {
    float px, py, pz, nx, ny, nz;
};

layout(std430, binding = 0) readonly buffer RestBuffer { RestVertex rest[]; };
layout(std430, binding = 1) readonly buffer PrimitiveBuffer { PrimitiveInfo primitives[]; };
layout(std430, binding = 2) readonly buffer InfluenceBuffer { Influence influences[]; };
layout(std430, binding = 3) readonly buffer DeltaBuffer { Delta deltas[]; };
layout(std430, binding = 4) readonly buffer MatrixBuffer { mat4 matrices[]; };  // per frame
layout(std430, binding = 5) readonly buffer WeightBuffer { float weights[]; };  // per frame
// Vertex i's record starts at float out_first + i * out_stride (ComputeDeformer::bind_output):
// position, normal, and with TANGENTS the tangent; the record's other floats are not written.
layout(std430, binding = 6) writeonly buffer OutBuffer { float out_floats[]; };

layout(location = 0) uniform uint vertex_count;
layout(location = 3) uniform uint out_first;
layout(location = 4) uniform uint out_stride;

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
layout(std430, binding = 8) readonly buffer RestTangentBuffer { vec4 rest_tangents[]; };
struct TangentDelta {
    float x, y, z;
};
layout(std430, binding = 9) readonly buffer TangentDeltaBuffer { TangentDelta tangent_deltas[]; };

vec4 rest_tangent(const uint i) {
    return rest_tangents[i];
}

vec3 tangent_delta(const PrimitiveInfo prim, const uint t, const uint local) {
    if (prim.first_tangent_delta == 0xFFFFFFFFu) return vec3(0.0);
    const TangentDelta d = tangent_deltas[prim.first_tangent_delta + t * prim.vertex_count + local];
    return vec3(d.x, d.y, d.z);
}
#else
vec4 rest_tangent(const uint i) {
    return vec4(0.0);
}

vec3 tangent_delta(const PrimitiveInfo prim, const uint t, const uint local) {
    return vec3(0.0);
}
#endif

// Normal transform by the cofactor matrix (det times the inverse transpose), negated where the
// matrix mirrors so normals stay outward: detail::cofactor_normal (runtime/src/vertex_stream.h).
vec3 cofactor_normal(const mat3 m, const vec3 n) {
    const vec3 c0 = cross(m[1], m[2]);
    const vec3 c1 = cross(m[2], m[0]);
    const vec3 c2 = cross(m[0], m[1]);
    const vec3 r = c0 * n.x + c1 * n.y + c2 * n.z;
    return dot(m[0], c0) < 0.0 ? -r : r;
}

// v normalized, or `fallback` where v is zero (a degenerate transform keeps the input normal).
vec3 unit_or(const vec3 v, const vec3 fallback) {
    const float len2 = dot(v, v);
    return len2 > 0.0 ? v / sqrt(len2) : fallback;
}

// A tangent through the matrix whose cofactor takes the normal, so it stays perpendicular to it:
// unit, w flipped where m mirrors; a degenerate m keeps t (detail::transform_tangent).
vec4 transform_tangent(const mat3 m, const vec4 t) {
    const vec3 r = m * t.xyz;
    const float len2 = dot(r, r);
    if (!(len2 > 0.0)) return t;
    return vec4(r / sqrt(len2), dot(m[0], cross(m[1], m[2])) < 0.0 ? -t.w : t.w);
}

#ifdef DUAL_QUATERNIONS
// ScenePose::skin_dual_quaternions byte for byte, 17 floats a joint (sweepskin::DualQuaternion:
// real xyzw, dual xyzw, scale_shear column-major), with the skin matrices' offsets; per frame.
layout(std430, binding = 7) readonly buffer DualQuaternionBuffer { float dual_quaternions[]; };
// Entries of `matrices` below this are skin joints (unused here), from it on nodes' model matrices.
layout(location = 1) uniform uint skin_matrix_count;

vec4 real_part(const uint j) {
    const uint b = 17u * j;
    return vec4(dual_quaternions[b], dual_quaternions[b + 1u], dual_quaternions[b + 2u],
                dual_quaternions[b + 3u]);
}

// x rotated by the unit quaternion (rw, r): x + 2 r x (r x x + rw x).
vec3 rotate(const vec3 r, const float rw, const vec3 x) {
    return x + 2.0 * cross(r, cross(r, x) + rw * x);
}

// Influence k of a skinned vertex; a primitive without influences follows joint 0 with weight 1.
Influence influence(const PrimitiveInfo prim, const uint first, const uint k) {
    return prim.influences == 0u ? Influence(0u, 1.0) : influences[first + k];
}

// Blends the influences of a skinned vertex as Blend::add and applies them as Blend::apply.
void skin_dual_quaternion(const PrimitiveInfo prim, const uint local, inout vec3 p,
                          inout vec3 n, inout vec4 tangent) {
    const uint first = prim.first_influence + local * prim.influences;
    // The hemisphere is that of the heaviest influence (the first on ties), as on the CPU.
    uint pivot = 0u;
    for (uint k = 1u; k < prim.influences; ++k)
        if (influences[first + k].weight > influences[first + pivot].weight) pivot = k;
    const vec4 reference = real_part(prim.matrix + influence(prim, first, pivot).joint);
    vec4 real = vec4(0.0), dual = vec4(0.0);
    mat3 scale_shear = mat3(0.0);
    for (uint k = 0u; k < max(prim.influences, 1u); ++k) {
        const Influence j = influence(prim, first, k);
        const uint b = 17u * (prim.matrix + j.joint);
        const vec4 q = real_part(prim.matrix + j.joint);
        // q and -q are the same motion; blending across hemispheres takes the long way round.
        const float signed_weight = dot(q, reference) < 0.0 ? -j.weight : j.weight;
        real += q * signed_weight;
        dual += vec4(dual_quaternions[b + 4u], dual_quaternions[b + 5u], dual_quaternions[b + 6u],
                     dual_quaternions[b + 7u]) * signed_weight;
        for (uint c = 0u; c < 3u; ++c)
            scale_shear[c] += vec3(dual_quaternions[b + 8u + 3u * c],
                                   dual_quaternions[b + 9u + 3u * c],
                                   dual_quaternions[b + 10u + 3u * c]) * j.weight;
    }
    // Normalized by |real| only (the paper's approximate blending); all-zero weights leave the
    // identity rotation, no translation and a zero scale, so the vertex goes to the origin.
    const float len2 = dot(real, real);
    const float inv = len2 > 0.0 ? 1.0 / sqrt(len2) : 0.0;
    const vec3 r = real.xyz * inv;
    const float rw = len2 > 0.0 ? real.w * inv : 1.0;
    const vec3 d = dual.xyz * inv;
    const float dw = dual.w * inv;
    const vec3 t = 2.0 * (rw * d - dw * r + cross(r, d));
    p = rotate(r, rw, scale_shear * p) + t;
    n = unit_or(rotate(r, rw, cofactor_normal(scale_shear, n)), n);
    tangent = transform_tangent(scale_shear, tangent);
    tangent.xyz = rotate(r, rw, tangent.xyz);
}
#endif

void main() {
    // Dispatches wider than 65535 groups wrap into y (GL's minimum limit per dimension).
    const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
    if (i >= vertex_count) return;
    const RestVertex r = rest[i];
    const PrimitiveInfo prim = primitives[r.primitive];
    const uint local = i - prim.first_vertex;
    vec3 p = vec3(r.px, r.py, r.pz);
    vec3 n = vec3(r.nx, r.ny, r.nz);
    vec4 tangent = rest_tangent(i);

    // Morph targets apply only when a weight is non-zero, and then normals and tangents are
    // renormalized.
    bool morphed = false;
    for (uint t = 0u; t < prim.targets; ++t) morphed = morphed || weights[prim.first_weight + t] != 0.0;
    if (morphed) {
        for (uint t = 0u; t < prim.targets; ++t) {
            const float w = weights[prim.first_weight + t];
            if (w == 0.0) continue;
            const Delta d = deltas[prim.first_delta + t * prim.vertex_count + local];
            p += w * vec3(d.px, d.py, d.pz);
            n += w * vec3(d.nx, d.ny, d.nz);
            tangent.xyz += w * tangent_delta(prim, t, local);
        }
        const float len = length(n);
        if (len > 0.0) n /= len;
        const float tangent_len = length(tangent.xyz);
        if (tangent_len > 0.0) tangent.xyz /= tangent_len;
    }

#ifdef DUAL_QUATERNIONS
    if (prim.matrix < skin_matrix_count) {
        skin_dual_quaternion(prim, local, p, n, tangent);
        store(i, p, n, tangent);
        return;
    }
#endif
    mat4 m;
    if (prim.influences == 0u) {
        m = matrices[prim.matrix];
    } else {
        const uint first = prim.first_influence + local * prim.influences;
        Influence k = influences[first];
        m = matrices[prim.matrix + k.joint] * k.weight;
        for (uint j = 1u; j < prim.influences; ++j) {
            k = influences[first + j];
            m += matrices[prim.matrix + k.joint] * k.weight;
        }
    }
    p = (m * vec4(p, 1.0)).xyz;
    n = unit_or(cofactor_normal(mat3(m), n), n);
    store(i, p, n, transform_tangent(mat3(m), tangent));
}
