// The volume a triangle surface encloses, for the sweep's volume option and the quality tool
// (which measures what the option keeps). An open surface, such as a limb's share of a mesh, is
// closed by capping each boundary loop with a fan to the centroid of its vertices.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "sweepskin/export.h"
#include "sweepskin/span.h"

namespace sweepskin {

// Three indices into a position array, counterclockwise seen from outside the surface.
using Triangle = std::array<uint32_t, 3>;

// For every vertex, the lowest index of a vertex at exactly the same position. glTF splits
// vertices along UV seams and hard edges; mapping triangles through this restores the surface's
// connectivity, so such splits are neither open boundaries nor gaps between triangles. The
// positions must be finite.
SWEEPSKIN_RUNTIME_API std::vector<uint32_t> weld_positions(Span<const glm::vec3> positions);

// Triangles (sharing indices where they share vertices) and the loops of directed boundary
// edges that close them, each capped by a fan to its vertices' centroid oriented against it.
// Where a boundary cannot be followed (inconsistent orientation, non-manifold) a loop closes
// where it stopped.
struct ClosedSurface {
    std::vector<Triangle> triangles;
    std::vector<std::vector<uint32_t>> caps;
};

SWEEPSKIN_RUNTIME_API ClosedSurface close_surface(std::vector<Triangle> triangles);

// Signed volume enclosed by `surface` over positions + g * motions as the cubic
// c[0] + c[1] g + c[2] g^2 + c[3] g^3 (motions may be empty: then only c[0] is non-zero), by the
// divergence theorem: the tetrahedra the triangles and caps span with `reference`, positive for
// outward-facing triangles. `reference` changes the result only by rounding; a point inside (on
// the limb's axis) keeps the terms small. No allocation; sums in double precision.
SWEEPSKIN_RUNTIME_API std::array<double, 4> enclosed_volume(Span<const glm::vec3> positions,
                                                            Span<const glm::vec3> motions,
                                                            const ClosedSurface& surface,
                                                            const glm::vec3& reference);

// The same over the caps and the triangles t with counted[t] zero (the others' share of the
// volume found elsewhere, as the sweep finds that of the parts of a limb that move affinely).
SWEEPSKIN_RUNTIME_API std::array<double, 4> enclosed_volume(Span<const glm::vec3> positions,
                                                            Span<const glm::vec3> motions,
                                                            const ClosedSurface& surface,
                                                            const glm::vec3& reference,
                                                            Span<const uint8_t> counted);

}  // namespace sweepskin
