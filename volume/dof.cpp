#include "volume/dof.h"
#include "volume/grid_layout.h"

#include "cas/cyclidic_cas.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "volume/miquel.h"
#include "volume/sparse_rank.h"

#include <Eigen/SVD>
#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <type_traits>

// LAPACK's SVD (Debian's liblapack; the trailing arguments are the lengths of the character
// arguments, which gfortran-compiled Fortran expects): values by QR iteration (dgesvd), vectors by LAPACK's divide and
// conquer (dgesdd, faster with vectors). Eigen 3.4's BDCSVD is not used: on a 3×2
// cyclide grid at the cyclide's own CAS it returned the singular values 7.7e-8 and 4.9e-8 where
// JacobiSVD and LAPACK find a double 0.595 and the kernel (docs/dof.md, "The dense reference").
extern "C" void dgesvd_(const char* jobu, const char* jobvt, const int* m, const int* n, double* a, const int* lda,
                        double* s, double* u, const int* ldu, double* vt, const int* ldvt, double* work,
                        const int* lwork, int* info, std::size_t jobuLength, std::size_t jobvtLength);
extern "C" void dgesdd_(const char* jobz, const int* m, const int* n, double* a, const int* lda, double* s, double* u,
                        const int* ldu, double* vt, const int* ldvt, double* work, const int* lwork, int* iwork,
                        int* info, std::size_t jobzLength);

namespace dupin {

namespace {

/// Singular values (descending) and, on request, the thin U and the full V of a dense matrix.
struct DenseSvd {
  Eigen::VectorXd values;
  Eigen::MatrixXd u; ///< m × min(m, n), with vectors
  Eigen::MatrixXd v; ///< n × n, with vectors
};

/// LAPACK's SVD of `matrix`: dgesvd (values only, by QR iteration) or dgesdd (divide and conquer,
/// with vectors when asked). Returns LAPACK's info (0 = success; > 0: the iteration did not
/// converge, which happens on some inputs with some BLAS builds, e.g. OpenBLAS under
/// OMP_NUM_THREADS=1).
int lapackSvd(const Eigen::MatrixXd& matrix, bool wantVectors, bool divideAndConquer, DenseSvd& out) {
  const int m = static_cast<int>(matrix.rows()), n = static_cast<int>(matrix.cols()), k = std::min(m, n);
  Eigen::MatrixXd a = matrix; // column-major, overwritten
  out.values.resize(k);
  int info = 0, lwork = -1;
  double query = 0.0;
  if (!wantVectors && !divideAndConquer) {
    const char job = 'N';
    double dummy = 0.0;
    const int one = 1;
    dgesvd_(&job, &job, &m, &n, a.data(), &m, out.values.data(), &dummy, &one, &dummy, &one, &query, &lwork, &info, 1,
            1);
    lwork = std::max(1, static_cast<int>(query));
    std::vector<double> work(static_cast<size_t>(lwork));
    dgesvd_(&job, &job, &m, &n, a.data(), &m, out.values.data(), &dummy, &one, &dummy, &one, work.data(), &lwork, &info,
            1, 1);
    return info;
  }
  // 'S': thin U (m × k) and V^T (k × n), all of V when m >= n; 'A' otherwise, for the kernel; 'N': values.
  const char job = !wantVectors ? 'N' : (m >= n ? 'S' : 'A');
  const int uCols = job == 'S' ? k : (job == 'A' ? m : 1), vtRows = job == 'S' ? k : (job == 'A' ? n : 1);
  Eigen::MatrixXd u(job == 'N' ? 1 : m, uCols), vt(vtRows, job == 'N' ? 1 : n);
  const int ldu = static_cast<int>(u.rows());
  std::vector<int> iwork(8 * static_cast<size_t>(k));
  dgesdd_(&job, &m, &n, a.data(), &m, out.values.data(), u.data(), &ldu, vt.data(), &vtRows, &query, &lwork,
          iwork.data(), &info, 1);
  lwork = std::max(1, static_cast<int>(query));
  std::vector<double> work(static_cast<size_t>(lwork));
  dgesdd_(&job, &m, &n, a.data(), &m, out.values.data(), u.data(), &ldu, vt.data(), &vtRows, work.data(), &lwork,
          iwork.data(), &info, 1);
  if (wantVectors && info == 0) {
    out.u = u.leftCols(k);
    out.v = vt.transpose();
  }
  return info;
}

DenseSvd denseSvd(const Eigen::MatrixXd& matrix, bool wantVectors) {
  DenseSvd out;
  const int m = static_cast<int>(matrix.rows()), n = static_cast<int>(matrix.cols());
  if (m == 0 || n == 0) {
    out.v = Eigen::MatrixXd::Identity(n, n);
    out.u.resize(m, 0);
    return out;
  }
  if (!matrix.allFinite()) throw ComputationError("dense SVD: the Jacobian has non-finite entries");
  // LAPACK first (QR iteration for values, divide and conquer for vectors), then the other LAPACK
  // algorithm, then Eigen's one-sided Jacobi SVD (slow, always converges): three correct SVDs, tried
  // in order of speed when one does not converge.
  if (lapackSvd(matrix, wantVectors, wantVectors, out) == 0) return out;
  if (!wantVectors && lapackSvd(matrix, false, true, out) == 0) return out;
  const Eigen::JacobiSVD<Eigen::MatrixXd> jacobi(matrix, wantVectors ? (Eigen::ComputeThinU | Eigen::ComputeFullV)
                                                                     : static_cast<unsigned>(0));
  out.values = jacobi.singularValues();
  if (wantVectors) {
    out.u = jacobi.matrixU();
    out.v = jacobi.matrixV();
  }
  return out;
}

template <class T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

template <class T>
T sqrtT(const T& x) {
  using std::sqrt;
  return sqrt(x);
}

// ---------------------------------------------------------------------------------------------
// Constraint systems

/// A list of residual blocks over a vector of unknowns. Each block's parameter blocks are either
/// unknowns (first column >= 0) or constants (column -1); `values` point into storage owned by the
/// caller, so the system can be re-evaluated after the caller moves the point.
class ConstraintSystem {
public:
  explicit ConstraintSystem(int unknowns) : unknowns_(unknowns) {}

