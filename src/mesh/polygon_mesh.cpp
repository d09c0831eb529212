#include "mesh/polygon_mesh.h"

#include "common/error.h"

#include <Eigen/Geometry>
#include <algorithm>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <tuple>

namespace dupin {

namespace detail {

FaceSideGroups groupFaceSidesByEdge(const PolygonMesh& mesh) {
  FaceSideGroups g;
  const int nf = mesh.numFaces();
  const int nv = mesh.numVertices();
  g.faceStart.resize(nf + 1);
  g.faceStart[0] = 0;
  for (int f = 0; f < nf; ++f) g.faceStart[f + 1] = g.faceStart[f] + static_cast<int>(mesh.faces[f].size());
  const int ns = g.faceStart[nf];
  g.sideFace.resize(ns);
  g.sideFrom.resize(ns);
  g.sideTo.resize(ns);
  for (int f = 0; f < nf; ++f) {
    const std::vector<int>& face = mesh.faces[f];
    const int k = static_cast<int>(face.size());
    for (int i = 0; i < k; ++i) {
      const int s = g.faceStart[f] + i;
      g.sideFace[s] = f;
      g.sideFrom[s] = face[i];
      g.sideTo[s] = face[(i + 1) % k];
    }
  }

  // Counting sort by the smaller vertex, then a small sort by the larger one inside each bucket.
  std::vector<int> bucketStart(nv + 1, 0);
  for (int s = 0; s < ns; ++s) ++bucketStart[std::min(g.sideFrom[s], g.sideTo[s]) + 1];
  for (int v = 0; v < nv; ++v) bucketStart[v + 1] += bucketStart[v];
  g.sides.resize(ns);
  {
    std::vector<int> fill(bucketStart.begin(), bucketStart.end() - 1);
    for (int s = 0; s < ns; ++s) g.sides[fill[std::min(g.sideFrom[s], g.sideTo[s])]++] = s;
  }
  auto larger = [&](int s) { return std::max(g.sideFrom[s], g.sideTo[s]); };
  auto before = [&](int a, int b) { return larger(a) < larger(b) || (larger(a) == larger(b) && a < b); };
  g.groupStart.clear();
  g.groupStart.reserve(ns / 2 + 2);
  for (int v = 0; v < nv; ++v) {
    const auto first = g.sides.begin() + bucketStart[v];
    const auto last = g.sides.begin() + bucketStart[v + 1];
    if (last - first > 16) {
      std::sort(first, last, before);
    } else {
      for (auto it = first + (first != last ? 1 : 0); it < last; ++it) {
        const int s = *it;
        auto j = it;
        for (; j > first && before(s, *(j - 1)); --j) *j = *(j - 1);
        *j = s;
      }
    }
    for (auto it = first; it < last; ++it) {
      if (it == first || larger(*it) != larger(*(it - 1)))
        g.groupStart.push_back(static_cast<int>(it - g.sides.begin()));
    }
  }
  g.groupStart.push_back(ns);
  return g;
}

std::string FaceSideGroups::edgeName(int g) const {
  const int s = sides[groupStart[g]];
  return std::to_string(std::min(sideFrom[s], sideTo[s])) + "-" + std::to_string(std::max(sideFrom[s], sideTo[s]));
}

std::string checkFaceIndices(const PolygonMesh& mesh, bool refuseRepeated) {
  const int nv = mesh.numVertices();
  std::vector<int> seenInFace(nv, -1);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const std::vector<int>& face = mesh.faces[f];
    if (face.size() < 3) {
      return "face " + std::to_string(f) + " has " + std::to_string(face.size()) + " vertices, at least 3 are required";
    }
    for (int v : face) {
      if (v < 0 || v >= nv) {
        return "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
               ", out of range (the mesh has " + std::to_string(nv) + " vertices)";
      }
      if (refuseRepeated && seenInFace[v] == f)
        return "face " + std::to_string(f) + " uses vertex " + std::to_string(v) + " twice";
      seenInFace[v] = f;
    }
  }
  return {};
}

} // namespace detail

