// Mesh quality measures (quality.h). Möller, "A Fast Triangle-Triangle Intersection Test",
// Journal of Graphics Tools 2(2), 1997, for the intersection test.
#include "quality.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace sweepskin::quality {
namespace {

using D3 = glm::dvec3;

// Where edge (u, w) crosses the plane, from the lower index so both triangles of the edge agree.
D3 crossing(Span<const glm::vec3> positions, const double* distance, const Triangle& t, int u,
            int w) {
    if (t[u] > t[w]) std::swap(u, w);
    const double f = distance[u] / (distance[u] - distance[w]);
    const D3 a(positions[t[u]]), b(positions[t[w]]);
    return a + f * (b - a);
}

// The interval a triangle covers on the line where its plane meets the other triangle's:
// `along` are its vertices projected on the line, `distance` their signed distances from the
// other plane. False when all three lie in that plane.
bool line_interval(const double along[3], const double distance[3], double* lo, double* hi) {
    int lone;
    if (distance[0] * distance[1] > 0) {
        lone = 2;
    } else if (distance[0] * distance[2] > 0) {
        lone = 1;
    } else if (distance[1] * distance[2] > 0 || distance[0] != 0) {
        lone = 0;
    } else if (distance[1] != 0) {
        lone = 1;
    } else if (distance[2] != 0) {
        lone = 2;
    } else {
        return false;
    }
    const int a = (lone + 1) % 3, b = (lone + 2) % 3;
    const double t0 =
        along[a] + (along[lone] - along[a]) * distance[a] / (distance[a] - distance[lone]);
    const double t1 =
        along[b] + (along[lone] - along[b]) * distance[b] / (distance[b] - distance[lone]);
    *lo = std::min(t0, t1), *hi = std::max(t0, t1);
    return true;
}

// Coplanar triangles overlap with positive area unless an edge normal of either separates
// them (the separating axis theorem in their plane); `drop` is the axis projected away.
bool coplanar_overlap(const D3 a[3], const D3 b[3], int drop, double tolerance) {
    const int i = (drop + 1) % 3, j = (drop + 2) % 3;
    glm::dvec2 p[2][3];
    for (int k = 0; k < 3; ++k) p[0][k] = {a[k][i], a[k][j]}, p[1][k] = {b[k][i], b[k][j]};
    for (int t = 0; t < 2; ++t)
        for (int k = 0; k < 3; ++k) {
            const glm::dvec2 e = p[t][(k + 1) % 3] - p[t][k];
            const glm::dvec2 axis = glm::dvec2(-e.y, e.x) / std::max(glm::length(e), 1e-300);
            double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
            for (int s = 0; s < 2; ++s)
                for (const glm::dvec2& q : p[s]) {
                    const double x = glm::dot(q, axis);
                    lo[s] = std::min(lo[s], x), hi[s] = std::max(hi[s], x);
                }
            if (hi[0] <= lo[1] + tolerance || hi[1] <= lo[0] + tolerance) return false;
        }
    return true;
}

int largest_axis(const D3& v) {
    const D3 m = glm::abs(v);
    return m.x >= m.y && m.x >= m.z ? 0 : m.y >= m.z ? 1 : 2;
}

struct Box {
    glm::vec3 lo, hi;
};

}  // namespace

std::vector<Triangle> remap_triangles(Span<const Triangle> triangles, Span<const uint32_t> remap) {
    std::vector<Triangle> out;
    out.reserve(triangles.size);
    for (const Triangle& t : triangles) out.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
    return out;
}

std::vector<Edge> unique_edges(Span<const Triangle> triangles) {
    std::vector<Edge> edges;
    edges.reserve(3 * triangles.size);
    for (const Triangle& t : triangles)
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = t[k], b = t[(k + 1) % 3];
            if (a != b) edges.push_back({std::min(a, b), std::max(a, b)});
        }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
}

