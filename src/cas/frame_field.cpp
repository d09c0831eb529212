#include "cas/frame_field.h"

#include "mesh/vertex_normals.h"

#include <Eigen/LU>
#include <Eigen/SVD>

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
  const int pos = topo.fanPosition(v, h);
  if (pos < 0) throw std::logic_error("fanPosition: halfedge not in fan");
  return pos;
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

StartFrameBasis startFrameBasis(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots) {
  StartFrameBasis b;
  b.identity = propagate(mesh, topo, roots, std::vector<Frame>(roots.size(), Frame::Identity()), &b.signs);
  const std::vector<int> comp = topo.componentOfVertex();
  std::vector<int> rootOfComponent(topo.numComponents(), -1);
  for (size_t r = 0; r < roots.size(); ++r) rootOfComponent[comp[roots[r]]] = static_cast<int>(r);
  b.rootIndex.assign(topo.numVertices(), -1);
  for (int v = 0; v < topo.numVertices(); ++v)
    if (topo.valence(v) > 0) b.rootIndex[v] = rootOfComponent[comp[v]];
  return b;
}

Eigen::Vector3d circleTangent(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  const Eigen::Vector3d a = u - v, c = w - v;
  const Eigen::Vector3d t = c / c.squaredNorm() - a / a.squaredNorm();
  const double len = t.norm();
  return len > 0.0 ? Eigen::Vector3d(t / len) : Eigen::Vector3d::Zero();
}

namespace {

/// Adds the term <a_h, y> of halfedge h (a_h the labelled frame axis at its origin) to the
/// Procrustes matrix of its component: <a_h, y> = trace(R^T m_h) with m_h below.
void addTangentTerm(const StartFrameBasis& b, const MeshTopology& topo, int h, const Eigen::Vector3d& y, double weight,
                    std::vector<Eigen::Matrix3d>& m) {
  const int v = topo.origin(h);
  const int l = b.identity.labels[h];
  const int k = labelAxis(l);
  m[b.rootIndex[v]] +=
      (weight * labelSign(l) * b.signs[v][k]) * b.pullBack(v, y) * Eigen::Vector3d::Unit(k).transpose();
}

std::vector<Eigen::Matrix3d> meshNormalMatrices(const PolygonMesh& mesh, const MeshTopology& topo,
                                                const StartFrameBasis& b, size_t numRoots) {
  const std::vector<Eigen::Vector3d> normals = vertexNormals(mesh);
  std::vector<Eigen::Matrix3d> m(numRoots, Eigen::Matrix3d::Zero());
  for (int v = 0; v < topo.numVertices(); ++v) {
    const int val = topo.valence(v);
    if (val == 0) continue;
    m[b.rootIndex[v]] += b.signs[v][2] * b.pullBack(v, normals[v]) * Eigen::Vector3d::UnitZ().transpose();
    for (int h : topo.fan(v))
      addTangentTerm(b, topo, h, (mesh.vertices[topo.target(h)] - mesh.vertices[v]).normalized(), 1.0 / val, m);
  }
  return m;
}

/// Rotation about `axis` (unit) by `angle`.
Eigen::Matrix3d axisRotation(const Eigen::Vector3d& axis, double angle) {
  Eigen::Matrix3d k;
  k << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  return Eigen::Matrix3d::Identity() + std::sin(angle) * k + (1.0 - std::cos(angle)) * k * k;
}

/// The rotation maximizing trace(R^T m) and, among the maximizers when they are not unique,
/// the one maximizing trace(R^T tieBreak). trace(R^T m) = s1 + s2 + d s3 at R = U diag(1, 1, d) V^T
/// (d = det(U V^T)); it is unique iff s2 + d s3 > 0. Otherwise (m of rank one, or d = -1 with
/// s2 = s3) the maximizers are R0 Rot(v1, phi), phi free, and phi is chosen for tieBreak.
struct RotationFit {
  Eigen::Matrix3d rotation; ///< a maximizer of trace(R^T m)
  Eigen::Vector3d freeAxis; ///< the maximizers are rotation * Rot(freeAxis, phi) if !unique
  bool unique = true;
};

/// The rotations maximizing trace(R^T m): trace = s1 + s2 + d s3 at R0 = U diag(1, 1, d) V^T
/// (d = det(U V^T)). R0 is the only maximizer iff s2 + d s3 > 0; otherwise (m of rank one, or
/// d = -1 with s2 = s3) the maximizers are R0 Rot(v1, phi), phi free.
RotationFit fitRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  const double d = (u * v.transpose()).determinant() < 0 ? -1.0 : 1.0;
  if (d < 0) u.col(2) = -u.col(2);
  RotationFit fit;
  fit.rotation = u * v.transpose();
  fit.freeAxis = v.col(0);
  constexpr double kUnique = 1e-8;
  fit.unique = s[0] > 0.0 && s[1] + d * s[2] > kUnique * s[0];
  return fit;
}

