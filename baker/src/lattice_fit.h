// Penalized least-squares fit of one B-spline lattice level (P-splines: Eilers, Marx, "Flexible
// Smoothing with B-splines and Penalties", Statistical Science 11(2):89-121, 1996, on a tensor
// product as in Eilers, Currie, Durbán, "Fast and compact smoothing on large multidimensional
// grids", CSDA 50(1):61-76, 2006), on lattices periodic in u (docs/design.md §5).
#pragma once

#include <cstdint>
#include <vector>

#include "sweepskin/lattice.h"

namespace sweepskin::baker {

struct LatticeSamples {
    std::vector<float> u, v, value;  // u wraps, v in [0, 1]
};

// The lattice of columns x cells cells minimizing the squared misfit to `values` at the samples
// plus `smoothness` times a thin-plate penalty on its control values (second differences around,
// along and across), scaled to the misfit's own size so that one smoothness suits any lattice
// and sample count. The penalty fills cells no sample reaches from their neighbours.
Lattice fit_least_squares(const LatticeSamples& samples, const std::vector<float>& values,
                          uint32_t columns, uint32_t cells, double smoothness);

}  // namespace sweepskin::baker
