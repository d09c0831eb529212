#include "volume/tessellation.h"

#include "common/error.h"
#include "geometry/circular_arc.h"
#include "mesh/mesh_topology.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

namespace dupin {

namespace {

// Cell corners (p00, p10, p11, p01) of each face in the face's own parameters (CyclidicCell::face).
constexpr int kFaceCorners[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
// Faces whose patch normal fa x fb points into the cell: the cell map is positively oriented
// (det(f_u, f_v, f_s) > 0), so f_v x f_s = +u, f_u x f_s = -v and f_u x f_v = +s.
constexpr bool kInwardPatch[6] = {true, false, false, true, true, false};
// Cell face over side q of a CAS face (side q runs faces[f][q] -> faces[f][q + 1]): u runs along
// side 0, v along side 3 backwards (CyclidicCell corner order of buildVolumeStructure).
constexpr int kSideFace[4] = {2, 1, 3, 0};
// Base-face corner of the cell corner c & 3 (corners 0, 1, 2, 3 = faces[f][0], [1], [3], [2]).
constexpr int kBaseCorner[4] = {0, 1, 3, 2};

void checkSubdivisions(const Subdivisions& s) {
  if (s.horizontal < 1 || s.vertical < 1)
    throw InputError("", "tessellation subdivisions must be at least 1 (got " + std::to_string(s.horizontal) + ", " +
                             std::to_string(s.vertical) + ")");
}

void checkCells(const VolumeStructure& vol) {
  if (vol.numLayers < 1 || vol.cells.size() != static_cast<size_t>(vol.numLayers) * vol.numBaseFaces())
    throw InputError("", "the structure has no cells to tessellate (build it with cells)");
}

/// Side q of CAS face f that runs along halfedge h.
int sideOfHalfedge(const PolygonMesh& mesh, const MeshTopology& topo, int h) {
  const auto& fv = mesh.faces[topo.face(h)];
  for (int q = 0; q < 4; ++q)
    if (fv[q] == topo.origin(h) && fv[(q + 1) % 4] == topo.target(h)) return q;
  throw std::logic_error("tessellation: CAS face " + std::to_string(topo.face(h)) +
                         " is not a quad consistent with its halfedges");
}

/// 2 R sin^2(sweep / 4k) = R (1 - cos(sweep / 2k)): the chord error of k equal pieces of `arc`.
double sagitta(const CircularArc& arc, int k) {
  if (arc.isStraight()) return 0.0;
  const double s = std::sin(arc.sweepAngle() / (4.0 * k));
  return 2.0 * arc.radius() * s * s;
}

/// R sweep^2 / 8 >= k^2 sagitta(arc, k) for every k (sin x <= x): the chord error of k pieces is
/// at most this over k^2.
double sagittaCoefficient(const CircularArc& arc) {
  return arc.isStraight() ? 0.0 : arc.radius() * arc.sweepAngle() * arc.sweepAngle() / 8.0;
}

/// The smallest k >= 1 with coefficient / k^2 <= target.
int piecesFor(double coefficient, double target) {
  if (coefficient <= target) return 1;
  return static_cast<int>(std::ceil(std::sqrt(coefficient / target) - 1e-12));
}

/// Calls visit(arc, vertical) for the 12 edges of every cell (shared edges more than once).
template <class Visit>
void forEachCellEdgeArc(const VolumeStructure& vol, Visit&& visit) {
  for (const CyclidicCell& cell : vol.cells) {
    std::array<Eigen::Vector3d, 8> p;
    std::array<std::array<Eigen::Vector3d, 3>, 8> d;
    for (int c = 0; c < 8; ++c) cell.evaluate(c & 1, (c >> 1) & 1, (c >> 2) & 1, &p[c], &d[c][0], &d[c][1], &d[c][2]);
    for (int c = 0; c < 8; ++c)
      for (int axis = 0; axis < 3; ++axis) {
        if ((c >> axis) & 1) continue; // edges start at the corner with coordinate 0
        const int e = c | (1 << axis);
        visit(CircularArc(p[c], p[e], d[c][axis]), axis == 2);
      }
  }
}

/// Builds a welded triangle mesh from cell faces (see the header for the point placement).
class Tessellator {
public:
  Tessellator(const VolumeStructure& vol, const Subdivisions& sub)
      : vol_(vol), sub_(sub), corner_(vol.vertices.size(), -1) {}

  /// Face `cellFace` of cell (layer, baseFace), oriented as the boundary of that cell.
  void addFace(int layer, int baseFace, int cellFace) {
    const int cellIndex = layer * vol_.numBaseFaces() + baseFace;
    const CyclidicCell& cell = vol_.cells[cellIndex];
    const CyclidePatch patch = cell.face(cellFace);
    const auto& fv = vol_.base.mesh.faces[baseFace];
    // global vertex ids of the patch corners p00, p10, p11, p01
    int g[4];
    for (int q = 0; q < 4; ++q) {
      const int c = kFaceCorners[cellFace][q];
      g[q] = vol_.vertexIndex(layer + (c >> 2), fv[kBaseCorner[c & 3]]);
    }
    const int ka = sub_.horizontal, kb = cellFace >= 4 ? sub_.horizontal : sub_.vertical;
    // grid of mesh vertex indices, i along a (0..ka), j along b (0..kb)
    grid_.assign(static_cast<size_t>(ka + 1) * (kb + 1), -1);
    auto at = [&](int i, int j) -> int& { return grid_[static_cast<size_t>(j) * (ka + 1) + i]; };
    at(0, 0) = cornerVertex(g[0]);
    at(ka, 0) = cornerVertex(g[1]);
    at(ka, kb) = cornerVertex(g[2]);
    at(0, kb) = cornerVertex(g[3]);
    // boundary arcs: (global ids from, to; patch parameters (a, b) of from, then of to; pieces; slots)
    edgePoints(patch, g[0], g[1], 0.0, 0.0, 1.0, 0.0, ka, [&](int t) -> int& { return at(t, 0); });
    edgePoints(patch, g[1], g[2], 1.0, 0.0, 1.0, 1.0, kb, [&](int t) -> int& { return at(ka, t); });
    edgePoints(patch, g[3], g[2], 0.0, 1.0, 1.0, 1.0, ka, [&](int t) -> int& { return at(t, kb); });
    edgePoints(patch, g[0], g[3], 0.0, 0.0, 0.0, 1.0, kb, [&](int t) -> int& { return at(0, t); });
    for (int j = 1; j < kb; ++j)
      for (int i = 1; i < ka; ++i) {
        at(i, j) = static_cast<int>(mesh_.vertices.size());
        mesh_.vertices.push_back(patch.point(static_cast<double>(i) / ka, static_cast<double>(j) / kb));
      }
    const bool flip = kInwardPatch[cellFace];
    const int layerLabel = layer;
    auto emit = [&](int a, int b, int c) {
      mesh_.triangles.push_back(flip ? std::array<int, 3>{a, c, b} : std::array<int, 3>{a, b, c});
      mesh_.triangleLayer.push_back(layerLabel);
      mesh_.triangleCell.push_back(cellIndex);
    };
    const auto& x = mesh_.vertices;
    for (int j = 0; j < kb; ++j)
      for (int i = 0; i < ka; ++i) {
        const int a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
        // counter-clockwise in (a, b) parameters; split along the shorter diagonal
        if ((x[c] - x[a]).squaredNorm() <= (x[d] - x[b]).squaredNorm()) {
          emit(a, b, c);
          emit(a, c, d);
        } else {
          emit(a, b, d);
          emit(b, c, d);
        }
      }
  }

  TriangleMesh take() { return std::move(mesh_); }

private:
  int cornerVertex(int gid) {
    if (corner_[gid] < 0) {
      corner_[gid] = static_cast<int>(mesh_.vertices.size());
      mesh_.vertices.push_back(vol_.vertices[gid]);
    }
    return corner_[gid];
  }

  /// Fills slot(t), t = 1..n-1, with the points of the arc g0 -> g1 of `patch` (from the parameter
  /// point (a0, b0) to (a1, b1), along one parameter axis): computed once per arc, from the end with
  /// the smaller global index, at arc-length fractions, and shared by every face through the arc.
  template <class Slot>
  void edgePoints(const CyclidePatch& patch, int g0, int g1, double a0, double b0, double a1, double b1, int n,
                  Slot&& slot) {
    if (n < 2) return;
    const bool forward = g0 < g1;
    const std::uint64_t key =
        (static_cast<std::uint64_t>(std::min(g0, g1)) << 32) | static_cast<std::uint32_t>(std::max(g0, g1));
    auto found = arcStart_.find(key);
    int start;
    if (found != arcStart_.end()) {
      start = found->second;
    } else {
      // tangent at the canonical start, pointing along the arc toward the other end
      const double as = forward ? a0 : a1, bs = forward ? b0 : b1;
      Eigen::Vector3d fa, fb;
      patch.evaluate(as, bs, nullptr, &fa, &fb);
      Eigen::Vector3d tangent = (a1 != a0) ? fa : fb;
      if ((forward ? 1.0 : -1.0) * ((a1 != a0) ? a1 - a0 : b1 - b0) < 0) tangent = -tangent;
      const int lo = std::min(g0, g1), hi = std::max(g0, g1);
      const CircularArc arc(vol_.vertices[lo], vol_.vertices[hi], tangent.normalized());
      start = static_cast<int>(mesh_.vertices.size());
      for (int m = 1; m < n; ++m) mesh_.vertices.push_back(arc.pointAt(static_cast<double>(m) / n));
      arcStart_.emplace(key, start);
    }
    for (int t = 1; t < n; ++t) slot(t) = start + (forward ? t : n - t) - 1;
  }

  const VolumeStructure& vol_;
  Subdivisions sub_;
  TriangleMesh mesh_;
  std::vector<int> corner_; // mesh vertex of each structure vertex, -1 if not yet used
  std::unordered_map<std::uint64_t, int> arcStart_;
  std::vector<int> grid_;
};

} // namespace

TriangleMesh tessellateBoundary(const VolumeStructure& vol, int layerBegin, int layerEnd,
                                const Subdivisions& subdivisions) {
  checkSubdivisions(subdivisions);
  checkCells(vol);
  if (layerBegin < 0 || layerEnd > vol.numLayers || layerBegin >= layerEnd)
    throw InputError("", "layer range [" + std::to_string(layerBegin) + ", " + std::to_string(layerEnd) +
                             ") is empty or outside the structure's " + std::to_string(vol.numLayers) + " layers");
  const PolygonMesh& mesh = vol.base.mesh;
  const MeshTopology topo(mesh);
  Tessellator t(vol, subdivisions);
  for (int f = 0; f < mesh.numFaces(); ++f) t.addFace(layerBegin, f, 4);
  for (int f = 0; f < mesh.numFaces(); ++f) t.addFace(layerEnd - 1, f, 5);
  for (int h = 0; h < topo.numHalfedges(); ++h) {
    if (topo.face(h) < 0 || topo.face(topo.twin(h)) >= 0) continue;
    const int side = sideOfHalfedge(mesh, topo, h);
    for (int k = layerBegin; k < layerEnd; ++k) t.addFace(k, topo.face(h), kSideFace[side]);
  }
  return t.take();
}

TriangleMesh tessellateBoundary(const VolumeStructure& vol, int layerBegin, int layerEnd, int subdivisions) {
  return tessellateBoundary(vol, layerBegin, layerEnd, Subdivisions{subdivisions, subdivisions});
}

TriangleMesh tessellateCellFaces(const VolumeStructure& vol, const Subdivisions& subdivisions) {
  checkSubdivisions(subdivisions);
  checkCells(vol);
  const PolygonMesh& mesh = vol.base.mesh;
  const MeshTopology topo(mesh);
  Tessellator t(vol, subdivisions);
  for (int l = 0; l <= vol.numLayers; ++l)
    for (int f = 0; f < mesh.numFaces(); ++f) {
      if (l == 0)
        t.addFace(0, f, 4);
      else
        t.addFace(l - 1, f, 5);
    }
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = topo.face(2 * e) >= 0 ? 2 * e : 2 * e + 1;
    const int side = sideOfHalfedge(mesh, topo, h);
    for (int k = 0; k < vol.numLayers; ++k) t.addFace(k, topo.face(h), kSideFace[side]);
  }
  return t.take();
}

double chordErrorBound(const VolumeStructure& vol, const Subdivisions& subdivisions) {
  checkSubdivisions(subdivisions);
  double horizontal = 0.0, vertical = 0.0;
  forEachCellEdgeArc(vol, [&](const CircularArc& arc, bool isVertical) {
    if (isVertical)
      vertical = std::max(vertical, sagitta(arc, subdivisions.vertical));
    else
      horizontal = std::max(horizontal, sagitta(arc, subdivisions.horizontal));
  });
  return horizontal + vertical;
}

Subdivisions subdivisionsForChordError(const VolumeStructure& vol, double maxError, int maxSubdivisions, bool* capped) {
  if (!(maxError > 0.0)) throw InputError("", "the chord error bound must be positive");
  checkCells(vol);
  maxSubdivisions = std::max(1, maxSubdivisions);
  // chord error <= ch / kh^2 + cv / kv^2; split the budget to minimize the triangle count, about
  // F kh^2 (horizontal faces) + B kh kv (vertical faces over the B boundary edges)
  double ch = 0.0, cv = 0.0;
  forEachCellEdgeArc(vol, [&](const CircularArc& arc, bool isVertical) {
    double& c = isVertical ? cv : ch;
    c = std::max(c, sagittaCoefficient(arc));
  });
  const MeshTopology topo(vol.base.mesh);
  double boundaryEdges = 0;
  for (int e = 0; e < topo.numEdges(); ++e) boundaryEdges += topo.isBoundaryEdge(e) ? 1 : 0;
  const double faces = vol.numBaseFaces();
  Subdivisions best{0, 0};
  double bestCost = INFINITY;
  for (int kv = 1; kv <= maxSubdivisions; ++kv) {
    const double budget = maxError - cv / (static_cast<double>(kv) * kv);
    if (budget <= 0.0) continue;
    const int kh = piecesFor(ch, budget);
    if (kh > maxSubdivisions) continue;
    const double cost = faces * kh * kh + boundaryEdges * kh * kv;
    if (cost < bestCost) {
      bestCost = cost;
      best = {kh, kv};
    }
    if (cv / (static_cast<double>(kv) * kv) < 1e-3 * maxError) break; // more vertical pieces cannot help
  }
  if (capped) *capped = best.horizontal == 0;
  if (best.horizontal == 0) // unreachable within the cap: half the budget each, capped
    best = {std::min(piecesFor(ch, 0.5 * maxError), maxSubdivisions),
            std::min(piecesFor(cv, 0.5 * maxError), maxSubdivisions)};
  return best;
}

double signedVolume(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) return 0.0;
  const Eigen::Vector3d o = mesh.vertices[0]; // reference point: keeps far-away coordinates accurate
  double v = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o, c = mesh.vertices[t[2]] - o;
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

double surfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const auto& t : mesh.triangles)
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
  return area;
}

