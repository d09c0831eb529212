// The sparse rank path (volume/sparse_rank.h) against matrices with known singular values, and
// against the dense SVD (the reference) on every experiment size where both run.
#include "volume/dof.h"
#include "volume/sparse_rank.h"

#include "common/error.h"
#include "mesh/circular_nets.h"
#include "support/nets.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

using namespace dupin;

namespace {

PolygonMesh grid(CircularNetKind kind, int m, int n) {
  return test::quarterGrid(kind, m, n);
}
PolygonMesh ring(int m, int n) {
  return test::hyperboloidRing(m, n);
}

/// J = Q1 diag(s) Q2 with block-diagonal random rotations Q1 (rows) and Q2 (columns) in 3×3
/// blocks: sparse, with the singular values s exactly (up to rounding).
Eigen::SparseMatrix<double> knownSpectrum(const std::vector<double>& s, unsigned seed) {
  const int n = static_cast<int>(s.size());
  test::Rng rng(seed);
  Eigen::MatrixXd block;
  std::vector<Eigen::Triplet<double>> q1, d, q2;
  for (int b = 0; b < n; b += 3) {
    const int w = std::min(3, n - b);
    const Eigen::Matrix3d r1 = rng.rotation(), r2 = rng.rotation();
    for (int i = 0; i < w; ++i)
      for (int j = 0; j < w; ++j) {
        // Rotations of the first w coordinates only (w < 3 at the end: a permutation-free identity).
        q1.emplace_back(b + i, b + j, w == 3 ? r1(i, j) : (i == j ? 1.0 : 0.0));
        q2.emplace_back(b + i, b + j, w == 3 ? r2(i, j) : (i == j ? 1.0 : 0.0));
      }
  }
  // The column rotation acts on a shifted block structure, so that J is not block diagonal.
  Eigen::SparseMatrix<double> a(n, n), c(n, n), shift(n, n), diag(n, n);
  a.setFromTriplets(q1.begin(), q1.end());
  c.setFromTriplets(q2.begin(), q2.end());
  std::vector<Eigen::Triplet<double>> p, dd;
  for (int i = 0; i < n; ++i) {
    p.emplace_back(i, (i + 1) % n, 1.0);
    dd.emplace_back(i, i, s[i]);
  }
  shift.setFromTriplets(p.begin(), p.end());
  diag.setFromTriplets(dd.begin(), dd.end());
  const Eigen::SparseMatrix<double> shifted = Eigen::SparseMatrix<double>(shift.transpose()) * c * shift;
  return Eigen::SparseMatrix<double>(a * diag * shifted);
}

/// Same rank, the same singular values just above the gap (relative 1e-6), both kernels below
/// the threshold, the same sigma_max, a clear gap on both.
void expectAgreement(const std::function<DofResult(const DofOptions&)>& experiment, const std::string& where) {
  DofOptions dense, sparse;
  dense.method = DofMethod::Dense;
  sparse.method = DofMethod::Sparse;
  const DofResult d = experiment(dense), s = experiment(sparse);
  ASSERT_EQ(d.method, "dense SVD") << where;
  ASSERT_EQ(s.method, "sparse") << where;
  EXPECT_EQ(s.unknowns, d.unknowns) << where;
  EXPECT_EQ(s.rank, d.rank) << where;
  EXPECT_EQ(s.dof, d.dof) << where;
  EXPECT_TRUE(s.converged) << where;
  EXPECT_NEAR(s.sigmaMax, d.sigmaMax, 1e-9 * d.sigmaMax) << where;
  for (int k = std::max(1, d.rank - 2); k <= d.rank; ++k) {
    ASSERT_FALSE(std::isnan(s.sigma(k))) << where << " sigma_" << k;
    EXPECT_NEAR(s.sigma(k), d.sigma(k), 1e-6 * d.sigma(k)) << where << " sigma_" << k;
  }
  for (int k = d.rank + 1; k <= d.unknowns; ++k) {
    EXPECT_LE(s.sigma(k), d.threshold * d.sigmaMax) << where << " sigma_" << k;
    EXPECT_LE(d.sigma(k), d.threshold * d.sigmaMax) << where << " sigma_" << k;
  }
  EXPECT_GT(s.gap, 1e4) << where;
  EXPECT_EQ(s.largestGapRank, s.rank) << where;
  EXPECT_LT(s.residual, 1e-12) << where;
}

} // namespace

