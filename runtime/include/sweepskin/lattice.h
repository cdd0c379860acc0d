// Uniform bicubic B-spline lattices around a limb: periodic in u (around), open in v (along).
// A lattice of `columns` x `cells` cells has columns x (cells + 3) control values; cell (i, j)
// is shaped by columns i-1..i+2 (mod columns) and rows j..j+3 (Lee, Wolberg, Shin 1997, with
// the u direction wrapped). OpenSubdiv evaluates the same function exactly (see docs/design.md §5).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sweepskin/export.h"

namespace sweepskin {

struct Lattice {
    uint32_t columns = 0;        // cells (and control columns) around, >= 3
    uint32_t cells = 0;          // cells along, >= 1
    std::vector<float> control;  // (cells + 3) rows of `columns` values, row-major
    // > 0: every control value is a whole multiple of `step` within 32767 steps of zero, so the
    // asset stores it in 16 bits exactly (quantize); 0: any float.
    float step = 0.0f;

    size_t rows() const { return size_t(cells) + 3; }
    float& at(size_t row, size_t column) { return control[row * columns + column]; }
    float at(size_t row, size_t column) const { return control[row * columns + column]; }
    bool valid() const { return columns >= 3 && cells >= 1 && control.size() == rows() * columns; }
};

// The uniform cubic B-spline basis at t in [0, 1]: B0 = (1-t)^3/6 ... B3 = t^3/6.
SWEEPSKIN_RUNTIME_API void bspline_basis(float t, float out[4]);

// The lattice's function at (u, v): u wraps (any real), v is clamped to [0, 1].
SWEEPSKIN_RUNTIME_API float evaluate(const Lattice& lattice, float u, float v);

// Cell and local coordinates of (u, v): column i, row j, and s, t in [0, 1).
struct LatticeCoordinate {
    uint32_t column, row;
    float s, t;
};
SWEEPSKIN_RUNTIME_API LatticeCoordinate locate(const Lattice& lattice, float u, float v);

// The lattice with each control value rounded to the nearest whole multiple of
// step = max |control| / 32767 (16 bits with a per-lattice scale): no value moves by more than
// step / 2, and quantizing again changes nothing.
SWEEPSKIN_RUNTIME_API Lattice quantize(Lattice lattice);

// The same function on a lattice with twice the cells in each direction (exact B-spline
// refinement: masks (1, 6, 1)/8 at old knots and (1, 1)/2 at midpoints).
SWEEPSKIN_RUNTIME_API Lattice refine(const Lattice& lattice);

}  // namespace sweepskin
