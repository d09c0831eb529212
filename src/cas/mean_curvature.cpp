#include "cas/mean_curvature.h"

#include "geometry/circular_arc.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dupin {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegree = M_PI / 180.0;

/// The arc from `from` to `to` with unit tangent `tangent` at `from`, seen from `from`.
ArcAtNode arcAt(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Eigen::Vector3d& tangent,
                const Eigen::Vector3d& normal) {
  try {
    const CircularArc arc(from, to, tangent);
    return {arc.startTangent(), arc.signedCurvature(normal)};
  } catch (const std::invalid_argument&) { // coincident ends, or a tangent pointing away from the other end
    return {tangent, kNaN};
  }
}

/// Per vertex the arcs meeting there, given per edge (v, w, a_vw, a_wv) and per vertex a normal.
template <class Edges, class NormalOf>
std::vector<double> meanCurvatureOf(const std::vector<Eigen::Vector3d>& vertices, const Edges& edges, NormalOf normalOf,
                                    const MeanCurvatureOptions& options) {
  const int numVertices = static_cast<int>(vertices.size());
  std::vector<std::vector<ArcAtNode>> arcs(numVertices);
  for (const auto& e : edges) {
    arcs[e.v].push_back(arcAt(vertices[e.v], vertices[e.w], e.avw, normalOf(e.v)));
    arcs[e.w].push_back(arcAt(vertices[e.w], vertices[e.v], e.awv, normalOf(e.w)));
  }
  std::vector<double> h(numVertices, kNaN);
  for (int v = 0; v < numVertices; ++v) h[v] = nodeMeanCurvature(arcs[v], normalOf(v), options);
  return h;
}
} // namespace

double nodeMeanCurvature(const std::vector<ArcAtNode>& arcs, const Eigen::Vector3d& normal,
                         const MeanCurvatureOptions& options) {
  const double nn = normal.norm();
  if (arcs.size() < 2 || !(nn > 0.0)) return kNaN;
  const Eigen::Vector3d n = normal / nn;
  // A basis (x, y) of the tangent plane, to measure the directions of the families' tangent lines.
  const Eigen::Vector3d x = n.unitOrthogonal(), y = n.cross(x);
  struct Family {
    Eigen::Vector3d direction; ///< unit, in the tangent plane
    double sum = 0.0;
    int count = 0;
  };
  std::vector<Family> families;
  const double sameLine = std::cos(options.familyToleranceDeg * kDegree);
  for (const ArcAtNode& a : arcs) {
    const Eigen::Vector3d t = a.tangent - a.tangent.dot(n) * n;
    const double tn = t.norm();
    if (!(tn > 1e-6) || !std::isfinite(a.normalCurvature)) return kNaN; // tangent along the normal: no arc
    const Eigen::Vector3d d = t / tn;
    auto it = std::find_if(families.begin(), families.end(),
                           [&](const Family& f) { return std::abs(f.direction.dot(d)) >= sameLine; });
    if (it == families.end()) {
      families.push_back({d});
      it = families.end() - 1;
    }
    it->sum += a.normalCurvature;
    ++it->count;
  }
  const int k = static_cast<int>(families.size());
  if (k < 2) return kNaN;
  // Lemma 2: the tangent lines must be 180°/k apart (directions modulo 180°).
  std::vector<double> angles;
  for (const Family& f : families) {
    double a = std::atan2(f.direction.dot(y), f.direction.dot(x));
    if (a < 0) a += M_PI;
    if (a >= M_PI) a -= M_PI;
    angles.push_back(a);
  }
  std::sort(angles.begin(), angles.end());
  const double gap = M_PI / k, tolerance = options.regularityToleranceDeg * kDegree;
  for (int i = 0; i < k; ++i) {
    const double next = i + 1 < k ? angles[i + 1] : angles[0] + M_PI;
    if (std::abs(next - angles[i] - gap) > tolerance) return kNaN;
  }
  double h = 0.0;
  for (const Family& f : families) h += f.sum / f.count;
  return h / k;
}

std::vector<double> meanCurvature(const CyclidicCas& cas, const MeanCurvatureOptions& options) {
  return meanCurvatureOf(
      cas.mesh.vertices, cas.edges, [&](int v) -> Eigen::Vector3d { return cas.frames[v].col(2); }, options);
}

std::vector<double> meanCurvature(const GeneralCas& cas, const MeanCurvatureOptions& options) {
  return meanCurvatureOf(
      cas.mesh.vertices, cas.edges, [&](int v) -> Eigen::Vector3d { return cas.normals[v]; }, options);
}

MeanCurvatureSummary summarizeMeanCurvature(const std::vector<double>& values) {
  MeanCurvatureSummary s;
  double sum = 0.0;
  for (double h : values) {
    if (!std::isfinite(h)) {
      ++s.undefined;
      continue;
    }
    if (s.defined == 0) s.min = s.max = h;
    s.min = std::min(s.min, h);
    s.max = std::max(s.max, h);
    sum += h;
    ++s.defined;
  }
  if (s.defined > 0) s.mean = sum / s.defined;
  return s;
}

nlohmann::json meanCurvatureToJson(const std::vector<double>& values) {
  nlohmann::json out = nlohmann::json::array();
  for (double h : values) out.push_back(std::isfinite(h) ? nlohmann::json(h) : nlohmann::json(nullptr));
  return out;
}

} // namespace dupin
