#include "cas/lattice.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/reference_surface.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace dupin {

const char* toString(CasType type) {
  switch (type) {
  case CasType::Quad:
    return "quad";
  case CasType::Hex:
    return "hex";
  case CasType::Tri:
    return "tri";
  }
  return "?";
}

int regularValence(CasType type) {
  return type == CasType::Quad ? 4 : type == CasType::Tri ? 6 : 3;
}

std::string LatticeOptions::validate() const {
  if ((size > 0) == (count > 0)) return "give either a size > 0 or a count > 0";
  if (!std::isfinite(size) || size < 0) return "size must be a positive length";
  if (type == CasType::Quad && !(angleDeg > 5 && angleDeg < 175)) return "the quad angle must be in (5, 175) degrees";
  return "";
}

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

double cross2(const Vector2d& a, const Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// A planar lattice: points and faces (counter-clockwise), covering a box.
struct PlanarLattice {
  std::vector<Vector2d> points;
  std::vector<std::vector<int>> faces;
};

/// Lattice points i e1 + j e2 + origin for (i, j) in a range covering the box, with quads or
/// triangles as faces.
PlanarLattice skewLattice(const Vector2d& lo, const Vector2d& hi, const Vector2d& e1, const Vector2d& e2,
                          const Vector2d& origin, bool triangles) {
  // Range of (i, j): solve the box corners in the lattice basis.
  Eigen::Matrix2d basis;
  basis.col(0) = e1;
  basis.col(1) = e2;
  const Eigen::Matrix2d inverse = basis.inverse();
  double imin = 1e300, imax = -1e300, jmin = 1e300, jmax = -1e300;
  for (const Vector2d& c : {lo, hi, Vector2d(lo.x(), hi.y()), Vector2d(hi.x(), lo.y())}) {
    const Vector2d ij = inverse * (c - origin);
    imin = std::min(imin, ij.x());
    imax = std::max(imax, ij.x());
    jmin = std::min(jmin, ij.y());
    jmax = std::max(jmax, ij.y());
  }
  const int i0 = static_cast<int>(std::floor(imin)) - 1, i1 = static_cast<int>(std::ceil(imax)) + 1;
  const int j0 = static_cast<int>(std::floor(jmin)) - 1, j1 = static_cast<int>(std::ceil(jmax)) + 1;
  const int ni = i1 - i0 + 1;
  PlanarLattice lattice;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) lattice.points.push_back(origin + i * e1 + j * e2);
  auto id = [&](int i, int j) { return (j - j0) * ni + (i - i0); };
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) {
      if (triangles) {
        lattice.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        lattice.faces.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        lattice.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return lattice;
}

/// The honeycomb with edge length h: the dual of the triangular lattice of spacing h √3 (vertices at
/// the triangles' centres, one hexagon around each triangular lattice point).
PlanarLattice honeycomb(const Vector2d& lo, const Vector2d& hi, double h, const Vector2d& origin) {
  const double s = h * std::sqrt(3.0);
  const Vector2d e1(s, 0), e2(0.5 * s, 0.5 * std::sqrt(3.0) * s);
  const PlanarLattice tri = skewLattice(lo - Vector2d(s, s), hi + Vector2d(s, s), e1, e2, origin, true);
  PlanarLattice hex;
  for (const auto& t : tri.faces) hex.points.push_back((tri.points[t[0]] + tri.points[t[1]] + tri.points[t[2]]) / 3.0);
  // Triangles around each lattice point, in counter-clockwise order by angle.
  std::vector<std::vector<int>> around(tri.points.size());
  for (int t = 0; t < static_cast<int>(tri.faces.size()); ++t)
    for (int v : tri.faces[t]) around[v].push_back(t);
  for (int v = 0; v < static_cast<int>(tri.points.size()); ++v) {
    if (around[v].size() != 6) continue;
    std::vector<std::pair<double, int>> byAngle;
    for (int t : around[v]) {
      const Vector2d d = hex.points[t] - tri.points[v];
      byAngle.emplace_back(std::atan2(d.y(), d.x()), t);
    }
    std::sort(byAngle.begin(), byAngle.end());
    std::vector<int> face;
    for (const auto& [angle, t] : byAngle) face.push_back(t);
    hex.faces.push_back(face);
  }
  return hex;
}

/// Point location in the parameter domain: a uniform bucket grid over the triangles' boxes.
class Locator {
public:
  Locator(const PolygonMesh& mesh, const std::vector<Vector2d>& uv) : mesh_(mesh), uv_(uv) {
    lo_ = hi_ = uv[0];
    for (const auto& p : uv) {
      lo_ = lo_.cwiseMin(p);
      hi_ = hi_.cwiseMax(p);
    }
    n_ = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(mesh.numFaces()) / 2)));
    cell_ = (hi_ - lo_) / n_;
    cell_ = cell_.cwiseMax(Vector2d::Constant(1e-300));
    buckets_.resize(static_cast<size_t>(n_) * n_);
    for (int f = 0; f < mesh.numFaces(); ++f) {
      Vector2d a = uv[mesh.faces[f][0]], b = a;
      for (int v : mesh.faces[f]) {
        a = a.cwiseMin(uv[v]);
        b = b.cwiseMax(uv[v]);
      }
      const auto [i0, j0] = bucket(a);
      const auto [i1, j1] = bucket(b);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) buckets_[static_cast<size_t>(j) * n_ + i].push_back(f);
    }
  }
  /// The triangle containing p (with barycentric tolerance `slack`) and its barycentrics, or -1.
  int locate(const Vector2d& p, Vector3d& bary, double slack = 1e-12) const {
    if (p.x() < lo_.x() - 1e-9 * (hi_ - lo_).norm() || p.y() < lo_.y() - 1e-9 * (hi_ - lo_).norm() ||
        p.x() > hi_.x() + 1e-9 * (hi_ - lo_).norm() || p.y() > hi_.y() + 1e-9 * (hi_ - lo_).norm())
      return -1;
    const auto [i, j] = bucket(p);
    int best = -1;
    double bestMin = -std::numeric_limits<double>::infinity();
    for (int f : buckets_[static_cast<size_t>(j) * n_ + i]) {
      const auto& face = mesh_.faces[f];
      const Vector2d a = uv_[face[0]], b = uv_[face[1]], c = uv_[face[2]];
      const double area = cross2(b - a, c - a);
      if (!(area > 0)) continue;
      const double l1 = cross2(p - a, c - a) / area, l2 = cross2(b - a, p - a) / area, l0 = 1 - l1 - l2;
      const double m = std::min({l0, l1, l2});
      if (m > bestMin) {
        bestMin = m;
        best = f;
        bary = Vector3d(l0, l1, l2);
      }
    }
    if (best < 0 || bestMin < -slack) return -1;
    bary = bary.cwiseMax(0.0);
    bary /= bary.sum();
    return best;
  }

