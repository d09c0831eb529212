#include "cas/cyclidic_fit.h"

#include "cas/circularity.h"
#include "cas/circularize.h" // detail::makeProximityCost
#include "common/error.h"
#include "common/format.h"
#include "mesh/mesh_topology.h"
#include "surface/reference_surface.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace dupin {

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
constexpr double kRadToDeg = 180.0 / M_PI;

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

/// Rotation angle of A^T B in degrees.
double rotationAngleDeg(const Mat3& a, const Mat3& b) {
  const Mat3 r = a.transpose() * b;
  const double c = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
  // acos is inaccurate near 0: use the skew part as well.
  const Vec3 s(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  return std::atan2(0.5 * s.norm(), c) * kRadToDeg;
}

Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

/// SO(3) stored as 9 column-major entries; Plus(R, δ) = R exp([δ]×).
class RotationManifold final : public ceres::Manifold {
public:
  int AmbientSize() const override { return 9; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* out) const override {
    const Eigen::Map<const Mat3> r(x);
    const Eigen::Map<const Vec3> d(delta);
    const double angle = d.norm();
    Mat3 e = Mat3::Identity();
    if (angle > 0) e = Eigen::AngleAxisd(angle, d / angle).toRotationMatrix();
    Eigen::Map<Mat3>{out} = r * e;
    return true;
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    const Eigen::Map<const Mat3> r(x);
    Eigen::Map<Eigen::Matrix<double, 9, 3, Eigen::RowMajor>> j(jacobian);
    for (int i = 0; i < 3; ++i) {
      const Mat3 d = r * hat(Vec3::Unit(i));
      j.col(i) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(d.data());
    }
    return true;
  }
  bool Minus(const double* y, const double* x, double* out) const override {
    const Eigen::Map<const Mat3> ry(y), rx(x);
    const Eigen::AngleAxisd aa(Mat3(rx.transpose() * ry));
    Eigen::Map<Vec3>{out} = aa.angle() * aa.axis();
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    // The pseudo-inverse of PlusJacobian: its columns R [e_i]× are orthogonal with norm √2.
    double plus[27];
    PlusJacobian(x, plus);
    const Eigen::Map<const Eigen::Matrix<double, 9, 3, Eigen::RowMajor>> p(plus);
    Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> j(jacobian);
    j = 0.5 * p.transpose();
    return true;
  }
};

/// Symmetry of the edge v -> w: k (F_w − T F_v D), T = I − 2 d dᵀ/|d|², d = x_v − x_w, D negating
/// column `axis`. Residuals column-major (column j of the 3×3 difference at rows 3j..3j+2).
class SymmetryCost final : public ceres::SizedCostFunction<9, 3, 3, 9, 9> {
public:
  SymmetryCost(const double* weight, int axis) : weight_(weight), axis_(axis) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> xv(p[0]), xw(p[1]);
    const Eigen::Map<const Mat3> fv(p[2]), fw(p[3]);
    const Vec3 d = xv - xw;
    const double s = d.squaredNorm();
    if (!(s > 0)) return false;
    const double k = std::sqrt(*weight_);
    Mat3 g = fv;
    g.col(axis_) = -g.col(axis_);
    const Eigen::RowVector3d dg = d.transpose() * g; // d · g_j
    const Mat3 r = fw - g + (2.0 / s) * d * dg;
    Eigen::Map<Eigen::Matrix<double, 9, 1>>{residuals} = k * Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r.data());
    if (!jacobians) return true;
    if (jacobians[0] || jacobians[1]) {
      Eigen::Matrix<double, 9, 3, Eigen::RowMajor> jd;
      for (int j = 0; j < 3; ++j)
        jd.middleRows<3>(3 * j) = k * ((2.0 / s) * (dg[j] * Mat3::Identity() + d * g.col(j).transpose()) -
                                       (4.0 * dg[j] / (s * s)) * d * d.transpose());
      if (jacobians[0]) Eigen::Map<Eigen::Matrix<double, 9, 3, Eigen::RowMajor>>{jacobians[0]} = jd;
      if (jacobians[1]) Eigen::Map<Eigen::Matrix<double, 9, 3, Eigen::RowMajor>>{jacobians[1]} = -jd;
    }
    if (jacobians[2]) {
      Eigen::Map<Eigen::Matrix<double, 9, 9, Eigen::RowMajor>> j(jacobians[2]);
      j.setZero();
      const Mat3 t = Mat3::Identity() - (2.0 / s) * d * d.transpose();
      for (int c = 0; c < 3; ++c) j.block<3, 3>(3 * c, 3 * c) = (c == axis_ ? k : -k) * t;
    }
    if (jacobians[3]) {
      Eigen::Map<Eigen::Matrix<double, 9, 9, Eigen::RowMajor>> j(jacobians[3]);
      j = k * Eigen::Matrix<double, 9, 9>::Identity();
    }
    return true;
  }