  /// Takes ownership of `cost`.
  void add(ceres::CostFunction* cost, std::vector<const double*> values, std::vector<int> columns) {
    equations_ += cost->num_residuals();
    terms_.push_back({std::unique_ptr<ceres::CostFunction>(cost), std::move(values), std::move(columns)});
  }

  int unknowns() const { return unknowns_; }
  int equations() const { return equations_; }

  /// Residuals and (if `jacobian`) the dense Jacobian at the current values.
  void evaluate(Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian) const {
    if (jacobian) jacobian->setZero(equations_, unknowns_);
    evaluateTerms(residuals, jacobian != nullptr, [&](int row, int column, double value) {
      (*jacobian)(row, column) += value; // sums a node used twice by one term
    });
  }

  /// Residuals and the sparse Jacobian (column-major) at the current values.
  void evaluateSparse(Eigen::VectorXd* residuals, Eigen::SparseMatrix<double>* jacobian) const {
    std::vector<Eigen::Triplet<double>> entries;
    evaluateTerms(residuals, true, [&](int row, int column, double value) {
      if (value != 0.0) entries.emplace_back(row, column, value);
    });
    jacobian->resize(equations_, unknowns_);
    jacobian->setFromTriplets(entries.begin(), entries.end()); // sums duplicates (a node used twice)
  }

  double maxResidual() const {
    Eigen::VectorXd r;
    evaluate(&r, nullptr);
    return r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
  }

private:
  /// Evaluates every term at the current values into `residuals`; with `wantJacobian`, hands each
  /// Jacobian entry to sink(row, column, value) (entries of a column used twice come twice).
  template <class Sink>
  void evaluateTerms(Eigen::VectorXd* residuals, bool wantJacobian, Sink&& sink) const {
    residuals->setZero(equations_);
    int row = 0;
    std::vector<std::vector<double>> blocks;
    std::vector<double*> pointers;
    for (const Term& t : terms_) {
      const int nr = t.cost->num_residuals();
      const auto& sizes = t.cost->parameter_block_sizes();
      blocks.assign(sizes.size(), {});
      pointers.assign(sizes.size(), nullptr);
      for (size_t b = 0; b < sizes.size(); ++b) {
        if (t.columns[b] < 0 || !wantJacobian) continue;
        blocks[b].assign(static_cast<size_t>(nr) * sizes[b], 0.0);
        pointers[b] = blocks[b].data();
      }
      if (!t.cost->Evaluate(t.values.data(), residuals->data() + row, wantJacobian ? pointers.data() : nullptr))
        throw std::logic_error("ConstraintSystem: a residual could not be evaluated");
      for (size_t b = 0; b < sizes.size() && wantJacobian; ++b) {
        if (!pointers[b]) continue;
        for (int i = 0; i < nr; ++i)
          for (int j = 0; j < sizes[b]; ++j) sink(row + i, t.columns[b] + j, blocks[b][i * sizes[b] + j]);
      }
      row += nr;
    }
  }

  struct Term {
    std::unique_ptr<ceres::CostFunction> cost;
    std::vector<const double*> values;
    std::vector<int> columns;
  };
  int unknowns_ = 0;
  int equations_ = 0;
  std::vector<Term> terms_;
};

// ---------------------------------------------------------------------------------------------
// Residuals

/// Concyclicity of the quad (p0, p1, p2, p3): with d = p_drop and a, b, c the other three in
/// cyclic order, the signed distances of d from the plane of a, b, c and from the sphere centred
/// at their circumcentre through them.
struct ConcyclicResidual {
  int drop = 3;

