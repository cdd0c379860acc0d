// Blend shapes: weighted sums of morph-target deltas, applied before skinning into the outputs,
// which the skinning then reads in place.
#include <algorithm>

#include <glm/geometric.hpp>

#include "vertex_stream.h"

namespace sweepskin {

namespace detail {

bool morphs(const Primitive& primitive, Span<const float> weights) {
    for (size_t t = 0; t < weights.size && t < primitive.targets.size(); ++t)
        if (weights[t] != 0.0f) return true;
    return false;
}

void morph_into(const Primitive& primitive, Span<const float> weights, size_t begin, size_t end,
                const VertexOutputs& out) {
    const size_t targets = std::min(weights.size, primitive.targets.size());
    const bool tangents = out.tangents.data && !primitive.tangents.empty();
    for (size_t v = begin; v < end; ++v) {
        glm::vec3 p = primitive.positions[v], n = primitive.normals[v];
        glm::vec4 tangent = tangents ? primitive.tangents[v] : glm::vec4(0.0f);
        for (size_t t = 0; t < targets; ++t) {
            if (weights[t] == 0.0f) continue;
            const MorphTarget& target = primitive.targets[t];
            if (!target.positions.empty()) p += weights[t] * target.positions[v];
            if (!target.normals.empty()) n += weights[t] * target.normals[v];
            if (tangents && !target.tangents.empty())
                tangent += glm::vec4(weights[t] * target.tangents[v], 0.0f);
        }
        store(out.positions, v, p);
        if (out.normals.data) store(out.normals, v, n / std::max(glm::length(n), 1e-20f));
        if (tangents) {
            const glm::vec3 xyz(tangent);
            store_tangent(out.tangents, v,
                          glm::vec4(xyz / std::max(glm::length(xyz), 1e-20f), tangent.w));
        }
    }
}

}  // namespace detail
}  // namespace sweepskin
