#include "cas/radius_repetition.h"

#include "cas/general_cas.h"
#include "cas/lattice.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/curvature.h"

#include <ceres/ceres.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace dupin {

using Vec3 = Eigen::Vector3d;

const char* toString(RadiusRepetitionMode mode) {
  switch (mode) {
  case RadiusRepetitionMode::None:
    return "none";
  case RadiusRepetitionMode::Along:
    return "along";
  case RadiusRepetitionMode::Across:
    return "across";
  }
  return "?";
}

std::string RadiusRepetitionOptions::validate() const {
  if (groups < 0) return "the number of radius groups must be >= 0 (0: one per flow line or strip)";
  if (!(weight > 0) || !std::isfinite(weight)) return "the radius weight must be > 0";
  if (!(transverseAngleWeight >= 0) || !std::isfinite(transverseAngleWeight))
    return "the transverse angle weight must be >= 0";
  if (!(maxSpread > 0)) return "the radius spread limit must be > 0";
  if (iterationFactor < 1) return "the iteration factor must be >= 1";
  return "";
}

int RadiusGroups::distinctRadii(double tolerance) const {
  std::vector<double> k;
  for (const Group& g : groups) k.push_back(g.inverseRadius);
  std::sort(k.begin(), k.end());
  int count = 0;
  double first = 0;
  for (size_t i = 0; i < k.size(); ++i)
    if (i == 0 || std::abs(k[i] - first) > tolerance * std::max(std::abs(first), std::abs(k[i]))) {
      ++count;
      first = k[i];
    }
  return count;
}

template <typename T>
T arcInverseRadius(const T* u, const T* v, const T* a) {
  using V = Eigen::Matrix<T, 3, 1>;
  const Eigen::Map<const V> p(u), q(v), t(a);
  const V d = q - p;
  const V c = t.cross(d);
  using std::sqrt;
  return T(2) * sqrt(c.squaredNorm() + T(1e-24)) / (t.norm() * d.squaredNorm());
}
template double arcInverseRadius<double>(const double*, const double*, const double*);

namespace {

/// Union–find over edge indices.
struct Components {
  explicit Components(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
  std::vector<int> parent;
};

/// 1D k-means of weighted values into at most k clusters; returns the cluster of each value,
/// clusters numbered by ascending centre.
std::vector<int> kMeans1d(const std::vector<double>& values, const std::vector<double>& weights, int k) {
  const int n = static_cast<int>(values.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return values[a] < values[b]; });
  std::vector<double> centre(k);
  for (int c = 0; c < k; ++c) centre[c] = values[order[std::min(n - 1, (2 * c + 1) * n / (2 * k))]];
  std::vector<int> cluster(n, 0);
  for (int iteration = 0; iteration < 100; ++iteration) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      int best = 0;
      for (int c = 1; c < k; ++c)
        if (std::abs(values[i] - centre[c]) < std::abs(values[i] - centre[best])) best = c;
      changed |= best != cluster[i];
      cluster[i] = best;
    }
    std::vector<double> sum(k, 0), weight(k, 0);
    for (int i = 0; i < n; ++i) {
      sum[cluster[i]] += weights[i] * values[i];
      weight[cluster[i]] += weights[i];
    }
    for (int c = 0; c < k; ++c)
      if (weight[c] > 0) centre[c] = sum[c] / weight[c];
    if (!changed && iteration > 0) break;
  }
  // Renumber the non-empty clusters by ascending centre.
  std::vector<int> used;
  for (int c = 0; c < k; ++c)
    if (std::count(cluster.begin(), cluster.end(), c) > 0) used.push_back(c);
  std::sort(used.begin(), used.end(), [&](int a, int b) { return centre[a] < centre[b]; });
  std::vector<int> rank(k, -1);
  for (size_t r = 0; r < used.size(); ++r) rank[used[r]] = static_cast<int>(r);
  for (int& c : cluster) c = rank[c];
  return cluster;
}