private:
  const double* weight_;
  int axis_;
};

/// Start tangent against the chord: k (σ F_v e_axis − (x_w − x_v)/|x_w − x_v|).
class ChordCost final : public ceres::SizedCostFunction<3, 3, 3, 9> {
public:
  ChordCost(double weight, int axis, double sign) : k_(std::sqrt(weight)), axis_(axis), sign_(sign) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> xv(p[0]), xw(p[1]);
    const Eigen::Map<const Mat3> fv(p[2]);
    const Vec3 c = xw - xv;
    const double length = c.norm();
    if (!(length > 0)) return false;
    const Vec3 u = c / length;
    Eigen::Map<Vec3>{residuals} = k_ * (sign_ * fv.col(axis_) - u);
    if (!jacobians) return true;
    const Mat3 du = (Mat3::Identity() - u * u.transpose()) / length; // ∂u/∂x_w
    if (jacobians[0]) Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]} = k_ * du;
    if (jacobians[1]) Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[1]} = -k_ * du;
    if (jacobians[2]) {
      Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> j(jacobians[2]);
      j.setZero();
      j.block<3, 3>(0, 3 * axis_) = k_ * sign_ * Mat3::Identity();
    }
    return true;
  }

private:
  double k_;
  int axis_;
  double sign_;
};

/// Frame normal against Φ's normal at the closest point of the vertex: k (F_v e3 − N(π(x_v))).
/// N is held fixed in the derivative (as the tangent plane of f_prox).
class NormalCost final : public ceres::SizedCostFunction<3, 3, 9> {
public:
  NormalCost(const ReferenceSurface* surface, const Vec3& origin, double diagonal, double weight)
      : surface_(surface), origin_(origin), diagonal_(diagonal), k_(std::sqrt(weight)) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> x(p[0]);
    const Eigen::Map<const Mat3> f(p[1]);
    const Vec3 point = origin_ + diagonal_ * x;
    const SurfacePoint sp = hint_.face >= 0 ? surface_->closestPoint(point, hint_) : surface_->closestPoint(point);
    hint_ = sp;
    Eigen::Map<Vec3>{residuals} = k_ * (f.col(2) - sp.normal);
    if (!jacobians) return true;
    if (jacobians[0]) Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]}.setZero();
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> j(jacobians[1]);
      j.setZero();
      j.block<3, 3>(0, 6) = k_ * Mat3::Identity();
    }
    return true;
  }

private:
  const ReferenceSurface* surface_;
  Vec3 origin_;
  double diagonal_, k_;
  mutable SurfacePoint hint_;
};

/// Closeness k (x − target) · scale.
class AnchorCost final : public ceres::SizedCostFunction<3, 3> {
public:
  AnchorCost(double k, const Vec3& target) : k_(k), target_(target) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    Eigen::Map<Vec3>{residuals} = k_ * (Eigen::Map<const Vec3>(p[0]) - target_);
    if (jacobians && jacobians[0])
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]} = k_ * Mat3::Identity();
    return true;
  }

private:
  double k_;
  Vec3 target_;
};

/// Second difference k (x_u − 2 x_v + x_w) · scale.
class FairnessCost final : public ceres::SizedCostFunction<3, 3, 3, 3> {
public:
  explicit FairnessCost(double k) : k_(k) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    for (int i = 0; i < 3; ++i) residuals[i] = k_ * (p[0][i] - 2 * p[1][i] + p[2][i]);
    if (!jacobians) return true;
    const double c[3] = {k_, -2 * k_, k_};
    for (int b = 0; b < 3; ++b)
      if (jacobians[b])
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[b]} = c[b] * Mat3::Identity();
    return true;
  }

