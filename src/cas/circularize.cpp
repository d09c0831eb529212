#include "cas/circularize.h"

#include "common/format.h"

#include "common/error.h"
#include "geometry/circle.h"
#include "mesh/mesh_topology.h"
#include "surface/reference_surface.h"

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace dupin {

namespace {

using Vec3 = Eigen::Vector3d;
using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Weight w of the edge safeguard w·(1 − ℓ/a)² below the activation length a. Its residual and
/// Jacobian are continuous at ℓ = a (a plain hinge there made Levenberg–Marquardt crawl); against a
/// circle residual pulling with force F the edge stops where (1 − ℓ/a)³ = F·a / (2w²), which for
/// circle residuals up to a median edge keeps ℓ above ~0.75 a, well above the hard limit a/2.
constexpr double kSafeguardWeight = 3.0;
/// A step taken with a trust region at least this large had little Levenberg–Marquardt damping
/// (Jacobi-scaled diagonal weight <= 1e-3): the model was trusted, so the next round may begin.
constexpr double kGaussNewtonRadius = 1e3;
/// Initial trust region radius of phase 2 (see circularize()), and the largest radius allowed at
/// all: Levenberg–Marquardt then always adds at least 1e-10 of the diagonal to the normal
/// equations, which keeps them numerically positive definite even when the regularization has
/// decayed to nothing (a larger radius let CHOLMOD fail on nearly singular systems).
constexpr double kProximalRadius = 1e10;

// ---------------------------------------------------------------------------------------------
// Cost functions. Vertices are normalized coordinates; `scale_` = 1 / median edge turns lengths
// into median-edge units. Jacobians are analytic (checked with ceres::GradientChecker in tests).

/// Vertex v on the circle (centre c, radius r, unit axis n): residuals n·(v − c) and ‖v − c‖ − r.
class CircleIncidenceCost final : public ceres::SizedCostFunction<2, 3, 4, 3> {
public:
  explicit CircleIncidenceCost(double scale) : scale_(scale) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> v(p[0]), c(p[1]), n(p[2]);
    const double radius = p[1][3];
    const Vec3 d = v - c;
    const double len = d.norm();
    residuals[0] = scale_ * n.dot(d);
    residuals[1] = scale_ * (len - radius);
    if (!jacobians) return true;
    // A vertex exactly at the centre has no radial direction (never happens for a real face).
    const Vec3 u = len > 0 ? Vec3(d / len) : Vec3::Zero();
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[0]);
      j.row(0) = scale_ * n.transpose();
      j.row(1) = scale_ * u.transpose();
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j(jacobians[1]);
      j.block<1, 3>(0, 0) = -scale_ * n.transpose();
      j(0, 3) = 0.0;
      j.block<1, 3>(1, 0) = -scale_ * u.transpose();
      j(1, 3) = -scale_;
    }
    if (jacobians[2]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[2]);
      j.row(0) = scale_ * d.transpose();
      j.row(1).setZero();
    }
    return true;
  }

private:
  double scale_;
};

/// weight · scale · (v − target): closeness to the input vertex.
class ClosenessCost final : public ceres::SizedCostFunction<3, 3> {
public:
  ClosenessCost(const double* weight, double scale, const double* target)
      : weight_(weight), scale_(scale), target_(target[0], target[1], target[2]) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const double k = *weight_ * scale_;
    Eigen::Map<Vec3>{residuals} = k * (Eigen::Map<const Vec3>(p[0]) - target_);
    if (jacobians && jacobians[0])
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]} = k * Eigen::Matrix3d::Identity();
    return true;
  }

private:
  const double* weight_;
  double scale_;
  Vec3 target_;
};

/// weight · scale · (u − 2v + w) along a flow line: the vertex part of f_Δ (paper eq. (2)).
class FairnessCost final : public ceres::SizedCostFunction<3, 3, 3, 3> {
public:
  FairnessCost(const double* weight, double scale) : weight_(weight), scale_(scale) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const double k = *weight_ * scale_;
    Eigen::Map<Vec3>{residuals} =
        k * (Eigen::Map<const Vec3>(p[0]) - 2.0 * Eigen::Map<const Vec3>(p[1]) + Eigen::Map<const Vec3>(p[2]));
    if (!jacobians) return true;
    const double factor[3] = {k, -2.0 * k, k};
    for (int i = 0; i < 3; ++i)
      if (jacobians[i])
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[i]} =
            factor[i] * Eigen::Matrix3d::Identity();
    return true;
  }

