// Multilevel B-spline approximation (Lee, Wolberg, Shin, "Scattered Data Interpolation with
// Multilevel B-Splines", IEEE TVCG 3(3):228-244, 1997) on lattices periodic in u (docs/design.md
// §5).
#pragma once

#include <cstdint>
#include <vector>

#include "sweepskin/lattice.h"

namespace sweepskin::baker {

struct MbaSamples {
    std::vector<float> u, v, value;  // u wraps, v in [0, 1]
};

struct MbaResult {
    std::vector<Lattice> levels;  // coarse to fine; each fits the previous levels' residual
    Lattice collapsed;            // the sum of all levels on the finest lattice
    std::vector<float> residual;  // value - collapsed(u, v) per sample
};

struct MbaLimits {
    uint32_t max_levels = 1;
    float tolerance = 0.0f;   // stop once every |residual| is at most this
    size_t max_controls = 0;  // never add a level with more control values than this (0: no cap)
};

// Level l has columns0 * 2^l by cells0 * 2^l cells; levels are added until a limit is met. The
// mean is subtracted first (the method is not affine invariant) and folded back into level 0
// and the collapsed lattice.
MbaResult fit_multilevel(const MbaSamples& samples, uint32_t columns0, uint32_t cells0,
                         const MbaLimits& limits);

}  // namespace sweepskin::baker
