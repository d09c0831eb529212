#include "mesh/mesh_topology.h"

#include "common/error.h"

#include <algorithm>
#include <numeric>

namespace dupin {

MeshTopology::MeshTopology(const PolygonMesh& mesh, const std::string& file) : numVertices_(mesh.numVertices()) {
  if (const std::string reason = detail::checkFaceIndices(mesh, true); !reason.empty()) throw InputError(file, reason);
  const detail::FaceSideGroups groups = detail::groupFaceSidesByEdge(mesh);
  const int ne = groups.numGroups();
  const int nh = 2 * ne;
  const int nf = mesh.numFaces();
  origin_.assign(nh, -1);
  face_.assign(nh, -1);
  next_.assign(nh, -1);
  prev_.assign(nh, -1);

  // Edge e is group e: halfedge 2e is its first side, 2e + 1 the opposite side or a boundary halfedge.
  std::vector<int> sideHalfedge(groups.sides.size());
  for (int e = 0; e < ne; ++e) {
    const int count = groups.groupSize(e);
    const int s1 = groups.sides[groups.groupStart[e]];
    if (count > 2) {
      throw InputError(file, "edge " + groups.edgeName(e) + " is shared by " + std::to_string(count) +
                                 " faces (non-manifold)");
    }
    origin_[2 * e] = groups.sideFrom[s1];
    origin_[2 * e + 1] = groups.sideTo[s1];
    face_[2 * e] = groups.sideFace[s1];
    sideHalfedge[s1] = 2 * e;
    if (count == 2) {
      const int s2 = groups.sides[groups.groupStart[e] + 1];
      if (groups.sideFrom[s2] == groups.sideFrom[s1]) {
        throw InputError(file, "edge " + groups.edgeName(e) + " is used twice in the same direction (by faces " +
                                   std::to_string(groups.sideFace[s1]) + " and " + std::to_string(groups.sideFace[s2]) +
                                   "): the faces need a consistent orientation (see orientFacesConsistently)");
      }
      face_[2 * e + 1] = groups.sideFace[s2];
      sideHalfedge[s2] = 2 * e + 1;
    }
  }
  faceHalfedge_.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const int first = groups.faceStart[f], k = groups.faceStart[f + 1] - first;
    faceHalfedge_[f] = sideHalfedge[first];
    for (int i = 0; i < k; ++i) {
      const int h = sideHalfedge[first + i], hn = sideHalfedge[first + (i + 1) % k];
      next_[h] = hn;
      prev_[hn] = h;
    }
  }

  // Fans: ccw() is injective on halfedges with a face, so the outgoing halfedges of a vertex split
  // into open chains (from a halfedge whose twin is a boundary halfedge to a boundary halfedge) and
  // cycles. A manifold vertex has exactly one of them.
  fan_.assign(numVertices_, {});
  boundaryVertex_.assign(numVertices_, 0);
  std::vector<int> fanCount(numVertices_, 0);
  std::vector<char> visited(nh, 0);
  std::vector<int> scratch;
  auto walkFan = [&](int start, bool open) {
    const int v = origin_[start];
    scratch.clear();
    for (int h = start;;) {
      visited[h] = 1;
      scratch.push_back(h);
      if (face_[h] < 0) break;
      h = ccw(h);
      if (!open && h == start) break;
      if (static_cast<int>(scratch.size()) > nh) {
        throw InputError(file, "internal error: the fan of vertex " + std::to_string(v) + " does not close");
      }
    }
    if (++fanCount[v] == 1) fan_[v].assign(scratch.begin(), scratch.end()); // one exact allocation
  };
  for (int h = 0; h < nh; ++h) {
    if (face_[h] >= 0 && face_[h ^ 1] < 0) walkFan(h, true);
  }
  for (int h = 0; h < nh; ++h) {
    if (face_[h] >= 0 && !visited[h]) walkFan(h, false);
  }
  for (int v = 0; v < numVertices_; ++v) {
    if (fanCount[v] > 1) {
      throw InputError(file, "vertex " + std::to_string(v) + " is non-manifold (its faces form " +
                                 std::to_string(fanCount[v]) + " separate fans)");
    }
    boundaryVertex_[v] = !fan_[v].empty() && face_[fan_[v].back()] < 0;
  }

  // Boundary halfedges: the next one starts where this one ends; a manifold vertex has exactly one.
  for (int h = 0; h < nh; ++h) {
    if (face_[h] >= 0) continue;
    const int outgoing = fan_[target(h)].back();
    next_[h] = outgoing;
    prev_[outgoing] = h;
  }
}

int MeshTopology::findHalfedge(int u, int v) const {
  if (u < 0 || u >= numVertices_ || v < 0 || v >= numVertices_) return -1;
  for (int h : fan_[u]) {
    if (target(h) == v) return h;
  }
  return -1;
}