private:
  const double* weight_;
  double scale_;
};

/// weight · (cos∠(prev − v, next − v) − cos θ₀): keeps the corner angle of a face at vertex v
/// near its input value θ₀ (a principal net stays principal: its corners stay near 90°).
class CornerAngleCost final : public ceres::SizedCostFunction<1, 3, 3, 3> {
public:
  CornerAngleCost(const double* weight, double targetCosine) : weight_(weight), target_(targetCosine) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> prev(p[0]), v(p[1]), next(p[2]);
    const Vec3 a = prev - v, b = next - v;
    const double la = a.norm(), lb = b.norm();
    const double k = *weight_;
    if (!(la > 0 && lb > 0)) { // a collapsed side has no angle (the edge safeguard prevents it)
      residuals[0] = 0;
      if (jacobians)
        for (int i = 0; i < 3; ++i)
          if (jacobians[i]) Eigen::Map<Vec3>{jacobians[i]}.setZero();
      return true;
    }
    const double c = a.dot(b) / (la * lb);
    residuals[0] = k * (c - target_);
    if (!jacobians) return true;
    const Vec3 ga = k * (b / (la * lb) - c * a / (la * la)), gb = k * (a / (la * lb) - c * b / (lb * lb));
    if (jacobians[0]) Eigen::Map<Vec3>{jacobians[0]} = ga;
    if (jacobians[1]) Eigen::Map<Vec3>{jacobians[1]} = -(ga + gb);
    if (jacobians[2]) Eigen::Map<Vec3>{jacobians[2]} = gb;
    return true;
  }

private:
  const double* weight_;
  double target_;
};

/// weight · max(0, 1 − ‖u − v‖ / activation): keeps an edge from collapsing.
class EdgeSafeguardCost final : public ceres::SizedCostFunction<1, 3, 3> {
public:
  EdgeSafeguardCost(double weight, double activation) : weight_(weight), activation_(activation) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Vec3 d = Eigen::Map<const Vec3>(p[0]) - Eigen::Map<const Vec3>(p[1]);
    const double len = d.norm();
    const bool active = len < activation_;
    const double t = active ? 1.0 - len / activation_ : 0.0;
    residuals[0] = weight_ * t * t;
    if (!jacobians) return true;
    const Vec3 g = active && len > 0 ? Vec3(-2.0 * weight_ * t / activation_ * d / len) : Vec3::Zero();
    if (jacobians[0]) Eigen::Map<Vec3>{jacobians[0]} = g;
    if (jacobians[1]) Eigen::Map<Vec3>{jacobians[1]} = -g;
    return true;
  }

private:
  double weight_, activation_;
};

/// f_prox (paper §2.1): distance of v from the tangent plane T_π(v) of Φ, or for a boundary vertex
/// from the tangent line T_π∂(v) of ∂Φ. The closest point is recomputed at every evaluation; the
/// derivative holds the plane (line) fixed, which for a smooth surface is the exact gradient of
/// the signed distance.
class ProximityCost final : public ceres::CostFunction {
public:
  ProximityCost(const ReferenceSurface* surface, const double* origin, double diagonal, const double* weight,
                double scale, bool boundary)
      : surface_(surface), origin_(origin[0], origin[1], origin[2]), diagonal_(diagonal), weight_(weight),
        scale_(scale), boundary_(boundary) {
    set_num_residuals(boundary ? 3 : 1);
    mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> v(p[0]);
    const Vec3 x = origin_ + diagonal_ * v;
    const double k = *weight_ * scale_;
    if (!boundary_) {
      // The previous result of this vertex prunes the search (Ceres evaluates each residual block
      // from one thread at a time, so the hint needs no lock).
      const SurfacePoint sp = hint_.face >= 0 ? surface_->closestPoint(x, hint_) : surface_->closestPoint(x);
      hint_ = sp;
      const Vec3 q = (sp.point - origin_) / diagonal_;
      residuals[0] = k * sp.normal.dot(v - q);
      if (jacobians && jacobians[0]) Eigen::Map<Vec3>{jacobians[0]} = k * sp.normal;
      return true;
    }
    const BoundaryPoint bp = surface_->closestBoundaryPoint(x);
    const Vec3 q = (bp.point - origin_) / diagonal_;
    const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - bp.tangent * bp.tangent.transpose();
    Eigen::Map<Vec3>{residuals} = k * projector * (v - q);
    if (jacobians && jacobians[0])
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]} = k * projector;
    return true;
  }

