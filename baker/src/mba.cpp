#include "mba.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sweepskin/lattice_evaluator.h"

namespace sweepskin::baker {
namespace {

// One approximation level (the BA algorithm of Lee et al., §3.2): each sample proposes the
// control values that reproduce it with least squares, and each control value takes the
// w^2-weighted average of the proposals that reach it.
Lattice approximate(const LatticeSamples& samples, const std::vector<float>& values,
                    uint32_t columns, uint32_t cells) {
    Lattice lat;
    lat.columns = columns;
    lat.cells = cells;
    lat.control.assign(lat.rows() * columns, 0.0f);
    std::vector<double> num(lat.control.size(), 0.0), den(lat.control.size(), 0.0);
    float bu[4], bv[4];
    for (size_t i = 0; i < values.size(); ++i) {
        const LatticeCoordinate c = locate(lat, samples.u[i], samples.v[i]);
        bspline_basis(c.s, bu);
        bspline_basis(c.t, bv);
        double sum_w2 = 0.0;
        for (int l = 0; l < 4; ++l)
            for (int k = 0; k < 4; ++k) sum_w2 += double(bu[k] * bv[l]) * double(bu[k] * bv[l]);
        for (int l = 0; l < 4; ++l)
            for (int k = 0; k < 4; ++k) {
                const double w = double(bu[k]) * double(bv[l]);
                const size_t at = (c.row + l) * columns + (c.column + columns + k - 1) % columns;
                num[at] += w * w * (w * double(values[i]) / sum_w2);
                den[at] += w * w;
            }
    }
    for (size_t i = 0; i < lat.control.size(); ++i)
        if (den[i] > 0.0) lat.control[i] = static_cast<float>(num[i] / den[i]);
    return lat;
}

}  // namespace

// Thin-plate weight of the least-squares fit against the misfit (lattice_fit.h): enough to fill
// the cells no vertex reaches, far too little to smooth away the detail of those they do.
constexpr double kSmoothness = 1e-3;

MbaResult fit_multilevel(const LatticeSamples& samples, uint32_t columns0, uint32_t cells0,
                         const MbaLimits& limits) {
    MbaResult out;
    const size_t n = samples.value.size();
    const double mean =
        n ? std::accumulate(samples.value.begin(), samples.value.end(), 0.0) / double(n) : 0.0;
    std::vector<float> residual = samples.value, target(n), left(n);
    double worst = HUGE_VAL;
    for (uint32_t level = 0; level < std::max(limits.max_levels, 1u); ++level) {
        const uint32_t columns = columns0 << level, cells = cells0 << level;
        if (level > 0 && limits.max_controls && size_t(columns) * (cells + 3) > limits.max_controls)
            break;
        if (level > 0 && limits.data_density &&
            out.levels.back().control.size() >= limits.data_density)
            break;
        const float shift = level == 0 ? float(mean) : 0.0f;
        for (size_t i = 0; i < n; ++i) target[i] = residual[i] - shift;
        Lattice lat = limits.fit == LatticeFit::mba
                          ? approximate(samples, target, columns, cells)
                          : fit_least_squares(samples, target, columns, cells, kSmoothness);
        for (float& c : lat.control) c += shift;
        lat = quantize(std::move(lat));
        double level_worst = 0.0;
        for (size_t i = 0; i < n; ++i) {
            left[i] = residual[i] - evaluate(lat, samples.u[i], samples.v[i]);
            level_worst = std::max(level_worst, double(std::abs(left[i])));
        }
        if (level > 0 && limits.least_gain > 0.0 && level_worst > (1.0 - limits.least_gain) * worst)
            break;
        std::swap(residual, left);
        worst = level_worst;
        out.levels.push_back(std::move(lat));
        if (worst <= limits.tolerance) break;
    }
    out.collapsed = scale_detail(out.levels, {});
    return out;
}

}  // namespace sweepskin::baker