  template <class T>
  bool operator()(const T* p0, const T* p1, const T* p2, const T* p3, T* r) const {
    const Vec3<T> q[4] = {Vec3<T>(p0[0], p0[1], p0[2]), Vec3<T>(p1[0], p1[1], p1[2]), Vec3<T>(p2[0], p2[1], p2[2]),
                          Vec3<T>(p3[0], p3[1], p3[2])};
    const Vec3<T>& a = q[(drop + 1) % 4];
    const Vec3<T>& b = q[(drop + 2) % 4];
    const Vec3<T>& c = q[(drop + 3) % 4];
    const Vec3<T>& d = q[drop];
    const Vec3<T> normal = (b - a).cross(c - a);
    r[0] = (d - a).dot(normal) / sqrtT(normal.squaredNorm());
    const Vec3<T> o = circumcentreT<T>(a, b, c);
    r[1] = sqrtT((d - o).squaredNorm()) - sqrtT((a - o).squaredNorm());
    return true;
  }
};

/// Shape quality of the triangle (a, b, c): twice its area over its longest edge squared.
double triangleQuality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double longest = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
  return longest > 0.0 ? (b - a).cross(c - a).norm() / longest : 0.0;
}

/// The vertex of a quad to test against the circle through the other three: the one whose
/// removal leaves the best-shaped triangle.
int bestDrop(const std::array<Eigen::Vector3d, 4>& q) {
  int best = 3;
  double bestQuality = -1.0;
  for (int i = 0; i < 4; ++i) {
    const double quality = triangleQuality(q[(i + 1) % 4], q[(i + 2) % 4], q[(i + 3) % 4]);
    if (quality > bestQuality) {
      bestQuality = quality;
      best = i;
    }
  }
  return best;
}

std::vector<double> flatten(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> coords(3 * points.size());
  for (size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c) coords[3 * i + c] = points[i][c];
  return coords;
}

/// Adds the two concyclicity residuals of the quad `nodes` (points coords[3 node .. 3 node + 2]).
/// Nodes below `firstUnknown` are constants; node k >= firstUnknown has the columns 3 (k − firstUnknown) + 0..2.
void addConcyclicQuad(ConstraintSystem& system, const std::vector<double>& coords, const std::array<int, 4>& nodes,
                      int firstUnknown) {
  std::array<Eigen::Vector3d, 4> q;
  std::vector<const double*> values;
  std::vector<int> columns;
  for (int i = 0; i < 4; ++i) {
    const double* p = &coords[3 * nodes[i]];
    q[i] = Eigen::Vector3d(p[0], p[1], p[2]);
    values.push_back(p);
    columns.push_back(nodes[i] >= firstUnknown ? 3 * (nodes[i] - firstUnknown) : -1);
  }
  auto* functor = new ConcyclicResidual{bestDrop(q)};
  system.add(new ceres::AutoDiffCostFunction<ConcyclicResidual, 2, 3, 3, 3, 3>(functor), values, columns);
}

/// Frame transport over an edge v -> w of a cyclidic CAS (paper §4, §6): with the frames
/// F_v = R(omega_v) F_v0, F_w = R(omega_w) F_w0 (R: rotation vector to matrix),
/// M = (F_w P)^T H F_v D must be the identity (H: reflection in the bisector plane, D: negation of
/// the edge's own axis, P: signed permutation of the tangent axes). Residual: the rotation vector
/// of M to first order, vee((M - M^T) / 2), in radians.
struct FrameTransportResidual {
  Eigen::Matrix3d target;     ///< F_w0 P
  Eigen::Matrix3d source;     ///< F_v0 D
  Eigen::Matrix3d reflection; ///< H

  template <class T>
  bool operator()(const T* omegaV, const T* omegaW, T* r) const {
    T rv[9], rw[9];
    ceres::AngleAxisToRotationMatrix(omegaV, rv); // column-major
    ceres::AngleAxisToRotationMatrix(omegaW, rw);
    const Eigen::Map<const Eigen::Matrix<T, 3, 3>> Rv(rv), Rw(rw);
    const Eigen::Matrix<T, 3, 3> m = (Rw * target.cast<T>()).transpose() * reflection.cast<T>() * Rv * source.cast<T>();
    r[0] = T(0.5) * (m(2, 1) - m(1, 2));
    r[1] = T(0.5) * (m(0, 2) - m(2, 0));
    r[2] = T(0.5) * (m(1, 0) - m(0, 1));
    return true;
  }
};

/// A unit vector a(s) = normalize(a0 + s0 u + s1 w) with (u, w) an orthonormal basis of the
/// tangent plane of the sphere at a0: the 2-parameter chart of an edge vector around a0.
struct UnitChart {
  Eigen::Vector3d a0, u, w;

  explicit UnitChart(const Eigen::Vector3d& a = Eigen::Vector3d::UnitX()) : a0(a.normalized()) {
    const Eigen::Vector3d helper = std::abs(a0.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    u = a0.cross(helper).normalized();
    w = a0.cross(u);
  }

  template <class T>
  Vec3<T> at(const T* s) const {
    const Vec3<T> x = a0.cast<T>() + u.cast<T>() * s[0] + w.cast<T>() * s[1];
    return x / sqrtT(x.squaredNorm());
  }
  /// Components of x in the tangent basis (u, w).
  template <class T>
  void tangentComponents(const Vec3<T>& x, T* r) const {
    r[0] = x.dot(u.cast<T>());
    r[1] = x.dot(w.cast<T>());
  }
};

/// f_cons (paper eq. (1)): a_wv = rho_vw(a_vw), as two components in the tangent plane at a_wv.
struct ConsistencyResidual {
  UnitChart from, to;
  Eigen::Vector3d chord; ///< v - w

