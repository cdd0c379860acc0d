// Uniform cubic B-spline lattices (Lee, Wolberg, Shin, "Scattered Data Interpolation with
// Multilevel B-Splines", IEEE TVCG 3(3), 1997), periodic in u.
#include "sweepskin/lattice.h"

#include <algorithm>
#include <cmath>

namespace sweepskin {

void bspline_basis(float t, float out[4]) {
    const float t2 = t * t, t3 = t2 * t, it = 1.0f - t;
    out[0] = it * it * it / 6.0f;
    out[1] = (3.0f * t3 - 6.0f * t2 + 4.0f) / 6.0f;
    out[2] = (-3.0f * t3 + 3.0f * t2 + 3.0f * t + 1.0f) / 6.0f;
    out[3] = t3 / 6.0f;
}

LatticeCoordinate locate(const Lattice& lattice, float u, float v) {
    const float x = (u - std::floor(u)) * float(lattice.columns);
    const float y = std::clamp(v, 0.0f, 1.0f) * float(lattice.cells);
    LatticeCoordinate c;
    c.column = std::min(uint32_t(x), lattice.columns - 1);
    c.row = std::min(uint32_t(y), lattice.cells - 1);
    c.s = x - float(c.column);
    c.t = y - float(c.row);
    return c;
}

float evaluate(const Lattice& lattice, float u, float v) {
    const LatticeCoordinate c = locate(lattice, u, v);
    float bu[4], bv[4];
    bspline_basis(c.s, bu);
    bspline_basis(c.t, bv);
    const uint32_t m = lattice.columns;
    float sum = 0.0f;
    for (int l = 0; l < 4; ++l) {
        const float* row = &lattice.control[(c.row + l) * m];
        float r = 0.0f;
        for (int k = 0; k < 4; ++k) r += bu[k] * row[(c.column + m + k - 1) % m];
        sum += bv[l] * r;
    }
    return sum;
}

Lattice quantize(Lattice lattice) {
    float largest = 0.0f;
    for (float c : lattice.control) largest = std::max(largest, std::abs(c));
    // A step that still holds every value is kept: recomputed from values already rounded it
    // could differ in the last bit and move every value again.
    if (!(lattice.step > 0.0f && largest <= 32767.0f * lattice.step)) {
        lattice.step = largest / 32767.0f;
        if (lattice.step == 0.0f) lattice.step = 1.0f;  // all zero: any step holds them
    }
    for (float& c : lattice.control) c = float(std::lround(c / lattice.step)) * lattice.step;
    return lattice;
}

Lattice refine(const Lattice& lattice) {
    const uint32_t m = lattice.columns;
    Lattice fine;
    fine.columns = 2 * m;
    fine.cells = 2 * lattice.cells;
    // Refine along u (periodic): column j sits on knot j.
    std::vector<float> wide(lattice.rows() * fine.columns);
    for (size_t r = 0; r < lattice.rows(); ++r)
        for (uint32_t j = 0; j < m; ++j) {
            const float prev = lattice.at(r, (j + m - 1) % m), here = lattice.at(r, j),
                        next = lattice.at(r, (j + 1) % m);
            wide[r * fine.columns + 2 * j] = (prev + 6.0f * here + next) / 8.0f;
            wide[r * fine.columns + 2 * j + 1] = (here + next) / 2.0f;
        }
    // Refine along v (open): row r sits on knot r - 1; fine row r' on fine knot r' - 1.
    fine.control.resize(fine.rows() * fine.columns);
    for (size_t fr = 0; fr < fine.rows(); ++fr) {
        const long knot = long(fr) - 1;  // in fine units
        for (uint32_t j = 0; j < fine.columns; ++j) {
            auto old = [&](long k) { return wide[size_t(k + 1) * fine.columns + j]; };
            const long k = knot >= 0 ? knot / 2 : -1;  // old knot at or below
            fine.at(fr, j) = knot % 2 == 0 ? (old(k - 1) + 6.0f * old(k) + old(k + 1)) / 8.0f
                                           : (old(k) + old(k + 1)) / 2.0f;
        }
    }
    return fine;
}

}  // namespace sweepskin