TEST(SparseRank, KnownSpectrumWithALargeKernel) {
  // 240 unknowns, 90 of them in the kernel: more than the first block (kernelHint 0) holds, so the
  // block must grow. Nonzero singular values spread over 1e-5 .. 1.
  std::vector<double> s(240);
  for (int i = 0; i < 240; ++i) s[i] = i % 8 < 3 ? 0.0 : std::pow(10.0, -5.0 * (i % 37) / 36.0);
  const int zeros = static_cast<int>(std::count(s.begin(), s.end(), 0.0));
  ASSERT_EQ(zeros, 90);
  const Eigen::SparseMatrix<double> j = knownSpectrum(s, 3);
  SparseRankOptions options;
  options.wantKernel = true;
  const SparseSpectrum spectrum = smallestSingularValues(j, options);
  EXPECT_TRUE(spectrum.converged);
  EXPECT_EQ(spectrum.kernelDimension, zeros);
  EXPECT_NEAR(spectrum.sigmaMax, 1.0, 1e-10);
  std::vector<double> sorted = s;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  ASSERT_GT(spectrum.values.size(), static_cast<size_t>(zeros));
  EXPECT_EQ(spectrum.first + static_cast<int>(spectrum.values.size()), 240);
  for (size_t i = 0; i < spectrum.values.size(); ++i) {
    const double exact = sorted[spectrum.first + i];
    if (exact == 0.0)
      EXPECT_LT(spectrum.values[i], 1e-11); // three orders below the threshold 1e-8
    else
      EXPECT_NEAR(spectrum.values[i], exact, 1e-8 * exact) << i;
  }
  // The kernel basis: orthonormal, and J maps it to (numerically) zero.
  ASSERT_EQ(spectrum.kernel.cols(), zeros);
  EXPECT_LT((spectrum.kernel.transpose() * spectrum.kernel - Eigen::MatrixXd::Identity(zeros, zeros)).norm(), 1e-10);
  EXPECT_LT((j * spectrum.kernel).norm(), 1e-10);
}

TEST(SparseRank, WideMatrixCountsTheMissingRows) {
  // 20 × 50: at least 30 zero singular values among the 50 (sigma_i = 0 for i > 20).
  test::Rng rng(11);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < 20; ++i)
    for (int k = 0; k < 4; ++k) t.emplace_back(i, rng.integer(0, 49), rng.normal());
  for (int i = 0; i < 20; ++i) t.emplace_back(i, i, 3.0); // full row rank
  Eigen::SparseMatrix<double> j(20, 50);
  j.setFromTriplets(t.begin(), t.end());
  const DofResult sparse = dofFromSparseJacobian(j, 1e-8);
  const DofResult dense = dofFromJacobian(Eigen::MatrixXd(j), 1e-8);
  EXPECT_EQ(dense.rank, 20);
  EXPECT_EQ(sparse.rank, 20);
  EXPECT_EQ(sparse.dof, 30);
  EXPECT_NEAR(sparse.sigma(20), dense.sigma(20), 1e-9 * dense.sigma(20));
}

TEST(DofSparse, AgreesWithTheDenseSvdOnGrids) {
  for (auto kind : {CircularNetKind::Cyclide, CircularNetKind::Dome, CircularNetKind::Torus})
    for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {3, 2}, {5, 5}, {7, 4}, {12, 12}}) {
      const PolygonMesh mesh = grid(kind, m, n);
      expectAgreement([&](const DofOptions& o) { return layerDof(mesh, 1, o); },
                      toString(kind) + " " + std::to_string(m) + "x" + std::to_string(n));
    }
  const PolygonMesh mesh = grid(CircularNetKind::Cyclide, 4, 3);
  expectAgreement([&](const DofOptions& o) { return layerDof(mesh, 2, o); }, "two layers 4x3");
}