private:
  const ReferenceSurface* surface_;
  Vec3 origin_;
  double diagonal_;
  const double* weight_;
  double scale_;
  bool boundary_;
  mutable SurfacePoint hint_;
};

// ---------------------------------------------------------------------------------------------

/// The circle that best fits four points: plane through their centroid with the Newell normal
/// (oriented like the face), algebraic (Kåsa) circle fit in that plane, mean radius.
void fitCircle(const std::vector<int>& face, const double* x, double* centreRadius, double* axis) {
  Vec3 p[4];
  Vec3 m = Vec3::Zero();
  for (int i = 0; i < 4; ++i) m += (p[i] = Eigen::Map<const Vec3>(x + 3 * face[i]));
  m /= 4.0;
  Vec3 normal = Vec3::Zero();
  for (int i = 0; i < 4; ++i) normal += (p[i] - m).cross(p[(i + 1) % 4] - m);
  if (!(normal.norm() > 0)) normal = Vec3::UnitZ();
  normal.normalize();
  const Vec3 e1 = (p[0] - m - (p[0] - m).dot(normal) * normal).normalized();
  const Vec3 e2 = normal.cross(e1);
  Eigen::Matrix<double, 4, 3> a;
  Eigen::Vector4d b;
  for (int i = 0; i < 4; ++i) {
    const double u = (p[i] - m).dot(e1), w = (p[i] - m).dot(e2);
    a.row(i) << 2 * u, 2 * w, 1.0;
    b(i) = u * u + w * w;
  }
  Vec3 centre = m;
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 4, 3>> qr(a);
  if (qr.rank() == 3) {
    const Vec3 s = qr.solve(b);
    centre = m + s(0) * e1 + s(1) * e2;
  }
  double radius = 0;
  for (int i = 0; i < 4; ++i) radius += (p[i] - centre).norm() / 4.0;
  Eigen::Map<Vec3>{centreRadius} = centre;
  centreRadius[3] = radius;
  Eigen::Map<Vec3>{axis} = normal;
}

/// The unique edges of a mesh as vertex pairs (via the face-side grouping of polygon_mesh.h).
std::vector<std::pair<int, int>> uniqueEdges(const PolygonMesh& mesh) {
  const detail::FaceSideGroups g = detail::groupFaceSidesByEdge(mesh);
  std::vector<std::pair<int, int>> edges(g.numGroups());
  for (int k = 0; k < g.numGroups(); ++k) {
    const int s = g.sides[g.groupStart[k]];
    edges[k] = {g.sideFrom[s], g.sideTo[s]};
  }
  return edges;
}

double medianEdge(const std::vector<Vec3>& p, const std::vector<std::pair<int, int>>& edges) {
  std::vector<double> len(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) len[e] = (p[edges[e].first] - p[edges[e].second]).norm();
  if (len.empty()) return 0.0;
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  return len[len.size() / 2];
}

/// checkCircularity() on raw positions with precomputed edges.
CircularityCheck measureFaces(const std::vector<Vec3>& p, const std::vector<std::vector<int>>& faces,
                              const std::vector<std::pair<int, int>>& edges, double tolerance,
                              double collapsedEdgeFraction) {
  CircularityCheck check;
  const double diagonal = boundingBoxDiagonal(p);
  const double collapsed = collapsedEdgeFraction * medianEdge(p, edges);
  check.perFace.assign(faces.size(), 0.0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& q = faces[f];
    if (q.size() != 4) continue;
    bool degenerate = false;
    for (int i = 0; i < 4; ++i) degenerate |= !((p[q[i]] - p[q[(i + 1) % 4]]).norm() >= collapsed);
    const double c = degenerate ? kInf : concyclicityResidual(p[q[0]], p[q[1]], p[q[2]], p[q[3]]) / diagonal;
    check.perFace[f] = c;
    check.collapsedFaces += degenerate ? 1 : 0;
    if (!(c <= tolerance)) check.failedFaces.push_back(static_cast<int>(f));
    if (check.worstFace < 0 || c > check.maxCircularity) {
      check.maxCircularity = c;
      check.worstFace = static_cast<int>(f);
    }
  }
  return check;
}

/// Regularization weights of the current round, read by the cost functions through pointers.
struct Weights {
  double closeness = 0, proximity = 0, fairness = 0, angle = 0;
};