/// Relative spread of a set of inverse radii: (max − min) / max(|mean|, floor).
double relativeSpread(const std::vector<double>& k, double floor, double* mean = nullptr) {
  if (k.empty()) return 0;
  const auto [lo, hi] = std::minmax_element(k.begin(), k.end());
  const double m = std::accumulate(k.begin(), k.end(), 0.0) / static_cast<double>(k.size());
  if (mean) *mean = m;
  return (*hi - *lo) / std::max(std::abs(m), floor);
}

/// f_rad for one edge: √(weight) · scale · (κ_i − 2 |a × (v − u)| / (|a| |v − u|²)).
struct RadiusTerm {
  RadiusTerm(const double* constraint, double weight, double scale)
      : constraint_(constraint), weight_(weight), scale_(scale) {}
  template <typename T>
  bool operator()(const T* u, const T* v, const T* a, const T* kappa, T* r) const {
    r[0] = T(std::sqrt(*constraint_ * weight_) * scale_) * (kappa[0] - arcInverseRadius(u, v, a));
    return true;
  }
  const double* constraint_;
  double weight_, scale_;
};

} // namespace

RadiusGroups radiusGroups(const MeshTopology& topo, const LatticeMesh& lattice, double angleDeg,
                          const std::vector<double>& inverseRadius, const RadiusRepetitionOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty())
    throw std::invalid_argument("radius repetition: " + problem);
  const int ne = topo.numEdges();
  RadiusGroups out;
  out.mode = options.mode;
  out.family.assign(ne, -1);
  out.groupOfEdge.assign(ne, -1);
  if (!options.enabled()) return out;
  if (lattice.uv.size() != static_cast<size_t>(topo.numVertices()))
    throw InputError("<arguments>", "--repeat-radius needs a lattice start (--size or --count), not --init: the "
                                    "edge families come from the lattice directions");
  // Families from the directions in the parameter plane (within 15 degrees of e1 or e2).
  const double alpha = angleDeg * M_PI / 180.0;
  const Eigen::Vector2d e1(1, 0), e2(std::cos(alpha), std::sin(alpha));
  auto cross2 = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); };
  const double limit = std::sin(15 * M_PI / 180.0);
  for (int e = 0; e < ne; ++e) {
    const int v = topo.origin(2 * e), w = topo.target(2 * e);
    if (!lattice.latticeVertex[v] && !lattice.latticeVertex[w]) continue; // along ∂Φ
    const Eigen::Vector2d d = (lattice.uv[w] - lattice.uv[v]).normalized();
    const double s1 = std::abs(cross2(d, e1)), s2 = std::abs(cross2(d, e2));
    if (std::min(s1, s2) < limit) out.family[e] = s1 <= s2 ? 0 : 1;
  }
  const int wanted = options.mode == RadiusRepetitionMode::Along ? 0 : 1;
  Components components(ne);
  if (options.mode == RadiusRepetitionMode::Along) {
    // Flow lines: straight across interior lattice vertices of valence 4.
    for (int v = 0; v < topo.numVertices(); ++v) {
      const auto& fan = topo.fan(v);
      if (topo.isBoundaryVertex(v) || fan.size() != 4 || !lattice.latticeVertex[v]) continue;
      for (int i = 0; i < 2; ++i) {
        const int a = topo.edge(fan[i]), b = topo.edge(fan[i + 2]);
        if (out.family[a] == 0 && out.family[b] == 0) components.join(a, b);
      }
    }
  } else {
    // Strips: opposite edges of a quad.
    for (int f = 0; f < topo.numFaces(); ++f) {
      int h[4];
      h[0] = topo.faceHalfedge(f);
      for (int i = 1; i < 4; ++i) h[i] = topo.next(h[i - 1]);
      if (topo.next(h[3]) != h[0]) continue; // not a quad
      for (int i = 0; i < 2; ++i) {
        const int a = topo.edge(h[i]), b = topo.edge(h[i + 2]);
        if (out.family[a] == 1 && out.family[b] == 1) components.join(a, b);
      }
    }
  }
  // Groups numbered by their first edge.
  std::vector<int> groupOfRoot(ne, -1);
  for (int e = 0; e < ne; ++e) {
    if (out.family[e] != wanted) continue;
    const int root = components.find(e);
    if (groupOfRoot[root] < 0) {
      groupOfRoot[root] = static_cast<int>(out.groups.size());
      out.groups.emplace_back();
    }
    out.groupOfEdge[e] = groupOfRoot[root];
    out.groups[groupOfRoot[root]].edges.push_back(e);
  }
  if (out.groups.empty())
    throw InputError("<arguments>", std::string("--repeat-radius ") + toString(options.mode) +
                                        ": the lattice has no edge of that family");
  if (options.groups > 0 && options.groups < static_cast<int>(out.groups.size())) {
    std::vector<double> mean, count;
    for (const auto& g : out.groups) {
      double sum = 0;
      for (int e : g.edges) sum += inverseRadius[e];
      mean.push_back(sum / static_cast<double>(g.edges.size()));
      count.push_back(static_cast<double>(g.edges.size()));
    }
    const std::vector<int> cluster = kMeans1d(mean, count, options.groups);
    const int k = *std::max_element(cluster.begin(), cluster.end()) + 1;
    std::vector<RadiusGroups::Group> merged(k);
    for (size_t g = 0; g < out.groups.size(); ++g)
      for (int e : out.groups[g].edges) merged[cluster[g]].edges.push_back(e);
    for (auto& g : merged) std::sort(g.edges.begin(), g.edges.end());
    out.groups = merged;
    for (int c = 0; c < k; ++c)
      for (int e : out.groups[c].edges) out.groupOfEdge[e] = c;
  }
  return out;
}

