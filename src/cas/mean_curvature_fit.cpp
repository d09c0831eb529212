#include "cas/mean_curvature_fit.h"

#include "cas/general_cas.h"
#include "common/error.h"
#include "common/format.h"
#include "mesh/mesh_topology.h"
#include "surface/reference_surface.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace dupin {

std::string MeanCurvatureFitOptions::validate() const {
  if (!std::isfinite(target)) return "the mean curvature must be finite";
  if (!(goal >= 0) || !std::isfinite(goal)) return "the mean-curvature goal must be >= 0 (0: the default)";
  if (!(weight > 0) || !std::isfinite(weight)) return "the mean-curvature weight must be > 0";
  if (!(turningWeight >= 0) || !std::isfinite(turningWeight)) return "the turning weight must be >= 0";
  if (!(regularizationWeight >= 0) || !std::isfinite(regularizationWeight))
    return "the hex regularization weight must be >= 0";
  return "";
}

namespace {

/// f_H of one node: parameters v, w_1..w_k, a_1..a_k.
struct MeanCurvatureTerm {
  MeanCurvatureTerm(int k, double orientation, double target, const double* weight, double relative)
      : k_(k), orientation_(orientation), target_(target), weight_(weight), relative_(relative) {}
  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    const T* w[8];
    const T* a[8];
    for (int i = 0; i < k_; ++i) {
      w[i] = p[1 + i];
      a[i] = p[1 + k_ + i];
    }
    r[0] = T(std::sqrt(*weight_ * relative_)) * (nodeMeanCurvatureT(p[0], w, a, k_, orientation_) - T(target_));
    return true;
  }
  int k_;
  double orientation_, target_;
  const double* weight_;
  double relative_;
};

ceres::CostFunction* meanCurvatureCost(int k, double orientation, double target, const double* weight,
                                       double relative) {
  if (k < 2 || k > 8) throw std::invalid_argument("mean-curvature term: 2 to 8 arcs per node");
  auto* cost = new ceres::DynamicAutoDiffCostFunction<MeanCurvatureTerm, 4>(
      new MeanCurvatureTerm(k, orientation, target, weight, relative));
  for (int i = 0; i < 1 + 2 * k; ++i) cost->AddParameterBlock(3);
  cost->SetNumResiduals(1);
  return cost;
}

/// f_Δ,hex: 2(u − v) − (v − w), linear.
struct HexRegularizationTerm {
  explicit HexRegularizationTerm(double weight) : k_(std::sqrt(weight)) {}
  template <typename T>
  bool operator()(const T* u, const T* v, const T* w, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(k_) * (T(2) * (u[i] - v[i]) - (v[i] - w[i]));
    return true;
  }
  double k_;
};

/// Distance of a normalized vertex to ∂Φ across the boundary tangent, √weight · P⊥(v − q).
class BoundaryTerm final : public ceres::SizedCostFunction<3, 3> {
public:
  BoundaryTerm(const ReferenceSurface* reference, const Eigen::Vector3d& origin, double diagonal, const double* weight)
      : reference_(reference), origin_(origin), diagonal_(diagonal), weight_(weight) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> v(p[0]);
    const BoundaryPoint bp = reference_->closestBoundaryPoint(origin_ + diagonal_ * v);
    const Eigen::Vector3d q = (bp.point - origin_) / diagonal_;
    const Eigen::Matrix3d projector =
        std::sqrt(*weight_) * (Eigen::Matrix3d::Identity() - bp.tangent * bp.tangent.transpose());
    Eigen::Map<Eigen::Vector3d>{residuals} = projector * (v - q);
    if (jacobians && jacobians[0]) Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[0]} = projector;
    return true;
  }

private:
  const ReferenceSurface* reference_;
  Eigen::Vector3d origin_;
  double diagonal_;
  const double* weight_;
};

/// f_turn: a − (w − v)/‖w − v‖ on (v, w, a).
struct TurningTerm {
  explicit TurningTerm(double weight) : k_(std::sqrt(weight)) {}
  template <typename T>
  bool operator()(const T* v, const T* w, const T* a, T* r) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const V3 d = Eigen::Map<const V3>(w) - Eigen::Map<const V3>(v);
    const V3 e = Eigen::Map<const V3>(a) - d / d.norm();
    for (int i = 0; i < 3; ++i) r[i] = T(k_) * e[i];
    return true;
  }
  double k_;
};

double nodeValue(const double* x, const double* a, const MeshTopology& topo, int v, const std::vector<int>& fan,
                 double orientation) {
  const double* w[8];
  const double* t[8];
  const int k = static_cast<int>(fan.size());
  for (int i = 0; i < k; ++i) {
    w[i] = x + 3 * topo.target(fan[i]);
    t[i] = a + 3 * fan[i];
  }
  return nodeMeanCurvatureT(x + 3 * v, w, t, k, orientation);
}

} // namespace