/// The corner angles of the quads of `faces` at positions `p`, in degrees, face by face.
std::vector<double> cornerAngles(const std::vector<Vec3>& p, const std::vector<std::vector<int>>& faces) {
  std::vector<double> angles;
  for (const auto& q : faces) {
    const int n = static_cast<int>(q.size());
    for (int i = 0; i < n; ++i) {
      const Vec3 a = p[q[(i + n - 1) % n]] - p[q[i]], b = p[q[(i + 1) % n]] - p[q[i]];
      angles.push_back(std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI);
    }
  }
  return angles;
}

/// Everything the solver works on, in normalized coordinates (centroid at the origin, bounding-box
/// diagonal 1), and the problem built from it.
struct State {
  const PolygonMesh& input;
  const ReferenceSurface* reference;
  const CircularizeOptions& options;
  std::vector<std::pair<int, int>> edges;
  std::vector<double> activation;              ///< per edge: where the safeguard starts (normalized)
  std::vector<std::array<int, 3>> fairTriples; ///< consecutive vertices of flow lines
  std::vector<int> boundaryVertices;
  std::vector<std::array<int, 3>> corners; ///< (previous, vertex, next) of every face corner
  std::vector<double> cornerCosines;       ///< their input cosines
  std::vector<double> x;                   ///< 3 per vertex
  std::vector<double> circle, axis;        ///< per face: centre + radius (4), unit axis (3)
  Vec3 origin = Vec3::Zero();
  double diagonal = 1.0;
  double scale = 1.0; ///< 1 / median input edge (normalized)
  Weights weights;
  ceres::SphereManifold<3> sphere;
  Clock::time_point start;

  State(const PolygonMesh& mesh, const ReferenceSurface* surface, const CircularizeOptions& opts)
      : input(mesh), reference(surface), options(opts), edges(uniqueEdges(mesh)), start(Clock::now()) {}

  double* vertex(int v) { return x.data() + 3 * v; }
  /// The current vertices (normalized).
  std::vector<Vec3> positions() const {
    std::vector<Vec3> p(input.vertices.size());
    for (size_t v = 0; v < p.size(); ++v) p[v] = Eigen::Map<const Vec3>(x.data() + 3 * v);
    return p;
  }
  /// Shortest edge relative to its safeguard length, half the activation length (>= 1: holds).
  double safeguardRatio(const std::vector<Vec3>& normalized) const {
    double worst = kInf;
    for (size_t e = 0; e < edges.size(); ++e)
      worst =
          std::min(worst, (normalized[edges[e].first] - normalized[edges[e].second]).norm() / (0.5 * activation[e]));
    return worst;
  }
  /// Max distance of a vertex from Φ or, without one, from its input position; relative to the
  /// input diagonal.
  double maxDistance(const std::vector<Vec3>& normalized) const {
    double worst = 0;
    for (size_t v = 0; v < normalized.size(); ++v) {
      const Vec3 xv = origin + diagonal * normalized[v];
      const double d = reference ? (reference->closestPoint(xv).point - xv).norm() : (xv - input.vertices[v]).norm();
      worst = std::max(worst, d / diagonal);
    }
    return worst;
  }

  /// The target functional. `anchor` (normalized, 3 per vertex) is what closeness pulls towards;
  /// f_Δ is included only if `withFairness`.
  std::unique_ptr<ceres::Problem> buildProblem(const std::vector<double>& anchor, bool withFairness) {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    auto problem = std::make_unique<ceres::Problem>(po);
    for (int f = 0; f < input.numFaces(); ++f) {
      for (int v : input.faces[f])
        problem->AddResidualBlock(new CircleIncidenceCost(scale), nullptr, vertex(v), &circle[4 * f], &axis[3 * f]);
      problem->SetManifold(&axis[3 * f], &sphere);
    }
    for (int v = 0; v < input.numVertices(); ++v)
      problem->AddResidualBlock(new ClosenessCost(&weights.closeness, scale, &anchor[3 * v]), nullptr, vertex(v));
    if (withFairness)
      for (const auto& t : fairTriples)
        problem->AddResidualBlock(new FairnessCost(&weights.fairness, scale), nullptr, vertex(t[0]), vertex(t[1]),
                                  vertex(t[2]));
    if (options.angleWeight > 0)
      for (size_t c = 0; c < corners.size(); ++c)
        problem->AddResidualBlock(new CornerAngleCost(&weights.angle, cornerCosines[c]), nullptr, vertex(corners[c][0]),
                                  vertex(corners[c][1]), vertex(corners[c][2]));
    for (size_t e = 0; e < edges.size(); ++e)
      if (activation[e] > 0)
        problem->AddResidualBlock(new EdgeSafeguardCost(kSafeguardWeight, activation[e]), nullptr,
                                  vertex(edges[e].first), vertex(edges[e].second));
    if (reference) {
      for (int v = 0; v < input.numVertices(); ++v)
        problem->AddResidualBlock(
            new ProximityCost(reference, origin.data(), diagonal, &weights.proximity, scale, false), nullptr,
            vertex(v));
      for (int v : boundaryVertices)
        problem->AddResidualBlock(
            new ProximityCost(reference, origin.data(), diagonal, &weights.proximity, scale, true), nullptr, vertex(v));
    }
    return problem;
  }
};

