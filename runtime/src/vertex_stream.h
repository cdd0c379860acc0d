// Internal to the runtime: strided float3 streams and the normal transform that the skinning
// jobs share.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec4.hpp>

#include "sweepskin/export.h"
#include "sweepskin/mesh.h"
#include "sweepskin/scene.h"
#include "sweepskin/skinning.h"

namespace sweepskin::detail {

// Vertex i's three floats in a strided stream.
inline const float* vertex_at(const VertexInput& in, size_t i) {
    return reinterpret_cast<const float*>(reinterpret_cast<const char*>(in.data) + i * in.stride);
}
inline char* vertex_bytes(const VertexOutput& out, size_t i) {
    return reinterpret_cast<char*>(out.data) + i * out.stride;
}
inline float* vertex_at(const VertexOutput& out, size_t i) {
    return reinterpret_cast<float*>(vertex_bytes(out, i));
}

// Whether `count` vertices fit a stream: its stride holds `floats` floats (three, four for
// tangents) and, where it gives its size, its last vertex's lie inside it.
template <typename Stream>
bool holds(const Stream& s, size_t count, size_t floats = 3) {
    const size_t vertex = floats * sizeof(float);
    if (!s.data || s.stride < vertex) return false;
    return s.size == 0 || count == 0 ||
           (s.size >= vertex && count - 1 <= (s.size - vertex) / s.stride);
}

// The skinning jobs' streams for `count` vertices: positions in and out, normals in and out or
// neither, and tangents in and out or neither (only with normals).
template <typename Job>
bool streams_hold(const Job& job, size_t count) {
    if ((job.in_normals.data == nullptr) != (job.out_normals.data == nullptr) ||
        (job.in_tangents.data == nullptr) != (job.out_tangents.data == nullptr) ||
        (job.in_tangents.data && !job.in_normals.data))
        return false;
    return holds(job.in_positions, count) && holds(job.out_positions, count) &&
           (!job.in_normals.data ||
            (holds(job.in_normals, count) && holds(job.out_normals, count))) &&
           (!job.in_tangents.data ||
            (holds(job.in_tangents, count, 4) && holds(job.out_tangents, count, 4)));
}

inline glm::vec3 load(const VertexInput& in, size_t i) {
    const float* p = vertex_at(in, i);
    return glm::vec3(p[0], p[1], p[2]);
}

inline void store(const VertexOutput& out, size_t i, const glm::vec3& v) {
    float* p = vertex_at(out, i);
    p[0] = v.x, p[1] = v.y, p[2] = v.z;
}
inline glm::vec4 load_tangent(const VertexInput& in, size_t i) {
    const float* p = vertex_at(in, i);
    return glm::vec4(p[0], p[1], p[2], p[3]);
}
inline void store_tangent(const VertexOutput& out, size_t i, const glm::vec4& t) {
    float* p = vertex_at(out, i);
    p[0] = t.x, p[1] = t.y, p[2] = t.z, p[3] = t.w;
}

// A tangent (xyz, w the bitangent's sign) through the 3x3 block whose cofactor takes the normal:
// m t stays perpendicular to the cofactor's normal (m t . m^-T n = t . n), and where m mirrors
// the bitangent turns with it, so w flips as the normal's sign does. Unit; a degenerate m keeps t.
inline glm::vec4 transform_tangent(const glm::mat3& m, const glm::vec4& t) {
    const glm::vec3 r = m * glm::vec3(t);
    const float len2 = glm::dot(r, r);
    const float det = glm::dot(m[0], glm::cross(m[1], m[2]));
    if (!(len2 > 0.0f)) return t;
    return glm::vec4(r / std::sqrt(len2), det < 0.0f ? -t.w : t.w);
}

// The normal through an affine 3x3 block, unnormalized: the cofactor matrix is det times the
// inverse transpose, and multiplying by the determinant's sign keeps it outward under mirroring.
inline glm::vec3 cofactor_normal(const glm::mat3& m, const glm::vec3& n) {
    const glm::vec3 c0 = glm::cross(m[1], m[2]);
    const glm::vec3 c1 = glm::cross(m[2], m[0]);
    const glm::vec3 c2 = glm::cross(m[0], m[1]);
    const glm::vec3 r = c0 * n.x + c1 * n.y + c2 * n.z;
    return glm::dot(m[0], c0) < 0.0f ? -r : r;
}

// The sorted, disjoint `ranges` of a primitive as seen by a job over its vertices
// [offset, offset + count): for_each(f) calls f(begin, end) for the parts inside, relative to
// offset, in order.
struct Window {
    Span<const VertexRange> ranges;
    size_t offset = 0, count = 0;

    template <typename F>
    void for_each(F&& f) const {
        for (const VertexRange& r : ranges) {
            const size_t begin = std::max<size_t>(r.begin, offset),
                         end = std::min<size_t>(r.end, offset + count);
            if (begin < end) f(begin - offset, end - offset);
        }
    }
};

// SkinningJob::run for the vertices of `window` only (job.vertex_count == window.count): the
// joint palette is built once for all its parts, and the SIMD steps of four vertices run on
// across them (only the window's last step is partial). Each vertex gets the bits SkinningJob
// gives it. False, writing nothing, if the job does not validate.
SWEEPSKIN_RUNTIME_API bool skin_window(const SkinningJob& job, const Window& window);

// The streams of a range of vertices, in and out: positions, and optionally (data null) normals
// and tangents (four floats each: xyz and the bitangent's sign w).
struct VertexInputs {
    VertexInput positions, normals, tangents;
};
struct VertexOutputs {
    VertexOutput positions, normals, tangents;
};

// Vertices [begin, end) of `primitive` with its morph targets under `weights` (one per target;
// zero weights cost nothing) into the output streams (vertex v at v), normals and tangents
// renormalized where they are wanted and the primitive has them. The skinning then reads them
// there in place. No allocation.
void morph_into(const Primitive& primitive, Span<const float> weights, size_t begin, size_t end,
                const VertexOutputs& out);
// Whether any of an instance's morph weights moves the primitive.
bool morphs(const Primitive& primitive, Span<const float> weights);

// Linear blend or dual quaternion skinning (deform_primitive's) of vertices [first, first + count)
// of an instance's primitive, read from `in` (vertex `first` first: the primitive's own streams
// or morphed ones) into `out`, whose vertex 0 is vertex `first`; normals and tangents where
// `out` wants them. False, writing nothing, where the jobs do not validate or dqs lacks the
// pose's dual quaternions.
bool skin_range(const Scene& scene, const ScenePose& pose, Deformer deformer, size_t instance,
                size_t primitive, size_t first, size_t count, const VertexInputs& in,
                const VertexOutputs& out);

// Morph targets then skin_range's skinning of vertices [first, first + count) of an instance's
// primitive into `out`, whose streams start at the primitive's vertex 0 (the morphed vertices
// are skinned there in place). Tangents where `out` wants them and the primitive has them.
bool deform_range(const Scene& scene, const ScenePose& pose, Deformer deformer, size_t instance,
                  size_t primitive, size_t first, size_t count, const VertexOutputs& out);

}  // namespace sweepskin::detail