namespace {

std::string formatNumber(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string faceKindRequired(int faceSize) {
  switch (faceSize) {
  case 3:
    return "a triangle mesh is required";
  case 4:
    return "a quad mesh is required";
  case 6:
    return "a hexagonal mesh is required";
  default:
    return "faces with " + std::to_string(faceSize) + " vertices are required";
  }
}

int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

} // namespace

void validateMesh(const PolygonMesh& mesh, const MeshRequirements& req, const std::string& file) {
  if (mesh.faces.empty()) throw InputError(file, "mesh has no faces");
  const int nv = mesh.numVertices();
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d& p = mesh.vertices[v];
    if (p.array().isNaN().any()) throw InputError(file, "vertex " + std::to_string(v) + " has NaN coordinates");
    if (!p.allFinite()) throw InputError(file, "vertex " + std::to_string(v) + " has infinite coordinates");
  }
  if (const std::string reason = detail::checkFaceIndices(mesh, true); !reason.empty()) throw InputError(file, reason);
  if (req.faceSize > 0) {
    for (int f = 0; f < mesh.numFaces(); ++f) {
      const int k = static_cast<int>(mesh.faces[f].size());
      if (k != req.faceSize) {
        throw InputError(file, "face " + std::to_string(f) + " has " + std::to_string(k) + " vertices, " +
                                   faceKindRequired(req.faceSize));
      }
    }
  }

  const detail::FaceSideGroups groups = detail::groupFaceSidesByEdge(mesh);
  const int ng = groups.numGroups();
  if (req.minRelativeEdgeLength > 0.0) {
    std::vector<double> length(ng);
    for (int g = 0; g < ng; ++g) {
      const int s = groups.sides[groups.groupStart[g]];
      length[g] = (mesh.vertices[groups.sideFrom[s]] - mesh.vertices[groups.sideTo[s]]).norm();
    }
    std::vector<double> sorted = length;
    std::nth_element(sorted.begin(), sorted.begin() + ng / 2, sorted.end());
    const double median = sorted[ng / 2];
    const double threshold = req.minRelativeEdgeLength * median;
    for (int g = 0; g < ng; ++g) {
      if (length[g] <= threshold) {
        throw InputError(file, "edge " + groups.edgeName(g) + " has zero length (" + formatNumber(length[g]) +
                                   ", median edge " + formatNumber(median) + ")");
      }
    }
  }

  if (!req.allowCoincidentVertices) {
    // Exact duplicates only: near ones joined by an edge are zero-length edges (above).
    std::vector<int> order(nv);
    std::iota(order.begin(), order.end(), 0);
    auto less = [&](int a, int b) {
      const Eigen::Vector3d &p = mesh.vertices[a], &q = mesh.vertices[b];
      return std::tie(p.x(), p.y(), p.z(), a) < std::tie(q.x(), q.y(), q.z(), b);
    };
    std::sort(order.begin(), order.end(), less);
    for (int i = 1; i < nv; ++i) {
      if (mesh.vertices[order[i]] == mesh.vertices[order[i - 1]]) {
        throw InputError(file, "vertices " + std::to_string(order[i - 1]) + " and " + std::to_string(order[i]) +
                                   " are at the same position (duplicate vertex; weld them)");
      }
    }
  }

  if (req.minRelativeFaceArea > 0.0) {
    for (int f = 0; f < mesh.numFaces(); ++f) {
      const std::vector<int>& face = mesh.faces[f];
      const Eigen::Vector3d& origin = mesh.vertices[face[0]];
      Eigen::Vector3d twiceArea = Eigen::Vector3d::Zero();
      double longest = 0.0;
      for (size_t i = 0; i < face.size(); ++i) {
        const Eigen::Vector3d a = mesh.vertices[face[i]] - origin;
        const Eigen::Vector3d b = mesh.vertices[face[(i + 1) % face.size()]] - origin;
        twiceArea += a.cross(b);
        longest = std::max(longest, (b - a).norm());
      }
      if (0.5 * twiceArea.norm() <= req.minRelativeFaceArea * longest * longest) {
        throw InputError(file, "face " + std::to_string(f) + " has zero area (" + formatNumber(0.5 * twiceArea.norm()) +
                                   ", longest edge " + formatNumber(longest) +
                                   "): its vertices are collinear or it folds onto itself");
      }
    }
  }

