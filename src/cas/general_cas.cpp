#include "cas/general_cas.h"

#include "common/format.h"

#include "cas/circularize.h"
#include "cas/mean_curvature.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/reference_surface.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace dupin {

std::string GeneralCasOptions::validate() const {
  if (!(proximityWeight >= 0 && fairnessWeight >= 0 && constraintWeight > 0 && growth >= 1))
    return "weights must be >= 0 (constraint weight > 0, growth >= 1)";
  if (maxRounds < 1 || iterationsPerRound < 1) return "maxRounds and iterationsPerRound must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  if (cgIterations < 1 || directLimit < 0) return "cgIterations must be >= 1 and directLimit >= 0";
  if (!(goals.plDeg >= 0 && goals.cons >= 0 && goals.ang >= 0)) return "goals must be >= 0 (0: the type's default)";
  if (std::string problem = meanCurvature.validate(); !problem.empty()) return problem;
  return radius.validate();
}

GeneralCasGoals defaultGoals(CasType type) {
  switch (type) {
  case CasType::Quad:
    return {1e-5, 1e-6, 7e-5};
  case CasType::Hex:
    return {7e-6, 2e-7, 1e-4};
  case CasType::Tri:
    return {2e-3, 2e-4, 1e-3};
  }
  return {};
}

std::vector<std::string> GeneralCas::missedGoals() const {
  std::vector<std::string> out;
  const GeneralCasMetrics& m = metrics;
  auto check = [&](const char* name, double value, double goal, const char* unit) {
    if (!(value <= goal))
      out.push_back(std::string(name) + " " + formatShort(value) + unit + " (goal " + formatShort(goal) + unit + ")");
  };
  check("s_pl", m.sPlDeg, goals.plDeg, " deg");
  check("s_cons", m.sCons, goals.cons, "");
  check("s_ang", m.sAng, goals.ang, "");
  for (const std::string& h : missedMeanCurvatureGoals(*this)) out.push_back(h);
  if (!foldedFaces.empty()) {
    std::string list = std::to_string(foldedFaces.size()) + " folded faces (a tangle):";
    for (size_t i = 0; i < foldedFaces.size() && i < 10; ++i) list += " " + std::to_string(foldedFaces[i]);
    if (foldedFaces.size() > 10) list += " ...";
    out.push_back(list);
  }
  return out;
}

std::vector<int> foldedFaces(const PolygonMesh& mesh, const ReferenceSurface& reference) {
  using Vec2 = Eigen::Vector2d;
  std::vector<std::pair<double, int>> flipped, crossing;
  auto orient = [](const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  };
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const auto& face = mesh.faces[f];
    const int k = static_cast<int>(face.size());
    if (k < 3) continue;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int v : face) centroid += mesh.vertices[v];
    centroid /= k;
    const Eigen::Vector3d n = reference.closestPoint(centroid).normal.normalized();
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    std::vector<Vec2> q(k);
    double perimeter = 0;
    for (int i = 0; i < k; ++i) {
      const Eigen::Vector3d d = mesh.vertices[face[i]] - centroid;
      q[i] = Vec2(d.dot(t1), d.dot(t2));
      perimeter += (mesh.vertices[face[(i + 1) % k]] - mesh.vertices[face[i]]).norm();
    }
    double area = 0;
    for (int i = 0; i < k; ++i) area += 0.5 * orient(Vec2::Zero(), q[i], q[(i + 1) % k]);
    const double relative = perimeter > 0 ? area / (perimeter * perimeter) : 0;
    if (!(relative > 0)) {
      flipped.emplace_back(relative, f);
      continue;
    }
    // Proper crossings of two edges that share no vertex.
    bool crosses = false;
    for (int i = 0; i < k && !crosses; ++i)
      for (int j = i + 2; j < k && !crosses; ++j) {
        if (i == 0 && j == k - 1) continue;
        const Vec2 &a = q[i], &b = q[(i + 1) % k], &c = q[j], &d = q[(j + 1) % k];
        crosses = orient(a, b, c) * orient(a, b, d) < 0 && orient(c, d, a) * orient(c, d, b) < 0;
      }
    if (crosses) crossing.emplace_back(relative, f);
  }
  std::sort(flipped.begin(), flipped.end());
  std::sort(crossing.begin(), crossing.end());
  std::vector<int> out;
  for (const auto& p : flipped) out.push_back(p.second);
  for (const auto& p : crossing) out.push_back(p.second);
  return out;
}

std::vector<CircularArc> GeneralCas::arcs() const {
  std::vector<CircularArc> out;
  out.reserve(edges.size());
  for (const Edge& e : edges) out.emplace_back(mesh.vertices[e.v], mesh.vertices[e.w], e.avw);
  return out;
}

