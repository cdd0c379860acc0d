// Displacement lattices evaluated through OpenSubdiv (docs/design.md §5): a periodic lattice of M
// columns and N + 3 rows is a quad-ring control mesh whose Catmull-Clark limit surface, refined
// adaptively with no boundary interpolation, is exactly the lattice's bicubic B-spline. This is
// the path for live lattices (edited, or detail scaled per level); a lattice that does not change
// is evaluated once per vertex and cached (sweep_deformer.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sweepskin/export.h"
#include "sweepskin/lattice.h"
#include "sweepskin/span.h"

namespace sweepskin {

// Points at which a lattice's function is wanted, located once on the patches.
struct LatticePoints {
    std::vector<float> u, v;
};

class SWEEPSKIN_RUNTIME_API LatticeEvaluator {
  public:
    // Builds the patch table for lattices of this size and locates `points` on it. Returns null
    // and sets `error` if OpenSubdiv does not give one regular patch per cell.
    static std::unique_ptr<LatticeEvaluator> create(uint32_t columns, uint32_t cells,
                                                    const LatticePoints& points,
                                                    std::string* error);
    ~LatticeEvaluator();

    // The function of `lattice` (of the size given to create) at every point, into `out`
    // (points.u.size() values). No allocation; false if the sizes do not match.
    bool evaluate(const Lattice& lattice, Span<float> out) const;

    size_t patch_count() const;

  private:
    LatticeEvaluator();
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// A layer's lattice with each level's detail scaled: the sum over levels of weights[l] times
// level l, refined to the finest level (the paper's multi-resolution editing). Weights of 1
// give the collapsed lattice. Allocates; call it when the weights change, not per frame.
SWEEPSKIN_RUNTIME_API Lattice scale_detail(const std::vector<Lattice>& levels,
                                           Span<const float> weights);

}  // namespace sweepskin
