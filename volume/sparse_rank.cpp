#include "volume/sparse_rank.h"

#include "common/error.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace dupin {

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

/// Largest eigenvalue of the symmetric positive semidefinite matrix A (Lanczos, Spectra).
double largestEigenvalue(const SparseMatrix& a) {
  const Eigen::Index n = a.rows();
  if (n < 8) return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(a)).eigenvalues().maxCoeff();
  Spectra::SparseSymMatProd<double> op(a);
  Spectra::SymEigsSolver<Spectra::SparseSymMatProd<double>> eigs(op, 1, std::min<Eigen::Index>(n, 24));
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-8);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw ComputationError("sparse rank: the Lanczos iteration for sigma_max did not converge");
  return eigs.eigenvalues()[0];
}

/// Orthonormal basis of the columns of v (Householder QR; v has full column rank in practice).
void orthonormalize(Eigen::MatrixXd& v) {
  const Eigen::Index n = v.rows(), k = v.cols();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(v);
  v.setIdentity(n, k);
  v.applyOnTheLeft(qr.householderQ());
}

/// |J v_i| for every column v_i of v, computed from J (in column chunks, to bound memory).
Eigen::VectorXd columnNorms(const SparseMatrix& j, const Eigen::MatrixXd& v) {
  Eigen::VectorXd norms(v.cols());
  const Eigen::Index chunk = 64;
  for (Eigen::Index c = 0; c < v.cols(); c += chunk) {
    const Eigen::Index w = std::min(chunk, v.cols() - c);
    const Eigen::MatrixXd b = j * v.middleCols(c, w);
    norms.segment(c, w) = b.colwise().norm().transpose();
  }
  return norms;
}

Eigen::MatrixXd randomBlock(Eigen::Index n, Eigen::Index k, std::mt19937_64& gen) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd v(n, k);
  for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = normal(gen);
  return v;
}

} // namespace