namespace {

using Vec3 = Eigen::Vector3d;

template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;

/// Writes a 3×3 Jacobian block (Ceres: row-major) or a 3-vector of residuals.
void storeBlock(double* to, const Eigen::Matrix3d& m) {
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(to);
  out = m;
}
void store(double* to, const Vec3& v) {
  Eigen::Map<Vec3> out(to);
  out = v;
}

/// f_pl: det(a, b, c), weight read at every evaluation.
struct PlanarityTerm {
  explicit PlanarityTerm(const double* w) : w_(w) {}
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    const Eigen::Map<const V3<T>> x(a), y(b), z(c);
    r[0] = T(std::sqrt(*w_)) * x.dot(y.cross(z));
    return true;
  }
  const double* w_;
};

/// f_cons: ρ_vw(a_vw) − a_wv, with d̂ = (v − w)/|v − w|: r = a − 2(d̂·a)d̂ − b. Analytic Jacobian
/// (the term is evaluated for every arc in every iteration).
class ConsistencyTerm final : public ceres::SizedCostFunction<3, 3, 3, 3, 3> {
public:
  explicit ConsistencyTerm(const double* w) : w_(w) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    using Mat3 = Eigen::Matrix3d;
    const Eigen::Map<const Vec3> v(p[0]), w(p[1]), a(p[2]), b(p[3]);
    const Vec3 chord = v - w;
    const double length = chord.norm();
    if (!(length > 0)) return false;
    const Vec3 d = chord / length;
    const double k = std::sqrt(*w_), da = d.dot(a);
    store(r, Vec3(k * (a - 2 * da * d - b)));
    if (!jacobians) return true;
    if (jacobians[0] || jacobians[1]) {
      // ∂r/∂d̂ = −2k((d̂·a) I + d̂ aᵀ), ∂d̂/∂v = (I − d̂ d̂ᵀ)/|v − w| = −∂d̂/∂w.
      const Mat3 dv =
          (-2 * k * (da * Mat3::Identity() + d * a.transpose())) * ((Mat3::Identity() - d * d.transpose()) / length);
      if (jacobians[0]) storeBlock(jacobians[0], dv);
      if (jacobians[1]) storeBlock(jacobians[1], -dv);
    }
    if (jacobians[2]) storeBlock(jacobians[2], k * (Mat3::Identity() - 2 * d * d.transpose()));
    if (jacobians[3]) storeBlock(jacobians[3], -k * Mat3::Identity());
    return true;
  }

private:
  const double* w_;
};

/// f_ang: ⟨a_uv, a_uw⟩ − cos φ.
struct AngleTerm {
  AngleTerm(const double* w, double cosine, double factor = 1) : w_(w), cosine_(cosine), factor_(factor) {}
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const Eigen::Map<const V3<T>> x(a), y(b);
    r[0] = T(std::sqrt(*w_ * factor_)) * (x.dot(y) - T(cosine_));
    return true;
  }
  const double* w_;
  double cosine_, factor_;
};

/// f_Δ on vertices: u − 2v + w.
struct SecondDifferenceTerm {
  explicit SecondDifferenceTerm(double weight) : k_(std::sqrt(weight)) {}
  template <typename T>
  bool operator()(const T* u, const T* v, const T* w, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(k_) * (u[i] - T(2) * v[i] + w[i]);
    return true;
  }
  double k_;
};

/// s_uv: the intersection of the end tangents of the arc from u to v, u + a (|d|² / (2 a·d)),
/// d = v − u. For arcs near a half circle (a·d below 1e-3 |d|) the denominator is held at that floor
/// to keep the point finite.
constexpr double kTangentFloor = 1e-3;

Vec3 tangentPoint(const double* u, const double* v, const double* a) {
  const Eigen::Map<const Vec3> p(u), q(v), t(a);
  const Vec3 d = q - p;
  const double along = std::max(t.dot(d), kTangentFloor * d.norm());
  return p + t * (d.squaredNorm() / (2 * along));
}

/// The tangent point and its derivatives with respect to u, v and a.
struct TangentPointJacobian {
  Vec3 s;
  Eigen::Matrix3d du, dv, da;
};

TangentPointJacobian tangentPointJacobian(const double* u, const double* v, const double* a) {
  const Eigen::Map<const Vec3> p(u), q(v), t(a);
  const Vec3 d = q - p;
  const double n = d.squaredNorm(), length = std::sqrt(n);
  double m = t.dot(d);
  Vec3 gd, gt; // ∂g/∂d, ∂g/∂a of g = |d|² / (2 a·d)
  if (m >= kTangentFloor * length) {
    gd = d / m - (n / (2 * m * m)) * t;
    gt = -(n / (2 * m * m)) * d;
  } else { // g = |d| / (2 floor)
    m = kTangentFloor * length;
    gd = length > 0 ? Vec3(d / (2 * kTangentFloor * length)) : Vec3::Zero();
    gt.setZero();
  }
  const double g = n / (2 * m);
  TangentPointJacobian j;
  j.s = p + g * t;
  j.dv = t * gd.transpose();
  j.du = Eigen::Matrix3d::Identity() - j.dv;
  j.da = g * Eigen::Matrix3d::Identity() + t * gt.transpose();
  return j;
}