private:
  std::pair<int, int> bucket(const Vector2d& p) const {
    const int i = std::clamp(static_cast<int>((p.x() - lo_.x()) / cell_.x()), 0, n_ - 1);
    const int j = std::clamp(static_cast<int>((p.y() - lo_.y()) / cell_.y()), 0, n_ - 1);
    return {i, j};
  }
  const PolygonMesh& mesh_;
  const std::vector<Vector2d>& uv_;
  Vector2d lo_, hi_, cell_;
  int n_ = 1;
  std::vector<std::vector<int>> buckets_;
};

/// Parameters t in [0, 1] where segment a -> b crosses the polygon's edges (each edge taken
/// half-open, so a crossing through a polygon vertex counts once), ascending.
std::vector<double> crossings(const Vector2d& a, const Vector2d& b, const std::vector<Vector2d>& polygon) {
  std::vector<double> out;
  const Vector2d d = b - a;
  for (size_t k = 0; k < polygon.size(); ++k) {
    const Vector2d p = polygon[k], q = polygon[(k + 1) % polygon.size()];
    const Vector2d e = q - p;
    const double denom = cross2(d, e);
    if (std::abs(denom) < 1e-300) continue;
    const double t = cross2(p - a, e) / denom, s = cross2(p - a, d) / denom;
    if (t >= 0 && t <= 1 && s >= 0 && s < 1) out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

int countCrossings(const Vector2d& a, const Vector2d& b, const std::vector<Vector2d>& polygon) {
  return static_cast<int>(crossings(a, b, polygon).size());
}

/// The first crossing of a -> b with the polygon, or -1.
double firstCrossing(const Vector2d& a, const Vector2d& b, const std::vector<Vector2d>& polygon) {
  const std::vector<double> t = crossings(a, b, polygon);
  return t.empty() ? -1.0 : t.front();
}

double distanceToPolygon(const Vector2d& x, const std::vector<Vector2d>& polygon) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < polygon.size(); ++k) {
    const Vector2d p = polygon[k], q = polygon[(k + 1) % polygon.size()];
    const Vector2d e = q - p;
    const double t = std::clamp((x - p).dot(e) / std::max(e.squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (x - (p + t * e)).norm());
  }
  return best;
}

/// Drops faces until the mesh is manifold and connected: at a vertex whose faces form several fans
/// (connected through edges at the vertex) only the largest fan keeps its faces; edges used by more
/// than two faces keep the first two; then only the largest edge-connected component stays.
/// Returns the number of faces dropped; unused vertices stay (compacted by the caller).
int makeManifold(PolygonMesh& mesh) {
  int dropped = 0;
  for (bool changed = true; changed;) {
    changed = false;
    const int nf = mesh.numFaces();
    std::vector<char> drop(nf, 0);
    std::map<std::pair<int, int>, std::vector<int>> edgeFaces;
    for (int f = 0; f < nf; ++f) {
      const auto& face = mesh.faces[f];
      for (size_t i = 0; i < face.size(); ++i)
        edgeFaces[std::minmax(face[i], face[(i + 1) % face.size()])].push_back(f);
    }
    for (auto& [edge, faces] : edgeFaces)
      for (size_t i = 2; i < faces.size(); ++i) drop[faces[i]] = 1;
    std::vector<std::vector<int>> vertexFaces(mesh.numVertices());
    for (int f = 0; f < nf; ++f)
      if (!drop[f])
        for (int v : mesh.faces[f]) vertexFaces[v].push_back(f);
    for (int v = 0; v < mesh.numVertices(); ++v) {
      const auto& around = vertexFaces[v];
      if (around.size() < 2) continue;
      // Union faces around v that share an edge at v.
      std::vector<int> group(around.size());
      std::iota(group.begin(), group.end(), 0);
      std::function<int(int)> find = [&](int i) { return group[i] == i ? i : group[i] = find(group[i]); };
      std::map<int, std::vector<int>> byNeighbour; // other end of an edge at v -> local face indices
      for (size_t i = 0; i < around.size(); ++i) {
        const auto& face = mesh.faces[around[i]];
        const size_t k = face.size();
        for (size_t j = 0; j < k; ++j)
          if (face[j] == v) {
            byNeighbour[face[(j + 1) % k]].push_back(static_cast<int>(i));
            byNeighbour[face[(j + k - 1) % k]].push_back(static_cast<int>(i));
          }
      }
      for (const auto& [neighbour, locals] : byNeighbour)
        for (size_t i = 1; i < locals.size(); ++i) group[find(locals[i])] = find(locals[0]);
      std::map<int, int> size;
      for (size_t i = 0; i < around.size(); ++i) ++size[find(static_cast<int>(i))];
      if (size.size() < 2) continue;
      int best = -1, bestSize = -1;
      for (const auto& [root, n] : size)
        if (n > bestSize) {
          bestSize = n;
          best = root;
        }
      for (size_t i = 0; i < around.size(); ++i)
        if (find(static_cast<int>(i)) != best) drop[around[i]] = 1;
    }
    // Largest edge-connected component.
    std::vector<int> component(nf, -1);
    std::vector<int> componentSize;
    for (int f = 0; f < nf; ++f) {
      if (drop[f] || component[f] >= 0) continue;
      const int id = static_cast<int>(componentSize.size());
      componentSize.push_back(0);
      std::vector<int> stack{f};
      component[f] = id;
      while (!stack.empty()) {
        const int g = stack.back();
        stack.pop_back();
        ++componentSize[id];
        const auto& face = mesh.faces[g];
        for (size_t i = 0; i < face.size(); ++i)
          for (int h : edgeFaces[std::minmax(face[i], face[(i + 1) % face.size()])])
            if (!drop[h] && component[h] < 0) {
              component[h] = id;
              stack.push_back(h);
            }
      }
    }
    const int largest =
        static_cast<int>(std::max_element(componentSize.begin(), componentSize.end()) - componentSize.begin());
    std::vector<std::vector<int>> kept;
    for (int f = 0; f < nf; ++f)
      if (!drop[f] && component[f] == largest) kept.push_back(mesh.faces[f]);
    if (static_cast<int>(kept.size()) != nf) {
      dropped += nf - static_cast<int>(kept.size());
      mesh.faces = kept;
      changed = true;
    }
  }
  return dropped;
}

} // namespace

