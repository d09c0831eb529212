#include "cas/cas_quality.h"

#include "common/error.h"
#include "common/format.h"
#include "mesh/mesh_topology.h"
#include "surface/reference_surface.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace dupin {

namespace {
constexpr double kDeg = 180.0 / M_PI;

/// Angle between two vectors in degrees (atan2: accurate near 0 and 180°); 0 if one is zero.
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double s = a.cross(b).norm(), c = a.dot(b);
  if (s == 0.0 && c == 0.0) return 0.0;
  return std::atan2(s, c) * kDeg;
}

/// Whether the four corners of a planar quad cross: the turns at the corners do not all agree.
bool quadCrosses(const std::array<Eigen::Vector3d, 4>& p) {
  std::array<Eigen::Vector3d, 4> turn;
  for (int i = 0; i < 4; ++i) turn[i] = (p[(i + 1) % 4] - p[i]).cross(p[(i + 2) % 4] - p[(i + 1) % 4]);
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if (turn[i].dot(turn[j]) < 0) return true;
  return false;
}

// Four-point Gauss-Legendre rule on [0, 1].
constexpr double kGaussX[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
constexpr double kGaussW[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};

/// "12 (95.3 deg), 40 (91 deg), ... (113 in all)": the worst five of `ids` by `key` (the largest
/// first, or the smallest).
template <class Key>
std::string worstList(const std::vector<int>& ids, Key key, const std::string& unit, bool largestFirst = true,
                      bool showValues = true) {
  std::vector<int> sorted = ids;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [&](int a, int b) { return largestFirst ? key(a) > key(b) : key(a) < key(b); });
  std::string s;
  const size_t shown = std::min<size_t>(sorted.size(), 5);
  for (size_t i = 0; i < shown; ++i)
    s += (i ? ", " : "") + std::to_string(sorted[i]) +
         (showValues ? " (" + formatShort(key(sorted[i])) + unit + ")" : std::string());
  if (sorted.size() > shown) s += ", ... (" + std::to_string(sorted.size()) + " in all)";
  return s;
}
} // namespace

double surfaceArea(const PolygonMesh& mesh) {
  const PolygonMesh tri = triangulateFaces(mesh);
  double area = 0.0;
  for (const auto& f : tri.faces) {
    const Eigen::Vector3d& a = tri.vertices[f[0]];
    area += 0.5 * (tri.vertices[f[1]] - a).cross(tri.vertices[f[2]] - a).norm();
  }
  return area;
}

