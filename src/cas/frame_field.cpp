#include "cas/frame_field.h"

#include "mesh/vertex_normals.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

namespace dupin {

namespace {

bool isRegularQuadVertex(const MeshTopology& topo, int v) {
  const int val = topo.valence(v);
  return topo.isBoundaryVertex(v) ? (val == 2 || val == 3) : val == 4;
}

int fanPosition(const MeshTopology& topo, int v, int h) {
  const auto& fan = topo.fan(v);
  for (size_t i = 0; i < fan.size(); ++i)
    if (fan[i] == h) return static_cast<int>(i);
  throw std::logic_error("fanPosition: halfedge not in fan");
}

/// Labels the fan of v so that fan position `pos` gets `label` and the others follow ccw.
void labelFan(const MeshTopology& topo, int v, int pos, int label, std::vector<std::int8_t>& labels) {
  const auto& fan = topo.fan(v);
  for (size_t i = 0; i < fan.size(); ++i)
    labels[fan[i]] = static_cast<std::int8_t>(rotateLabel(label, static_cast<int>(i) - pos));
}

/// Breadth-first propagation. If `signs` is given, also records per vertex the accumulated column
/// signs Q_v (F_v = P_v R Q_v, see bestStartFrames).
FrameField propagate(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots,
                     const std::vector<Frame>& startFrames, std::vector<Eigen::Vector3d>* signs) {
  if (roots.size() != startFrames.size()) throw std::invalid_argument("propagateFrames: one start frame per root");
  const int nv = topo.numVertices();
  FrameField field;
  field.frames.assign(nv, Frame::Identity());
  field.labels.assign(topo.numHalfedges(), 0);
  field.parent.assign(nv, -1);
  field.roots = roots;
  if (signs) signs->assign(nv, Eigen::Vector3d::Ones());
  std::vector<char> seen(nv, 0);
  std::deque<int> queue;
  for (size_t r = 0; r < roots.size(); ++r) {
    const int root = roots[r];
    field.frames[root] = startFrames[r];
    seen[root] = 1;
    labelFan(topo, root, 0, 0, field.labels);
    queue.push_back(root);
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      for (int h : topo.fan(v)) {
        const int w = topo.target(h);
        if (seen[w]) continue;
        seen[w] = 1;
        const int label = field.labels[h];
        const int axis = labelAxis(label);
        field.frames[w] = transportFrame(mesh.vertices[v], mesh.vertices[w], field.frames[v], axis);
        if (signs) {
          (*signs)[w] = (*signs)[v];
          (*signs)[w][axis] = -(*signs)[w][axis];
        }
        labelFan(topo, w, fanPosition(topo, w, topo.twin(h)), rotateLabel(label, 2), field.labels);
        field.parent[w] = h;
        queue.push_back(w);
      }
    }
  }
  return field;
}

} // namespace

std::vector<int> chooseRoots(const PolygonMesh& mesh, const MeshTopology& topo) {
  const std::vector<int> comp = topo.componentOfVertex();
  const int nc = topo.numComponents();
  std::vector<Eigen::Vector3d> centroid(nc, Eigen::Vector3d::Zero());
  std::vector<int> count(nc, 0);
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (topo.valence(v) == 0) continue;
    centroid[comp[v]] += mesh.vertices[v];
    ++count[comp[v]];
  }
  std::vector<int> best(nc, -1);
  std::vector<double> bestScore(nc, std::numeric_limits<double>::infinity());
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (topo.valence(v) == 0) continue;
    const int c = comp[v];
    const double d = (mesh.vertices[v] - centroid[c] / count[c]).squaredNorm();
    // Regular vertices always beat singular ones.
    const double score = isRegularQuadVertex(topo, v) ? d : d + 1e300;
    if (score < bestScore[c]) {
      bestScore[c] = score;
      best[c] = v;
    }
  }
  std::vector<int> roots;
  for (int c = 0; c < nc; ++c)
    if (best[c] >= 0) roots.push_back(best[c]);
  return roots;
}

FrameField propagateFrames(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots,
                           const std::vector<Frame>& startFrames) {
  return propagate(mesh, topo, roots, startFrames, nullptr);
}