/// One progress line per Levenberg–Marquardt iteration, the weight schedule, the stopping rule
/// (every face within the tolerance, no edge below the safeguard) and the time-to-accuracy history.
///
/// The schedule runs inside a Ceres solve: after a successful Gauss–Newton-like step (trust region
/// radius at least kGaussNewtonRadius, i.e. little Levenberg–Marquardt damping) the regularization
/// weights, read by the cost functions through pointers, are multiplied by `decay` (proximalDecay
/// in phase 2; the paper changes its weights "in each round of iteration"). Ceres then compares the next candidate,
/// costed with the new weights, against the current cost under the old ones; since weights only
/// decrease this errs towards accepting that one step, and the Jacobian at the accepted point uses
/// the new weights. One solve instead of one per round saves the preprocessing and the symbolic
/// Cholesky analysis of every round.
class Monitor final : public ceres::IterationCallback {
public:
  Monitor(State& state, const LogFn& log, std::vector<CircularizeIteration>& history)
      : state_(state), log_(log), history_(history) {
    setRound(0);
  }
  int round = 0;
  int stopAtRound = std::numeric_limits<int>::max(); ///< end the solve when this round begins
  int proximalFrom = -1; ///< first round of phase 2 (closeness anchored at the phase-1 result), or -1
  bool reached = false;

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const bool fresh = s.iteration == 0 || s.step_is_successful;
    // Weights set here are used from the next Jacobian on: the step about to be taken was computed
    // with the current ones, so the round advances already at iteration 0 (else one step is lost).
    const bool advance = s.iteration == 0 || (s.step_is_successful && s.trust_region_radius >= kGaussNewtonRadius);
    if (s.iteration == 0 && !history_.empty()) { // a later solve starts from the state of the last line
      if (round + 1 < state_.options.maxRounds) setRound(round + 1);
      return ceres::SOLVER_CONTINUE;
    }
    if (fresh) {
      const std::vector<Vec3> p = state_.positions();
      const CircularityCheck check = measureFaces(p, state_.input.faces, state_.edges, state_.options.tolerance,
                                                  state_.options.collapsedEdgeFraction);
      last_.maxCircularity = check.maxCircularity;
      last_.maxDistance = state_.maxDistance(p);
      reached = check.failedFaces.empty() && state_.safeguardRatio(p) >= 1.0;
    }
    last_.round = round;
    last_.iteration = static_cast<int>(history_.size());
    last_.cost = s.cost;
    last_.seconds = std::chrono::duration<double>(Clock::now() - state_.start).count();
    history_.push_back(last_);
    logMessage(log_, LogLevel::Info,
               "circularize: iteration " + std::to_string(last_.iteration) + " (round " + std::to_string(round) +
                   "): cost " + formatShort(s.cost) + ", max circularity " + formatShort(last_.maxCircularity) +
                   (state_.reference ? ", max distance to reference " : ", max move ") +
                   formatShort(last_.maxDistance) + ", " + formatShort(last_.seconds) + " s");
    if (reached) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    if (advance && round + 1 < state_.options.maxRounds) {
      setRound(round + 1);
      if (round >= stopAtRound) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

private:
  void setRound(int r) {
    round = r;
    // Phase 1 decays by `decay`, the proximal phase 2 by proximalDecay.
    const int first = proximalFrom < 0 ? r : std::min(r, proximalFrom);
    const double m = std::pow(state_.options.decay, first) * std::pow(state_.options.proximalDecay, r - first);
    state_.weights.closeness = state_.options.closenessWeight * m;
    state_.weights.proximity = state_.options.proximityWeight * m;
    state_.weights.fairness = state_.options.fairnessWeight * m;
    state_.weights.angle = state_.options.angleWeight * m;
  }

  State& state_;
  const LogFn& log_;
  std::vector<CircularizeIteration>& history_;
  CircularizeIteration last_;
};

std::string facesList(const std::vector<int>& faces, size_t limit) {
  std::string s;
  for (size_t i = 0; i < faces.size() && i < limit; ++i) s += (i ? " " : "") + std::to_string(faces[i]);
  if (faces.size() > limit) s += " ...";
  return s;
}

} // namespace