CasQuality measureCasQuality(const CyclidicCas& cas, const ReferenceSurface* reference,
                             const CasQualityOptions& options) {
  if (options.samplesPerSide < 2) throw std::invalid_argument("measureCasQuality: samplesPerSide must be >= 2");
  if (cas.patches.size() != cas.mesh.faces.size())
    throw std::invalid_argument("measureCasQuality: the CAS has no patches (build them first)");
  CasQuality q;
  const int n = options.samplesPerSide;
  q.samplesPerSide = n;
  const auto& X = cas.mesh.vertices;

  // Arcs.
  q.turningDeg.reserve(cas.edges.size());
  for (size_t e = 0; e < cas.edges.size(); ++e) {
    const CasEdge& ed = cas.edges[e];
    const double t = angleDeg(ed.avw, X[ed.w] - X[ed.v]);
    q.turningDeg.push_back(t);
    if (t >= 90.0) ++q.numLongArcs;
    if (q.worstTurningEdge < 0 || t > q.maxTurningDeg) {
      q.maxTurningDeg = t;
      q.worstTurningEdge = static_cast<int>(e);
    }
  }
  if (!q.turningDeg.empty()) {
    std::vector<double> sorted = q.turningDeg;
    const size_t mid = sorted.size() / 2;
    std::nth_element(sorted.begin(), sorted.begin() + mid, sorted.end());
    q.medianTurningDeg = sorted[mid];
    if (sorted.size() % 2 == 0) {
      const double below = *std::max_element(sorted.begin(), sorted.begin() + mid);
      q.medianTurningDeg = 0.5 * (q.medianTurningDeg + below);
    }
  }

  // Connected components (by faces): each is oriented on its own against the reference.
  std::vector<int> component(X.size());
  std::iota(component.begin(), component.end(), 0);
  const auto findRoot = [&](int v) {
    while (component[v] != v) v = component[v] = component[component[v]];
    return v;
  };
  for (const auto& face : cas.mesh.faces)
    for (size_t k = 1; k < face.size(); ++k) component[findRoot(face[k])] = findRoot(face[0]);
  for (size_t v = 0; v < X.size(); ++v) component[v] = findRoot(static_cast<int>(v));

  // Reference at the nodes: distances, normal deviations, and the orientation per component.
  std::vector<double> orient(X.size(), 1.0); // per component root
  if (reference) {
    q.hasReference = true;
    q.referenceDiagonal = reference->diagonal();
    const double scale = q.referenceDiagonal > 0 ? 1.0 / q.referenceDiagonal : 1.0;
    std::vector<SurfacePoint> closest(X.size());
    std::vector<double> agreement(X.size(), 0.0);
    for (size_t v = 0; v < X.size(); ++v) {
      closest[v] = v > 0 ? reference->closestPoint(X[v], closest[v - 1]) : reference->closestPoint(X[v]);
      agreement[component[v]] += cas.frames[v].col(2).dot(closest[v].normal);
    }
    for (size_t v = 0; v < X.size(); ++v)
      if (component[v] == static_cast<int>(v) && agreement[v] < 0) {
        orient[v] = -1.0;
        q.normalsFlipped = true;
      }
    q.nodeNormalDeviationDeg.resize(X.size());
    q.nodeDistance.resize(X.size());
    for (size_t v = 0; v < X.size(); ++v) {
      q.nodeDistance[v] = (X[v] - closest[v].point).norm() * scale;
      q.nodeNormalDeviationDeg[v] = angleDeg(orient[component[v]] * cas.frames[v].col(2), closest[v].normal);
      q.maxNodeDistance = std::max(q.maxNodeDistance, q.nodeDistance[v]);
      if (q.worstNodeNormalVertex < 0 || q.nodeNormalDeviationDeg[v] > q.maxNodeNormalDeviationDeg) {
        q.maxNodeNormalDeviationDeg = q.nodeNormalDeviationDeg[v];
        q.worstNodeNormalVertex = static_cast<int>(v);
      }
    }
  }

  // Patches.
  q.patches.resize(cas.patches.size());
  q.minJacobianRatio = std::numeric_limits<double>::infinity();
  SurfacePoint hint;
  bool haveHint = false;
  for (size_t f = 0; f < cas.patches.size(); ++f) {
    const CyclidePatch& patch = cas.patches[f];
    const std::vector<int>& face = cas.mesh.faces[f];
    PatchQuality& pq = q.patches[f];
    pq.crossed = quadCrosses({X[face[0]], X[face[1]], X[face[2]], X[face[3]]});
    // Corner (u, v) = (0,0), (1,0), (1,1), (0,1) is face vertex 0, 1, 2, 3.
    const Eigen::Vector3d n00 = cas.frames[face[0]].col(2), n10 = cas.frames[face[1]].col(2),
                          n11 = cas.frames[face[2]].col(2), n01 = cas.frames[face[3]].col(2);
    std::vector<double> aligned;
    aligned.reserve(static_cast<size_t>(n) * n);
    double meanJ = 0.0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double u = static_cast<double>(i) / (n - 1), v = static_cast<double>(j) / (n - 1);
        Eigen::Vector3d p, fu, fv;
        patch.evaluate(u, v, &p, &fu, &fv);
        const Eigen::Vector3d jac = fu.cross(fv);
        const Eigen::Vector3d blend = (1 - u) * (1 - v) * n00 + u * (1 - v) * n10 + u * v * n11 + (1 - u) * v * n01;
        const double bn = blend.norm();
        aligned.push_back(bn > 0 ? jac.dot(blend) / bn : 0.0);
        meanJ += jac.norm() / (static_cast<double>(n) * n);
        if (reference) {
          const SurfacePoint sp = haveHint ? reference->closestPoint(p, hint) : reference->closestPoint(p);
          hint = sp;
          haveHint = true;
          pq.maxDistance =
              std::max(pq.maxDistance, (p - sp.point).norm() / (q.referenceDiagonal > 0 ? q.referenceDiagonal : 1.0));
          const double dev = jac.norm() > 0 ? angleDeg(orient[component[face[0]]] * jac, sp.normal) : 180.0;
          pq.maxNormalDeviationDeg = std::max(pq.maxNormalDeviationDeg, dev);
        }
      }
    double minRatio = std::numeric_limits<double>::infinity();
    for (double a : aligned) minRatio = std::min(minRatio, meanJ > 0 ? a / meanJ : 0.0);
    pq.minJacobianRatio = minRatio;
    pq.folded = !(minRatio > 0.0);
    for (int b = 0; b < 4; ++b)
      for (int a = 0; a < 4; ++a) {
        Eigen::Vector3d p, fu, fv;
        patch.evaluate(kGaussX[a], kGaussX[b], &p, &fu, &fv);
        pq.area += kGaussW[a] * kGaussW[b] * fu.cross(fv).norm();
      }
    q.patchArea += pq.area;
    q.numCrossedQuads += pq.crossed;
    q.numFoldedPatches += pq.folded;
    if (pq.minJacobianRatio < q.minJacobianRatio) {
      q.minJacobianRatio = pq.minJacobianRatio;
      q.worstJacobianFace = static_cast<int>(f);
    }
    if (reference) {
      if (q.worstPatchDistanceFace < 0 || pq.maxDistance > q.maxPatchDistance) {
        q.maxPatchDistance = pq.maxDistance;
        q.worstPatchDistanceFace = static_cast<int>(f);
      }
      if (q.worstPatchNormalFace < 0 || pq.maxNormalDeviationDeg > q.maxPatchNormalDeviationDeg) {
        q.maxPatchNormalDeviationDeg = pq.maxNormalDeviationDeg;
        q.worstPatchNormalFace = static_cast<int>(f);
      }
    }
  }
  if (cas.patches.empty()) q.minJacobianRatio = 0.0;
  q.referenceArea = reference ? options.referenceArea : 0.0;
  q.areaRatio = q.referenceArea > 0 ? q.patchArea / q.referenceArea : std::numeric_limits<double>::quiet_NaN();
  return q;
}