double enclosed_volume(Span<const glm::vec3> positions, Span<const Triangle> triangles,
                       const glm::vec3& reference) {
    return sweepskin::enclosed_volume(
        positions, {}, close_surface(std::vector<Triangle>(triangles.begin(), triangles.end())),
        reference)[0];
}

Section cross_section(Span<const glm::vec3> positions, Span<const Triangle> triangles,
                      const SlicePlane& plane) {
    const D3 origin(plane.origin), normal(plane.normal), keep_from(plane.keep_from),
        keep(plane.keep_direction);
    const bool bounded = keep != D3(0.0);
    Section section;
    D3 sum(0.0);
    for (const Triangle& t : triangles) {
        double distance[3];
        bool above[3];
        for (int k = 0; k < 3; ++k) {
            distance[k] = glm::dot(D3(positions[t[k]]) - origin, normal);
            above[k] = distance[k] > 0;
        }
        if (above[0] == above[1] && above[1] == above[2]) continue;
        const int lone = above[0] == above[1] ? 2 : above[0] == above[2] ? 1 : 0;
        D3 p = crossing(positions, distance, t, lone, (lone + 1) % 3);
        D3 q = crossing(positions, distance, t, (lone + 2) % 3, lone);
        // Counterclockwise about the normal when the lone vertex is above the plane.
        if (!above[lone]) std::swap(p, q);
        if (bounded && glm::dot(0.5 * (p + q) - keep_from, keep) < 0) {
            ++section.outside;
            continue;
        }
        section.area += 0.5 * glm::dot(normal, glm::cross(p - origin, q - origin));
        section.perimeter += glm::length(q - p);
        sum += q - p;
        ++section.segments;
    }
    section.gap = glm::length(sum);
    return section;
}

bool triangles_intersect(const glm::vec3 a_in[3], const glm::vec3 b_in[3]) {
    const D3 a[3] = {D3(a_in[0]), D3(a_in[1]), D3(a_in[2])};
    const D3 b[3] = {D3(b_in[0]), D3(b_in[1]), D3(b_in[2])};
    double size = 0;
    for (int k = 0; k < 3; ++k)
        size = std::max(
            {size, glm::length(a[(k + 1) % 3] - a[k]), glm::length(b[(k + 1) % 3] - b[k])});
    // Positions come from floats: closer than this (about float rounding at the triangles'
    // scale) counts as touching, so meshes that merely meet are not counted.
    const double tolerance = 1e-6 * size;
    const D3 na = glm::cross(a[1] - a[0], a[2] - a[0]), nb = glm::cross(b[1] - b[0], b[2] - b[0]);
    const double la = glm::length(na), lb = glm::length(nb);
    if (!(la > 0) || !(lb > 0)) return false;  // a degenerate triangle encloses nothing

    // Signed distances of each triangle's vertices from the other's plane; all on one side
    // (touching included) means no intersection.
    double da[3], db[3];
    for (int k = 0; k < 3; ++k) {
        da[k] = glm::dot(a[k] - b[0], nb) / lb;
        db[k] = glm::dot(b[k] - a[0], na) / la;
        if (std::abs(da[k]) < tolerance) da[k] = 0;
        if (std::abs(db[k]) < tolerance) db[k] = 0;
    }
    const auto one_side = [](const double* d) {
        return (d[0] >= 0 && d[1] >= 0 && d[2] >= 0) || (d[0] <= 0 && d[1] <= 0 && d[2] <= 0);
    };
    const bool coplanar = da[0] == 0 && da[1] == 0 && da[2] == 0;
    if (!coplanar && (one_side(da) || one_side(db))) return false;

    const D3 line = glm::cross(na, nb);
    const double line_length = glm::length(line);
    if (coplanar || !(line_length > 0))
        return coplanar && coplanar_overlap(a, b, largest_axis(na), tolerance);
    const D3 dir = line / line_length;
    double pa[3], pb[3];
    for (int k = 0; k < 3; ++k) pa[k] = glm::dot(a[k], dir), pb[k] = glm::dot(b[k], dir);
    double lo_a, hi_a, lo_b, hi_b;
    if (!line_interval(pa, da, &lo_a, &hi_a) || !line_interval(pb, db, &lo_b, &hi_b)) return false;
    return std::min(hi_a, hi_b) - std::max(lo_a, lo_b) > tolerance;
}