int weldCoincidentVertices(TriangleMesh& mesh, double tolerance) {
  const int n = mesh.numVertices();
  std::vector<int> representative(n);
  int merged = 0;
  if (tolerance > 0.0) {
    // hash grid with cells of size `tolerance`: a partner lies in one of the 27 neighbouring cells
    using Key = Eigen::Matrix<long long, 3, 1>;
    struct KeyHash {
      size_t operator()(const Key& k) const {
        return static_cast<size_t>(k.x()) * 73856093u ^ static_cast<size_t>(k.y()) * 19349663u ^
               static_cast<size_t>(k.z()) * 83492791u;
      }
    };
    struct KeyEq {
      bool operator()(const Key& a, const Key& b) const { return a == b; }
    };
    std::unordered_map<Key, std::vector<int>, KeyHash, KeyEq> cells;
    cells.reserve(n);
    const Eigen::Vector3d origin = n > 0 ? mesh.vertices[0] : Eigen::Vector3d::Zero();
    const double t2 = tolerance * tolerance;
    for (int v = 0; v < n; ++v) {
      const Eigen::Vector3d q = (mesh.vertices[v] - origin) / tolerance;
      // Clamped so that the conversion is defined even for tolerances tiny against the coordinates.
      auto cell = [](double x) { return static_cast<long long>(std::floor(std::max(-1e15, std::min(1e15, x)))); };
      const Key key(cell(q.x()), cell(q.y()), cell(q.z()));
      int found = -1;
      for (int dz = -1; dz <= 1 && found < 0; ++dz)
        for (int dy = -1; dy <= 1 && found < 0; ++dy)
          for (int dx = -1; dx <= 1 && found < 0; ++dx) {
            const auto it = cells.find(key + Key(dx, dy, dz));
            if (it == cells.end()) continue;
            for (int w : it->second)
              if ((mesh.vertices[w] - mesh.vertices[v]).squaredNorm() <= t2) {
                found = w;
                break;
              }
          }
      if (found >= 0) {
        representative[v] = found;
        ++merged;
      } else {
        representative[v] = v;
        cells[key].push_back(v);
      }
    }
  } else {
    struct ExactHash {
      size_t operator()(const Eigen::Vector3d& p) const {
        const std::hash<double> h;
        return h(p.x()) * 73856093u ^ h(p.y()) * 19349663u ^ h(p.z()) * 83492791u;
      }
    };
    struct ExactEq {
      bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const { return a == b; }
    };
    std::unordered_map<Eigen::Vector3d, int, ExactHash, ExactEq> seen;
    seen.reserve(n);
    for (int v = 0; v < n; ++v) {
      const auto [it, inserted] = seen.emplace(mesh.vertices[v], v);
      representative[v] = it->second;
      if (!inserted) ++merged;
    }
  }
  if (merged == 0) return 0;
  std::vector<int> newIndex(n, -1);
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(n - merged);
  for (int v = 0; v < n; ++v)
    if (representative[v] == v) {
      newIndex[v] = static_cast<int>(kept.size());
      kept.push_back(mesh.vertices[v]);
    }
  for (auto& t : mesh.triangles)
    for (int& i : t) i = newIndex[representative[i]];
  mesh.vertices = std::move(kept);
  return merged;
}

} // namespace dupin