/// f_Δ on tangent points: s_uv − 2 s_vw + s_wz, parameters u, v, w, z, a_uv, a_vw, a_wz. Analytic
/// Jacobian.
class TangentPointTerm final : public ceres::SizedCostFunction<3, 3, 3, 3, 3, 3, 3, 3> {
public:
  explicit TangentPointTerm(double weight) : k_(std::sqrt(weight)) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const TangentPointJacobian s1 = tangentPointJacobian(p[0], p[1], p[4]);
    const TangentPointJacobian s2 = tangentPointJacobian(p[1], p[2], p[5]);
    const TangentPointJacobian s3 = tangentPointJacobian(p[2], p[3], p[6]);
    const Vec3 sum = s1.s - 2 * s2.s + s3.s;
    if (!sum.allFinite()) return false;
    store(r, Vec3(k_ * sum));
    if (!jacobians) return true;
    if (jacobians[0]) storeBlock(jacobians[0], k_ * s1.du);
    if (jacobians[1]) storeBlock(jacobians[1], k_ * (s1.dv - 2 * s2.du));
    if (jacobians[2]) storeBlock(jacobians[2], k_ * (s3.du - 2 * s2.dv));
    if (jacobians[3]) storeBlock(jacobians[3], k_ * s3.dv);
    if (jacobians[4]) storeBlock(jacobians[4], k_ * s1.da);
    if (jacobians[5]) storeBlock(jacobians[5], -2 * k_ * s2.da);
    if (jacobians[6]) storeBlock(jacobians[6], k_ * s3.da);
    return true;
  }

private:
  double k_;
};

/// Graph Laplacian (hex CAS): v − mean of the neighbours; linear, analytic Jacobian.
class LaplacianTerm final : public ceres::CostFunction {
public:
  LaplacianTerm(double weight, int neighbours) : k_(std::sqrt(weight)), n_(neighbours) {
    set_num_residuals(3);
    for (int i = 0; i <= n_; ++i) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    for (int c = 0; c < 3; ++c) {
      double mean = 0;
      for (int i = 1; i <= n_; ++i) mean += p[i][c];
      r[c] = k_ * (p[0][c] - mean / n_);
    }
    if (jacobians)
      for (int i = 0; i <= n_; ++i)
        if (jacobians[i]) {
          Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jacobians[i]);
          j = (i == 0 ? k_ : -k_ / n_) * Eigen::Matrix3d::Identity();
        }
    return true;
  }

private:
  double k_;
  int n_;
};

/// Ends a Ceres solve successfully when `met` returns true (called after every iteration).
class GoalCallback final : public ceres::IterationCallback {
public:
  explicit GoalCallback(std::function<bool()> met) : met_(std::move(met)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration == 0 || !summary.step_is_successful) return ceres::SOLVER_CONTINUE;
    return met_() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

private:
  std::function<bool()> met_;
};

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

/// What the optimization works on (normalized: x = (p − origin) / diagonal).
struct Problem {
  const MeshTopology* topo = nullptr;
  std::vector<double> x; ///< 3 per vertex
  std::vector<double> a; ///< 3 per halfedge: a of origin(h) toward target(h)
  struct Angle {
    int h1, h2;
    double cosine;
  };
  std::vector<Angle> angles;
  std::vector<std::array<int, 3>> planar;      ///< halfedge triples
  std::vector<std::array<int, 3>> secondDiff;  ///< vertices u, v, w
  std::vector<std::array<int, 7>> tangentDiff; ///< u, v, w, z, h_uv, h_vw, h_wz
  std::vector<std::vector<int>> laplacian;     ///< v, neighbours...
  std::vector<int> boundary;                   ///< vertices on ∂Φ
  double* xv(int v) { return &x[3 * v]; }
  double* ah(int h) { return &a[3 * h]; }
};

} // namespace

namespace detail {
std::unique_ptr<ceres::CostFunction> makeConsistencyCost(const double* weight) {
  return std::make_unique<ConsistencyTerm>(weight);
}
std::unique_ptr<ceres::CostFunction> makeTangentPointCost(double weight) {
  return std::make_unique<TangentPointTerm>(weight);
}
} // namespace detail

