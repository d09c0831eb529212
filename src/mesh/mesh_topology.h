#pragma once
/// Half-edge combinatorics of a manifold, consistently oriented polygon mesh.
#include "mesh/polygon_mesh.h"

#include <string>
#include <vector>

namespace dupin {

/// A flow line: a maximal sequence of edges that goes "straight across" every vertex it passes
/// (the opposite edge at an interior valence-4 vertex; the other boundary edge at a boundary
/// valence-3 vertex). It ends at singular vertices, boundary corners, or closes up.
struct FlowLine {
  std::vector<int> vertices;  ///< consecutive vertices; for a closed line the first is not repeated
  std::vector<int> halfedges; ///< halfedges vertices[i] -> vertices[i+1] (and the closing one if closed)
  bool closed = false;
};

/// Half-edge structure built from a PolygonMesh. Halfedge h runs origin(h) -> target(h) and has
/// face(h) on its left (-1 for boundary halfedges, which form the boundary loops). Every edge has
/// two halfedges, twin of each other. The mesh must be manifold and consistently oriented; the
/// constructor throws InputError(file, reason) otherwise.
class MeshTopology {
public:
  explicit MeshTopology(const PolygonMesh& mesh, const std::string& file = "");

  int numVertices() const { return numVertices_; }
  int numFaces() const { return static_cast<int>(faceHalfedge_.size()); }
  int numEdges() const { return static_cast<int>(origin_.size() / 2); }
  int numHalfedges() const { return static_cast<int>(origin_.size()); }

  int origin(int h) const { return origin_[h]; }
  int target(int h) const { return origin_[twin(h)]; }
  int twin(int h) const { return h ^ 1; } ///< halfedges 2e and 2e+1 belong to edge e
  int edge(int h) const { return h >> 1; }
  int face(int h) const { return face_[h]; }
  int next(int h) const { return next_[h]; }
  int prev(int h) const { return prev_[h]; }
  /// The halfedge of face f that starts at the face's first vertex (faces[f][0] -> faces[f][1]).
  int faceHalfedge(int f) const { return faceHalfedge_[f]; }
  /// Next outgoing halfedge counter-clockwise around origin(h): twin(prev(h)). Requires face(h) >= 0.
  int ccw(int h) const { return twin(prev_[h]); }
  /// The halfedge from u to v, or -1.
  int findHalfedge(int u, int v) const;

  /// Outgoing halfedges of v in counter-clockwise order. For a boundary vertex the list starts
  /// with the outgoing boundary-edge halfedge that has a face and ends with the one whose face is -1.
  const std::vector<int>& fan(int v) const { return fan_[v]; }
  int valence(int v) const { return static_cast<int>(fan_[v].size()); }
  /// Position of the outgoing halfedge h in fan(v), or -1 if h does not leave v.
  int fanPosition(int v, int h) const;
  bool isBoundaryVertex(int v) const { return boundaryVertex_[v]; }
  bool isBoundaryEdge(int e) const { return face_[2 * e] < 0 || face_[2 * e + 1] < 0; }

  /// Vertices whose valence differs from the regular one of a quad mesh: 4 inside, 3 on the
  /// boundary (boundary corners of valence 2 are regular too).
  std::vector<int> singularQuadVertices() const;
  /// Boundary loops as vertex sequences (following the boundary halfedges).
  std::vector<std::vector<int>> boundaryLoops() const;
  /// Connected components: component index per vertex, and their count.
  int numComponents() const;
  std::vector<int> componentOfVertex() const;
  /// V - E + F.
  int eulerCharacteristic() const { return numVertices_ - numEdges() + numFaces(); }
  /// All flow lines of a quad mesh; every edge belongs to exactly one.
  std::vector<FlowLine> flowLines() const;

private:
  int numVertices_ = 0;
  std::vector<int> origin_, face_, next_, prev_, faceHalfedge_;
  std::vector<std::vector<int>> fan_;
  std::vector<char> boundaryVertex_;
};

/// The dual mesh: one vertex per face (its centroid), one face per interior vertex (the centroids
/// of the faces around it, counter-clockwise like the input). Boundary vertices give no face, so
/// the dual of a disk is a smaller disk; the dual of a triangle mesh has vertices of valence 3
/// (a hexagon-dominant mesh: the initial mesh of a hex CAS, paper §2.1). Throws InputError naming
/// `file` if the mesh is not manifold and oriented, or if it has no interior vertex.
PolygonMesh dualMesh(const PolygonMesh& mesh, const std::string& file = "");

} // namespace dupin