double MeanCurvatureTerms::maxDeviation(const double* x, const double* a, const MeshTopology& topo, int* worst) const {
  double out = 0;
  if (worst) *worst = -1;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const double d = std::abs(nodeValue(x, a, topo, nodes[i], fans[i], orientation[i]) - targetNormalized);
    if (!(d <= out)) { // NaN counts as worst
      out = std::isfinite(d) ? d : std::numeric_limits<double>::infinity();
      if (worst) *worst = nodes[i];
    }
  }
  return out;
}

MeanCurvatureTerms addMeanCurvatureTerms(ceres::Problem& problem, const MeshTopology& topo, int valence, bool hex,
                                         const std::vector<char>& latticeVertex,
                                         const std::vector<Eigen::Vector3d>& surfaceNormal, double* x, double* a,
                                         double diagonal, const double* constraintWeight,
                                         const MeanCurvatureFitOptions& options) {
  MeanCurvatureTerms terms;
  if (!options.enabled) return terms;
  if (const std::string problemText = options.validate(); !problemText.empty())
    throw std::invalid_argument("mean-curvature fit: " + problemText);
  terms.targetNormalized = options.target * diagonal;
  for (int v = 0; v < topo.numVertices(); ++v) {
    const auto& fan = topo.fan(v);
    if (topo.isBoundaryVertex(v) || static_cast<int>(fan.size()) != valence || !latticeVertex[v]) continue;
    const int k = valence;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int i = 0; i < k; ++i)
      n += Eigen::Map<const Eigen::Vector3d>(a + 3 * fan[i])
               .cross(Eigen::Map<const Eigen::Vector3d>(a + 3 * fan[(i + 1) % k]));
    const double orientation = n.dot(surfaceNormal[v]) < 0 ? -1.0 : 1.0;
    terms.nodes.push_back(v);
    terms.fans.push_back(fan);
    terms.orientation.push_back(orientation);
    std::vector<double*> blocks{x + 3 * v};
    for (int h : fan) blocks.push_back(x + 3 * topo.target(h));
    for (int h : fan) blocks.push_back(a + 3 * h);
    // √(λ · weight) (H_v − H), λ the current constraint weight.
    problem.AddResidualBlock(
        meanCurvatureCost(k, orientation, terms.targetNormalized, constraintWeight, options.weight), nullptr, blocks);
  }
  if (hex && options.regularizationWeight > 0) {
    for (int v = 0; v < topo.numVertices(); ++v) {
      const auto& fan = topo.fan(v);
      if (topo.isBoundaryVertex(v) || fan.size() != 3) continue;
      for (int h : fan) {
        const int u = topo.target(h);
        const int f1 = topo.face(h), f2 = topo.face(topo.twin(h));
        for (int g : fan) {
          const int f = topo.face(g);
          if (f < 0 || f == f1 || f == f2) continue;
          // The vertex of the hexagon f opposite v: three steps around it from v.
          int e = g, steps = 0;
          do {
            e = topo.next(e);
            ++steps;
          } while (e != g && steps < 7);
          if (steps != 6) continue; // not a hexagon
          const int w = topo.origin(topo.next(topo.next(topo.next(g))));
          terms.regularization.push_back({u, v, w});
        }
      }
    }
    for (const auto& t : terms.regularization)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HexRegularizationTerm, 3, 3, 3, 3>(
                                   new HexRegularizationTerm(options.regularizationWeight)),
                               nullptr, x + 3 * t[0], x + 3 * t[1], x + 3 * t[2]);
  }
  if (options.turningWeight > 0) {
    for (int h = 0; h < topo.numHalfedges(); ++h)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<TurningTerm, 3, 3, 3, 3>(new TurningTerm(options.turningWeight)), nullptr,
          x + 3 * topo.origin(h), x + 3 * topo.target(h), a + 3 * h);
    terms.turningTerms = topo.numHalfedges();
  }
  return terms;
}

std::vector<int> addBoundaryOnlyTerms(ceres::Problem& problem, const MeshTopology& topo,
                                      const ReferenceSurface& reference, const Eigen::Vector3d& origin, double diagonal,
                                      double* x, const double* constraintWeight, const MeanCurvatureFitOptions& options,
                                      const std::vector<int>& onBoundaryList) {
  std::vector<int> out;
  if (!options.boundaryOnly) return out;
  if (!reference.hasBoundary()) throw InputError("", "--boundary-only: the reference surface has no boundary");
  out = onBoundaryList;
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  for (int v : out)
    problem.AddResidualBlock(new BoundaryTerm(&reference, origin, diagonal, constraintWeight), nullptr, x + 3 * v);
  (void)topo;
  return out;
}