GeneralCas fitGeneralCas(const LatticeMesh& initial, CasType type, double angleDeg, const ReferenceSurface& reference,
                         const GeneralCasOptions& options, const LogFn& log, std::vector<GeneralCasRound>* roundsOut) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty())
    throw std::invalid_argument("fit options: " + problem);
  GeneralCasGoals goals = defaultGoals(type);
  if (options.goals.plDeg > 0) goals.plDeg = options.goals.plDeg;
  if (options.goals.cons > 0) goals.cons = options.goals.cons;
  if (options.goals.ang > 0) goals.ang = options.goals.ang;
  const PolygonMesh& mesh = initial.mesh;
  const MeshTopology topo(mesh);
  const int nv = mesh.numVertices();
  const double diagonal = reference.diagonal();
  Vec3 origin = Vec3::Zero();
  for (const auto& p : mesh.vertices) origin += p;
  origin /= nv;

  Problem pb;
  pb.topo = &topo;
  pb.x.resize(3 * nv);
  for (int v = 0; v < nv; ++v) Eigen::Map<Vec3>(pb.xv(v)) = (mesh.vertices[v] - origin) / diagonal;
  // Edge vectors: chords projected to the tangent plane of Φ at the vertex.
  pb.a.resize(3 * topo.numHalfedges());
  std::vector<Vec3> surfaceNormal(nv);
  for (int v = 0; v < nv; ++v) surfaceNormal[v] = reference.closestPoint(mesh.vertices[v]).normal;
  for (int h = 0; h < topo.numHalfedges(); ++h) {
    const int v = topo.origin(h), w = topo.target(h);
    Vec3 d = mesh.vertices[w] - mesh.vertices[v];
    const Vec3 projected = d - surfaceNormal[v].dot(d) * surfaceNormal[v];
    if (projected.norm() > 1e-6 * d.norm()) d = projected;
    Eigen::Map<Vec3>(pb.ah(h)) = d.normalized();
  }
  if (options.meanCurvature.warmStart) warmStartEdgeVectors(*options.meanCurvature.warmStart, topo, pb.a);

  // Terms.
  const double alpha = angleDeg * M_PI / 180.0;
  std::vector<double> allowed;
  if (type == CasType::Quad) allowed = {alpha, M_PI - alpha};
  if (type == CasType::Hex) allowed = {2 * M_PI / 3};
  if (type == CasType::Tri) allowed = {M_PI / 3};
  const int regular = regularValence(type);
  int singular = 0; // interior vertices of another valence (user-supplied meshes)
  for (int v = 0; v < nv; ++v) {
    const auto& fan = topo.fan(v);
    const int k = static_cast<int>(fan.size());
    const bool interior = !topo.isBoundaryVertex(v);
    // f_pl: consecutive triples (cyclic inside; along the fan on the boundary).
    if (k >= 3) {
      if (interior && k == 3) {
        pb.planar.push_back({fan[0], fan[1], fan[2]});
      } else if (interior) {
        for (int i = 0; i < k; ++i) pb.planar.push_back({fan[(i + k - 1) % k], fan[i], fan[(i + 1) % k]});
      } else {
        for (int i = 1; i + 1 < k; ++i) pb.planar.push_back({fan[i - 1], fan[i], fan[i + 1]});
      }
    }
    // f_ang at interior lattice vertices: the planar lattice's angles. On a user-supplied mesh (no
    // parameter points): the type's angles at vertices of the regular valence (for quads the nearer
    // of α, π − α to the initial angle), and 360°/k at singular vertices of valence k (the angles
    // of a planar node add up to 360°).
    if (interior && initial.latticeVertex[v]) {
      const bool fromLattice = !initial.uv.empty();
      if (!fromLattice && k != regular) ++singular;
      for (int i = 0; i < k; ++i) {
        const int h1 = fan[i], h2 = fan[(i + 1) % k];
        double angle = 0;
        if (fromLattice) {
          const Eigen::Vector2d d1 = initial.uv[topo.target(h1)] - initial.uv[v];
          const Eigen::Vector2d d2 = initial.uv[topo.target(h2)] - initial.uv[v];
          angle = std::acos(std::clamp(d1.normalized().dot(d2.normalized()), -1.0, 1.0));
        } else if (k == regular) {
          angle = std::acos(
              std::clamp(Eigen::Map<const Vec3>(pb.ah(h1)).dot(Eigen::Map<const Vec3>(pb.ah(h2))), -1.0, 1.0));
        } else {
          if (k >= 3) pb.angles.push_back({h1, h2, std::cos(2 * M_PI / k)});
          continue;
        }
        double best = allowed[0];
        for (double a : allowed)
          if (std::abs(a - angle) < std::abs(best - angle)) best = a;
        if (!fromLattice || std::abs(best - angle) < 0.1) pb.angles.push_back({h1, h2, std::cos(best)});
      }
    }
    // f_Δ.
    if (type == CasType::Hex) {
      if (k >= 2) {
        std::vector<int> term{v};
        for (int h : fan) term.push_back(topo.target(h));
        pb.laplacian.push_back(term);
      }
    } else if (interior && k == regular && initial.latticeVertex[v]) {
      for (int i = 0; i < k / 2; ++i) {
        const int hu = fan[i], hw = fan[i + k / 2];
        const int u = topo.target(hu), w = topo.target(hw);
        pb.secondDiff.push_back({u, v, w});
        // Continue the line past w: the edge of w opposite to w -> v.
        if (!topo.isBoundaryVertex(w) && topo.valence(w) == regular && initial.latticeVertex[w]) {
          const auto& fw = topo.fan(w);
          const int back = static_cast<int>(std::find(fw.begin(), fw.end(), topo.twin(hw)) - fw.begin());
          const int hz = fw[(back + regular / 2) % regular];
          const int z = topo.target(hz);
          // u -> v -> w -> z: halfedges u->v, v->w, w->z.
          pb.tangentDiff.push_back({u, v, w, z, topo.twin(hu), hw, hz});
        }
      }
    }
    if (initial.onBoundary[v]) pb.boundary.push_back(v);
  }

  // Weights (read through pointers by the constraint terms).
  double constraint = options.constraintWeight;
  const double proximity = std::sqrt(options.proximityWeight);
  const double origin3[3] = {origin.x(), origin.y(), origin.z()};

  // f_rad (paper §3): its unknowns live in `radius`, which outlives `problem`.
  if (options.radius.enabled() && type != CasType::Quad)
    throw std::invalid_argument("fit options: radius repetition applies to quad CAS only");
  RadiusRepetitionTerms radius(topo, initial, angleDeg, options.radius, pb.x.data(), pb.a.data());
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::SphereManifold<3> sphere;
  radius.addTo(problem, &constraint, pb.x.data(), pb.a.data());
  for (int v = 0; v < nv && !options.meanCurvature.boundaryOnly; ++v) {
    problem.AddResidualBlock(detail::makeProximityCost(&reference, origin3, diagonal, &proximity, 1.0, false).release(),
                             nullptr, pb.xv(v));
  }
  if (reference.hasBoundary() && !options.meanCurvature.boundaryOnly)
    for (int v : pb.boundary)
      problem.AddResidualBlock(
          detail::makeProximityCost(&reference, origin3, diagonal, &proximity, 1.0, true).release(), nullptr, pb.xv(v));
  for (const auto& t : pb.planar)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlanarityTerm, 1, 3, 3, 3>(new PlanarityTerm(&constraint)),
                             nullptr, pb.ah(t[0]), pb.ah(t[1]), pb.ah(t[2]));
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e;
    problem.AddResidualBlock(new ConsistencyTerm(&constraint), nullptr, pb.xv(topo.origin(h)), pb.xv(topo.target(h)),
                             pb.ah(h), pb.ah(h ^ 1));
  }
  for (const auto& t : pb.angles)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AngleTerm, 1, 3, 3>(
                                 new AngleTerm(&constraint, t.cosine, radius.angleFactor(t.h1, t.h2))),
                             nullptr, pb.ah(t.h1), pb.ah(t.h2));
  for (const auto& t : pb.secondDiff)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SecondDifferenceTerm, 3, 3, 3, 3>(
                                 new SecondDifferenceTerm(options.fairnessWeight)),
                             nullptr, pb.xv(t[0]), pb.xv(t[1]), pb.xv(t[2]));
  for (const auto& t : pb.tangentDiff)
    problem.AddResidualBlock(new TangentPointTerm(options.fairnessWeight), nullptr, pb.xv(t[0]), pb.xv(t[1]),
                             pb.xv(t[2]), pb.xv(t[3]), pb.ah(t[4]), pb.ah(t[5]), pb.ah(t[6]));
  for (const auto& t : pb.laplacian) {
    std::vector<double*> blocks;
    for (int v : t) blocks.push_back(pb.xv(v));
    problem.AddResidualBlock(new LaplacianTerm(options.fairnessWeight, static_cast<int>(t.size()) - 1), nullptr,
                             blocks);
  }
  if (options.meanCurvature.boundaryOnly)
    pb.boundary = addBoundaryOnlyTerms(problem, topo, reference, origin, diagonal, pb.x.data(), &constraint,
                                       options.meanCurvature, pb.boundary);
  const MeanCurvatureTerms hTerms =
      addMeanCurvatureTerms(problem, topo, regular, type == CasType::Hex, initial.latticeVertex, surfaceNormal,
                            pb.x.data(), pb.a.data(), diagonal, &constraint, options.meanCurvature);
  if (options.meanCurvature.enabled)
    goals.meanCurvature = options.meanCurvature.goal > 0 ? options.meanCurvature.goal
                                                         : MeanCurvatureFitOptions::kDefaultRelativeGoal / diagonal;
  if (options.meanCurvature.boundaryOnly) goals.boundaryDistance = kBoundaryOnlyGoal;
  for (int h = 0; h < topo.numHalfedges(); ++h) problem.SetManifold(pb.ah(h), &sphere);

  // Metrics of the current state.
  GeneralCas cas;
  cas.type = type;
  cas.angleDeg = angleDeg;
  cas.onBoundary = initial.onBoundary;
  // `full`: also s_prox, s_Δ and the normals (not needed to check the goals).
  auto measure = [&](GeneralCasMetrics& m, bool full = true) {
    m.numVertices = nv;
    m.numEdges = topo.numEdges();
    m.numFaces = topo.numFaces();
    m.angleConstraints = static_cast<int>(pb.angles.size());
    m.singularVertices = singular;
    m.fairnessTerms = static_cast<int>(pb.secondDiff.size() + pb.tangentDiff.size() + pb.laplacian.size());
    m.sProx = m.sPlDeg = m.sCons = m.sAng = m.sDeltaV = 0;
    m.sDeltaE = type == CasType::Hex ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    if (full) cas.normals.assign(nv, Vec3::UnitZ());
    for (int v = 0; v < nv; ++v) {
      SurfacePoint sp;
      if (full) {
        const Vec3 p = origin + diagonal * Eigen::Map<const Vec3>(pb.xv(v));
        sp = reference.closestPoint(p);
        m.sProx = std::max(m.sProx, (p - sp.point).norm() / diagonal);
      }
      const auto& fan = topo.fan(v);
      Eigen::Matrix3Xd vectors(3, fan.size());
      for (size_t i = 0; i < fan.size(); ++i) vectors.col(i) = Eigen::Map<const Vec3>(pb.ah(fan[i]));
      Vec3 n = sp.normal;
      if (fan.size() >= 2) {
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(vectors * vectors.transpose(), Eigen::ComputeFullU);
        n = svd.matrixU().col(2);
        if (n.dot(sp.normal) < 0) n = -n;
      }
      if (full) cas.normals[v] = n;
      for (int h : fan) {
        const double c = std::clamp(n.dot(Eigen::Map<const Vec3>(pb.ah(h))), -1.0, 1.0);
        m.sPlDeg = std::max(m.sPlDeg, std::abs(90.0 - std::acos(c) * 180.0 / M_PI));
      }
    }
    for (int e = 0; e < topo.numEdges(); ++e) {
      const int h = 2 * e;
      const Vec3 p = Eigen::Map<const Vec3>(pb.xv(topo.origin(h))), q = Eigen::Map<const Vec3>(pb.xv(topo.target(h)));
      const Vec3 d = (p - q).normalized();
      const Vec3 a = Eigen::Map<const Vec3>(pb.ah(h)), b = Eigen::Map<const Vec3>(pb.ah(h ^ 1));
      m.sCons = std::max(m.sCons, (a - 2 * d.dot(a) * d - b).norm());
    }
    for (const auto& t : pb.angles)
      m.sAng = std::max(
          m.sAng, std::abs(Eigen::Map<const Vec3>(pb.ah(t.h1)).dot(Eigen::Map<const Vec3>(pb.ah(t.h2))) - t.cosine));
    if (options.meanCurvature.enabled) {
      m.sH = hTerms.maxDeviation(pb.x.data(), pb.a.data(), topo, &m.worstHNode) / diagonal;
      m.meanCurvatureNodes = static_cast<int>(hTerms.nodes.size());
    }
    if (options.meanCurvature.boundaryOnly)
      m.sProxBoundary = maxBoundaryDistance(reference, pb.x.data(), origin, diagonal, pb.boundary);
    if (!full) return;
    for (const auto& t : pb.secondDiff) {
      const Vec3 r = Eigen::Map<const Vec3>(pb.xv(t[0])) - 2 * Eigen::Map<const Vec3>(pb.xv(t[1])) +
                     Eigen::Map<const Vec3>(pb.xv(t[2]));
      m.sDeltaV = std::max(m.sDeltaV, r.norm());
    }
    for (const auto& t : pb.tangentDiff) {
      const Vec3 r = tangentPoint(pb.xv(t[0]), pb.xv(t[1]), pb.ah(t[4])) -
                     2 * tangentPoint(pb.xv(t[1]), pb.xv(t[2]), pb.ah(t[5])) +
                     tangentPoint(pb.xv(t[2]), pb.xv(t[3]), pb.ah(t[6]));
      m.sDeltaE = std::max(m.sDeltaE, r.norm());
    }
    if (type == CasType::Hex)
      for (const auto& t : pb.laplacian) {
        Vec3 mean = Vec3::Zero();
        for (size_t i = 1; i < t.size(); ++i) mean += Eigen::Map<const Vec3>(pb.xv(t[i]));
        m.sDeltaV = std::max(m.sDeltaV, (Eigen::Map<const Vec3>(pb.xv(t[0])) - mean / (t.size() - 1)).norm());
      }
  };

  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  const int numParameters = 3 * (nv + topo.numHalfedges());
  const bool iterative = options.solver == GeneralCasOptions::Solver::ConjugateGradients ||
                         (options.solver == GeneralCasOptions::Solver::Auto && numParameters > options.directLimit);
  if (iterative) {
    // Inexact Levenberg–Marquardt steps: conjugate gradients on the normal equations (CGNR) with a
    // Jacobi preconditioner. The supernodal Cholesky factorization grows like n^1.5 here (the
    // tangent-point terms couple four vertices along a flow line) and dominates above ~20k unknowns.
    so.linear_solver_type = ceres::CGNR;
    so.preconditioner_type = ceres::JACOBI;
    so.max_linear_solver_iterations = options.cgIterations;
  }
  so.num_threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  so.max_num_iterations = radius.iterations(options.iterationsPerRound);
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  // Goals checked after every iteration: a round ends as soon as they hold (the parameter blocks
  // are then current, update_state_every_iteration).
  GeneralCasMetrics probe;
  GoalCallback goalCallback([&] {
    measure(probe, false);
    return probe.sPlDeg <= goals.plDeg && probe.sCons <= goals.cons && probe.sAng <= goals.ang &&
           !(probe.sH > goals.meanCurvature) && !(probe.sProxBoundary > goals.boundaryDistance) &&
           radius.spread(pb.x.data(), pb.a.data()) <= options.radius.maxSpread;
  });
  so.update_state_every_iteration = true;
  so.callbacks.push_back(&goalCallback);

  GeneralCasMetrics metrics;
  measure(metrics);
  logMessage(log, LogLevel::Info,
             std::string("fit: ") + toString(type) + " CAS, " + std::to_string(nv) + " vertices, " +
                 std::to_string(topo.numEdges()) + " arcs" +
                 (singular ? ", " + std::to_string(singular) + " singular vertices (angles 360/k)" : std::string()) +
                 "; start: s_prox " + formatShort(metrics.sProx) + ", s_pl " + formatShort(metrics.sPlDeg) +
                 " deg, s_cons " + formatShort(metrics.sCons) + ", s_ang " + formatShort(metrics.sAng));
  int iterations = 0, round = 0;
  std::vector<double> excess; // worst residual/goal ratio after each round
  for (; round < options.maxRounds; ++round) {
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    iterations += static_cast<int>(summary.iterations.size()) - 1;
    logMessage(log, LogLevel::Debug, summary.FullReport());
    const auto measureStart = std::chrono::steady_clock::now();
    measure(metrics);
    {
      std::ostringstream t;
      t << "fit: round " << round + 1 << " times: preprocessor " << formatShort(summary.preprocessor_time_in_seconds)
        << " s, residuals " << formatShort(summary.residual_evaluation_time_in_seconds) << " s ("
        << summary.num_residual_evaluations << "), jacobians "
        << formatShort(summary.jacobian_evaluation_time_in_seconds) << " s (" << summary.num_jacobian_evaluations
        << "), linear solver " << formatShort(summary.linear_solver_time_in_seconds) << " s ("
        << summary.num_linear_solves << "), metrics " << formatShort(seconds(measureStart)) << " s";
      logMessage(log, LogLevel::Debug, t.str());
    }
    std::ostringstream line;
    line << "fit: round " << round + 1 << " (constraint weight " << formatShort(constraint) << "): s_prox "
         << formatShort(metrics.sProx) << ", s_pl " << formatShort(metrics.sPlDeg) << " deg, s_cons "
         << formatShort(metrics.sCons) << ", s_ang " << formatShort(metrics.sAng) << ", " << formatShort(seconds(start))
         << " s";
    const double spread = radius.spread(pb.x.data(), pb.a.data());
    if (radius.enabled()) line << ", radius spread " << formatShort(spread);
    logMessage(log, LogLevel::Info, line.str());
    if (roundsOut) {
      GeneralCasRound r;
      r.round = round + 1;
      r.iterations = iterations;
      r.weight = constraint;
      r.seconds = seconds(start);
      r.metrics = metrics;
      roundsOut->push_back(r);
    }
    if (metrics.sPlDeg <= goals.plDeg && metrics.sCons <= goals.cons && metrics.sAng <= goals.ang &&
        !(metrics.sH > goals.meanCurvature) && !(metrics.sProxBoundary > goals.boundaryDistance) &&
        spread <= options.radius.maxSpread) {
      ++round;
      break;
    }
    // Stalled: the worst residual/goal ratio gained less than a factor 2 over the last three rounds
    // (from the fifth on: the first rounds at low weight may not move at all).
    excess.push_back(
        std::max({metrics.sPlDeg / goals.plDeg, metrics.sCons / goals.cons, metrics.sAng / goals.ang,
                  options.meanCurvature.enabled ? metrics.sH / goals.meanCurvature : 0.0,
                  options.meanCurvature.boundaryOnly ? metrics.sProxBoundary / goals.boundaryDistance : 0.0,
                  spread / options.radius.maxSpread}));
    const size_t r = excess.size();
    if (r >= 5 && !(excess[r - 4] >= 2 * excess[r - 1])) {
      metrics.stalled = true;
      logMessage(log, LogLevel::Info, "fit: no progress toward the goals in the last three rounds; stopping");
      ++round;
      break;
    }
    constraint *= options.growth;
  }

  cas.mesh = mesh;
  for (int v = 0; v < nv; ++v) cas.mesh.vertices[v] = origin + diagonal * Eigen::Map<const Vec3>(pb.xv(v));
  for (int e = 0; e < topo.numEdges(); ++e) {
    GeneralCas::Edge edge;
    edge.v = topo.origin(2 * e);
    edge.w = topo.target(2 * e);
    edge.avw = Eigen::Map<const Vec3>(pb.ah(2 * e));
    edge.awv = Eigen::Map<const Vec3>(pb.ah(2 * e + 1));
    cas.edges.push_back(edge);
  }
  cas.goals = goals;
  if (options.meanCurvature.enabled) cas.targetMeanCurvature = options.meanCurvature.target;
  metrics.sProxBoundary = maxBoundaryDistance(reference, cas.mesh.vertices, pb.boundary);
  cas.foldedFaces = foldedFaces(cas.mesh, reference);
  metrics.foldedFaces = static_cast<int>(cas.foldedFaces.size());
  if (radius.enabled()) cas.radius = measureRadiusGroups(cas, radius.groups(), diagonal);
  metrics.iterations = iterations;
  metrics.rounds = round;
  metrics.seconds = seconds(start);
  cas.metrics = metrics;
  return cas;
}

} // namespace dupin

