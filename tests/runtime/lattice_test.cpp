#include "sweepskin/lattice.h"
#include "sweepskin/lattice_evaluator.h"
#include "sweepskin/spline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sweepskin {
namespace {

Lattice random_lattice(uint32_t columns, uint32_t cells, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    Lattice l;
    l.columns = columns;
    l.cells = cells;
    l.control.resize(l.rows() * columns);
    for (float& c : l.control) c = u(rng);
    return l;
}

TEST(Lattice, BasisIsAPartitionOfUnity) {
    for (float t : {0.0f, 0.25f, 0.5f, 0.9f, 1.0f}) {
        float b[4];
        bspline_basis(t, b);
        EXPECT_NEAR(b[0] + b[1] + b[2] + b[3], 1.0f, 1e-6f);
    }
    Lattice flat = random_lattice(5, 3, 1);
    for (float& c : flat.control) c = 2.5f;
    EXPECT_NEAR(evaluate(flat, 0.37f, 0.61f), 2.5f, 1e-6f);
}

TEST(Lattice, PeriodicInUAndClampedInV) {
    const Lattice l = random_lattice(7, 4, 2);
    EXPECT_NEAR(evaluate(l, 0.2f, 0.3f), evaluate(l, 1.2f, 0.3f), 1e-5f);
    EXPECT_NEAR(evaluate(l, 0.2f, 0.3f), evaluate(l, -0.8f, 0.3f), 1e-5f);
    // Continuous across the seam u = 0 = 1.
    EXPECT_NEAR(evaluate(l, 1e-4f, 0.5f), evaluate(l, 1.0f - 1e-4f, 0.5f), 2e-3f);
    EXPECT_NEAR(evaluate(l, 0.5f, -3.0f), evaluate(l, 0.5f, 0.0f), 1e-6f);
}

TEST(Lattice, RefinementKeepsTheFunction) {
    const Lattice coarse = random_lattice(6, 3, 3);
    const Lattice fine = refine(coarse);
    ASSERT_TRUE(fine.valid());
    EXPECT_EQ(fine.columns, 12u);
    EXPECT_EQ(fine.cells, 6u);
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u01(0, 1);
    for (int i = 0; i < 200; ++i) {
        const float u = u01(rng), v = u01(rng);
        EXPECT_NEAR(evaluate(coarse, u, v), evaluate(fine, u, v), 1e-5f) << u << "," << v;
    }
}

TEST(Spline, InterpolatesWithContinuousSecondDerivative) {
    const CubicSpline s = make_natural_spline({0, 1, 2.5f, 3, 5}, {1, 3, 2, 2.5f, 0});
    for (size_t i = 0; i < s.knots.size(); ++i) EXPECT_NEAR(s(s.knots[i]), s.values[i], 1e-6f);
    const float h = 1e-2f;
    for (size_t i = 1; i + 1 < s.knots.size(); ++i) {
        const float x = s.knots[i];
        const float left = (s(x) - 2 * s(x - h) + s(x - 2 * h)) / (h * h);
        const float right = (s(x + 2 * h) - 2 * s(x + h) + s(x)) / (h * h);
        EXPECT_NEAR(left, right, 0.2f) << "knot " << i;
    }
    EXPECT_FLOAT_EQ(s(-1.0f), 1.0f);  // constant outside
    const CubicSpline line = make_natural_spline({0, 1, 2, 4}, {0, 2, 4, 8});
    EXPECT_NEAR(line(3.0f), 6.0f, 1e-5f);
}

// docs/design.md §5: OpenSubdiv's patches on the quad ring are exactly the lattice's B-spline.
TEST(LatticeEvaluator, OpenSubdivMatchesTheLattice) {
    for (auto [columns, cells] : {std::pair{4u, 1u}, std::pair{7u, 3u}, std::pair{16u, 24u}}) {
        const Lattice l = random_lattice(columns, cells, columns * 31 + cells);
        LatticePoints points;
        std::mt19937 rng(columns);
        std::uniform_real_distribution<float> u01(0, 1);
        for (int i = 0; i < 500; ++i) points.u.push_back(u01(rng)), points.v.push_back(u01(rng));
        points.u.insert(points.u.end(), {0.0f, 0.999999f, 0.5f}),
            points.v.insert(points.v.end(), {0.0f, 1.0f, 1.0f});
        std::string error;
        const auto evaluator = LatticeEvaluator::create(columns, cells, points, &error);
        ASSERT_TRUE(evaluator) << error;
        EXPECT_EQ(evaluator->patch_count(), size_t(columns) * cells);
        std::vector<float> out(points.u.size());
        ASSERT_TRUE(evaluator->evaluate(l, out));
        for (size_t i = 0; i < out.size(); ++i)
            ASSERT_NEAR(out[i], evaluate(l, points.u[i], points.v[i]), 1e-5f)
                << columns << "x" << cells << " at " << i;
        const Lattice other = random_lattice(columns + 1, cells, 1);
        EXPECT_FALSE(evaluator->evaluate(other, out));
    }
}

TEST(LatticeEvaluator, DetailScalingWeighsEachLevel) {
    const std::vector<Lattice> levels = {random_lattice(4, 2, 1), random_lattice(8, 4, 2),
                                         random_lattice(16, 8, 3)};
    const std::vector<float> ones(3, 1.0f), coarse_only = {1.0f, 0.0f, 0.0f},
                                            doubled_fine = {1.0f, 1.0f, 2.0f};
    const Lattice all = scale_detail(levels, ones), coarse = scale_detail(levels, coarse_only);
    const Lattice more = scale_detail(levels, doubled_fine);
    ASSERT_TRUE(all.valid());
    EXPECT_EQ(all.columns, 16u);
    for (float u : {0.1f, 0.45f, 0.8f})
        for (float v : {0.2f, 0.7f}) {
            const float sum =
                evaluate(levels[0], u, v) + evaluate(levels[1], u, v) + evaluate(levels[2], u, v);
            EXPECT_NEAR(evaluate(all, u, v), sum, 1e-5f);
            EXPECT_NEAR(evaluate(coarse, u, v), evaluate(levels[0], u, v), 1e-5f);
            EXPECT_NEAR(evaluate(more, u, v), sum + evaluate(levels[2], u, v), 1e-5f);
        }
}

}  // namespace
}  // namespace sweepskin
