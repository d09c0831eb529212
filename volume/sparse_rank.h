#pragma once
/// The smallest singular values (and the numerical kernel) of a large sparse matrix, for the
/// degree-of-freedom experiments (volume/dof.h) at sizes where a dense SVD is out of reach.
///
/// Method (docs/dof.md, "Sparse rank"): sigma_max from a few Lanczos steps on JᵀJ (Spectra);
/// then block inverse (subspace) iteration with a shifted supernodal Cholesky factorization of
/// JᵀJ + delta·I (CHOLMOD), with a Rayleigh–Ritz step on J itself after every solve. The block
/// grows until it holds the whole numerical kernel plus a margin of nonzero singular values. The
/// reported values are the norms |J v_i| of the final Ritz vectors, computed from J (not from
/// JᵀJ), so numerically zero singular values come out at rounding level (~1e-16 sigma_max) rather
/// than at the square root of it, and the rank threshold is not blurred by squaring.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <vector>

namespace dupin {

/// Options of smallestSingularValues().
struct SparseRankOptions {
  /// Relative rank threshold: singular values <= threshold · sigma_max are numerically zero.
  double threshold = 1e-8;
  /// Initial guess of the kernel dimension (only speeds things up; the block grows if needed).
  int kernelHint = 0;
  /// Nonzero singular values kept in the block above the kernel (their Ritz values are the
  /// values reported above the gap, so the margin must exceed the few values reported).
  int margin = 8;
  /// Shift delta of the factorization, relative to sigma_max^2.
  double relativeShift = 1e-12;
  /// Convergence: the Ritz values above the threshold change by less than this, relatively.
  double tolerance = 1e-10;
  int maxIterations = 60;
  unsigned seed = 1;       ///< for the random start block
  bool wantKernel = false; ///< also return an orthonormal basis of the numerical kernel
};

/// The smallest singular values of an m×n matrix J, counted among n (sigma_i = 0 for
/// i > min(m, n), as in a full SVD of the square JᵀJ).
struct SparseSpectrum {
  double sigmaMax = 0.0;
  /// sigma_{first+1} ... sigma_n, descending (first = n − values.size()).
  std::vector<double> values;
  int first = 0;
  int kernelDimension = 0; ///< how many of `values` are <= threshold · sigma_max
  int iterations = 0;      ///< block inverse iterations done
  bool converged = false;  ///< false if maxIterations were reached first
  Eigen::MatrixXd kernel;  ///< n × kernelDimension orthonormal basis, if wantKernel
};

/// See the file comment. Throws ComputationError if the shifted factorization fails.
SparseSpectrum smallestSingularValues(const Eigen::SparseMatrix<double>& jacobian, const SparseRankOptions& options);

/// The largest singular value of J (Lanczos on JᵀJ, Spectra).
double largestSingularValue(const Eigen::SparseMatrix<double>& jacobian);

/// One damped Gauss–Newton (Levenberg–Marquardt) step −(JᵀJ + mu·I)⁻¹ Jᵀ r by a sparse Cholesky
/// factorization; the same filter as the dense SVD step V diag(sigma / (sigma² + mu)) Uᵀ r.
Eigen::VectorXd dampedStep(const Eigen::SparseMatrix<double>& jacobian, const Eigen::VectorXd& residual, double mu);

/// Peak resident memory of this process so far, in MiB (getrusage ru_maxrss).
double peakMemoryMiB();

} // namespace dupin