std::string CircularizeOptions::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  auto nonNegative = [](double v) { return std::isfinite(v) && v >= 0; };
  if (!positive(tolerance) || tolerance >= 1) return "tolerance must be in (0, 1)";
  if (!nonNegative(closenessWeight)) return "closenessWeight must be >= 0";
  if (!nonNegative(proximityWeight)) return "proximityWeight must be >= 0";
  if (!nonNegative(fairnessWeight)) return "fairnessWeight must be >= 0";
  if (!nonNegative(angleWeight)) return "angleWeight must be >= 0";
  if (!(angleFaceCircularity >= 0)) return "angleFaceCircularity must be >= 0";
  if (!(boundaryReach >= 0)) return "boundaryReach must be >= 0";
  if (!positive(decay) || decay > 1) return "decay must be in (0, 1]";
  if (!positive(proximalDecay) || proximalDecay > 1) return "proximalDecay must be in (0, 1]";
  if (maxRounds < 1) return "maxRounds must be >= 1";
  if (fairnessSteps < 0) return "fairnessSteps must be >= 0";
  if (iterations < 1) return "iterations must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  if (!nonNegative(minEdgeFraction) || minEdgeFraction >= 0.5) return "minEdgeFraction must be in [0, 0.5)";
  if (!nonNegative(collapsedEdgeFraction) || collapsedEdgeFraction >= 1)
    return "collapsedEdgeFraction must be in [0, 1)";
  return "";
}

CircularityCheck checkCircularity(const PolygonMesh& mesh, double tolerance, double collapsedEdgeFraction) {
  if (const std::string bad = detail::checkFaceIndices(mesh, false); !bad.empty()) throw InputError("", bad);
  return measureFaces(mesh.vertices, mesh.faces, uniqueEdges(mesh), tolerance, collapsedEdgeFraction);
}

namespace detail {

std::unique_ptr<ceres::CostFunction> makeCircleIncidenceCost(double scale) {
  return std::make_unique<CircleIncidenceCost>(scale);
}
std::unique_ptr<ceres::CostFunction> makeClosenessCost(const double* weight, double scale, const double target[3]) {
  return std::make_unique<ClosenessCost>(weight, scale, target);
}
std::unique_ptr<ceres::CostFunction> makeFairnessCost(const double* weight, double scale) {
  return std::make_unique<FairnessCost>(weight, scale);
}
std::unique_ptr<ceres::CostFunction> makeCornerAngleCost(const double* weight, double targetCosine) {
  return std::make_unique<CornerAngleCost>(weight, targetCosine);
}
std::unique_ptr<ceres::CostFunction> makeEdgeSafeguardCost(double weight, double activation) {
  return std::make_unique<EdgeSafeguardCost>(weight, activation);
}
std::unique_ptr<ceres::CostFunction> makeProximityCost(const ReferenceSurface* surface, const double origin[3],
                                                       double diagonal, const double* weight, double scale,
                                                       bool boundary) {
  return std::make_unique<ProximityCost>(surface, origin, diagonal, weight, scale, boundary);
}

} // namespace detail

