// Internal to the runtime: how the rig lays out what it binds, shared by the rig's building
// (sweep_rig.cpp), its detail editing (sweep_detail.cpp), the volume pass (sweep_volume.cpp) and
// the frame (sweep_frame.cpp): the table entries' rest arc lengths, one limb's section table,
// points bound to the rest table, and the four-lane blocks the kernels read.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "section_table.h"
#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin {

inline float smoothstep01(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x * x * (3.0f - 2.0f * x);
}

// Rest arc length of table entry k.
float section_s(const Limb& limb, uint32_t k);

// The table entry at or below rest arc length s, and the weight of the next one.
std::pair<uint32_t, float> table_position(const Limb& limb, float s);

// What one limb's table under `pose` is made from (section_table.h), without volume bulge.
detail::TableLimb table_limb(const Limb& limb, const LimbPose& pose, const LimbControls& controls,
                             const SweepRig& rig, size_t l);

// One limb's table under `pose`: each posed section with the controls (scaling about the
// ellipse's center) folded in, and the stretch across the planes as a linear function of the
// plane coordinates.
void fill_sections(const Limb& limb, const LimbPose& pose, const LimbControls& controls,
                   const SweepRig& rig, size_t l, SectionTransform* out);

// The rest table of every limb, without controls.
std::vector<SectionTransform> rest_table(const SweepAsset& asset, const SweepRig& rig);

// The section table that sweeps an instance's limb vertices (section_tables).
size_t section_table(const Scene& scene, size_t instance);

// p in the frame of `t` (an interpolated rest section): (x, y) in the plane and the distance
// along the normal, before the stretch across the planes.
glm::vec3 frame_coordinates(const SectionTransform& t, const glm::vec3& p);

// Sets v.q so that the interpolated rest table `rest` (all limbs) takes v to `p`.
// Where the rest table lifts flesh off a hinge line (a bind pose bent enough for its fan to reach
// it), v.q is the point the lift takes to p.
void bind_to_rest(const SectionTransform* rest, const glm::vec3& p, SweepRig::BoundVertex& v);

// The vertex's rest normal n in the interpolated rest frame (x, y, stretch * normal), whose
// cofactor (after the lift) takes it back to n. After bind_to_rest.
void bind_normal_to_rest(const SectionTransform* rest, const glm::vec3& n,
                         SweepRig::BoundVertex& v);

// The vertex's bind tangent t (xyz, w) in the interpolated rest frame, from which the frame's
// matrix (x, y, stretch * normal, after the lift) takes it back to t. After bind_to_rest.
glm::vec4 bind_tangent_to_rest(const SectionTransform* rest, const glm::vec4& t,
                               const SweepRig::BoundVertex& v);

// Vertex i of a binding's swept list holds v, `local` its index in the primitive (the last
// vertex of a list fills its block's spare lanes); the same for seam vertices.
void set_swept_vertex(SweepRig::Binding& b, uint32_t i, const SweepRig::BoundVertex& v,
                      uint32_t local);
void set_seam_vertex(SweepRig::Binding& b, uint32_t i, const SweepRig::SeamVertex& v);

// SweepRig::LimbSurface::blocks from its vertices.
void set_surface_blocks(SweepRig::LimbSurface& s);

// An entry's frame as a matrix (x, y, stretch0 normal: the map of plane coordinates on a straight
// part), and whether two entries map alike there (a straight part's entries do: their origins
// lie on the bone, spaced as their rest arc lengths).
glm::mat3 entry_frame(const SectionTransform& t);
bool affine_alike(const SectionTransform& a, const SectionTransform& b);

// SweepRig::LimbSurface's affine parts (AffineSums) under the limb's rest table `rest`.
void set_surface_affine_parts(SweepRig::LimbSurface& s, const SectionTransform* rest);

}  // namespace sweepskin