LatticeMesh latticeOnSurface(const PolygonMesh& triangles, const std::vector<Vector2d>& uv,
                             const LatticeOptions& options, const std::string& file) {
  if (const std::string problem = options.validate(); !problem.empty())
    throw std::invalid_argument("lattice options: " + problem);
  if (uv.size() != triangles.vertices.size()) throw std::invalid_argument("lattice: one (u, v) per vertex needed");
  const MeshTopology topology(triangles, file);
  const auto loops = topology.boundaryLoops();
  if (loops.size() != 1) throw InputError(file, "the surface must have exactly one boundary loop");
  // The domain polygon. MeshTopology's loops run with the surface on the right; either way works
  // for crossings and distances.
  std::vector<Vector2d> polygon;
  for (int v : loops[0]) polygon.push_back(uv[v]);
  double area = 0, area2 = 0;
  for (const auto& face : triangles.faces) {
    const Vector3d& a = triangles.vertices[face[0]];
    area += 0.5 * (triangles.vertices[face[1]] - a).cross(triangles.vertices[face[2]] - a).norm();
    area2 += 0.5 * cross2(uv[face[1]] - uv[face[0]], uv[face[2]] - uv[face[0]]);
  }
  // Edge length from the wanted vertex count: parameter area per vertex of each lattice.
  const double alpha = options.angleDeg * M_PI / 180.0;
  double h = options.size;
  if (options.count > 0) {
    const double perVertex = options.type == CasType::Quad  ? std::sin(alpha)
                             : options.type == CasType::Tri ? std::sqrt(3.0) / 2
                                                            : 3 * std::sqrt(3.0) / 4;
    h = std::sqrt(std::abs(area2) / (options.count * perVertex));
  }
  LatticeMesh result;
  result.size = h;
  Vector2d lo = uv[0], hi = uv[0];
  for (const auto& p : uv) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).maxCoeff();
  if (!(h > 1e-6 * extent)) throw InputError(file, "the lattice size is far too small for the surface");
  if ((hi - lo).prod() / (h * h) > 5e7) throw InputError(file, "the lattice would have more than 5e7 vertices");
  // An origin off any special position of the domain (irrational fractions of h).
  const Vector2d origin = 0.5 * (lo + hi) + h * Vector2d(0.1234567, 0.3456789);
  PlanarLattice planar;
  switch (options.type) {
  case CasType::Quad:
    planar = skewLattice(lo, hi, Vector2d(h, 0), h * Vector2d(std::cos(alpha), std::sin(alpha)), origin, false);
    break;
  case CasType::Tri:
    planar = skewLattice(lo, hi, Vector2d(h, 0), h * Vector2d(0.5, std::sqrt(3.0) / 2), origin, true);
    break;
  case CasType::Hex:
    planar = honeycomb(lo, hi, h, origin);
    break;
  }

  // Inside points: in the domain and at least h / 4 from its boundary (no slivers at ∂Φ).
  const Locator locator(triangles, uv);
  const int numPoints = static_cast<int>(planar.points.size());
  std::vector<int> pointTriangle(numPoints, -1);
  std::vector<Vector3d> pointBary(numPoints);
  std::vector<char> inside(numPoints, 0);
  for (int p = 0; p < numPoints; ++p) {
    const Vector2d& x = planar.points[p];
    if (x.x() < lo.x() || x.y() < lo.y() || x.x() > hi.x() || x.y() > hi.y()) continue;
    pointTriangle[p] = locator.locate(x, pointBary[p]);
    inside[p] = pointTriangle[p] >= 0 && distanceToPolygon(x, polygon) >= 0.25 * h;
  }
  auto position = [&](int f, const Vector3d& b) {
    const auto& face = triangles.faces[f];
    return Vector3d(b[0] * triangles.vertices[face[0]] + b[1] * triangles.vertices[face[1]] +
                    b[2] * triangles.vertices[face[2]]);
  };

  std::map<int, int> vertexOfPoint;                    // lattice point -> mesh vertex
  std::map<std::pair<int, int>, int> vertexOfCrossing; // lattice edge (inside, outside) -> mesh vertex
  auto pointVertex = [&](int p) {
    auto [it, added] = vertexOfPoint.emplace(p, result.mesh.numVertices());
    if (added) {
      result.mesh.vertices.push_back(position(pointTriangle[p], pointBary[p]));
      result.uv.push_back(planar.points[p]);
      result.onBoundary.push_back(0);
      result.latticeVertex.push_back(1);
    }
    return it->second;
  };
  auto crossingVertex = [&](int in, int out) -> int {
    const auto key = std::make_pair(in, out);
    if (auto it = vertexOfCrossing.find(key); it != vertexOfCrossing.end()) return it->second;
    const Vector2d a = planar.points[in], b = planar.points[out];
    const double t = firstCrossing(a, b, polygon);
    if (t < 0) return -1;
    const Vector2d x = a + t * (b - a);
    Vector3d bary;
    const int f = locator.locate(x, bary, 1e-6);
    if (f < 0) return -1;
    const int index = result.mesh.numVertices();
    vertexOfCrossing.emplace(key, index);
    result.mesh.vertices.push_back(position(f, bary));
    result.uv.push_back(x);
    result.onBoundary.push_back(1);
    result.latticeVertex.push_back(0);
    return index;
  };

  for (const auto& face : planar.faces) {
    const int k = static_cast<int>(face.size());
    int numInside = 0;
    for (int p : face) numInside += inside[p];
    if (numInside == 0) continue;
    if (numInside == k) {
      // Entirely inside, unless an edge leaves the domain between two inside points (concavity).
      bool crosses = false;
      for (int i = 0; i < k && !crosses; ++i)
        crosses = countCrossings(planar.points[face[i]], planar.points[face[(i + 1) % k]], polygon) > 0;
      if (crosses) {
        ++result.droppedFaces;
        continue;
      }
      std::vector<int> out;
      for (int p : face) out.push_back(pointVertex(p));
      result.mesh.faces.push_back(out);
      continue;
    }
    // One run of inside points (else the face is dropped), entered and left through the boundary.
    int transitions = 0;
    for (int i = 0; i < k; ++i) transitions += inside[face[i]] != inside[face[(i + 1) % k]];
    if (transitions != 2) {
      ++result.droppedFaces;
      continue;
    }
    int first = 0; // first inside point of the run
    while (!(inside[face[first]] && !inside[face[(first + k - 1) % k]])) ++first;
    std::vector<int> out;
    bool ok = true;
    int i = first;
    while (inside[face[i]]) {
      const int next = (i + 1) % k;
      if (inside[face[next]] && countCrossings(planar.points[face[i]], planar.points[face[next]], polygon) > 0)
        ok = false;
      out.push_back(pointVertex(face[i]));
      i = next;
    }
    const int lastInside = face[(i + k - 1) % k], firstOutside = face[i];
    const int exitVertex = crossingVertex(lastInside, firstOutside);
    const int entryVertex = crossingVertex(face[first], face[(first + k - 1) % k]);
    if (!ok || exitVertex < 0 || entryVertex < 0) {
      ++result.droppedFaces;
      continue;
    }
    out.push_back(exitVertex);
    if (entryVertex != exitVertex) out.push_back(entryVertex);
    if (out.size() >= 3) result.mesh.faces.push_back(out);
  }
  if (result.mesh.numFaces() == 0)
    throw InputError(file,
                     "no lattice face lies on the surface: the size " + std::to_string(h) + " is too large for it");

  // Manifold and connected; unused vertices out.
  result.droppedFaces += makeManifold(result.mesh);
  {
    std::vector<int> remap(result.mesh.numVertices(), -1);
    PolygonMesh compact;
    LatticeMesh kept;
    for (auto& face : result.mesh.faces)
      for (int& v : face) {
        if (remap[v] < 0) {
          remap[v] = compact.numVertices();
          compact.vertices.push_back(result.mesh.vertices[v]);
          kept.uv.push_back(result.uv[v]);
          kept.onBoundary.push_back(result.onBoundary[v]);
          kept.latticeVertex.push_back(result.latticeVertex[v]);
        }
        v = remap[v];
      }
    compact.faces = result.mesh.faces;
    result.mesh = compact;
    result.uv = kept.uv;
    result.onBoundary = kept.onBoundary;
    result.latticeVertex = kept.latticeVertex;
  }
  MeshRequirements requirements;
  requirements.minRelativeEdgeLength = 1e-6;
  try {
    validateMesh(result.mesh, requirements, file);
  } catch (const InputError& error) {
    throw InputError(file, "the clipped lattice is not a valid mesh (" + error.reason() +
                               "); try another size or a smoother boundary");
  }
  // Lattice vertices whose fan is incomplete (a dropped face) are not lattice vertices any more.
  const MeshTopology lattice(result.mesh, file);
  for (int v = 0; v < lattice.numVertices(); ++v)
    if (lattice.isBoundaryVertex(v)) result.latticeVertex[v] = 0;
  return result;
}