std::vector<int> MeshTopology::singularQuadVertices() const {
  std::vector<int> singular;
  for (int v = 0; v < numVertices_; ++v) {
    const int k = valence(v);
    if (k == 0) continue;
    if (boundaryVertex_[v] ? (k != 2 && k != 3) : k != 4) singular.push_back(v);
  }
  return singular;
}

std::vector<std::vector<int>> MeshTopology::boundaryLoops() const {
  std::vector<std::vector<int>> loops;
  std::vector<char> visited(origin_.size(), 0);
  for (int start = 0; start < numHalfedges(); ++start) {
    if (face_[start] >= 0 || visited[start]) continue;
    std::vector<int> loop;
    for (int h = start; !visited[h]; h = next_[h]) {
      visited[h] = 1;
      loop.push_back(origin_[h]);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<int> MeshTopology::componentOfVertex() const {
  std::vector<int> parent(numVertices_);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int e = 0; e < numEdges(); ++e) {
    const int a = root(origin_[2 * e]), b = root(origin_[2 * e + 1]);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  // Components numbered in the order of their smallest vertex.
  std::vector<int> label(numVertices_, -1), component(numVertices_);
  int count = 0;
  for (int v = 0; v < numVertices_; ++v) {
    const int r = root(v);
    if (label[r] < 0) label[r] = count++;
    component[v] = label[r];
  }
  return component;
}

int MeshTopology::numComponents() const {
  const std::vector<int> component = componentOfVertex();
  return component.empty() ? 0 : *std::max_element(component.begin(), component.end()) + 1;
}

std::vector<FlowLine> MeshTopology::flowLines() const {
  const int nh = numHalfedges();
  std::vector<int> fanIndex(nh, -1);
  for (int v = 0; v < numVertices_; ++v) {
    for (int i = 0; i < valence(v); ++i) fanIndex[fan_[v][i]] = i;
  }
  // The outgoing halfedge straight across from outgoing halfedge h at origin(h), or -1 where lines end.
  auto straightAcross = [&](int h) {
    const int v = origin_[h];
    const std::vector<int>& fan = fan_[v];
    const int i = fanIndex[h];
    if (!boundaryVertex_[v]) return fan.size() == 4 ? fan[(i + 2) % 4] : -1;
    if (fan.size() != 3 || i == 1) return -1;
    return fan[2 - i];
  };

  std::vector<FlowLine> lines;
  std::vector<char> used(numEdges(), 0);
  for (int e = 0; e < numEdges(); ++e) {
    if (used[e]) continue;
    FlowLine line;
    // Walk backwards to the start of the line (or all the way round it).
    int start = 2 * e;
    for (int steps = 0; steps < numEdges(); ++steps) {
      const int across = straightAcross(start);
      if (across < 0) break;
      const int before = twin(across);
      if (before == 2 * e) {
        line.closed = true;
        break;
      }
      start = before;
    }
    int h = start;
    for (int steps = 0; steps < numEdges(); ++steps) {
      used[edge(h)] = 1;
      line.vertices.push_back(origin_[h]);
      line.halfedges.push_back(h);
      const int across = straightAcross(twin(h));
      if (across < 0 || across == start) break;
      h = across;
    }
    if (!line.closed) line.vertices.push_back(target(line.halfedges.back()));
    lines.push_back(std::move(line));
  }
  return lines;
}

PolygonMesh dualMesh(const PolygonMesh& mesh, const std::string& file) {
  const MeshTopology topo(mesh, file);
  PolygonMesh dual;
  dual.vertices.reserve(mesh.faces.size());
  for (const auto& face : mesh.faces) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int v : face) centroid += mesh.vertices[v];
    dual.vertices.push_back(centroid / static_cast<double>(face.size()));
  }
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (topo.isBoundaryVertex(v) || topo.valence(v) < 3) continue;
    std::vector<int> face;
    for (int h : topo.fan(v)) face.push_back(topo.face(h));
    dual.faces.push_back(face);
  }
  if (dual.faces.empty()) throw InputError(file, "the mesh has no interior vertex, so its dual is empty");
  // Faces of the input that touch no interior vertex (corner triangles) are isolated in the dual.
  std::vector<int> remap(dual.vertices.size(), -1);
  PolygonMesh compact;
  for (auto& face : dual.faces)
    for (int& f : face) {
      if (remap[f] < 0) {
        remap[f] = compact.numVertices();
        compact.vertices.push_back(dual.vertices[f]);
      }
      f = remap[f];
    }
  compact.faces = std::move(dual.faces);
  return compact;
}

int MeshTopology::fanPosition(int v, int h) const {
  const auto& fan = fan_[v];
  for (size_t i = 0; i < fan.size(); ++i)
    if (fan[i] == h) return static_cast<int>(i);
  return -1;
}

} // namespace dupin
