// Natural cubic splines (C2 interpolation), used for the key-ellipsoid profile along a limb.
#pragma once

#include <vector>

#include "sweepskin/export.h"

namespace sweepskin {

struct SWEEPSKIN_RUNTIME_API CubicSpline {
    std::vector<float> knots;   // strictly increasing
    std::vector<float> values;  // one per knot
    std::vector<float> second;  // second derivative at each knot (natural: zero at both ends)

    // The interpolant at x; constant extension outside [knots.front(), knots.back()].
    // Contract: the three arrays have the same non-zero size.
    float operator()(float x) const;
};

// Interpolates (knots[i], values[i]) with a natural C2 cubic; one knot gives a constant.
SWEEPSKIN_RUNTIME_API CubicSpline make_natural_spline(std::vector<float> knots,
                                                      std::vector<float> values);

}  // namespace sweepskin
