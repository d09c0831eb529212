#pragma once
/// Orthonormal frames propagated over a quad mesh by reflections in bisector planes: the edge
/// vectors and normals of a cyclidic CAS (paper §4; GEOMETRY.md, "Frame propagation").
#include "geometry/reflection.h"
#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"

#include <cstdint>
#include <vector>

namespace dupin {

/// Signed frame-axis label of a halfedge v -> w: which frame vector at v is the arc's start
/// tangent a_vw. 0 = +e1, 1 = +e2, 2 = -e1, 3 = -e2. Around a regular vertex the labels of the
/// counter-clockwise fan are L, L+1, L+2, L+3 (mod 4), so n = e1 x e2 is the mesh normal side.
inline int labelAxis(int label) {
  return label & 1;
}
inline double labelSign(int label) {
  return (label & 2) ? -1.0 : 1.0;
}
inline int rotateLabel(int label, int quarterTurns) {
  return (((label + quarterTurns) % 4) + 4) % 4;
}

/// Frames per vertex and axis labels per halfedge.
struct FrameField {
  std::vector<Frame> frames;       ///< per vertex: columns (e1, e2, n)
  std::vector<std::int8_t> labels; ///< per halfedge (MeshTopology numbering)
  std::vector<int> parent;         ///< per vertex: halfedge by which propagation reached it; -1 for roots
  std::vector<int> roots;          ///< the start vertex of each connected component

  /// Unit start tangent a_vw of halfedge h = (v -> w).
  Eigen::Vector3d tangent(const MeshTopology& topo, int h) const {
    const int l = labels[h];
    return labelSign(l) * frames[topo.origin(h)].col(labelAxis(l));
  }
  const Eigen::Vector3d normal(int v) const { return frames[v].col(2); }
};

/// A regular vertex (interior valence 4, boundary valence 3 or 2) of each connected component,
/// the one closest to the component's centroid; a singular one only if there is no regular one.
std::vector<int> chooseRoots(const PolygonMesh& mesh, const MeshTopology& topo);

/// Propagates `startFrames[i]` (orthonormal) from `roots[i]` over its component, breadth first.
/// Each vertex gets its frame from the vertex that reached it: F_w = transportFrame(v, w, F_v, axis).
FrameField propagateFrames(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots,
                           const std::vector<Frame>& startFrames);

/// Frames as a function of the start frames. Propagation is linear in the start frame R of a
/// component: F_v = G_v Q_v R Q_v, with G_v the frame propagated from the identity and Q_v the
/// diagonal of accumulated column signs (each transport flips the column of its edge axis).
struct StartFrameBasis {
  FrameField identity;                ///< propagated from identity start frames
  std::vector<Eigen::Vector3d> signs; ///< per vertex: the diagonal of Q_v
  std::vector<int> rootIndex;         ///< per vertex: index into roots of its component; -1 if isolated

