// Geometric quality of a deformed triangle mesh, for comparing deformers on the same limb: the
// enclosed volume, the area of plane cross-sections, self-intersecting triangle pairs and the
// largest angle between neighbouring vertex normals. Pure functions over positions and triangles;
// nothing here knows about limbs or poses. Sums are taken in double precision.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "sweepskin/closed_surface.h"
#include "sweepskin/span.h"

namespace sweepskin::quality {

using sweepskin::Triangle;
using sweepskin::weld_positions;
// Two indices into a position (or normal) array.
using Edge = std::array<uint32_t, 2>;

// The triangles with their indices replaced by `remap[index]`.
std::vector<Triangle> remap_triangles(Span<const Triangle> triangles, Span<const uint32_t> remap);

// Each undirected edge of the triangles once, smaller index first, sorted.
std::vector<Edge> unique_edges(Span<const Triangle> triangles);

// Signed volume enclosed by the triangles, closed as the sweep's volume option closes a limb
// (sweepskin/closed_surface.h). Triangles must share indices where they share vertices.
double enclosed_volume(Span<const glm::vec3> positions, Span<const Triangle> triangles,
                       const glm::vec3& reference);

// A cutting plane through `origin` with unit `normal`. With a non-zero `keep_direction` only
// the half-plane where (p - keep_from) . keep_direction >= 0 counts, e.g. one bone's side of a
// bent joint's bisector plane.
struct SlicePlane {
    glm::vec3 origin{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    glm::vec3 keep_from{0.0f};
    glm::vec3 keep_direction{0.0f};
};

// The intersection of a surface with a plane. `area` is the area enclosed by the intersection
// segments: the shoelace sum of the segments relative to the plane's origin, each segment
// oriented by its triangle's winding, so it is positive for an outward-facing surface whichever
// way the normal points, and an inside-out (folded) part subtracts. `gap` is the length of the sum
// of the segments as vectors: zero up to rounding when they form closed loops; otherwise the area
// depends on the origin and the caller should not trust it. `segments` counts the segments that
// were summed, `outside` those left out because their midpoint lies outside the half-plane.
struct Section {
    double area = 0;
    double perimeter = 0;
    double gap = 0;
    size_t segments = 0;
    size_t outside = 0;
};

// A vertex exactly on the plane counts as below it, so a surface passing through a vertex is
// cut once. Points where an edge crosses the plane are computed from the edge's lower index, so
// the two triangles of an edge give the same point and closed loops telescope exactly.
Section cross_section(Span<const glm::vec3> positions, Span<const Triangle> triangles,
                      const SlicePlane& plane);

// Möller's test ("A Fast Triangle-Triangle Intersection Test", 1997), coplanar pairs included.
// Triangles that only touch (within a tolerance relative to their size) do not intersect.
bool triangles_intersect(const glm::vec3 a[3], const glm::vec3 b[3]);

// Pairs of triangles that intersect, skipping pairs that share a vertex index (neighbours always
// touch). A uniform grid over the triangles' bounding boxes limits the tests to nearby pairs,
// and each pair is tested once, in the cell holding the low corner of its boxes' overlap.
size_t count_self_intersections(Span<const glm::vec3> positions, Span<const Triangle> triangles);

// Largest angle (radians) between the normals at the two ends of any edge; 0 for no edges.
// Normals need not be unit length; a zero normal makes the angle of its edges 0.
double largest_normal_angle(Span<const glm::vec3> normals, Span<const Edge> edges);

}  // namespace sweepskin::quality
