// Internal to the runtime: strided float3 streams and the normal transform that the skinning
// jobs share.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "sweepskin/skinning.h"

namespace sweepskin::detail {

inline glm::vec3 load(const VertexInput& in, size_t i) {
    const float* p =
        reinterpret_cast<const float*>(reinterpret_cast<const char*>(in.data) + i * in.stride);
    return glm::vec3(p[0], p[1], p[2]);
}

inline void store(const VertexOutput& out, size_t i, const glm::vec3& v) {
    float* p = reinterpret_cast<float*>(reinterpret_cast<char*>(out.data) + i * out.stride);
    p[0] = v.x, p[1] = v.y, p[2] = v.z;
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
bool skin_window(const SkinningJob& job, const Window& window);

}  // namespace sweepskin::detail
