// Penalized least squares on a B-spline lattice (Eilers, Marx 1996; Eilers, Currie, Durbán 2006):
// the normal equations of the samples' misfit plus a difference penalty on the control values,
// solved by sparse LDL^T (Eigen). Unlike MBA's local averaging (mba.cpp), every control value
// is fitted to all the samples its patch reaches at once, so a lattice no denser than the data
// reproduces it about as well as MBA does with many times the control values.
#include "lattice_fit.h"

#include <cmath>
#include <initializer_list>
#include <utility>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace sweepskin::baker {
namespace {

// Two control values interact when within 3 rows and 3 columns of each other: the normal matrix
// is held as a 7 x 7 band per control value while samples are added, so a million samples cost
// no more memory than a few.
constexpr int kReach = 3, kBand = 2 * kReach + 1;

}  // namespace

Lattice fit_least_squares(const LatticeSamples& samples, const std::vector<float>& values,
                          uint32_t columns, uint32_t cells, double smoothness) {
    Lattice lat;
    lat.columns = columns;
    lat.cells = cells;
    const size_t m = columns, count = lat.rows() * m;
    lat.control.assign(count, 0.0f);
    std::vector<double> band(count * kBand * kBand, 0.0), rhs(count, 0.0);
    float bu[4], bv[4];
    for (size_t i = 0; i < values.size(); ++i) {
        const LatticeCoordinate c = locate(lat, samples.u[i], samples.v[i]);
        bspline_basis(c.s, bu);
        bspline_basis(c.t, bv);
        for (int l = 0; l < 4; ++l)
            for (int k = 0; k < 4; ++k) {
                const double w = double(bu[k]) * double(bv[l]);
                const size_t at = (c.row + l) * m + (c.column + m + k - 1) % m;
                rhs[at] += w * double(values[i]);
                double* row = &band[at * kBand * kBand];
                for (int l2 = 0; l2 < 4; ++l2)
                    for (int k2 = 0; k2 < 4; ++k2)
                        row[(l2 - l + kReach) * kBand + (k2 - k + kReach)] +=
                            w * double(bu[k2]) * double(bv[l2]);
            }
    }
    std::vector<Eigen::Triplet<double>> normal;
    double misfit_trace = 0.0;
    for (size_t at = 0; at < count; ++at) {
        const long row = long(at / m), column = long(at % m);
        for (int dr = -kReach; dr <= kReach; ++dr)
            for (int dc = -kReach; dc <= kReach; ++dc) {
                const double w = band[at * kBand * kBand + (dr + kReach) * kBand + dc + kReach];
                if (w == 0.0) continue;
                const size_t other =
                    size_t(row + dr) * m + size_t((column + dc + long(m)) % long(m));
                normal.emplace_back(int(at), int(other), w);
                if (dr == 0 && dc == 0) misfit_trace += w;
            }
    }
    if (misfit_trace == 0.0) return lat;  // no samples: nothing to fit

    // Thin-plate energy on the control grid: second differences around (periodic), along, and
    // across (the mixed term, twice weighted).
    std::vector<Eigen::Triplet<double>> differences;
    int next = 0;
    const auto difference = [&](std::initializer_list<std::pair<size_t, double>> terms) {
        for (const auto& [index, weight] : terms)
            differences.emplace_back(next, int(index), weight);
        ++next;
    };
    const size_t rows = lat.rows();
    for (size_t r = 0; r < rows; ++r)
        for (size_t i = 0; i < m; ++i) {
            const size_t here = r * m + i, right = r * m + (i + 1) % m,
                         left = r * m + (i + m - 1) % m;
            difference({{left, 1.0}, {here, -2.0}, {right, 1.0}});
            if (r > 0 && r + 1 < rows) difference({{here - m, 1.0}, {here, -2.0}, {here + m, 1.0}});
            if (r + 1 < rows) {
                const double s = std::sqrt(2.0);
                difference({{here, s}, {right, -s}, {here + m, -s}, {right + m, s}});
            }
        }
    Eigen::SparseMatrix<double> d(next, Eigen::Index(count));
    d.setFromTriplets(differences.begin(), differences.end());
    const Eigen::SparseMatrix<double> penalty = d.transpose() * d;
    double penalty_trace = 0.0;
    for (int k = 0; k < penalty.outerSize(); ++k) penalty_trace += penalty.coeff(k, k);

    // The penalty spares values linear along the limb; a ridge far below both terms pins them
    // where the samples do not (a layer of one ring).
    for (size_t at = 0; at < count; ++at)
        normal.emplace_back(int(at), int(at), 1e-9 * misfit_trace / double(count));
    const int size = int(count);
    Eigen::SparseMatrix<double> system(size, size);
    system.setFromTriplets(normal.begin(), normal.end());
    system += (smoothness * misfit_trace / penalty_trace) * penalty;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
    const Eigen::VectorXd x =
        solver.solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), Eigen::Index(count)));
    if (solver.info() != Eigen::Success) return lat;  // the system is positive definite: never
    for (size_t i = 0; i < count; ++i) lat.control[i] = float(x[Eigen::Index(i)]);
    return lat;
}

}  // namespace sweepskin::baker