size_t count_self_intersections(Span<const glm::vec3> positions, Span<const Triangle> triangles) {
    if (triangles.size < 2) return 0;
    std::vector<Box> boxes(triangles.size);
    Box all{glm::vec3(HUGE_VALF), glm::vec3(-HUGE_VALF)};
    double extent_sum = 0;
    for (size_t i = 0; i < triangles.size; ++i) {
        Box& b = boxes[i];
        b.lo = b.hi = positions[triangles[i][0]];
        for (int k = 1; k < 3; ++k)
            b.lo = glm::min(b.lo, positions[triangles[i][k]]),
            b.hi = glm::max(b.hi, positions[triangles[i][k]]);
        all.lo = glm::min(all.lo, b.lo), all.hi = glm::max(all.hi, b.hi);
        const glm::vec3 e = b.hi - b.lo;
        extent_sum += std::max({e.x, e.y, e.z});
    }
    // Cells about the size of a triangle keep a few triangles per cell; at most 1024 per axis
    // keeps the cell coordinates small whatever the spread.
    const glm::vec3 span = all.hi - all.lo;
    const float cell = std::max({float(extent_sum / double(triangles.size)),
                                 std::max({span.x, span.y, span.z}) / 1024.0f, 1e-30f});
    const auto cell_of = [&](const glm::vec3& p) {
        return glm::ivec3(glm::clamp((p - all.lo) / cell, glm::vec3(0.0f), glm::vec3(1023.0f)));
    };
    const auto key = [](const glm::ivec3& c) {
        return uint64_t(c.x) << 20 | uint64_t(c.y) << 10 | uint64_t(c.z);
    };

    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    for (uint32_t i = 0; i < triangles.size; ++i) {
        const glm::ivec3 lo = cell_of(boxes[i].lo), hi = cell_of(boxes[i].hi);
        for (int x = lo.x; x <= hi.x; ++x)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int z = lo.z; z <= hi.z; ++z) grid[key({x, y, z})].push_back(i);
    }
    size_t count = 0;
    for (const auto& [cell_key, members] : grid)
        for (size_t m = 0; m < members.size(); ++m)
            for (size_t n = m + 1; n < members.size(); ++n) {
                const uint32_t i = members[m], j = members[n];
                const Box &bi = boxes[i], &bj = boxes[j];
                if (glm::any(glm::lessThan(bi.hi, bj.lo)) || glm::any(glm::lessThan(bj.hi, bi.lo)))
                    continue;
                if (key(cell_of(glm::max(bi.lo, bj.lo))) != cell_key) continue;
                const Triangle &ti = triangles[i], &tj = triangles[j];
                bool shared = false;
                for (uint32_t u : ti) shared = shared || u == tj[0] || u == tj[1] || u == tj[2];
                if (shared) continue;
                const glm::vec3 a[3] = {positions[ti[0]], positions[ti[1]], positions[ti[2]]};
                const glm::vec3 b[3] = {positions[tj[0]], positions[tj[1]], positions[tj[2]]};
                count += triangles_intersect(a, b) ? 1 : 0;
            }
    return count;
}

double largest_normal_angle(Span<const glm::vec3> normals, Span<const Edge> edges) {
    double largest = 0;
    for (const Edge& e : edges) {
        const D3 a(normals[e[0]]), b(normals[e[1]]);
        largest = std::max(largest, std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
    }
    return largest;
}

}  // namespace sweepskin::quality