namespace dupin {

namespace {
nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}
nlohmann::json numberOrNull(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}
} // namespace

nlohmann::json generalCasToJson(const GeneralCas& cas, const std::string& source) {
  using nlohmann::json;
  json doc;
  doc["format"] = "dupin.cas";
  doc["version"] = 1;
  doc["kind"] = "general";
  doc["type"] = toString(cas.type);
  if (cas.type == CasType::Quad) doc["angle_deg"] = cas.angleDeg;
  doc["source"] = source;
  doc["units"] = "input mesh units";
  json vertices = json::array(), faces = json::array(), normals = json::array(), boundary = json::array();
  for (const auto& p : cas.mesh.vertices) vertices.push_back(vec(p));
  for (const auto& f : cas.mesh.faces) faces.push_back(f);
  for (const auto& n : cas.normals) normals.push_back(vec(n));
  for (char b : cas.onBoundary) boundary.push_back(b != 0);
  doc["vertices"] = vertices;
  doc["faces"] = faces;
  doc["normals"] = normals;
  doc["on_boundary"] = boundary;
  json edges = json::array();
  const std::vector<CircularArc> arcs = cas.arcs();
  for (size_t e = 0; e < cas.edges.size(); ++e) {
    const auto& edge = cas.edges[e];
    edges.push_back({{"v", edge.v},
                     {"w", edge.w},
                     {"a_vw", vec(edge.avw)},
                     {"a_wv", vec(edge.awv)},
                     {"radius", numberOrNull(arcs[e].isStraight() ? INFINITY : arcs[e].radius())}});
  }
  doc["edges"] = edges;
  doc["mean_curvature"] = meanCurvatureToJson(meanCurvature(cas));
  const GeneralCasMetrics& m = cas.metrics;
  doc["metrics"] = {{"num_vertices", m.numVertices},
                    {"num_edges", m.numEdges},
                    {"num_faces", m.numFaces},
                    {"s_prox", m.sProx},
                    {"s_pl_deg", m.sPlDeg},
                    {"s_cons", m.sCons},
                    {"s_ang", m.sAng},
                    {"s_delta_v", m.sDeltaV},
                    {"s_delta_e", numberOrNull(m.sDeltaE)},
                    {"angle_constraints", m.angleConstraints},
                    {"singular_vertices", m.singularVertices},
                    {"folded_faces", m.foldedFaces},
                    {"iterations", m.iterations},
                    {"rounds", m.rounds},
                    {"converged", cas.converged()}};
  doc["goals"] = {{"s_pl_deg", cas.goals.plDeg}, {"s_cons", cas.goals.cons}, {"s_ang", cas.goals.ang}};
  addMeanCurvatureFitJson(doc, cas);
  if (!cas.radius.empty()) doc["radius_groups"] = radiusGroupsToJson(cas.radius);
  return doc;
}

void writeGeneralCasJson(const std::string& path, const GeneralCas& cas, const std::string& source) {
  const nlohmann::json doc = generalCasToJson(cas, source);
  writeFileAtomically(path, [&](std::ostream& out) { out << doc.dump() << '\n'; });
}

} // namespace dupin