TEST(DofSparse, AgreesWithTheDenseSvdOnRingsFansAndCas) {
  for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 5}, {3, 11}, {5, 12}}) {
    const PolygonMesh mesh = ring(m, n);
    expectAgreement([&](const DofOptions& o) { return layerDof(mesh, 1, o); },
                    "ring " + std::to_string(m) + "x" + std::to_string(n));
  }
  for (int k : {3, 5, 6}) {
    const PolygonMesh fan = test::kiteFan(k);
    expectAgreement([&](const DofOptions& o) { return layerDof(fan, 1, o); }, "kite fan " + std::to_string(k));
  }
  const PolygonMesh fan = test::kiteFan(5);
  expectAgreement([&](const DofOptions& o) { return cyclidicCasDof(fan, o); }, "cyclidic CAS, kite fan 5");
  const PolygonMesh mesh = grid(CircularNetKind::Cyclide, 5, 4);
  expectAgreement([&](const DofOptions& o) { return cyclidicCasDof(mesh, o); }, "cyclidic CAS 5x4");
  expectAgreement([&](const DofOptions& o) { return orthogonalCasDof(mesh, o); }, "orthogonal CAS 5x4");
  expectAgreement([&](const DofOptions& o) { return cyclidicCasDof(ring(3, 11), o); }, "cyclidic CAS ring 3x11");
}

TEST(DofDenseReference, CyclideOwnFramesGiveThreePlusMPlusN) {
  // At the cyclide's own CAS (flow-circle start frames on a cyclide net) the orthogonal-CAS count is
  // 3 + m + n like elsewhere on the family of cyclidic CAS; Eigen 3.4's BDCSVD returned two spurious
  // singular values near 5e-8 here (dropping a double 0.595), so the dense count once read 7 on 3x2.
  for (auto [m, n] : std::vector<std::pair<int, int>>{{3, 2}, {2, 3}, {4, 2}, {5, 4}}) {
    const PolygonMesh mesh = grid(CircularNetKind::Cyclide, m, n);
    expectAgreement(
        [&](const DofOptions& o) {
          DofOptions own = o;
          own.cyclideFrames = true;
          return orthogonalCasDof(mesh, own);
        },
        "orthogonal CAS at the cyclide's frames " + std::to_string(m) + "x" + std::to_string(n));
    DofOptions own;
    own.cyclideFrames = true;
    EXPECT_EQ(orthogonalCasDof(mesh, own).dof, 3 + m + n);
  }
}

TEST(DofSparse, GenericPointsOnTheSparsePath) {
  // --generic and --generic-base walk along kernel directions and project back; on the sparse path
  // both come from sparse factorizations. The count must stay 3 + m + n (paper §5).
  DofOptions options;
  options.method = DofMethod::Sparse;
  options.genericStep = 0.05;
  expectAgreement(
      [&](const DofOptions& o) {
        DofOptions g = o;
        g.genericStep = 0.0;
        return layerDof(grid(CircularNetKind::Torus, 6, 5), 1, g);
      },
      "torus 6x5");
  const DofResult generic = layerDof(grid(CircularNetKind::Torus, 6, 5), 1, options);
  EXPECT_EQ(generic.dof, 3 + 6 + 5);
  EXPECT_LT(generic.residual, 1e-12);
  options.genericStep = 0.0;
  options.genericBase = true;
  const DofResult base = layerDof(grid(CircularNetKind::Torus, 6, 5), 1, options);
  EXPECT_EQ(base.dof, 3 + 6 + 5);
  EXPECT_LT(base.residual, 1e-12);
  EXPECT_GT(base.gap, 1e4);
}

TEST(DofSparse, TooLargeIsASizeError) {
  DofOptions small;
  small.maxUnknowns = 100;
  EXPECT_THROW(layerDof(grid(CircularNetKind::Dome, 8, 8), 1, small), DofSizeError);
  DofOptions dense;
  dense.method = DofMethod::Dense;
  // 3 · 47 · 47 = 6627 unknowns > the dense limit 6000, refused before any work.
  EXPECT_THROW(layerDof(grid(CircularNetKind::Dome, 46, 46), 1, dense), DofSizeError);
}