RadiusRepetitionTerms::RadiusRepetitionTerms(const MeshTopology& topo, const LatticeMesh& lattice, double angleDeg,
                                             const RadiusRepetitionOptions& options, const double* x, const double* a)
    : topo_(&topo), options_(options) {
  if (!options.enabled()) return;
  const int ne = topo.numEdges();
  std::vector<double> kappa(ne);
  double length = 0;
  for (int e = 0; e < ne; ++e) {
    const int v = topo.origin(2 * e), w = topo.target(2 * e);
    kappa[e] = arcInverseRadius(x + 3 * v, x + 3 * w, a + 6 * e);
    length += (Eigen::Map<const Vec3>(x + 3 * w) - Eigen::Map<const Vec3>(x + 3 * v)).norm();
  }
  scale_ = ne > 0 ? length / ne : 1;
  groups_ = radiusGroups(topo, lattice, angleDeg, kappa, options);
  for (const auto& g : groups_.groups) {
    double sum = 0;
    for (int e : g.edges) sum += kappa[e];
    inverseRadius_.push_back(sum / static_cast<double>(g.edges.size()));
  }
  weight_ = options.weight;
}

void RadiusRepetitionTerms::addTo(ceres::Problem& problem, const double* constraintWeight, double* x, double* a) {
  if (!enabled()) return;
  for (size_t g = 0; g < groups_.groups.size(); ++g) {
    problem.AddParameterBlock(&inverseRadius_[g], 1);
    for (int e : groups_.groups[g].edges) {
      const int v = topo_->origin(2 * e), w = topo_->target(2 * e);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RadiusTerm, 1, 3, 3, 3, 1>(new RadiusTerm(constraintWeight, weight_, scale_)),
          nullptr, x + 3 * v, x + 3 * w, a + 6 * e, &inverseRadius_[g]);
    }
  }
}

double RadiusRepetitionTerms::angleFactor(int h1, int h2) const {
  if (!enabled()) return 1;
  const bool transverse = groups_.family[topo_->edge(h1)] == 1 || groups_.family[topo_->edge(h2)] == 1;
  return transverse ? options_.transverseAngleWeight : 1.0;
}