CircularizeResult circularize(const PolygonMesh& quads, const ReferenceSurface* reference,
                              const CircularizeOptions& options, const LogFn& log) {
  if (const std::string bad = options.validate(); !bad.empty()) throw std::invalid_argument("circularize: " + bad);
  MeshRequirements req;
  req.faceSize = 4;
  validateMesh(quads, req, "");
  const MeshTopology topo(quads);
  const int nv = quads.numVertices(), nf = quads.numFaces();

  CircularizeResult result;
  result.sProx = std::numeric_limits<double>::quiet_NaN();
  State state(quads, reference, options);

  // Normalize: centroid to the origin, bounding-box diagonal to 1; residuals in median edges.
  for (const Vec3& p : quads.vertices) state.origin += p / nv;
  state.diagonal = boundingBoxDiagonal(quads.vertices);
  state.x.resize(3 * nv);
  for (int v = 0; v < nv; ++v) Eigen::Map<Vec3>(state.vertex(v)) = (quads.vertices[v] - state.origin) / state.diagonal;
  const std::vector<double> x0 = state.x;
  const std::vector<Vec3> p0 = state.positions();
  const double median = medianEdge(p0, state.edges);
  state.scale = 1.0 / median;
  const double safeguard = options.minEdgeFraction * median;
  for (const auto& [a, b] : state.edges) state.activation.push_back(std::min(2.0 * safeguard, (p0[a] - p0[b]).norm()));
  for (const FlowLine& line : topo.flowLines()) {
    const int k = static_cast<int>(line.vertices.size());
    for (int i = line.closed ? 0 : 1; i < (line.closed ? k : k - 1); ++i)
      state.fairTriples.push_back({line.vertices[(i + k - 1) % k], line.vertices[i], line.vertices[(i + 1) % k]});
  }
  for (const auto& q : quads.faces) {
    // Faces far from circular (a cell cut by the boundary is a trapezoid, not cyclic) must change
    // their corners: only the nearly circular ones (the principal net) keep theirs.
    if (concyclicityResidual(p0[q[0]], p0[q[1]], p0[q[2]], p0[q[3]]) > options.angleFaceCircularity * median) continue;
    for (int i = 0; i < 4; ++i) {
      const int prev = q[(i + 3) % 4], v = q[i], next = q[(i + 1) % 4];
      state.corners.push_back({prev, v, next});
      const Vec3 a = p0[prev] - p0[v], b = p0[next] - p0[v];
      state.cornerCosines.push_back(a.dot(b) / (a.norm() * b.norm()));
    }
  }
  if (reference && reference->hasBoundary())
    for (int v = 0; v < nv; ++v)
      // Only boundary vertices of the net that start on ∂Φ are held to it: a boundary vertex
      // inside Φ (a staircase or notch of a network) pulled to the rim would shear every face
      // between it and the rim (issue 14: 90° corners became 56–124°).
      if (topo.isBoundaryVertex(v) &&
          (reference->closestBoundaryPoint(quads.vertices[v]).point - quads.vertices[v]).norm() <=
              options.boundaryReach * median * state.diagonal)
        state.boundaryVertices.push_back(v);

  // Auxiliary circles, fitted to the input faces.
  state.circle.resize(4 * nf);
  state.axis.resize(3 * nf);
  for (int f = 0; f < nf; ++f) fitCircle(quads.faces[f], state.x.data(), &state.circle[4 * f], &state.axis[3 * f]);

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.num_threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // The monitor ends the solve at the tolerance; these only stop a solve that cannot improve.
  so.max_trust_region_radius = kProximalRadius;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  so.update_state_every_iteration = true; // the monitor measures the current vertices
  Monitor monitor(state, log, result.history);
  so.callbacks.push_back(&monitor);

  // Phase 1 with f_Δ for fairnessSteps steps; phase 2 without it (f_Δ couples vertices two apart
  // along flow lines, which makes the Cholesky factorization three to four times as expensive)
  // and with closeness re-anchored at the phase-1 result, so that the fairing is kept: without
  // f_Δ the closeness term alone decides where vertices settle along the circular meshes.
  const bool withFairness = options.fairnessWeight > 0 && options.fairnessSteps > 0;
  const bool twoPhases = withFairness && options.fairnessSteps + 1 < options.maxRounds;
  std::string lastMessage;
  for (int phase = 0; phase < (twoPhases ? 2 : 1) && !monitor.reached; ++phase) {
    const bool fairness = withFairness && phase == 0;
    if (phase == 1) monitor.proximalFrom = monitor.round;
    // The weights set after step k are in force from step k + 2 on (Ceres evaluated the Jacobian for
    // step k + 1 before calling back), so phase 1 stops when round fairnessSteps + 1 is set.
    monitor.stopAtRound = twoPhases && phase == 0 ? options.fairnessSteps + 1 : std::numeric_limits<int>::max();
    const std::unique_ptr<ceres::Problem> problem = state.buildProblem(phase == 0 ? x0 : state.x, fairness);
    so.max_num_iterations = std::max(1, options.iterations - result.iterations);
    ceres::Solver::Summary summary;
    ceres::Solve(so, problem.get(), &summary);
    result.iterations += std::max(0, static_cast<int>(summary.iterations.size()) - 1);
    lastMessage = summary.message;
    // Phase 2 is a proximal method (closeness anchored at its start): that term damps the steps, so
    // Levenberg–Marquardt starts almost undamped; otherwise its damping (radius growing 3× per
    // step from the default 1e4) would make convergence linear.
    so.initial_trust_region_radius = kProximalRadius;
    if (summary.termination_type == ceres::FAILURE || result.iterations >= options.iterations) break;
  }
  result.rounds = monitor.round + 1;

  // Results in input units.
  result.mesh.faces = quads.faces;
  // Input plus the displacement: unmoved vertices come back bit for bit (an exact net is a fixed
  // point), moved ones without the rounding of a round trip through normalized coordinates.
  result.mesh.vertices = quads.vertices;
  for (int v = 0; v < nv; ++v)
    result.mesh.vertices[v] +=
        state.diagonal * (Eigen::Map<const Vec3>(state.vertex(v)) - Eigen::Map<const Vec3>(&x0[3 * v]));
  const std::vector<Vec3> p = state.positions();
  const CircularityCheck check =
      measureFaces(result.mesh.vertices, quads.faces, state.edges, options.tolerance, options.collapsedEdgeFraction);
  // Faces with an edge below its safeguard length fail too.
  std::vector<char> failed(nf, 0);
  for (int f : check.failedFaces) failed[f] = 1;
  int belowSafeguard = 0;
  for (int f = 0; f < nf; ++f) {
    const auto& q = quads.faces[f];
    for (int i = 0; i < 4 && !failed[f]; ++i) {
      const Vec3 a0 = p0[q[i]] - p0[q[(i + 1) % 4]];
      const double hard = 0.5 * std::min(2.0 * safeguard, a0.norm());
      if ((p[q[i]] - p[q[(i + 1) % 4]]).norm() < hard) {
        failed[f] = 1;
        ++belowSafeguard;
      }
    }
  }
  for (int f = 0; f < nf; ++f)
    if (failed[f]) result.failedFaces.push_back(f);
  result.maxCircularity = check.maxCircularity;
  result.worstFace = check.worstFace;
  for (int v = 0; v < nv; ++v)
    result.maxMove = std::max(result.maxMove, (result.mesh.vertices[v] - quads.vertices[v]).norm() / state.diagonal);
  if (reference) result.sProx = state.maxDistance(p);
  result.shortestEdge = kInf;
  for (const auto& [a, b] : state.edges)
    result.shortestEdge = std::min(result.shortestEdge, (p[a] - p[b]).norm() / median);
  {
    const std::vector<double> before = cornerAngles(quads.vertices, quads.faces);
    const std::vector<double> after = cornerAngles(result.mesh.vertices, quads.faces);
    result.inputCornerAngles = {*std::min_element(before.begin(), before.end()),
                                *std::max_element(before.begin(), before.end())};
    result.cornerAngles = {*std::min_element(after.begin(), after.end()),
                           *std::max_element(after.begin(), after.end())};
    for (size_t c = 0; c < before.size(); ++c)
      result.maxCornerAngleChange = std::max(result.maxCornerAngleChange, std::abs(after[c] - before[c]));
  }
  result.converged = result.failedFaces.empty();
  result.seconds = std::chrono::duration<double>(Clock::now() - state.start).count();

  std::ostringstream msg;
  if (result.converged) {
    msg << "every face within " << formatShort(options.tolerance) << " of the diagonal (max "
        << formatShort(result.maxCircularity) << ") after " << result.iterations << " iterations, " << result.rounds
        << " rounds";
  } else {
    msg << result.failedFaces.size() << " of " << nf << " faces not circular within " << formatShort(options.tolerance);
    if (check.collapsedFaces) msg << " (" << check.collapsedFaces << " with a collapsed edge)";
    if (belowSafeguard) msg << " (" << belowSafeguard << " more with an edge below the safeguard)";
    msg << " after " << result.iterations << " iterations, " << result.rounds
        << " rounds; faces: " << facesList(result.failedFaces, 20) << "; solver: " << lastMessage;
  }
  result.message = msg.str();
  return result;
}

} // namespace dupin