  template <class T>
  bool operator()(const T* sFrom, const T* sTo, T* r) const {
    const Vec3<T> a = from.at(sFrom);
    const Vec3<T> d = chord.cast<T>();
    const Vec3<T> reflected = a - (T(2) * d.dot(a) / d.squaredNorm()) * d;
    to.tangentComponents<T>(reflected - to.at(sTo), r);
    return true;
  }
};

/// Right angle between two edge vectors at a vertex: <a, b> = 0.
struct OrthogonalityResidual {
  UnitChart first, second;

  template <class T>
  bool operator()(const T* s1, const T* s2, T* r) const {
    r[0] = first.at(s1).dot(second.at(s2));
    return true;
  }
};

/// Smooth flow line through a vertex: a + b = 0, as two components in the tangent plane at b.
struct SmoothnessResidual {
  UnitChart first, second;

  template <class T>
  bool operator()(const T* s1, const T* s2, T* r) const {
    second.tangentComponents<T>(Vec3<T>(first.at(s1) + second.at(s2)), r);
    return true;
  }
};

/// Common tangent plane at a vertex (f_pl without the normal): det(a_1, a_2, a_j) = 0.
struct CoplanarityResidual {
  UnitChart first, second, third;

  template <class T>
  bool operator()(const T* s1, const T* s2, const T* s3, T* r) const {
    r[0] = first.at(s1).dot(second.at(s2).cross(third.at(s3)));
    return true;
  }
};

// ---------------------------------------------------------------------------------------------
// Shared steps

/// Largest problem of the dense SVD (O(n^3) time, 3 n^2 doubles: about 2 min and 900 MB).
constexpr long long kDenseMax = 6000;

/// Checks the options and the problem size before any expensive work.
void checkInput(const DofOptions& options, long long unknowns, const std::string& file, const std::string& what) {
  const std::string bad = options.validate();
  if (!bad.empty()) throw std::invalid_argument("DofOptions: " + bad);
  if (unknowns > options.maxUnknowns)
    throw DofSizeError(file, what + " has " + std::to_string(unknowns) + " unknowns, more than the limit " +
                                 std::to_string(options.maxUnknowns) +
                                 " (--max-unknowns; one layer over a 200x200 grid has 121203)");
  if (options.method == DofMethod::Dense && unknowns > kDenseMax)
    throw DofSizeError(file, what + " has " + std::to_string(unknowns) + " unknowns; the dense SVD accepts at most " +
                                 std::to_string(kDenseMax) + " (use the sparse path)");
}

void validateQuads(const PolygonMesh& mesh, const std::string& file) {
  MeshRequirements req;
  req.faceSize = 4;
  validateMesh(mesh, req, file);
}

/// The cyclidic CAS through the base mesh (validates it and refuses non-circular faces).
CyclidicCas baseCas(const PolygonMesh& mesh, const DofOptions& options, const std::string& file) {
  CasOptions cas;
  cas.tolerance = options.circularityTolerance;
  cas.buildPatches = false;
  // MeshNormals: a generic member of the 3-parameter family (on a net sampled from a cyclide the
  // flow-circle start frame is the cyclide's own). The count 7 instead of 3+m+n = 8 once measured
  // there on a 3x2 grid was Eigen's BDCSVD, not the geometry (docs/dof.md, "The dense reference").
  cas.startFrames = options.cyclideFrames ? StartFrameChoice::FlowCircles : StartFrameChoice::MeshNormals;
  return buildCyclidicCas(mesh, cas, file);
}

/// Translation to the centroid of `reference` and scaling to its bounding-box diagonal 1.
void normalize(const std::vector<Eigen::Vector3d>& reference, std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : reference) centroid += p;
  centroid /= static_cast<double>(reference.size());
  const double scale = 1.0 / boundingBoxDiagonal(reference);
  for (auto& p : points) p = (p - centroid) * scale;
}

double meanEdgeLength(const PolygonMesh& mesh, const MeshTopology& topo) {
  double sum = 0.0;
  for (int e = 0; e < topo.numEdges(); ++e)
    sum += (mesh.vertices[topo.origin(2 * e)] - mesh.vertices[topo.target(2 * e)]).norm();
  return sum / topo.numEdges();
}

bool useDense(const DofOptions& options, int unknowns) {
  return options.method == DofMethod::Dense || (options.method == DofMethod::Auto && unknowns <= options.denseLimit);
}

/// Moves the unknowns `x` (the storage `system` reads) onto the zero set of `system` by
/// Levenberg–Marquardt steps (damping divided by 10 after a successful step, multiplied by 10 after
/// a failed one, never below (1e-8 sigma_max)^2 so that the numerically zero singular values of the
/// redundant constraints are not inverted). Stops at a largest residual of 1e-14, or below 1e-11
/// when a step gains less than a factor 2. Returns the largest absolute residual at the end. The
/// step V diag(sigma / (sigma^2 + mu)) Uᵀ r comes from a dense SVD (small systems) or, the same
/// filter, from a sparse Cholesky factorization of JᵀJ + mu I (dampedStep).
double projectOntoConstraints(const ConstraintSystem& system, const DofOptions& options, double* x) {
  const int n = system.unknowns();
  const bool dense = useDense(options, n);
  Eigen::Map<Eigen::VectorXd> xs(x, n);
  Eigen::VectorXd r, trial;
  Eigen::MatrixXd jac;
  Eigen::SparseMatrix<double> sparse;
  system.evaluate(&r, nullptr);
  double mu = -1.0;
  for (int steps = 0; steps < 30 && r.cwiseAbs().maxCoeff() > 1e-14; ++steps) {
    std::optional<DenseSvd> svd;
    Eigen::VectorXd ur;
    double sigmaMax = 0.0;
    if (dense) {
      system.evaluate(&r, &jac);
      svd = denseSvd(jac, true);
      if (svd->values.size() > 0) sigmaMax = svd->values[0];
      ur = svd->u.transpose() * r;
    } else {
      system.evaluateSparse(&r, &sparse);
      sigmaMax = largestSingularValue(sparse);
    }
    if (sigmaMax == 0.0) break;
    const double lambdaMax = sigmaMax * sigmaMax;
    const double muMin = 1e-16 * lambdaMax;
    if (mu < 0.0) mu = std::max(muMin, 1e-4 * lambdaMax);
    const Eigen::VectorXd start = xs;
    bool accepted = false;
    for (; mu < 1e10 * lambdaMax; mu *= 10.0) {
      if (dense) {
        const Eigen::VectorXd& sigma = svd->values;
        xs = start -
             svd->v.leftCols(sigma.size()) * (sigma.array() / (sigma.array().square() + mu)).matrix().cwiseProduct(ur);
      } else {
        xs = start + dampedStep(sparse, r, mu);
      }
      system.evaluate(&trial, nullptr);
      if (trial.squaredNorm() < r.squaredNorm()) {
        accepted = true;
        mu = std::max(muMin, 0.1 * mu);
        break;
      }
    }
    if (!accepted) {
      xs = start;
      break;
    }
    // Near the rounding floor (about 1e-14 here) further steps only shuffle the last digits.
    const bool stagnating = trial.squaredNorm() > 0.25 * r.squaredNorm();
    r = trial;
    if (stagnating && r.cwiseAbs().maxCoeff() < 1e-11) break;
  }
  return r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
}

/// An orthonormal basis of the numerical kernel of the Jacobian of `system` at its current values
/// (dense SVD or sparse path).
Eigen::MatrixXd kernelBasis(const ConstraintSystem& system, const DofOptions& options) {
  const int n = system.unknowns();
  Eigen::VectorXd r;
  if (useDense(options, n)) {
    Eigen::MatrixXd jac;
    system.evaluate(&r, &jac);
    const DenseSvd svd = denseSvd(jac, true);
    const Eigen::VectorXd& sigma = svd.values;
    int rank = 0;
    while (rank < sigma.size() && sigma[rank] > options.threshold * sigma[0]) ++rank;
    return svd.v.rightCols(n - rank);
  }
  Eigen::SparseMatrix<double> sparse;
  system.evaluateSparse(&r, &sparse);
  SparseRankOptions rank;
  rank.threshold = options.threshold;
  rank.wantKernel = true;
  return smallestSingularValues(sparse, rank).kernel;
}

/// Moves the unknowns `x` to a generic point of the zero set of `system` (x must lie on it): three
/// steps along random kernel directions of the Jacobian (rank from `threshold`), scaled so that
/// the largest coordinate change is `size`, each followed by projectOntoConstraints(). A step whose
/// projection does not reach the set (residual above 1e-12) is retried at half the size.
/// Returns how many of the three steps moved (0: the point is where it started).
int walkOnConstraints(const ConstraintSystem& system, const DofOptions& options, double size, unsigned seed,
                      double* x) {
  const int n = system.unknowns();
  int moved = 0;
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int step = 0; step < 3; ++step) {
    const Eigen::MatrixXd kernel = kernelBasis(system, options);
    if (kernel.cols() == 0) return moved; // an isolated point: nowhere to go
    Eigen::VectorXd g(kernel.cols());
    for (int i = 0; i < g.size(); ++i) g[i] = normal(gen);
    Eigen::VectorXd direction = kernel * g;
    direction /= direction.cwiseAbs().maxCoeff();
    const Eigen::VectorXd start = Eigen::Map<Eigen::VectorXd>(x, n);
    for (double length = size; length > 1e-3 * size; length *= 0.5) {
      Eigen::Map<Eigen::VectorXd>(x, n) = start + length * direction;
      if (projectOntoConstraints(system, options, x) <= 1e-12) {
        ++moved;
        break;
      }
      Eigen::Map<Eigen::VectorXd>(x, n) = start;
    }
  }
  return moved;
}