private:
  double k_;
};

/// Distance of the fourth corner of a quad from the circle through the other three: (off the
/// circle's plane, off its radius). Computed relative to the first corner for precision.
Eigen::Vector2d circleResidual(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const Vec3 b = p1 - p0, c = p2 - p0, d = p3 - p0;
  const Vec3 n = b.cross(c);
  const double n2 = n.squaredNorm();
  const Vec3 centre = (c.squaredNorm() * n.cross(b) + b.squaredNorm() * c.cross(n)) / (2 * n2);
  const Vec3 u = n / std::sqrt(n2);
  const double off = u.dot(d);
  const Vec3 inPlane = d - off * u;
  return {off, (inPlane - centre).norm() - centre.norm()};
}

/// The exact finish: the smallest move (Gauss–Newton on the minimal-norm correction,
///   δ = Jᵀ (J Jᵀ)⁻¹ (−r),
/// with the two circle residuals of every face, central-difference Jacobian) that makes every face
/// circular to `goal` (absolute). Returns the largest residual reached.
double makeCircular(PolygonMesh& mesh, double goal, double edge, int maxIterations) {
  const int nf = mesh.numFaces(), nv = mesh.numVertices();
  auto residuals = [&](int f) {
    const auto& q = mesh.faces[f];
    return circleResidual(mesh.vertices[q[0]], mesh.vertices[q[1]], mesh.vertices[q[2]], mesh.vertices[q[3]]);
  };
  auto worst = [&]() {
    double w = 0;
    for (int f = 0; f < nf; ++f) w = std::max(w, residuals(f).cwiseAbs().maxCoeff());
    return w;
  };
  double current = worst(), previous = std::numeric_limits<double>::infinity();
  const double step = 1e-6 * edge;
  // Until the goal, or the rounding level (no halving of the residual any more).
  for (int it = 0; it < maxIterations && current > goal && current < 0.5 * previous; ++it) {
    previous = current;
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::VectorXd r(2 * nf);
    for (int f = 0; f < nf; ++f) {
      r.segment<2>(2 * f) = residuals(f) / edge;
      for (int corner : mesh.faces[f])
        for (int k = 0; k < 3; ++k) {
          double& coordinate = mesh.vertices[corner][k];
          const double saved = coordinate;
          coordinate = saved + step;
          const Eigen::Vector2d plus = residuals(f);
          coordinate = saved - step;
          const Eigen::Vector2d minus = residuals(f);
          coordinate = saved;
          const Eigen::Vector2d derivative = (plus - minus) / (2 * step); // per unit length, times edge / edge
          triplets.emplace_back(2 * f, 3 * corner + k, derivative[0]);
          triplets.emplace_back(2 * f + 1, 3 * corner + k, derivative[1]);
        }
    }
    Eigen::SparseMatrix<double> j(2 * nf, 3 * nv);
    j.setFromTriplets(triplets.begin(), triplets.end()); // duplicates (none here) would be summed
    Eigen::SparseMatrix<double> normal = j * j.transpose();
    for (int i = 0; i < 2 * nf; ++i) normal.coeffRef(i, i) += 1e-14;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd lambda = solver.solve(-r);
    const Eigen::VectorXd delta = edge * (j.transpose() * lambda);
    if (!delta.allFinite()) break;
    for (int v = 0; v < nv; ++v) mesh.vertices[v] += delta.segment<3>(3 * v);
    current = worst();
  }
  return current;
}

double median(std::vector<double> x) {
  if (x.empty()) return 0;
  const size_t m = x.size() / 2;
  std::nth_element(x.begin(), x.begin() + m, x.end());
  return x[m];
}

double triangleArea(const PolygonMesh& mesh) {
  double area = 0;
  for (const auto& f : mesh.faces)
    for (size_t i = 1; i + 1 < f.size(); ++i)
      area +=
          0.5 * (mesh.vertices[f[i]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[i + 1]] - mesh.vertices[f[0]]).norm();
  return area;
}

} // namespace