double RadiusRepetitionTerms::spread(const double* x, const double* a) const {
  if (!enabled()) return 0;
  double worst = 0;
  for (const auto& g : groups_.groups) {
    std::vector<double> k;
    for (int e : g.edges) {
      const int v = topo_->origin(2 * e), w = topo_->target(2 * e);
      k.push_back(arcInverseRadius(x + 3 * v, x + 3 * w, a + 6 * e));
    }
    worst = std::max(worst, relativeSpread(k, 1.0)); // normalized units: the floor 1/diagonal is 1
  }
  return worst;
}

RadiusGroups measureRadiusGroups(const GeneralCas& cas, RadiusGroups groups, double diagonal) {
  groups.maxSpread = 0;
  groups.worstGroup = -1;
  for (size_t g = 0; g < groups.groups.size(); ++g) {
    RadiusGroups::Group& group = groups.groups[g];
    std::vector<double> k;
    for (int e : group.edges) {
      const auto& edge = cas.edges[e];
      const Vec3 a = edge.avw.normalized();
      k.push_back(arcInverseRadius(cas.mesh.vertices[edge.v].data(), cas.mesh.vertices[edge.w].data(), a.data()));
    }
    double mean = 0;
    group.spread = relativeSpread(k, 1.0 / diagonal, &mean);
    group.inverseRadius = mean;
    group.radius = mean > 0 ? 1.0 / mean : std::numeric_limits<double>::infinity();
    if (groups.worstGroup < 0 || group.spread > groups.maxSpread) {
      groups.maxSpread = group.spread;
      groups.worstGroup = static_cast<int>(g);
    }
  }
  return groups;
}

nlohmann::json radiusGroupsToJson(const RadiusGroups& groups) {
  using nlohmann::json;
  json list = json::array();
  for (size_t g = 0; g < groups.groups.size(); ++g) {
    const auto& group = groups.groups[g];
    list.push_back({{"id", g},
                    {"radius", std::isfinite(group.radius) ? json(group.radius) : json(nullptr)},
                    {"inverse_radius", group.inverseRadius},
                    {"spread", group.spread},
                    {"edges", group.edges}});
  }
  return {{"mode", toString(groups.mode)},
          {"count", groups.groups.size()},
          {"distinct_radii", groups.distinctRadii(1e-6)},
          {"max_spread", groups.maxSpread},
          {"worst_group", groups.worstGroup},
          {"family", groups.family},
          {"groups", list}};
}

void writeRadiusSchedule(const std::string& path, const RadiusGroups& groups, const GeneralCas& cas) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "group,radius,edge,v,w\n" << std::setprecision(17);
    for (size_t g = 0; g < groups.groups.size(); ++g)
      for (int e : groups.groups[g].edges) {
        out << g << ',';
        if (std::isfinite(groups.groups[g].radius))
          out << groups.groups[g].radius;
        else
          out << "inf";
        out << ',' << e << ',' << cas.edges[e].v << ',' << cas.edges[e].w << '\n';
      }
  });
}