DofResult measure(const ConstraintSystem& system, const DofOptions& options, const std::string& what, int kernelHint) {
  Eigen::VectorXd r;
  DofResult result;
  if (useDense(options, system.unknowns())) {
    Eigen::MatrixXd jac;
    system.evaluate(&r, &jac);
    result = dofFromJacobian(jac, options.threshold);
  } else {
    Eigen::SparseMatrix<double> jac;
    system.evaluateSparse(&r, &jac);
    result = dofFromSparseJacobian(jac, options.threshold, kernelHint);
  }
  result.what = what;
  result.residual = r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
  return result;
}

/// The signed permutation matrix closest to m (greedy on the largest entries).
Eigen::Matrix3d nearestSignedPermutation(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d p = Eigen::Matrix3d::Zero();
  bool rowUsed[3] = {false, false, false}, colUsed[3] = {false, false, false};
  for (int k = 0; k < 3; ++k) {
    int bi = -1, bj = -1;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (!rowUsed[i] && !colUsed[j] && (bi < 0 || std::abs(m(i, j)) > std::abs(m(bi, bj)))) {
          bi = i;
          bj = j;
        }
    p(bi, bj) = m(bi, bj) < 0.0 ? -1.0 : 1.0;
    rowUsed[bi] = colUsed[bj] = true;
  }
  return p;
}

} // namespace

