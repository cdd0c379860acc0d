#include "sweepskin/closed_surface.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>
#include <utility>

#include <glm/geometric.hpp>

namespace sweepskin {
namespace {

using D3 = glm::dvec3;
using Edge = std::array<uint32_t, 2>;

uint64_t edge_key(uint32_t a, uint32_t b) {
    return uint64_t(a) << 32 | b;
}

// The boundary of a surface as directed edges: each edge as often as it occurs more than its
// reverse, so interior edges of a consistently oriented surface cancel.
std::vector<Edge> boundary_edges(const std::vector<Triangle>& triangles) {
    std::vector<uint64_t> directed;
    directed.reserve(3 * triangles.size());
    for (const Triangle& t : triangles)
        for (int k = 0; k < 3; ++k) directed.push_back(edge_key(t[k], t[(k + 1) % 3]));
    std::sort(directed.begin(), directed.end());
    std::vector<Edge> boundary;
    for (size_t i = 0; i < directed.size();) {
        size_t j = i;
        while (j < directed.size() && directed[j] == directed[i]) ++j;
        const uint32_t a = uint32_t(directed[i] >> 32), b = uint32_t(directed[i]);
        const auto reverse = std::equal_range(directed.begin(), directed.end(), edge_key(b, a));
        const ptrdiff_t excess = ptrdiff_t(j - i) - (reverse.second - reverse.first);
        for (ptrdiff_t k = 0; k < excess; ++k) boundary.push_back({a, b});
        i = j;
    }
    return boundary;
}

// Boundary edges chained head to tail into loops of vertices.
std::vector<std::vector<uint32_t>> boundary_loops(const std::vector<Edge>& edges) {
    std::unordered_map<uint32_t, std::vector<size_t>> outgoing;
    for (size_t e = 0; e < edges.size(); ++e) outgoing[edges[e][0]].push_back(e);
    std::vector<bool> used(edges.size(), false);
    std::vector<std::vector<uint32_t>> loops;
    for (size_t start = 0; start < edges.size(); ++start) {
        if (used[start]) continue;
        used[start] = true;
        std::vector<uint32_t> loop{edges[start][0]};
        uint32_t at = edges[start][1];
        while (at != loop.front()) {
            loop.push_back(at);
            size_t next = edges.size();
            for (size_t e : outgoing[at])
                if (!used[e]) {
                    next = e;
                    break;
                }
            if (next == edges.size()) break;
            used[next] = true;
            at = edges[next][1];
        }
        loops.push_back(std::move(loop));
    }
    return loops;
}

// det(a + g a', b + g b', c + g c') as a cubic in g.
void add_determinant(const D3& a, const D3& da, const D3& b, const D3& db, const D3& c,
                     const D3& dc, std::array<double, 4>& out) {
    const auto det = [](const D3& x, const D3& y, const D3& z) {
        return glm::dot(x, glm::cross(y, z));
    };
    out[0] += det(a, b, c);
    out[1] += det(da, b, c) + det(a, db, c) + det(a, b, dc);
    out[2] += det(da, db, c) + det(da, b, dc) + det(a, db, dc);
    out[3] += det(da, db, dc);
}

}  // namespace

std::vector<uint32_t> weld_positions(Span<const glm::vec3> positions) {
    std::vector<uint32_t> order(positions.size);
    std::iota(order.begin(), order.end(), 0u);
    const auto less = [&](uint32_t a, uint32_t b) {
        const glm::vec3 &p = positions[a], &q = positions[b];
        if (p.x != q.x) return p.x < q.x;
        if (p.y != q.y) return p.y < q.y;
        if (p.z != q.z) return p.z < q.z;
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<uint32_t> remap(positions.size);
    for (size_t i = 0; i < order.size();) {
        size_t j = i;
        while (j < order.size() && positions[order[j]] == positions[order[i]])
            remap[order[j++]] = order[i];
        i = j;
    }
    return remap;
}

ClosedSurface close_surface(std::vector<Triangle> triangles) {
    ClosedSurface s;
    s.caps = boundary_loops(boundary_edges(triangles));
    s.triangles = std::move(triangles);
    return s;
}

std::array<double, 4> enclosed_volume(Span<const glm::vec3> positions,
                                      Span<const glm::vec3> motions, const ClosedSurface& surface,
                                      const glm::vec3& reference) {
    return enclosed_volume(positions, motions, surface, reference, {});
}

std::array<double, 4> enclosed_volume(Span<const glm::vec3> positions,
                                      Span<const glm::vec3> motions, const ClosedSurface& surface,
                                      const glm::vec3& reference, Span<const uint8_t> counted) {
    const D3 r(reference);
    const bool moving = !motions.empty();
    const auto at = [&](uint32_t v) { return D3(positions[v]) - r; };
    const auto motion = [&](uint32_t v) { return moving ? D3(motions[v]) : D3(0.0); };
    std::array<double, 4> c = {0, 0, 0, 0};
    // Where the motion is local (the volume option's bulge moves only the bend region) most
    // triangles stand still: their volume is one determinant, not eight.
    const auto still = [&](uint32_t v) {
        return !moving || (motions[v].x == 0.0f && motions[v].y == 0.0f && motions[v].z == 0.0f);
    };
    for (size_t i = 0; i < surface.triangles.size(); ++i) {
        if (!counted.empty() && counted[i]) continue;
        const Triangle& t = surface.triangles[i];
        if (still(t[0]) && still(t[1]) && still(t[2]))
            c[0] += glm::dot(at(t[0]), glm::cross(at(t[1]), at(t[2])));
        else
            add_determinant(at(t[0]), motion(t[0]), at(t[1]), motion(t[1]), at(t[2]), motion(t[2]),
                            c);
    }
    for (const std::vector<uint32_t>& loop : surface.caps) {
        D3 centroid(0.0), centroid_motion(0.0);
        for (uint32_t v : loop) centroid += at(v), centroid_motion += motion(v);
        centroid /= double(loop.size()), centroid_motion /= double(loop.size());
        for (size_t k = 0; k < loop.size(); ++k) {
            const uint32_t a = loop[k], b = loop[(k + 1) % loop.size()];
            add_determinant(at(b), motion(b), at(a), motion(a), centroid, centroid_motion, c);
        }
    }
    for (double& x : c) x /= 6.0;
    return c;
}

}  // namespace sweepskin