  /// F_v for the given start frames (one per root).
  Frame frame(int v, const std::vector<Frame>& start) const {
    const Eigen::Vector3d& q = signs[v];
    return identity.frames[v] * q.asDiagonal() * start[rootIndex[v]] * q.asDiagonal();
  }
  /// P_v^T y = Q_v G_v^T y: the vector y at v pulled back to the root (y = F_v x iff Q_v G_v^T y = R Q_v x).
  Eigen::Vector3d pullBack(int v, const Eigen::Vector3d& y) const {
    return signs[v].cwiseProduct(identity.frames[v].transpose() * y);
  }
};

/// One propagation from identity start frames (the roots as in propagateFrames()).
StartFrameBasis startFrameBasis(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots);

/// Unit tangent at v of the circle through u, v, w, pointing from v towards w along the arc that
/// does not contain u (the direction of the line through u and w after an inversion centred at v:
/// (w - v)/|w - v|^2 - (u - v)/|u - v|^2, normalized). For collinear points with v between u and w
/// it is the direction of w - v. Zero if u == w. Requires u != v and w != v.
Eigen::Vector3d circleTangent(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& w);

/// The start frame of each component (3 free parameters each, paper §6), chosen so that the arcs
/// continue the discrete flow lines as circles: for every regular vertex v and every pair of
/// opposite halfedges v -> w, v -> u (the same frame axis with opposite signs, so the two arcs join
/// smoothly at v), the start tangent a_vw should be the tangent t_vw at v of the circle through
/// u, v, w. Maximizes
///   sum_{(v -> w)} <a_vw, t_vw>  =  sum cos(angle(a_vw, t_vw))
/// over R in SO(3): an orthogonal Procrustes problem (F_v is linear in R), one SVD per component.
/// Properties: the angle between a_vw and t_vw is the jump of the flow line's curvature at v
/// (zero iff the arcs v -> w and v -> u lie on one circle: the CAS is G2 along its flow lines and
/// across patch sides at the vertices), so a net sampled from one Dupin cyclide (torus, sphere,
/// cyclide) along its curvature lines gets the cyclide's own frames and every patch lies on the
/// cyclide. Each term is an angle between two circles at a point, which Möbius maps preserve,
/// so the choice commutes with Möbius maps on every circular net: the CAS of an inverted net is
/// the inverted CAS. (The jump of normal curvature alone, kappa_n(v->w) - kappa_n(v->u) with
/// kappa_n = 2 <w - v, n_v> / |w - v|^2, depends on the normals only, i.e. on 2 of the 3
/// parameters; the curvature jump within the tangent plane fixes the rotation about the normal.)
/// When these terms leave a rotation free (a strip one face wide constrains one axis only; a single
/// face none), that rotation is chosen by meshNormalStartFrames' objective — not Möbius invariant.
std::vector<Frame> bestStartFrames(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots);

/// The objective of bestStartFrames() as sum_r trace(R_r^T M_r): the matrices M_r, one per root,
/// and (if numTerms) the number of halfedge terms.
std::vector<Eigen::Matrix3d> flowCircleMatrices(const PolygonMesh& mesh, const MeshTopology& topo,
                                                const StartFrameBasis& basis, size_t numRoots, int* numTerms = nullptr);

/// The earlier Euclidean choice, kept as a fallback and for comparison: maximizes
///   sum_v <n_v, N_v> + sum_{v->w} <a_vw, (w - v)/|w - v|> / valence(v)
/// over R in SO(3) (one SVD). N_v are the mesh's vertex normals; the chord term fixes the
/// rotation about the normal. Neither term is zero on a cyclide net (14° off on a 3x3 torus net)
/// nor preserved by Möbius maps.
std::vector<Frame> meshNormalStartFrames(const PolygonMesh& mesh, const MeshTopology& topo,
                                         const std::vector<int>& roots);

/// Where propagation is not path independent.
struct HolonomyReport {
  /// Per face: distance between the start frame and the frame carried once around the face.
  /// Zero (to rounding) iff the face is circular (holonomy theorem).
  std::vector<double> perFace;
  double maxFace = 0.0;
  int worstFace = -1;
  /// Edges not used by propagation: mismatch between the frame carried over the edge and the
  /// frame found at its end, compared modulo signed permutations of (e1, e2). Non-zero values on
  /// an all-circular mesh come from non-contractible loops (cylinder- or torus-like meshes).
  double maxCycle = 0.0;
  int worstCycleEdge = -1;
  int numNonTreeEdges = 0;
  /// Edges whose two axis labels disagree: the seams of the combinatorial holonomy of the
  /// singular vertices (a quarter turn of (e1, e2) around a valence-3 or valence-5 vertex).
  int labelSeamEdges = 0;
  struct SingularVertex {
    int vertex = -1;
    int valence = 0;
    bool boundary = false;
    double frameMismatch = 0.0; ///< frames carried in from the neighbours vs. its own, modulo permutation
  };
  std::vector<SingularVertex> singular;
  double maxSingular = 0.0;
};

HolonomyReport checkHolonomy(const PolygonMesh& mesh, const MeshTopology& topo, const FrameField& field);

/// Distance between two frames modulo signed permutations of the first two columns
/// (the normals are compared directly).
double frameMismatchModuloTangentPermutation(const Frame& a, const Frame& b);

} // namespace dupin