std::vector<QualityViolation> casQualityViolations(const CasQuality& q, const CasQualityLimits& limits,
                                                   QualityHintStyle style) {
  const bool cli = style == QualityHintStyle::CommandLine;
  auto hint = [&](const char* flag, const char* key) {
    return cli ? std::string(flag) : std::string("\"cas\": {") + key + "} in the design";
  };
  std::vector<QualityViolation> out;
  auto range = [](size_t count) {
    std::vector<int> ids(count);
    std::iota(ids.begin(), ids.end(), 0);
    return ids;
  };
  if (!limits.allowLongArcs && q.numLongArcs > 0) {
    std::vector<int> ids;
    for (int e : range(q.turningDeg.size()))
      if (q.turningDeg[e] >= 90.0) ids.push_back(e);
    out.push_back({std::to_string(q.numLongArcs) + " arc(s) of 180 degrees or more (edges, central angle: " +
                       worstList(
                           ids, [&](int e) { return 2.0 * q.turningDeg[e]; }, " deg") +
                       ")",
                   hint("--allow-long-arcs", "\"allow_long_arcs\": true")});
  }
  if (!limits.allowFolds && (q.numCrossedQuads > 0 || q.numFoldedPatches > 0)) {
    std::vector<int> crossed, folded;
    for (int f : range(q.patches.size())) {
      if (q.patches[f].crossed) crossed.push_back(f);
      if (q.patches[f].folded) folded.push_back(f);
    }
    std::string what;
    if (!crossed.empty())
      what += std::to_string(crossed.size()) + " self-crossing quad(s) (faces " +
              worstList(
                  crossed, [&](int f) { return q.patches[f].minJacobianRatio; }, "", false, false) +
              ")";
    if (!folded.empty())
      what += std::string(what.empty() ? "" : " and ") + std::to_string(folded.size()) +
              " folded patch(es) (faces, min Jacobian ratio: " +
              worstList(
                  folded, [&](int f) { return q.patches[f].minJacobianRatio; }, "", false) +
              ")";
    out.push_back({what, hint("--allow-folds", "\"allow_folds\": true")});
  }
  if (q.hasReference) {
    if (q.maxTurningDeg > limits.maxTurningDeg) {
      std::vector<int> ids;
      for (int e : range(q.turningDeg.size()))
        if (q.turningDeg[e] > limits.maxTurningDeg) ids.push_back(e);
      out.push_back({"arcs turn by up to " + formatShort(q.maxTurningDeg) + " degrees (median " +
                         formatShort(q.medianTurningDeg) + ") between start tangent and chord, more than " +
                         formatShort(limits.maxTurningDeg) + " (edges " +
                         worstList(
                             ids, [&](int e) { return q.turningDeg[e]; }, " deg") +
                         ")",
                     hint("--max-turning DEG", "\"max_turning_deg\": DEG")});
    }
    if (q.maxNormalDeviationDeg() > limits.maxNormalDeviationDeg) {
      std::vector<int> nodes, faces;
      for (int v : range(q.nodeNormalDeviationDeg.size()))
        if (q.nodeNormalDeviationDeg[v] > limits.maxNormalDeviationDeg) nodes.push_back(v);
      for (int f : range(q.patches.size()))
        if (q.patches[f].maxNormalDeviationDeg > limits.maxNormalDeviationDeg) faces.push_back(f);
      std::string what = "normals deviate from the reference's by up to " + formatShort(q.maxNormalDeviationDeg()) +
                         " degrees, more than " + formatShort(limits.maxNormalDeviationDeg) + " (";
      if (!nodes.empty())
        what += "vertices " + worstList(
                                  nodes, [&](int v) { return q.nodeNormalDeviationDeg[v]; }, " deg");
      if (!faces.empty())
        what += std::string(nodes.empty() ? "" : "; ") + "patches of faces " +
                worstList(
                    faces, [&](int f) { return q.patches[f].maxNormalDeviationDeg; }, " deg");
      out.push_back({what + ")", hint("--max-normal-deviation DEG", "\"max_normal_deviation_deg\": DEG")});
    }
    if (q.maxPatchDistance > limits.maxPatchDistance) {
      std::vector<int> faces;
      for (int f : range(q.patches.size()))
        if (q.patches[f].maxDistance > limits.maxPatchDistance) faces.push_back(f);
      out.push_back({"patch points lie up to " + formatShort(q.maxPatchDistance) +
                         " of the reference's diagonal from it, more than " + formatShort(limits.maxPatchDistance) +
                         " (faces " +
                         worstList(
                             faces, [&](int f) { return q.patches[f].maxDistance; }, "") +
                         ")",
                     hint("--max-patch-distance FRACTION", "\"max_patch_distance\": FRACTION")});
    }
  }
  return out;
}

std::vector<QualityViolation> enforceCasQuality(const CasQuality& quality, const CasQualityLimits& limits,
                                                const std::string& subject, QualityHintStyle style, const LogFn& log,
                                                bool offerAccept) {
  std::vector<QualityViolation> v = casQualityViolations(quality, limits, style);
  if (v.empty()) return v;
  const std::string acceptHint =
      style == QualityHintStyle::CommandLine ? "--accept" : "\"cas\": {\"accept\": true} in the design";
  if (limits.accept) {
    for (const auto& x : v)
      logMessage(log, LogLevel::Warning, subject + ": " + x.what + "; kept anyway (" + acceptHint + ")");
    return v;
  }
  std::string message = subject + " is not a fair CAS: ";
  for (size_t i = 0; i < v.size(); ++i) message += (i ? "; " : "") + v[i].what + " [relax: " + v[i].relax + "]";
  message += offerAccept ? "; refused (" + acceptHint + " keeps it anyway)" : "; refused";
  throw ComputationError(message);
}

} // namespace dupin