namespace {

/// What alignRadiusLevelSets() evaluates per angle.
class LevelSetObjective {
public:
  LevelSetObjective(const PolygonMesh& mesh, const std::vector<Eigen::Vector2d>& uv, RadiusRepetitionMode mode)
      : mesh_(mesh), uv_(uv), mode_(mode) {
    const int nv = mesh.numVertices(), nt = mesh.numFaces();
    const std::vector<PrincipalCurvatures> curvature = principalCurvatures(mesh);
    std::vector<Eigen::Matrix3d> second(nv);
    for (int v = 0; v < nv; ++v) {
      const auto& c = curvature[v];
      second[v] = c.k1 * c.d1 * c.d1.transpose() + c.k2 * c.d2 * c.d2.transpose();
    }
    // Vertices on ∂Φ and their neighbours: the divergence lacks its boundary flux on the first, and
    // the vertex averages of Q below carry that error to the second.
    boundary_.assign(nv, 0);
    {
      const MeshTopology topo(mesh);
      for (int v = 0; v < nv; ++v) boundary_[v] = topo.isBoundaryVertex(v);
      std::vector<char> near = boundary_;
      for (int h = 0; h < topo.numHalfedges(); ++h)
        if (boundary_[topo.origin(h)]) near[topo.target(h)] = 1;
      boundary_ = near;
    }
    vertexArea_.assign(nv, 0);
    for (int t = 0; t < nt; ++t) {
      const auto& f = mesh.faces[t];
      const Vec3 &p0 = mesh.vertices[f[0]], &p1 = mesh.vertices[f[1]], &p2 = mesh.vertices[f[2]];
      Triangle tri;
      const Vec3 n = (p1 - p0).cross(p2 - p0);
      tri.area = 0.5 * n.norm();
      tri.normal = tri.area > 0 ? Vec3(n.normalized()) : Vec3::UnitZ();
      const Vec3 p[3] = {p0, p1, p2};
      for (int i = 0; i < 3; ++i) {
        // ∇λ_i = n × e_i / (2A), e_i the edge opposite i (counter-clockwise).
        const Vec3 e = p[(i + 2) % 3] - p[(i + 1) % 3];
        tri.gradient[i] = tri.area > 0 ? Vec3(tri.normal.cross(e) / (2 * tri.area)) : Vec3::Zero();
        // cot of the angle at i.
        const Vec3 a = p[(i + 1) % 3] - p[i], b = p[(i + 2) % 3] - p[i];
        tri.cot[i] = a.dot(b) / std::max(a.cross(b).norm(), 1e-300);
        vertexArea_[f[i]] += tri.area / 3;
      }
      const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - tri.normal * tri.normal.transpose();
      tri.second = projector * ((second[f[0]] + second[f[1]] + second[f[2]]) / 3) * projector;
      tri.interior = !boundary_[f[0]] && !boundary_[f[1]] && !boundary_[f[2]];
      triangles_.push_back(tri);
    }
  }

  /// ∫ (∂Q/∂T)² dA for the level sets of φ = ⟨uv, (−sin θ, cos θ)⟩; `mean` receives the mean of Q.
  double operator()(double theta, double* mean = nullptr) const {
    const int nv = mesh_.numVertices(), nt = mesh_.numFaces();
    const Eigen::Vector2d normal(-std::sin(theta), std::cos(theta));
    std::vector<Vec3> unit(nt), tangent(nt);
    std::vector<double> quantity(nt, 0), divergence(nv, 0);
    for (int t = 0; t < nt; ++t) {
      const auto& f = mesh_.faces[t];
      const Triangle& tri = triangles_[t];
      Vec3 g = Vec3::Zero();
      for (int i = 0; i < 3; ++i) g += uv_[f[i]].dot(normal) * tri.gradient[i];
      const double length = g.norm();
      unit[t] = length > 0 ? Vec3(g / length) : Vec3::Zero();
      tangent[t] = tri.normal.cross(unit[t]);
      if (mode_ == RadiusRepetitionMode::Across) {
        quantity[t] = unit[t].dot(tri.second * unit[t]);
      } else {
        quantity[t] = tangent[t].dot(tri.second * tangent[t]);
        // Integrated divergence of the unit gradient field (cotangent formula).
        const Vec3 p[3] = {mesh_.vertices[f[0]], mesh_.vertices[f[1]], mesh_.vertices[f[2]]};
        for (int i = 0; i < 3; ++i) {
          const int j = (i + 1) % 3, k = (i + 2) % 3;
          divergence[f[i]] += 0.5 * (tri.cot[k] * (p[j] - p[i]).dot(unit[t]) + tri.cot[j] * (p[k] - p[i]).dot(unit[t]));
        }
      }
    }
    if (mode_ == RadiusRepetitionMode::Along)
      for (int t = 0; t < nt; ++t) {
        const auto& f = mesh_.faces[t];
        double kg = 0;
        for (int i = 0; i < 3; ++i) kg += divergence[f[i]] / std::max(vertexArea_[f[i]], 1e-300) / 3;
        quantity[t] = std::sqrt(quantity[t] * quantity[t] + kg * kg);
      }
    // Q at the vertices (area-weighted), its gradient per triangle, the derivative along T.
    std::vector<double> atVertex(nv, 0), weight(nv, 0);
    for (int t = 0; t < nt; ++t)
      for (int v : mesh_.faces[t]) {
        atVertex[v] += triangles_[t].area * quantity[t];
        weight[v] += triangles_[t].area;
      }
    for (int v = 0; v < nv; ++v)
      if (weight[v] > 0) atVertex[v] /= weight[v];
    double sum = 0, total = 0, area = 0;
    for (int t = 0; t < nt; ++t) {
      const Triangle& tri = triangles_[t];
      if (!tri.interior) continue;
      const auto& f = mesh_.faces[t];
      Vec3 grad = Vec3::Zero();
      for (int i = 0; i < 3; ++i) grad += atVertex[f[i]] * tri.gradient[i];
      const double along = grad.dot(tangent[t]);
      sum += tri.area * along * along;
      total += tri.area * quantity[t];
      area += tri.area;
    }
    if (mean) *mean = area > 0 ? total / area : 0;
    return sum;
  }

private:
  struct Triangle {
    double area = 0;
    Vec3 normal;
    Vec3 gradient[3];
    double cot[3] = {0, 0, 0};
    Eigen::Matrix3d second;
    bool interior = true;
  };
  const PolygonMesh& mesh_;
  const std::vector<Eigen::Vector2d>& uv_;
  RadiusRepetitionMode mode_;
  std::vector<Triangle> triangles_;
  std::vector<char> boundary_;
  std::vector<double> vertexArea_;
};

} // namespace