std::string CyclidicFitOptions::validate() const {
  if (count > 0) {
    if (network.spacing > 0 || network.rows > 0 || network.cols > 0) return "give the spacing or the count, not both";
  } else if (const std::string bad = network.validate(); !bad.empty()) {
    return bad;
  }
  if (count < 0) return "the count must be >= 0";
  if (!(proximityWeight >= 0 && anchorWeight >= 0 && normalWeight >= 0 && fairnessWeight >= 0 && chordWeight >= 0))
    return "weights must be >= 0";
  if (!(constraintWeight > 0 && growth >= 1)) return "the constraint weight must be > 0 and the growth >= 1";
  if (maxRounds < 1 || iterationsPerRound < 1) return "maxRounds and iterationsPerRound must be >= 1";
  if (!(symmetryGoal > 0 && circularTolerance > 0 && maxFrameDriftDeg > 0)) return "goals must be > 0";
  return "";
}

double spacingForCount(double area, int count) {
  return std::sqrt(area / std::max(1, count));
}

namespace detail {
std::unique_ptr<ceres::CostFunction> makeSymmetryCost(const double* weight, int axis) {
  return std::make_unique<SymmetryCost>(weight, axis);
}
std::unique_ptr<ceres::CostFunction> makeChordCost(double weight, int axis, double sign) {
  return std::make_unique<ChordCost>(weight, axis, sign);
}
std::unique_ptr<ceres::Manifold> makeRotationManifold() {
  return std::make_unique<RotationManifold>();
}
} // namespace detail

std::string coverageShortfall(double coverage, double minCoverage, const std::string& surface,
                              const std::string& relax) {
  if (coverage >= minCoverage) return "";
  return "the curvature-line network covers only " + formatShort(100 * coverage) + " % of the area of " + surface +
         " (at least " + formatShort(100 * minCoverage) +
         " % asked): its parametrization folds around umbilic regions, and dupin builds no singular vertices or "
         "T-junctions yet; fit a part of the surface without umbilics, or lower " +
         relax;
}