std::string DofOptions::validate() const {
  if (!(threshold > 0.0 && threshold < 1.0)) return "threshold must be in (0, 1)";
  if (!(circularityTolerance >= 0.0 && std::isfinite(circularityTolerance))) return "circularityTolerance must be >= 0";
  if (maxUnknowns < 1) return "maxUnknowns must be >= 1";
  if (denseLimit < 0) return "denseLimit must be >= 0";
  if (!(layerSpacing > 0.0 && std::isfinite(layerSpacing))) return "layerSpacing must be > 0";
  if (!(genericStep >= 0.0 && std::isfinite(genericStep))) return "genericStep must be >= 0";
  if (inversion && !(inversion->radius > 0.0 && std::isfinite(inversion->radius)))
    return "the inversion radius must be > 0";
  return "";
}

double DofResult::sigma(int k) const {
  if (k < 1) return std::numeric_limits<double>::quiet_NaN();
  if (k > std::min(equations, unknowns)) return 0.0;
  if (k == 1) return sigmaMax;
  const int i = k - 1 - first;
  return i >= 0 && i < static_cast<int>(singularValues.size()) ? singularValues[i]
                                                               : std::numeric_limits<double>::quiet_NaN();
}

namespace {

/// Rank, DOF, gap and largest gap from sigma_max and the computed singular values (result.first,
/// result.singularValues, descending; the kernel must be among them).
void rankFromSpectrum(DofResult& result) {
  const double sigmaMax = result.sigmaMax;
  const auto& sv = result.singularValues;
  const int count = static_cast<int>(sv.size());
  result.rank = result.first;
  if (sigmaMax > 0.0) {
    for (int i = 0; i < count; ++i)
      if (sv[i] > result.threshold * sigmaMax) ++result.rank;
    // sigma(k), 1-based, zero beyond min(equations, unknowns) (the rest of the kernel).
    const double floor = std::numeric_limits<double>::epsilon() * sigmaMax;
    auto sigma = [&](int k) {
      const int i = k - 1 - result.first;
      return k > std::min(result.equations, result.unknowns) ? 0.0 : i >= 0 && i < count ? sv[i] : sigmaMax;
    };
    auto ratio = [&](int k) { return sigma(k) / std::max(sigma(k + 1), floor); };
    result.gap = ratio(result.rank);
    double best = -1.0;
    for (int k = std::max(1, result.first + 1); k <= std::min(result.unknowns, result.first + count); ++k)
      if (ratio(k) > best) {
        best = ratio(k);
        result.largestGapRank = k;
      }
  } else {
    result.rank = 0;
  }
  result.dof = result.unknowns - result.rank;
}

} // namespace