  if (!req.allowDuplicateFaces) {
    std::vector<std::vector<int>> sorted(mesh.faces);
    for (auto& face : sorted) std::sort(face.begin(), face.end());
    std::vector<int> order(mesh.numFaces());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return std::tie(sorted[a], a) < std::tie(sorted[b], b); });
    for (size_t i = 1; i < order.size(); ++i) {
      if (sorted[order[i]] == sorted[order[i - 1]]) {
        throw InputError(file, "faces " + std::to_string(order[i - 1]) + " and " + std::to_string(order[i]) +
                                   " have the same vertices (duplicate face)");
      }
    }
  }

  if (req.manifold) {
    for (int g = 0; g < ng; ++g) {
      if (groups.groupSize(g) > 2) {
        throw InputError(file, "edge " + groups.edgeName(g) + " is shared by " + std::to_string(groups.groupSize(g)) +
                                   " faces (non-manifold)");
      }
    }
    // Corners (one per side, at its first vertex) are joined across shared edges; the corners of a
    // manifold vertex form a single fan.
    const int ns = static_cast<int>(groups.sides.size());
    std::vector<int> parent(ns);
    std::iota(parent.begin(), parent.end(), 0);
    auto nextSide = [&](int s) {
      const int f = groups.sideFace[s];
      const int k = groups.faceStart[f + 1] - groups.faceStart[f];
      return groups.faceStart[f] + (s - groups.faceStart[f] + 1) % k;
    };
    auto unite = [&](int a, int b) { parent[findRoot(parent, a)] = findRoot(parent, b); };
    for (int g = 0; g < ng; ++g) {
      if (groups.groupSize(g) != 2) continue;
      const int s1 = groups.sides[groups.groupStart[g]], s2 = groups.sides[groups.groupStart[g] + 1];
      if (groups.sideFrom[s1] == groups.sideTo[s2]) { // opposite directions
        unite(s1, nextSide(s2));
        unite(nextSide(s1), s2);
      } else {
        unite(s1, s2);
        unite(nextSide(s1), nextSide(s2));
      }
    }
    std::vector<int> fans(nv, 0);
    std::vector<char> counted(ns, 0);
    for (int s = 0; s < ns; ++s) {
      const int r = findRoot(parent, s);
      if (!counted[r]) {
        counted[r] = 1;
        ++fans[groups.sideFrom[s]];
      }
    }
    for (int v = 0; v < nv; ++v) {
      if (fans[v] > 1) {
        throw InputError(file, "vertex " + std::to_string(v) + " is non-manifold (its faces form " +
                                   std::to_string(fans[v]) + " separate fans)");
      }
    }
  }

  if (!req.allowIsolatedVertices) {
    std::vector<char> used(nv, 0);
    for (const std::vector<int>& face : mesh.faces) {
      for (int v : face) used[v] = 1;
    }
    for (int v = 0; v < nv; ++v) {
      if (!used[v]) throw InputError(file, "vertex " + std::to_string(v) + " is not used by any face");
    }
  }
}

bool orientFacesConsistently(PolygonMesh& mesh) {
  // Repeated vertices are tolerated here; only structurally broken faces are refused.
  if (const std::string reason = detail::checkFaceIndices(mesh, false); !reason.empty()) throw InputError("", reason);
  const int nf = mesh.numFaces();
  const detail::FaceSideGroups groups = detail::groupFaceSidesByEdge(mesh);

  // Face adjacency in compressed rows: neighbour face and whether the shared edge runs the same way.
  std::vector<int> rowStart(nf + 1, 0);
  auto forEachPair = [&](auto&& visit) {
    for (int g = 0; g < groups.numGroups(); ++g) {
      if (groups.groupSize(g) != 2) continue;
      const int s1 = groups.sides[groups.groupStart[g]], s2 = groups.sides[groups.groupStart[g] + 1];
      const int f1 = groups.sideFace[s1], f2 = groups.sideFace[s2];
      if (f1 != f2) visit(f1, f2, groups.sideFrom[s1] == groups.sideFrom[s2]);
    }
  };
  forEachPair([&](int f1, int f2, bool) {
    ++rowStart[f1 + 1];
    ++rowStart[f2 + 1];
  });
  for (int f = 0; f < nf; ++f) rowStart[f + 1] += rowStart[f];
  std::vector<int> neighbour(rowStart[nf]);
  std::vector<char> sameDirection(rowStart[nf]);
  {
    std::vector<int> fill(rowStart.begin(), rowStart.end() - 1);
    forEachPair([&](int f1, int f2, bool same) {
      neighbour[fill[f1]] = f2;
      sameDirection[fill[f1]++] = same;
      neighbour[fill[f2]] = f1;
      sameDirection[fill[f2]++] = same;
    });
  }

  std::vector<signed char> flip(nf, -1);
  std::vector<int> queue;
  queue.reserve(nf);
  for (int root = 0; root < nf; ++root) {
    if (flip[root] >= 0) continue;
    flip[root] = 0;
    queue.assign(1, root);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int f = queue[q];
      for (int j = rowStart[f]; j < rowStart[f + 1]; ++j) {
        const int g = neighbour[j];
        const signed char wanted = static_cast<signed char>(flip[f] ^ sameDirection[j]);
        if (flip[g] < 0) {
          flip[g] = wanted;
          queue.push_back(g);
        } else if (flip[g] != wanted) {
          return false; // not orientable (Moebius-like): leave the mesh unchanged
        }
      }
    }
  }
  for (int f = 0; f < nf; ++f) {
    if (flip[f] == 1) std::reverse(mesh.faces[f].begin() + 1, mesh.faces[f].end());
  }
  return true;
}

double boundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

} // namespace dupin