void warmStartEdgeVectors(const GeneralCas& cas, const MeshTopology& topo, std::vector<double>& a) {
  if (static_cast<int>(cas.edges.size()) != topo.numEdges())
    throw std::invalid_argument("warm start: the CAS has " + std::to_string(cas.edges.size()) + " edges, the mesh " +
                                std::to_string(topo.numEdges()));
  for (int e = 0; e < topo.numEdges(); ++e) {
    const GeneralCas::Edge& edge = cas.edges[e];
    if (edge.v != topo.origin(2 * e) || edge.w != topo.target(2 * e))
      throw std::invalid_argument("warm start: edge " + std::to_string(e) + " has other ends");
    Eigen::Map<Eigen::Vector3d>{&a[6 * e]} = edge.avw.normalized();
    Eigen::Map<Eigen::Vector3d>{&a[6 * e + 3]} = edge.awv.normalized();
  }
}

double maxBoundaryDistance(const ReferenceSurface& reference, const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<int>& boundary) {
  if (!reference.hasBoundary() || boundary.empty()) return std::numeric_limits<double>::quiet_NaN();
  double out = 0;
  for (int v : boundary) out = std::max(out, (reference.closestBoundaryPoint(vertices[v]).point - vertices[v]).norm());
  return out / reference.diagonal();
}

double maxBoundaryDistance(const ReferenceSurface& reference, const double* x, const Eigen::Vector3d& origin,
                           double diagonal, const std::vector<int>& boundary) {
  if (!reference.hasBoundary() || boundary.empty()) return std::numeric_limits<double>::quiet_NaN();
  double out = 0;
  for (int v : boundary) {
    const Eigen::Vector3d p = origin + diagonal * Eigen::Map<const Eigen::Vector3d>(x + 3 * v);
    out = std::max(out, (reference.closestBoundaryPoint(p).point - p).norm());
  }
  return out / diagonal;
}

std::vector<std::string> missedMeanCurvatureGoals(const GeneralCas& cas) {
  const GeneralCasMetrics& m = cas.metrics;
  std::vector<std::string> out;
  if (cas.goals.meanCurvature > 0 && !(m.sH <= cas.goals.meanCurvature))
    out.push_back("max |H_v - H| " + formatShort(m.sH) + " at node " + std::to_string(m.worstHNode) + " (goal " +
                  formatShort(cas.goals.meanCurvature) + ", H = " + formatShort(cas.targetMeanCurvature) + ")");
  if (cas.goals.boundaryDistance > 0 && !(m.sProxBoundary <= cas.goals.boundaryDistance))
    out.push_back("s_prox_boundary " + formatShort(m.sProxBoundary) + " (goal " +
                  formatShort(cas.goals.boundaryDistance) + ": boundary vertices off the boundary curve)");
  return out;
}

void addMeanCurvatureFitJson(nlohmann::json& doc, const GeneralCas& cas) {
  const GeneralCasMetrics& m = cas.metrics;
  auto numberOrNull = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  doc["metrics"]["s_prox_boundary"] = numberOrNull(m.sProxBoundary);
  if (cas.goals.boundaryDistance > 0) doc["goals"]["s_prox_boundary"] = cas.goals.boundaryDistance;
  if (!std::isfinite(cas.targetMeanCurvature)) return;
  doc["mean_curvature_fit"] = {{"H", cas.targetMeanCurvature},
                               {"max_deviation", numberOrNull(m.sH)},
                               {"worst_node", m.worstHNode},
                               {"goal", cas.goals.meanCurvature},
                               {"nodes", m.meanCurvatureNodes}};
  doc["goals"]["max_mean_curvature_deviation"] = cas.goals.meanCurvature;
}

std::vector<double> parseMeanCurvatureRange(const std::string& text) {
  auto number = [&](const std::string& s) {
    char* end = nullptr;
    const double value = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(value))
      throw std::invalid_argument("'" + text + "' is not a number or a range START:STOP:STEP");
    return value;
  };
  std::vector<std::string> parts;
  size_t from = 0;
  for (size_t i = 0; i <= text.size(); ++i)
    if (i == text.size() || text[i] == ':') {
      parts.push_back(text.substr(from, i - from));
      from = i + 1;
    }
  if (parts.size() == 1) return {number(parts[0])};
  if (parts.size() != 3) throw std::invalid_argument("'" + text + "' is not a number or a range START:STOP:STEP");
  const double start = number(parts[0]), stop = number(parts[1]), step = number(parts[2]);
  if (step == 0 || (stop - start) * step < 0)
    throw std::invalid_argument("range '" + text + "': STEP must be nonzero and point from START to STOP");
  const double count = std::floor((stop - start) / step + 1e-9);
  if (count > 999) throw std::invalid_argument("range '" + text + "' has more than 1000 values");
  std::vector<double> out;
  for (int i = 0; i <= static_cast<int>(count); ++i) {
    double value = start + i * step;
    if (std::abs(value) < 1e-12 * std::abs(step)) value = 0; // 0.1 * 3 - 0.3 and the like
    out.push_back(value);
  }
  return out;
}

namespace detail {
std::unique_ptr<ceres::CostFunction> makeMeanCurvatureCost(int k, double orientation, double target,
                                                           const double* weight) {
  return std::unique_ptr<ceres::CostFunction>(meanCurvatureCost(k, orientation, target, weight, 1.0));
}
} // namespace detail

} // namespace dupin