std::vector<Frame> bestStartFrames(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots) {
  std::vector<Eigen::Vector3d> q;
  const FrameField g = propagate(mesh, topo, roots, std::vector<Frame>(roots.size(), Frame::Identity()), &q);
  const std::vector<Eigen::Vector3d> normals = vertexNormals(mesh);
  const std::vector<int> comp = topo.componentOfVertex();
  std::vector<int> rootOfComponent(topo.numComponents(), -1);
  for (size_t r = 0; r < roots.size(); ++r) rootOfComponent[comp[roots[r]]] = static_cast<int>(r);
  std::vector<Eigen::Matrix3d> m(roots.size(), Eigen::Matrix3d::Zero());
  for (int v = 0; v < topo.numVertices(); ++v) {
    const int val = topo.valence(v);
    if (val == 0) continue;
    const int r = rootOfComponent[comp[v]];
    // P_v^T y = Q_v G_v^T y, with G_v the frame propagated from the identity.
    auto pullBack = [&](const Eigen::Vector3d& y) -> Eigen::Vector3d {
      return q[v].cwiseProduct(g.frames[v].transpose() * y);
    };
    m[r] += q[v][2] * pullBack(normals[v]) * Eigen::Vector3d::UnitZ().transpose();
    for (int h : topo.fan(v)) {
      const int l = g.labels[h];
      const int k = labelAxis(l);
      const Eigen::Vector3d chord = (mesh.vertices[topo.target(h)] - mesh.vertices[v]).normalized();
      m[r] += (labelSign(l) * q[v][k] / val) * pullBack(chord) * Eigen::Vector3d::Unit(k).transpose();
    }
  }
  std::vector<Frame> frames;
  for (const auto& mr : m) frames.push_back(bestRotation(mr));
  return frames;
}

double frameMismatchModuloTangentPermutation(const Frame& a, const Frame& b) {
  const double dn = (a.col(2) - b.col(2)).norm();
  auto d = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return std::min((x - y).norm(), (x + y).norm()); };
  const double same = std::max(d(a.col(0), b.col(0)), d(a.col(1), b.col(1)));
  const double swapped = std::max(d(a.col(0), b.col(1)), d(a.col(1), b.col(0)));
  return std::max(dn, std::min(same, swapped));
}

HolonomyReport checkHolonomy(const PolygonMesh& mesh, const MeshTopology& topo, const FrameField& field) {
  HolonomyReport rep;
  const auto& p = mesh.vertices;
  rep.perFace.assign(topo.numFaces(), 0.0);
  for (int f = 0; f < topo.numFaces(); ++f) {
    const int h0 = topo.faceHalfedge(f);
    const int v0 = topo.origin(h0);
    const int l0 = field.labels[h0];
    Frame fr = field.frames[v0];
    int h = h0;
    int k = 0;
    do {
      fr = transportFrame(p[topo.origin(h)], p[topo.target(h)], fr, labelAxis(rotateLabel(l0, k)));
      h = topo.next(h);
      ++k;
    } while (h != h0 && k < 64);
    const double e = frameDistance(fr, field.frames[v0]);
    rep.perFace[f] = e;
    if (e > rep.maxFace || rep.worstFace < 0) {
      rep.maxFace = e;
      rep.worstFace = f;
    }
  }
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e;
    const int v = topo.origin(h), w = topo.target(h);
    if (field.labels[topo.twin(h)] != rotateLabel(field.labels[h], 2)) ++rep.labelSeamEdges;
    if (field.parent[w] == h || field.parent[v] == topo.twin(h)) continue;
    ++rep.numNonTreeEdges;
    const Frame carried = transportFrame(p[v], p[w], field.frames[v], labelAxis(field.labels[h]));
    const double mis = frameMismatchModuloTangentPermutation(carried, field.frames[w]);
    if (mis > rep.maxCycle || rep.worstCycleEdge < 0) {
      rep.maxCycle = mis;
      rep.worstCycleEdge = e;
    }
  }
  for (int v : topo.singularQuadVertices()) {
    HolonomyReport::SingularVertex s;
    s.vertex = v;
    s.valence = topo.valence(v);
    s.boundary = topo.isBoundaryVertex(v);
    for (int h : topo.fan(v)) {
      const int u = topo.target(h);
      const int hu = topo.twin(h); // u -> v
      const Frame carried = transportFrame(p[u], p[v], field.frames[u], labelAxis(field.labels[hu]));
      s.frameMismatch = std::max(s.frameMismatch, frameMismatchModuloTangentPermutation(carried, field.frames[v]));
    }
    rep.maxSingular = std::max(rep.maxSingular, s.frameMismatch);
    rep.singular.push_back(s);
  }
  return rep;
}

} // namespace dupin