DofResult dofFromJacobian(const Eigen::MatrixXd& jacobian, double threshold) {
  const auto t0 = std::chrono::steady_clock::now();
  DofResult result;
  result.method = "dense SVD";
  result.unknowns = static_cast<int>(jacobian.cols());
  result.equations = static_cast<int>(jacobian.rows());
  result.threshold = threshold;
  Eigen::VectorXd sv;
  if (jacobian.size() > 0) sv = denseSvd(jacobian, false).values;
  result.singularValues.assign(sv.data(), sv.data() + sv.size());
  result.sigmaMax = sv.size() ? sv[0] : 0.0;
  rankFromSpectrum(result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

DofResult dofFromSparseJacobian(const Eigen::SparseMatrix<double>& jacobian, double threshold, int kernelHint) {
  const auto t0 = std::chrono::steady_clock::now();
  DofResult result;
  result.method = "sparse";
  result.unknowns = static_cast<int>(jacobian.cols());
  result.equations = static_cast<int>(jacobian.rows());
  result.threshold = threshold;
  SparseRankOptions options;
  options.threshold = threshold;
  options.kernelHint = kernelHint;
  const SparseSpectrum spectrum = smallestSingularValues(jacobian, options);
  result.sigmaMax = spectrum.sigmaMax;
  result.singularValues = spectrum.values;
  result.first = spectrum.first;
  result.iterations = spectrum.iterations;
  result.converged = spectrum.converged;
  rankFromSpectrum(result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

DofResult layerDof(const PolygonMesh& base, int layers, const DofOptions& options, const std::string& file) {
  if (layers < 1) throw std::invalid_argument("layerDof: layers must be >= 1");
  const std::string what = "layers (L=" + std::to_string(layers) + ")";
  validateQuads(base, file);
  const int n = base.numVertices();
  checkInput(options, 3LL * n * layers, file, what);
  PolygonMesh mesh = base;
  normalize(base.vertices, mesh.vertices); // unit-free from here on
  const CyclidicCas cas = baseCas(mesh, options, file);
  const MeshTopology topo(cas.mesh, file);

  // Layer k (k = 0 is the base) at distance k * spacing along the CAS normals: an exact 3D circular net.
  const double edge = meanEdgeLength(cas.mesh, topo);
  std::vector<Eigen::Vector3d> points = cas.mesh.vertices;
  for (int k = 1; k <= layers; ++k) {
    const CyclidicCas layer = offsetCas(cas, k * options.layerSpacing * edge);
    points.insert(points.end(), layer.mesh.vertices.begin(), layer.mesh.vertices.end());
  }
  if (options.inversion) {
    for (auto& p : points) {
      if ((p - options.inversion->centre).norm() < 1e-3)
        throw std::invalid_argument("layerDof: the inversion centre lies on the net");
      p = options.inversion->apply(p);
    }
    normalize(std::vector<Eigen::Vector3d>(points.begin(), points.begin() + n), points);
  }
  std::vector<double> coords = flatten(points);

  // The circularity constraints of the layers; nodes below `firstUnknown` are fixed.
  auto node = [&](int k, int v) { return k * n + v; };
  auto buildSystem = [&](ConstraintSystem& system, int firstUnknown) {
    if (firstUnknown == 0)
      for (const auto& f : cas.mesh.faces) addConcyclicQuad(system, coords, {f[0], f[1], f[2], f[3]}, 0);
    for (int k = 1; k <= layers; ++k) {
      for (int e = 0; e < topo.numEdges(); ++e) {
        const int v = topo.origin(2 * e), w = topo.target(2 * e);
        addConcyclicQuad(system, coords, {node(k - 1, v), node(k - 1, w), node(k, w), node(k, v)}, firstUnknown);
      }
      for (const auto& f : cas.mesh.faces)
        addConcyclicQuad(system, coords, {node(k, f[0]), node(k, f[1]), node(k, f[2]), node(k, f[3])}, firstUnknown);
    }
  };
  int baseWalked = -1;
  if (options.genericBase) {
    // Walk the whole 3D net (base and layers) along the set of 3D circular nets.
    ConstraintSystem whole(3 * n * (layers + 1));
    buildSystem(whole, 0);
    if (whole.maxResidual() > 1e-12) projectOntoConstraints(whole, options, coords.data());
    const double step = options.genericStep > 0.0 ? options.genericStep : 0.05;
    baseWalked = walkOnConstraints(whole, options, step * edge, options.seed + 1, coords.data());
  }
  ConstraintSystem system(3 * n * layers);
  buildSystem(system, n);
  // The offsets are exact wherever the CAS normals close up; project otherwise (the residual is reported).
  if (system.maxResidual() > 1e-12) projectOntoConstraints(system, options, coords.data() + 3 * n);
  int walked = -1;
  if (options.genericStep > 0.0)
    walked = walkOnConstraints(system, options, options.genericStep * edge, options.seed, coords.data() + 3 * n);
  // Each cell has 3 Miquel redundancies if nothing else degenerates (speeds up the sparse path only).
  const int miquel = layers * (3 * n - 2 * topo.numEdges() + topo.numFaces());
  DofResult result = measure(system, options, what, std::max(miquel, 0));
  result.walkSteps = walked < 0 ? baseWalked : (baseWalked < 0 ? walked : std::min(walked, baseWalked));
  return result;
}

DofResult cyclidicCasDof(const PolygonMesh& mesh, const DofOptions& options, const std::string& file) {
  const std::string what = "cyclidic CAS frames (paper sec. 6)";
  validateQuads(mesh, file);
  checkInput(options, 3LL * mesh.numVertices(), file, what);
  const CyclidicCas cas = baseCas(mesh, options, file);
  const MeshTopology topo(cas.mesh, file);
  std::vector<Eigen::Vector3d> points = cas.mesh.vertices;
  normalize(cas.mesh.vertices, points);

  std::vector<double> omega(3 * mesh.numVertices(), 0.0);
  ConstraintSystem system(static_cast<int>(omega.size()));
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e, v = topo.origin(h), w = topo.target(h);
    const int axis = labelAxis(cas.labels[h]);
    Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
    flip(axis, axis) = -1.0;
    const Eigen::Vector3d d = (points[v] - points[w]).normalized();
    auto* functor = new FrameTransportResidual;
    functor->reflection = Eigen::Matrix3d::Identity() - 2.0 * d * d.transpose();
    functor->source = cas.frames[v] * flip;
    const Frame carried = transportFrame(points[v], points[w], cas.frames[v], axis);
    functor->target = cas.frames[w] * nearestSignedPermutation(cas.frames[w].transpose() * carried);
    system.add(new ceres::AutoDiffCostFunction<FrameTransportResidual, 3, 3, 3>(functor),
               {&omega[3 * v], &omega[3 * w]}, {3 * v, 3 * w});
  }
  const int walked = options.genericStep > 0.0
                         ? walkOnConstraints(system, options, options.genericStep, options.seed, omega.data())
                         : -1;
  DofResult result = measure(system, options, what, 3);
  result.walkSteps = walked;
  return result;
}

DofResult orthogonalCasDof(const PolygonMesh& mesh, const DofOptions& options, const std::string& file) {
  const std::string what = "orthogonal CAS edge vectors (paper sec. 6)";
  validateQuads(mesh, file);
  {
    PolygonMesh oriented = mesh;
    if (!orientFacesConsistently(oriented)) throw InputError(file, "the mesh is not orientable");
    const MeshTopology topo(oriented, file);
    checkInput(options, 2LL * topo.numHalfedges(), file, what);
    if (!topo.singularQuadVertices().empty())
      throw InputError(file,
                       "vertex " + std::to_string(topo.singularQuadVertices()[0]) +
                           " is singular: an orthogonal quad CAS needs valence 4 inside and 2 or 3 on the boundary "
                           "(consecutive edges of other valences cannot all meet at right angles in one plane)");
  }
  const CyclidicCas cas = baseCas(mesh, options, file);
  const MeshTopology topo(cas.mesh, file);
  std::vector<Eigen::Vector3d> points = cas.mesh.vertices;
  normalize(cas.mesh.vertices, points);

  // The edge vectors of the cyclidic CAS: a point of the orthogonal-CAS constraint set.
  std::vector<UnitChart> chart(topo.numHalfedges());
  for (int e = 0; e < topo.numEdges(); ++e) {
    chart[2 * e] = UnitChart(cas.edges[e].avw);
    chart[2 * e + 1] = UnitChart(cas.edges[e].awv);
  }
  std::vector<double> s(2 * topo.numHalfedges(), 0.0);
  ConstraintSystem system(static_cast<int>(s.size()));
  auto addPair = [&](auto* functor, int h, int g) {
    using F = std::remove_pointer_t<decltype(functor)>;
    constexpr int kResiduals = std::is_same_v<F, OrthogonalityResidual> ? 1 : 2;
    system.add(new ceres::AutoDiffCostFunction<F, kResiduals, 2, 2>(functor), {&s[2 * h], &s[2 * g]}, {2 * h, 2 * g});
  };
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e, v = topo.origin(h), w = topo.target(h);
    addPair(new ConsistencyResidual{chart[h], chart[h + 1], points[v] - points[w]}, h, h + 1);
  }
  // One right angle per face corner: h and the next outgoing halfedge counter-clockwise share face(h).
  for (int h = 0; h < topo.numHalfedges(); ++h)
    if (topo.face(h) >= 0) addPair(new OrthogonalityResidual{chart[h], chart[topo.ccw(h)]}, h, topo.ccw(h));
  for (const FlowLine& line : topo.flowLines()) {
    const int count = static_cast<int>(line.halfedges.size());
    for (int i = 0; i + 1 < count + (line.closed ? 1 : 0); ++i) {
      const int in = topo.twin(line.halfedges[i]), out = line.halfedges[(i + 1) % count];
      addPair(new SmoothnessResidual{chart[in], chart[out]}, in, out);
    }
  }
  for (int v = 0; v < topo.numVertices(); ++v) {
    const auto& fan = topo.fan(v);
    for (size_t j = 2; j < fan.size(); ++j) {
      auto* functor = new CoplanarityResidual{chart[fan[0]], chart[fan[1]], chart[fan[j]]};
      system.add(new ceres::AutoDiffCostFunction<CoplanarityResidual, 1, 2, 2, 2>(functor),
                 {&s[2 * fan[0]], &s[2 * fan[1]], &s[2 * fan[j]]}, {2 * fan[0], 2 * fan[1], 2 * fan[j]});
    }
  }
  const int walked =
      options.genericStep > 0.0 ? walkOnConstraints(system, options, options.genericStep, options.seed, s.data()) : -1;
  DofResult result = measure(system, options, what, 4);
  result.walkSteps = walked;
  return result;
}

std::optional<GridShape> gridShape(const PolygonMesh& input) {
  PolygonMesh mesh = input;
  try {
    validateQuads(mesh, "");
    if (!orientFacesConsistently(mesh)) return std::nullopt;
    const std::optional<GridLayout> grid = detectGrid(MeshTopology(mesh));
    if (!grid) return std::nullopt;
    return GridShape{std::min(grid->m, grid->n), std::max(grid->m, grid->n)};
  } catch (const InputError&) {
    return std::nullopt;
  }
}

} // namespace dupin