SparseSpectrum smallestSingularValues(const SparseMatrix& jacobian, const SparseRankOptions& options) {
  const Eigen::Index n = jacobian.cols();
  SparseSpectrum out;
  if (n == 0) return out;
  const SparseMatrix a = (jacobian.transpose() * jacobian).pruned();
  const double lambdaMax = std::max(0.0, largestEigenvalue(a));
  out.sigmaMax = std::sqrt(lambdaMax);
  if (lambdaMax == 0.0) {
    out.values.assign(n, 0.0);
    out.kernelDimension = static_cast<int>(n);
    out.converged = true;
    if (options.wantKernel) out.kernel = Eigen::MatrixXd::Identity(n, n);
    return out;
  }
  const double zero = options.threshold * out.sigmaMax;

  // JᵀJ + delta I is positive definite; its inverse maps the kernel of J to 1/delta, sigma_i to
  // 1/(sigma_i^2 + delta), so block inverse iteration finds the kernel and the smallest sigma_i.
  Eigen::CholmodSupernodalLLT<SparseMatrix> cholesky;
  cholesky.setShift(options.relativeShift * lambdaMax);
  cholesky.compute(a);
  if (cholesky.info() != Eigen::Success)
    throw ComputationError("sparse rank: the Cholesky factorization of the shifted normal matrix failed");

  std::mt19937_64 gen(options.seed);
  const int margin = std::max(2, options.margin);
  const int report = std::max(1, margin / 2); // converged values reported above the kernel
  Eigen::Index k = std::min<Eigen::Index>(n, std::max(options.kernelHint, 0) + margin + 4);
  Eigen::MatrixXd v = randomBlock(n, k, gen);
  orthonormalize(v);
  // Phase 1: the whole block, until it holds the kernel (stable count over two iterations, or a
  // clear separation, with `margin` nonzero values above it). Phase 2: the kernel vectors are locked (they are
  // converged to rounding level: each iteration shrinks their components outside the kernel by delta / (sigma_r^2 +
  // delta)), and only the block above them iterates until the values reported above the gap are stable.
  Eigen::VectorXd norms, previous;
  int previousKernel = -1, kernel = 0;
  bool locked = false;
  Eigen::MatrixXd u; // phase 2: the unlocked columns
  for (out.iterations = 1; out.iterations <= options.maxIterations; ++out.iterations) {
    Eigen::MatrixXd& block = locked ? u : v;
    block = cholesky.solve(block);
    // From the random start, a second solve before orthonormalizing: components along sigma_i^2 >>
    // delta shrink by (delta / sigma_i^2)^2, those near the gap stay well above rounding level.
    if (out.iterations == 1) block = cholesky.solve(block);
    if (locked) { // keep the block orthogonal to the locked kernel (twice is enough)
      const auto k0 = v.leftCols(kernel);
      for (int pass = 0; pass < 2; ++pass) block -= k0 * (k0.transpose() * block);
    }
    orthonormalize(block);
    // Rayleigh–Ritz on JᵀJ restricted to the block (ascending Ritz values), then the norms |J v_i|
    // of the Ritz vectors from J itself.
    const Eigen::MatrixXd ab = a * block;
    const Eigen::MatrixXd g = block.transpose() * ab;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(g);
    block = block * eig.eigenvectors();
    const Eigen::VectorXd blockNorms = columnNorms(jacobian, block);
    if (locked) {
      v.rightCols(k - kernel) = u;
      norms.tail(k - kernel) = blockNorms;
    } else {
      norms = blockNorms;
      kernel = 0;
      for (Eigen::Index i = 0; i < k; ++i)
        if (norms[i] <= zero) ++kernel;
      if (kernel + margin > k && k < n) { // the block may not hold the whole kernel: grow it
        const Eigen::Index grown = std::min<Eigen::Index>(n, kernel + 2 * margin + k / 2);
        Eigen::MatrixXd w(n, grown);
        w << v, randomBlock(n, grown - k, gen);
        v = std::move(w);
        k = grown;
        orthonormalize(v);
        previousKernel = -1;
        continue;
      }
    }
    bool stable = kernel == previousKernel && previous.size() == norms.size();
    for (Eigen::Index i = kernel; stable && i < std::min<Eigen::Index>(k, kernel + report); ++i)
      stable = std::abs(norms[i] - previous[i]) <= options.tolerance * norms[i];
    // Lock once the count is stable, or at once if the kernel is separated from the rest by two
    // orders of magnitude on both sides of the threshold.
    const bool separated = kernel > 0 && kernel < k && norms[kernel - 1] <= 1e-2 * zero && norms[kernel] >= 1e2 * zero;
    const bool kernelStable = (kernel == previousKernel && out.iterations >= 2) || separated;
    previous = norms;
    previousKernel = kernel;
    if (stable) {
      out.converged = true;
      break;
    }
    if (!locked && kernelStable && kernel < k && kernel > 0) {
      locked = true;
      u = v.rightCols(k - kernel);
    }
  }
  out.iterations = std::min(out.iterations, options.maxIterations);

  // Sort ascending by |J v_i| (the Ritz order is by the Rayleigh quotients of JᵀJ, which agree
  // except at rounding level), then keep the kernel and the `report` converged values above it.
  std::vector<Eigen::Index> order(k);
  for (Eigen::Index i = 0; i < k; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](Eigen::Index x, Eigen::Index y) { return norms[x] < norms[y]; });
  out.kernelDimension = 0;
  for (Eigen::Index i = 0; i < k; ++i)
    if (norms[order[i]] <= zero) ++out.kernelDimension;
  const Eigen::Index kept = std::min<Eigen::Index>(k, out.kernelDimension + (k == n ? k : report));
  for (Eigen::Index i = kept - 1; i >= 0; --i) out.values.push_back(norms[order[i]]);
  out.first = static_cast<int>(n - kept);
  if (options.wantKernel) {
    out.kernel.resize(n, out.kernelDimension);
    for (int i = 0; i < out.kernelDimension; ++i) out.kernel.col(i) = v.col(order[i]);
  }
  return out;
}

double largestSingularValue(const SparseMatrix& jacobian) {
  if (jacobian.cols() == 0) return 0.0;
  return std::sqrt(std::max(0.0, largestEigenvalue((jacobian.transpose() * jacobian).pruned())));
}

Eigen::VectorXd dampedStep(const SparseMatrix& jacobian, const Eigen::VectorXd& residual, double mu) {
  const SparseMatrix a = (jacobian.transpose() * jacobian).pruned();
  Eigen::CholmodSupernodalLLT<SparseMatrix> cholesky;
  cholesky.setShift(mu);
  cholesky.compute(a);
  if (cholesky.info() != Eigen::Success)
    throw ComputationError("sparse projection: the Cholesky factorization of the damped normal matrix failed");
  return -cholesky.solve(jacobian.transpose() * residual);
}

double peakMemoryMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0; // ru_maxrss is in KiB on Linux
}

} // namespace dupin