LatticeMesh meshOnSurface(const PolygonMesh& input, CasType type, const ReferenceSurface& reference,
                          const std::string& file) {
  LatticeMesh result;
  result.mesh = input;
  MeshRequirements requirements;
  validateMesh(result.mesh, requirements, file);
  if (!orientFacesConsistently(result.mesh)) throw InputError(file, "the initial mesh is not orientable");
  {
    const MeshTopology topology(result.mesh, file);
    if (topology.numComponents() != 1)
      throw InputError(file, "the initial mesh has " + std::to_string(topology.numComponents()) +
                                 " pieces; give one connected mesh");
    // A few singular vertices are fine; a mesh of another kind is a mistake.
    const int regular = regularValence(type);
    int interior = 0, singular = 0;
    for (int v = 0; v < topology.numVertices(); ++v)
      if (!topology.isBoundaryVertex(v)) {
        ++interior;
        singular += topology.valence(v) != regular;
      }
    if (interior == 0) throw InputError(file, "the initial mesh has no interior vertex");
    if (2 * singular > interior)
      throw InputError(file, std::to_string(singular) + " of its " + std::to_string(interior) +
                                 " interior vertices have another valence than " + std::to_string(regular) +
                                 ": it is not a " + toString(type) + " mesh" +
                                 (type == CasType::Hex ? " (from a triangle mesh, take its dual: --dual)" : ""));
  }
  const int nv = result.mesh.numVertices();
  const double diagonal = reference.diagonal();
  // Orientation: faces counter-clockwise seen from Φ's normal side.
  double agreement = 0;
  for (const auto& face : result.mesh.faces) {
    Vector3d normal = Vector3d::Zero(), centroid = Vector3d::Zero();
    for (size_t i = 0; i < face.size(); ++i) {
      normal += result.mesh.vertices[face[i]].cross(result.mesh.vertices[face[(i + 1) % face.size()]]);
      centroid += result.mesh.vertices[face[i]] / static_cast<double>(face.size());
    }
    agreement += normal.dot(reference.closestPoint(centroid).normal);
  }
  if (agreement < 0)
    for (auto& face : result.mesh.faces) std::reverse(face.begin() + 1, face.end());
  // Onto Φ.
  std::vector<double> edges;
  for (const auto& face : result.mesh.faces)
    for (size_t i = 0; i < face.size(); ++i)
      edges.push_back((result.mesh.vertices[face[i]] - result.mesh.vertices[face[(i + 1) % face.size()]]).norm());
  std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
  const double median = edges[edges.size() / 2];
  result.size = median;
  const MeshTopology topology(result.mesh, file);
  result.onBoundary.assign(nv, 0);
  result.latticeVertex.assign(nv, 1);
  for (int v = 0; v < nv; ++v) {
    Vector3d& p = result.mesh.vertices[v];
    const SurfacePoint closest = reference.closestPoint(p);
    const double distance = (closest.point - p).norm();
    if (distance > 0.05 * diagonal) {
      std::ostringstream why;
      why << "vertex " << v << " of the initial mesh is " << distance << " from the surface ("
          << 100 * distance / diagonal << " % of its diagonal): is it the mesh of this surface, in the same units?";
      throw InputError(file, why.str());
    }
    p = closest.point;
    if (topology.isBoundaryVertex(v) && reference.hasBoundary()) {
      const BoundaryPoint edge = reference.closestBoundaryPoint(p);
      if ((edge.point - p).norm() <= 0.25 * median) {
        p = edge.point;
        result.onBoundary[v] = 1;
      }
    }
  }
  requirements.minRelativeEdgeLength = 1e-6;
  try {
    validateMesh(result.mesh, requirements, file);
  } catch (const InputError& error) {
    throw InputError(file, "the initial mesh moved onto the surface is not valid (" + error.reason() + ")");
  }
  return result;
}

} // namespace dupin
