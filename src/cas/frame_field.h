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

/// The start frame of each component (3 free parameters each, paper §6) chosen in closed form:
/// propagation is linear in the start frame R (F_v = P_v R Q_v), so maximizing
///   sum_v <n_v, N_v> + sum_{v->w} <a_vw, (w - v)/|w - v|> / valence(v)
/// over R in SO(3) is an orthogonal Procrustes problem, solved by one SVD. N_v are the mesh's
/// vertex normals; the chord term fixes the rotation about the normal (short, chord-like arcs).
std::vector<Frame> bestStartFrames(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<int>& roots);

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
