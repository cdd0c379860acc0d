// Multilevel B-spline approximation (Lee, Wolberg, Shin, "Scattered Data Interpolation with
// Multilevel B-Splines", IEEE TVCG 3(3):228-244, 1997) on lattices periodic in u (docs/design.md
// §5): a hierarchy of lattices, each doubling the last and fitting what the coarser ones leave,
// by MBA's own local averaging or by penalized least squares (lattice_fit.h).
#pragma once

#include <cstdint>
#include <vector>

#include "lattice_fit.h"
#include "sweepskin/baker/bake.h"
#include "sweepskin/export.h"
#include "sweepskin/lattice.h"

namespace sweepskin::baker {

struct MbaResult {
    std::vector<Lattice> levels;  // coarse to fine, quantized; each fits the previous' residual
    Lattice collapsed;            // the sum of all levels on the finest lattice (scale_detail)
};

struct MbaLimits {
    LatticeFit fit = LatticeFit::least_squares;  // how each level is fitted
    uint32_t max_levels = 1;
    float tolerance = 0.0f;   // stop once every |residual| is at most this
    size_t max_controls = 0;  // never add a level with more control values than this (0: no cap)
    // Add no level after one with at least this many control values (0: no limit): the data's
    // density, its sample count.
    size_t data_density = 0;
    // Keep a level only when it pays for itself: when it cuts the largest residual, what the
    // tolerance asks of it, by this share (a level holds four times the control values of the
    // one before); 0 keeps every level, as MBA's, which may gain little before a finer one
    // gains much.
    double least_gain = 0.0;
};

// Level l has columns0 * 2^l by cells0 * 2^l cells; levels are added until a limit is met. The
// mean is subtracted first (MBA is not affine invariant) and folded back into level 0. Each level
// is quantized (quantize) before the next fits what it leaves, so the levels reproduce the samples
// as the asset stores them.
SWEEPSKIN_BAKER_API MbaResult fit_multilevel(const LatticeSamples& samples, uint32_t columns0,
                                             uint32_t cells0, const MbaLimits& limits);

}  // namespace sweepskin::baker