CyclidicFit fitCyclidicCas(const PolygonMesh& surface, const ReferenceSurface& reference,
                           const CyclidicFitOptions& options, const std::string& file, const LogFn& log) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string bad = options.validate(); !bad.empty()) throw std::invalid_argument("cyclidic fit: " + bad);
  CyclidicFit fit;
  CyclidicFitMetrics& m = fit.metrics;

  // 1. The initial net.
  NetworkOptions networkOptions = options.network;
  networkOptions.minBoundaryCellAngle = std::max(networkOptions.minBoundaryCellAngle, options.minCutCellAngle);
  if (options.count > 0) {
    networkOptions.spacing = spacingForCount(triangleArea(surface), options.count);
    networkOptions.rows = networkOptions.cols = 0;
  }
  const NetworkResult net = curvatureNetwork(surface, networkOptions, file, log);
  fit.network = net.quads;
  m.networkCoverage = net.coveredAreaFraction;
  m.networkSeconds = seconds(start);
  const PolygonMesh& mesh = net.quads;
  const MeshTopology topo(mesh, file);
  const int nv = mesh.numVertices();
  if (!topo.singularQuadVertices().empty()) {
    // Boundary vertices of valence 4 (concave corners of the net) are regular for the labels.
    for (int v : topo.singularQuadVertices())
      if (!topo.isBoundaryVertex(v))
        throw ComputationError(file + ": the curvature network has a singular interior vertex (" + std::to_string(v) +
                               ", valence " + std::to_string(topo.valence(v)) +
                               "); the cyclidic fit handles regular nets only");
  }
  const std::vector<int> roots = chooseRoots(mesh, topo);
  if (roots.size() != 1) throw ComputationError(file + ": the curvature network is not connected");
  const FrameField labelling = propagateFrames(mesh, topo, roots, {Frame::Identity()});
  const std::vector<std::int8_t>& labels = labelling.labels;
  for (int e = 0; e < topo.numEdges(); ++e)
    if (labels[2 * e + 1] != rotateLabel(labels[2 * e], 2))
      throw ComputationError(file + ": the curvature network's edge labels do not close up (edge " + std::to_string(e) +
                             "); the cyclidic fit handles regular nets only");

  // Normalized coordinates: x = (p − origin) / diagonal; residuals in median edges.
  const double diagonal = reference.diagonal();
  Vec3 origin = Vec3::Zero();
  for (const auto& p : mesh.vertices) origin += p / nv;
  std::vector<double> x(3 * nv), frames(9 * nv);
  for (int v = 0; v < nv; ++v) Eigen::Map<Vec3>{&x[3 * v]} = (mesh.vertices[v] - origin) / diagonal;
  std::vector<double> edgeLengths;
  for (int e = 0; e < topo.numEdges(); ++e)
    edgeLengths.push_back((mesh.vertices[topo.origin(2 * e)] - mesh.vertices[topo.target(2 * e)]).norm() / diagonal);
  const double scale = 1.0 / median(edgeLengths);

  // Initial frames: closest rotation to the projected chords (labelled axes) and Φ's normal.
  for (int v = 0; v < nv; ++v) {
    const Vec3 n = reference.closestPoint(mesh.vertices[v]).normal;
    Mat3 target = 2.0 * n * Vec3::UnitZ().transpose();
    for (int h : topo.fan(v)) {
      Vec3 c = mesh.vertices[topo.target(h)] - mesh.vertices[v];
      c -= n.dot(c) * n;
      if (!(c.norm() > 0)) continue;
      const int l = labels[h];
      target += labelSign(l) * c.normalized() * Vec3::Unit(labelAxis(l)).transpose();
    }
    Eigen::Map<Mat3>{&frames[9 * v]} = bestRotation(target);
  }

  // 2. The optimization.
  const auto optimizationStart = std::chrono::steady_clock::now();
  double constraint = options.constraintWeight;
  const double proximity = std::sqrt(options.proximityWeight);
  const double origin3[3] = {origin.x(), origin.y(), origin.z()};
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  RotationManifold rotation;
  for (int v = 0; v < nv; ++v) {
    problem.AddResidualBlock(
        detail::makeProximityCost(&reference, origin3, diagonal, &proximity, scale, false).release(), nullptr,
        &x[3 * v]);
    if (options.anchorWeight > 0)
      problem.AddResidualBlock(
          new AnchorCost(std::sqrt(options.anchorWeight) * scale, Eigen::Map<const Vec3>(&x[3 * v])), nullptr,
          &x[3 * v]);
    if (options.normalWeight > 0)
      problem.AddResidualBlock(new NormalCost(&reference, origin, diagonal, options.normalWeight), nullptr, &x[3 * v],
                               &frames[9 * v]);
  }
  // Boundary term for the net's boundary vertices that lie on ∂Φ (within a quarter edge).
  int onBoundary = 0;
  if (reference.hasBoundary())
    for (int v = 0; v < nv; ++v) {
      if (!topo.isBoundaryVertex(v)) continue;
      const BoundaryPoint bp = reference.closestBoundaryPoint(mesh.vertices[v]);
      if ((bp.point - mesh.vertices[v]).norm() / diagonal * scale > 0.25) continue;
      ++onBoundary;
      problem.AddResidualBlock(
          detail::makeProximityCost(&reference, origin3, diagonal, &proximity, scale, true).release(), nullptr,
          &x[3 * v]);
    }
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e, v = topo.origin(h), w = topo.target(h);
    problem.AddResidualBlock(new SymmetryCost(&constraint, labelAxis(labels[h])), nullptr, &x[3 * v], &x[3 * w],
                             &frames[9 * v], &frames[9 * w]);
  }
  if (options.chordWeight > 0)
    for (int h = 0; h < topo.numHalfedges(); ++h) {
      const int v = topo.origin(h), w = topo.target(h);
      problem.AddResidualBlock(new ChordCost(options.chordWeight, labelAxis(labels[h]), labelSign(labels[h])), nullptr,
                               &x[3 * v], &x[3 * w], &frames[9 * v]);
    }
  int fairTerms = 0;
  if (options.fairnessWeight > 0)
    for (const FlowLine& line : topo.flowLines()) {
      const int k = static_cast<int>(line.vertices.size());
      for (int i = line.closed ? 0 : 1; i < (line.closed ? k : k - 1); ++i) {
        const int u = line.vertices[(i + k - 1) % k], v = line.vertices[i], w = line.vertices[(i + 1) % k];
        problem.AddResidualBlock(new FairnessCost(std::sqrt(options.fairnessWeight) * scale), nullptr, &x[3 * u],
                                 &x[3 * v], &x[3 * w]);
        ++fairTerms;
      }
    }
  for (int v = 0; v < nv; ++v) problem.SetManifold(&frames[9 * v], &rotation);

  auto symmetryResidual = [&]() {
    double worst = 0;
    for (int e = 0; e < topo.numEdges(); ++e) {
      const int h = 2 * e, v = topo.origin(h), w = topo.target(h);
      const Frame carried = transportFrame(Eigen::Map<const Vec3>(&x[3 * v]), Eigen::Map<const Vec3>(&x[3 * w]),
                                           Eigen::Map<const Mat3>(&frames[9 * v]), labelAxis(labels[h]));
      worst = std::max(worst, (carried - Eigen::Map<const Mat3>(&frames[9 * w])).cwiseAbs().maxCoeff());
    }
    return worst;
  };

  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  // One evaluation thread: Ceres adds the per-thread sums of the cost and the gradient in an
  // order that depends on the thread count, and the rounds at growing weights amplify those
  // rounding differences (1 and 2 threads gave vertices 4e-13 apart), so the files would depend on
  // --threads (docs/determinism.md). The linear solver (CHOLMOD) dominates and is single-threaded.
  so.num_threads = 1;
  so.max_num_iterations = options.iterationsPerRound;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  logMessage(log, LogLevel::Info,
             "cyclidic fit: " + std::to_string(nv) + " vertices, " + std::to_string(topo.numEdges()) + " arcs, " +
                 std::to_string(onBoundary) + " on the boundary of the surface, " + std::to_string(fairTerms) +
                 " fairness terms; start: symmetry " + formatShort(symmetryResidual()));
  double symmetry = symmetryResidual();
  for (; m.rounds < options.maxRounds && symmetry > options.symmetryGoal;) {
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (summary.termination_type == ceres::FAILURE)
      throw ComputationError("cyclidic fit of " + file + ": the optimization failed: " + summary.message);
    m.iterations += static_cast<int>(summary.iterations.size()) - 1;
    logMessage(log, LogLevel::Debug, summary.FullReport());
    ++m.rounds;
    symmetry = symmetryResidual();
    logMessage(log, LogLevel::Info,
               "cyclidic fit: round " + std::to_string(m.rounds) + " (symmetry weight " + formatShort(constraint) +
                   "): symmetry " + formatShort(symmetry) + ", " + formatShort(seconds(start)) + " s");
    constraint *= options.growth;
  }
  m.optimizedSymmetry = symmetry;
  fit.optimizedMesh = mesh;
  fit.optimizedFrames.resize(nv);
  for (int v = 0; v < nv; ++v) {
    fit.optimizedMesh.vertices[v] = origin + diagonal * Eigen::Map<const Vec3>(&x[3 * v]);
    fit.optimizedFrames[v] = Eigen::Map<const Mat3>(&frames[9 * v]);
  }
  m.optimizationSeconds = seconds(optimizationStart);

  // 3. The exact finish.
  const auto finishStart = std::chrono::steady_clock::now();
  PolygonMesh circular = fit.optimizedMesh;
  const double optimumCircularity = measureCircularity(circular).maxRelative;
  const double reached =
      makeCircular(circular, 1e-6 * options.circularTolerance * diagonal, median(edgeLengths) * diagonal, 8);
  logMessage(log, LogLevel::Debug,
             "cyclidic fit: the optimum's faces are circular to " + formatShort(optimumCircularity) +
                 " of the diagonal, after the finish to " + formatShort(reached / diagonal));
  for (int v = 0; v < nv; ++v)
    m.finishMove = std::max(m.finishMove, (circular.vertices[v] - fit.optimizedMesh.vertices[v]).norm() / diagonal);
  const FrameField field = propagateFrames(circular, topo, roots, {fit.optimizedFrames[roots[0]]});
  fit.cas = casFromFrames(circular, field.frames, field.labels, true);
  const CyclidicCas& cas = fit.cas;
  m.numVertices = nv;
  m.numEdges = topo.numEdges();
  m.numFaces = topo.numFaces();
  m.maxCircularity = cas.metrics.maxCircularity;
  m.worstCircularFace = cas.metrics.worstCircularFace;
  m.sCons = cas.metrics.sCons;
  m.sSymm = cas.metrics.sSymm;
  m.sAng = cas.metrics.sAng;
  m.longArcs = cas.metrics.numLongArcs;
  for (int v = 0; v < nv; ++v) {
    const double drift = rotationAngleDeg(cas.frames[v], fit.optimizedFrames[v]);
    if (drift > m.frameDriftDeg || m.worstDriftVertex < 0) {
      m.frameDriftDeg = drift;
      m.worstDriftVertex = v;
    }
  }
  m.finishSeconds = seconds(finishStart);

  // Quality of the exact CAS.
  std::vector<double> turning;
  for (int e = 0; e < topo.numEdges(); ++e) {
    const CasEdge& edge = cas.edges[e];
    const Vec3 chord = cas.mesh.vertices[edge.w] - cas.mesh.vertices[edge.v];
    const double t = std::max(angleDeg(edge.avw, chord), angleDeg(edge.awv, -chord));
    turning.push_back(t);
    if (t > m.maxTurningDeg || m.worstTurningEdge < 0) {
      m.maxTurningDeg = t;
      m.worstTurningEdge = e;
    }
  }
  m.medianTurningDeg = median(turning);
  for (int v = 0; v < nv; ++v) {
    const SurfacePoint sp = reference.closestPoint(cas.mesh.vertices[v]);
    m.maxVertexDistance = std::max(m.maxVertexDistance, (sp.point - cas.mesh.vertices[v]).norm() / diagonal);
    const double a = angleDeg(cas.frames[v].col(2), sp.normal);
    if (a > m.maxNormalDeviationDeg || m.worstNormalVertex < 0) {
      m.maxNormalDeviationDeg = a;
      m.worstNormalVertex = v;
    }
  }
  for (const CyclidePatch& patch : cas.patches)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const Vec3 p = patch.point(0.125 + 0.25 * i, 0.125 + 0.25 * j);
        const double d = p.allFinite() ? (reference.closestPoint(p).point - p).norm() / diagonal
                                       : std::numeric_limits<double>::infinity();
        m.maxPatchDistance = std::max(m.maxPatchDistance, d);
      }

  if (!(m.maxCircularity <= options.circularTolerance))
    fit.problems.push_back("face circularity " + formatShort(m.maxCircularity) + " of the diagonal (goal " +
                           formatShort(options.circularTolerance) + "), worst face " +
                           std::to_string(m.worstCircularFace));
  if (!(m.frameDriftDeg <= options.maxFrameDriftDeg))
    fit.problems.push_back("the exact frames drifted " + formatShort(m.frameDriftDeg) +
                           " deg from the optimized ones at vertex " + std::to_string(m.worstDriftVertex) + " (limit " +
                           formatShort(options.maxFrameDriftDeg) + " deg; optimized symmetry residual " +
                           formatShort(m.optimizedSymmetry) + ")");
  m.seconds = seconds(start);
  logMessage(log, LogLevel::Info,
             "cyclidic fit: finish moved the vertices by " + formatShort(m.finishMove) +
                 " of the diagonal, circularity " + formatShort(m.maxCircularity) + ", frames drifted " +
                 formatShort(m.frameDriftDeg) + " deg; turning max " + formatShort(m.maxTurningDeg) + " deg, median " +
                 formatShort(m.medianTurningDeg) + " deg; " + formatShort(m.seconds) + " s");
  return fit;
}

} // namespace dupin