std::vector<Eigen::Vector2d> alignRadiusLevelSets(const PolygonMesh& triangles, const std::vector<Eigen::Vector2d>& uv,
                                                  RadiusRepetitionMode mode, RadiusLevelSets* info) {
  if (mode == RadiusRepetitionMode::None) return uv;
  if (uv.size() != static_cast<size_t>(triangles.numVertices()))
    throw std::invalid_argument("alignRadiusLevelSets: one parameter point per vertex");
  const LevelSetObjective objective(triangles, uv, mode);
  constexpr int kSamples = 180;
  double best = 0, bestValue = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kSamples; ++i) {
    const double theta = M_PI * i / kSamples;
    const double value = objective(theta);
    if (value < bestValue) {
      bestValue = value;
      best = theta;
    }
  }
  // Golden-section refinement within one sample step.
  double lo = best - M_PI / kSamples, hi = best + M_PI / kSamples;
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  double c = hi - ratio * (hi - lo), d = lo + ratio * (hi - lo);
  double fc = objective(c), fd = objective(d);
  for (int i = 0; i < 40; ++i) {
    if (fc < fd) {
      hi = d;
      d = c;
      fd = fc;
      c = hi - ratio * (hi - lo);
      fc = objective(c);
    } else {
      lo = c;
      c = d;
      fc = fd;
      d = lo + ratio * (hi - lo);
      fd = objective(d);
    }
  }
  const double refined = 0.5 * (lo + hi);
  if (const double value = objective(refined); value < bestValue) {
    bestValue = value;
    best = refined;
  }
  // Keep the parameterization as it is when turning it gains less than 5 % (e.g. a cylinder, where
  // every direction gives curves of constant curvature).
  const double atZero = objective(0.0);
  if (atZero <= 1.05 * bestValue) {
    best = 0;
    bestValue = atZero;
  }
  double mean = 0;
  objective(best, &mean);
  if (info) {
    info->angleDeg = best * 180 / M_PI;
    info->objective = bestValue;
    info->objectiveAt0 = atZero;
    info->meanValue = mean;
  }
  const Eigen::Rotation2Dd rotation(-best);
  std::vector<Eigen::Vector2d> out(uv.size());
  for (size_t i = 0; i < uv.size(); ++i) out[i] = rotation * uv[i];
  return out;
}

} // namespace dupin
