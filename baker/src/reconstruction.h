// Paper §4.4-4.5 as the output surface of a point cloud: each limb's displaced surface (base
// sweep + displacement lattice) tessellated into a grid, added to the scan's mesh as a triangle
// primitive whose vertices are bound to the limb, so the runtime deforms it like any limb vertex.
#pragma once

#include <cstdint>

#include "sweepskin/asset.h"

namespace sweepskin::baker {

// For every limb layer whose source primitive has no triangles, appends rows x columns quads
// (rows along the limb, columns around it) to one new primitive of that primitive's mesh, with
// skin weights blending the limb's two bones across the elbow or knee. Only for scenes of one
// skinned mesh instance (a scan), where appended vertices come last in the asset's order.
void add_reconstruction(SweepAsset& asset, uint32_t rows, uint32_t columns);

}  // namespace sweepskin::baker
