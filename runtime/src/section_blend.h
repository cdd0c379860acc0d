// Internal to the runtime: the per-vertex half of the sweep deformer. A limb vertex blends the
// two posed sections around its rest plane (SectionTransform, SweepRig::BoundVertex): linear
// blend skinning with two influences whose "joints" are cross-sections, plus the stretch across
// the planes, which skinning does not have.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sweepskin/export.h"
#include "sweepskin/internal/sweep_math.h"
#include "sweepskin/internal/sweep_rig.h"
#include "sweepskin/skinning.h"

namespace sweepskin::detail {

// The scalar reference: sweep_math.h's formulas (which shaders/sweep.comp runs too) on the
// runtime's data, one vertex at a time.

// The section at v's rest plane: table[v.section] and the next entry blended by v.weight.
SWEEPSKIN_RUNTIME_API SectionTransform interpolate_section(const SectionTransform* table,
                                                           const SweepRig::BoundVertex& v);

// v's plane coordinates and rest normal as t's detail scaling and lift move them off the hinge
// line (SectionTransform::detail, lift; unchanged where t does neither), and the inverses of the
// lift that the binding uses: the coordinates the lift takes to c, and the rest normal at
// coordinates q that it takes to n.
using Lifted = sweep_math::Lifted;
SWEEPSKIN_RUNTIME_API Lifted lifted(const SectionTransform& t, const SweepRig::BoundVertex& v);
SWEEPSKIN_RUNTIME_API glm::vec2 unlifted(const SectionTransform& t, const glm::vec2& c);
SWEEPSKIN_RUNTIME_API glm::vec3 unlifted_normal(const SectionTransform& t, const glm::vec2& q,
                                                const glm::vec3& n);
// The stretch across the planes at plane coordinates q (sweep_math::stretch_at).
SWEEPSKIN_RUNTIME_API float stretch_at(const SectionTransform& t, const glm::vec3& q);

// The posed position of v on its interpolated section t (the normal's cofactor is skipped), and
// whether the contact plane moved it (`pressed`, optional).
SWEEPSKIN_RUNTIME_API glm::vec3 point_on(const SectionTransform& t, const SweepRig::BoundVertex& v,
                                         bool* pressed = nullptr);

// Both: the posed position of v on t and its normal, unit (what blend_sections computes for one
// vertex, rounded as the scalar formulas round).
SWEEPSKIN_RUNTIME_API void blend_section(const SectionTransform& t, const SweepRig::BoundVertex& v,
                                         glm::vec3* p, glm::vec3* n);

// A seam vertex's point between its skinned point and its point `swept` on section t, by its
// seam weight, about the ellipse's center (center_x, center_y in t's plane): along the axis and
// the radius linearly, around by the shorter turn (what blend_seams computes for one vertex).
SWEEPSKIN_RUNTIME_API glm::vec3 seam_point(const SectionTransform& t, float center_x,
                                           float center_y, float seam, const glm::vec3& skinned,
                                           const glm::vec3& swept);

// The lanes blend_sections, blend_seams and the section table (section_table.h) use: 8 where the
// CPU has AVX (the default), else 4 (1 without SSE2); asking for 8 without AVX keeps 4. For tests
// comparing the widths: set it while no job runs.
SWEEPSKIN_RUNTIME_API void set_kernel_lanes(int lanes);
SWEEPSKIN_RUNTIME_API int kernel_lanes();

// Moves the swept vertices of `count` blocks onto the posed sections of `table` (all limbs'),
// writing positions (and normals, if out_normals.data) at the elements their locals name, those
// in [first, end) only. No allocation; a vertex gets the same bits in any batch.
SWEEPSKIN_RUNTIME_API void blend_sections(const SectionTransform* table,
                                          const SweepRig::BoundBlock* blocks, size_t count,
                                          uint32_t first, uint32_t end, VertexOutput out_positions,
                                          VertexOutput out_normals);

// The same for seam vertices, blending from what the outputs hold (the skinning) into the sweep
// by each vertex's seam weight.
SWEEPSKIN_RUNTIME_API void blend_seams(const SectionTransform* table,
                                       const SweepRig::SeamBlock* blocks, size_t count,
                                       uint32_t first, uint32_t end, VertexOutput out_positions,
                                       VertexOutput out_normals);

// The tangents of the swept vertices of `count` blocks on `table`, from their rest tangents
// (`tangents`, by list index from the first block's), and those of seam vertices blended from
// what out_tangents holds (the skinning's), both perpendicular to the normals that
// blend_sections and blend_seams wrote before. Scalar (the formulas of sweep_math.h): only a
// layout with tangents pays for them. No allocation.
void blend_swept_tangents(const SectionTransform* table, const SweepRig::BoundBlock* blocks,
                          const glm::vec4* tangents, size_t count, uint32_t first, uint32_t end,
                          VertexOutput out_normals, VertexOutput out_tangents);
void blend_seam_tangents(const SectionTransform* table, const SweepRig::SeamBlock* blocks,
                         const glm::vec4* tangents, size_t count, uint32_t first, uint32_t end,
                         VertexOutput out_normals, VertexOutput out_tangents);

}  // namespace sweepskin::detail
