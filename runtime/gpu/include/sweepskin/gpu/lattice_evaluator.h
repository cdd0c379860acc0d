// Live displacement lattices on the GPU: D(u, v) of a fixed set of points re-evaluated whenever
// the control values change (editing, animated detail), by OpenSubdiv's GL compute evaluator.
// The periodic lattice is OpenSubdiv's quad-ring control mesh (docs/design.md §5: vertex r *
// columns + i, Catmull-Clark, VTX_BOUNDARY_NONE, adaptive refinement), whose patch table holds
// exactly one regular bicubic B-spline patch per lattice cell, so the values are those of
// sweepskin::evaluate up to float rounding. gpu::Deformer evaluates a baked character's lattices
// with it when it is made and whenever their detail weights change.
//
// GL state: as for Deformer, the creating context must be current for every call and when the
// evaluator is destroyed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sweepskin/export.h"
#include "sweepskin/lattice.h"
#include "sweepskin/lattice_evaluator.h"

namespace sweepskin::gpu {

class SWEEPSKIN_GPU_API LatticeEvaluator {
  public:
    LatticeEvaluator();
    LatticeEvaluator(LatticeEvaluator&& other) noexcept;
    LatticeEvaluator& operator=(LatticeEvaluator&& other) noexcept;
    ~LatticeEvaluator();

    // The topology of lattices of `columns` x `cells` cells (columns >= 3, cells >= 1) and the
    // points to evaluate them at, u wrapping and v clamped to [0, 1] as in sweepskin::evaluate:
    // the GPU twin of sweepskin::LatticeEvaluator::create. On failure returns false with one
    // sentence in `error`.
    static bool create(uint32_t columns, uint32_t cells, const LatticePoints& points,
                       LatticeEvaluator* out, std::string* error);

    // Uploads `lattice`'s control values and writes D(u, v) of every point into
    // output_buffer(). Returns false, doing nothing, when the lattice's size differs from the
    // one given to create(). Never allocates on the CPU side.
    bool evaluate(const Lattice& lattice);
    // The same, into `buffer` (a GL buffer of at least first + point_count() floats) from float
    // `first` on, for a caller that gathers several lattices' values in one buffer.
    bool evaluate(const Lattice& lattice, uint32_t buffer, size_t first);

    // The GL buffer name of the values: point_count() GL_FLOATs, tightly packed.
    uint32_t output_buffer() const;
    size_t point_count() const;
    // Copies the values back (for tests and tools; allocates and waits for the GPU).
    bool read_back(std::vector<float>* values) const;

  private:
    struct Impl;  // OpenSubdiv's tables and the GL objects, kept out of this header
    std::unique_ptr<Impl> impl_;
};

}  // namespace sweepskin::gpu
