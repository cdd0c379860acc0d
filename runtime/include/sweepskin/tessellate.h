// Triangle meshes of the sweep model for inspection and drawing: a limb's surfaces, its key
// ellipsoids and its bones, under any LimbPose. Every function appends to `out` (indices offset
// by the vertices already there), so one mesh can gather many parts; clear it to reuse its
// storage without allocating. Triangles are counter-clockwise seen from outside; normals unit.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "sweepskin/export.h"
#include "sweepskin/limb.h"
#include "sweepskin/scene.h"
#include "sweepskin/span.h"

namespace sweepskin {

struct TriangleMesh {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uvs;     // surface parameters (u around, v along), in [0, 1]
    std::vector<uint32_t> indices;  // three per triangle

    void clear() { positions.clear(), normals.clear(), uvs.clear(), indices.clear(); }
};

// A grid of rows x columns quads (rows >= 1, columns >= 3) over the base surface (layer null,
// rows evenly spaced in s over limb.s_begin..s_end) or over the displaced surface of `layer`
// (rows evenly spaced in its v over its s range). The column at u = 1 repeats u = 0 so UVs do
// not wrap; normals come from the grid's neighbouring points.
SWEEPSKIN_RUNTIME_API void tessellate_surface(const Limb& limb, const LimbPose& pose,
                                              const DisplacementLayer* layer, uint32_t rows,
                                              uint32_t columns, TriangleMesh& out);

// A UV sphere (rows >= 2 latitude bands, columns >= 3) scaled to the key ellipsoid: centered at
// its ellipse center in the plane of key.s, semi-axes semi_x, semi_y along the plane's x, y and
// half_length along its normal.
SWEEPSKIN_RUNTIME_API void tessellate_ellipsoid(const Limb& limb, const LimbPose& pose,
                                                const KeyEllipsoid& key, uint32_t rows,
                                                uint32_t columns, TriangleMesh& out);

// A flat-shaded octahedral bone from `head` to `tail` (nothing when they coincide): its square
// waist, a tenth of the way along, is a tenth of its length across.
SWEEPSKIN_RUNTIME_API void tessellate_bone(const glm::vec3& head, const glm::vec3& tail,
                                           TriangleMesh& out);

// The bones of every skin of `scene`: one from each joint to each child that is a joint too, at
// the joints' positions in `models` (ScenePose::models, one per node), except the two bones of
// each limb in `skipped_limbs`.
SWEEPSKIN_RUNTIME_API void tessellate_skeleton(const Scene& scene, Span<const glm::mat4> models,
                                               Span<const Limb> skipped_limbs, TriangleMesh& out);

}  // namespace sweepskin