/// Among the maximizers of `fit` (not unique, m not zero), the one maximizing trace(R^T t).
Eigen::Matrix3d breakTie(const RotationFit& fit, const Eigen::Matrix3d& t) {
  // trace((R0 Rot(k, phi))^T t) = const + a cos(phi) + b sin(phi), with N = R0^T t.
  const Eigen::Vector3d& k = fit.freeAxis;
  const Eigen::Matrix3d n = fit.rotation.transpose() * t;
  Eigen::Matrix3d kx;
  kx << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
  const double a = n.trace() - k.dot(n * k);
  const double b = kx.cwiseProduct(n).sum();
  return fit.rotation * axisRotation(k, std::atan2(b, a));
}

} // namespace

std::vector<Frame> meshNormalStartFrames(const PolygonMesh& mesh, const MeshTopology& topo,
                                         const std::vector<int>& roots) {
  const StartFrameBasis b = startFrameBasis(mesh, topo, roots);
  std::vector<Frame> frames;
  for (const auto& mr : meshNormalMatrices(mesh, topo, b, roots.size())) frames.push_back(bestRotation(mr));
  return frames;
}

std::vector<Eigen::Matrix3d> flowCircleMatrices(const PolygonMesh& mesh, const MeshTopology& topo,
                                                const StartFrameBasis& b, size_t numRoots, int* numTerms) {
  const auto& p = mesh.vertices;
  std::vector<Eigen::Matrix3d> m(numRoots, Eigen::Matrix3d::Zero());
  int terms = 0;
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (!isRegularQuadVertex(topo, v)) continue;
    const auto& fan = topo.fan(v);
    // Opposite halfedges of a regular fan: positions i and i + 2 (the boundary fan of a
    // valence-3 vertex starts and ends with its two boundary edges).
    const int pairs = fan.size() == 4 ? 2 : fan.size() == 3 ? 1 : 0;
    for (int i = 0; i < pairs; ++i) {
      const int h = fan[i], g = fan[i + 2];
      const Eigen::Vector3d t = circleTangent(p[topo.target(g)], p[v], p[topo.target(h)]);
      if (t.squaredNorm() == 0.0) continue;
      // a_vu = -a_vw and t_vu = -t_vw: both halfedges give the same term; count it once each.
      addTangentTerm(b, topo, h, t, 1.0, m);
      addTangentTerm(b, topo, g, -t, 1.0, m);
      terms += 2;
    }
  }
  if (numTerms) *numTerms = terms;
  return m;
}

std::vector<Frame> bestStartFrames(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots) {
  const StartFrameBasis b = startFrameBasis(mesh, topo, roots);
  const std::vector<Eigen::Matrix3d> m = flowCircleMatrices(mesh, topo, b, roots.size());
  std::vector<Eigen::Matrix3d> tieBreak; // computed only if some component needs it
  std::vector<Frame> frames;
  for (size_t r = 0; r < roots.size(); ++r) {
    const RotationFit fit = fitRotation(m[r]);
    if (fit.unique) {
      frames.push_back(fit.rotation);
      continue;
    }
    if (tieBreak.empty()) tieBreak = meshNormalMatrices(mesh, topo, b, roots.size());
    frames.push_back(m[r].isZero(0.0) ? bestRotation(tieBreak[r]) : breakTie(fit, tieBreak[r]));
  }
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
