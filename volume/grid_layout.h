#pragma once
/// Recognizing a quad mesh that is a topological rectangle (an m x n grid).
#include "mesh/mesh_topology.h"

#include <optional>
#include <vector>

namespace dupin {

/// Grid coordinates of a rectangular quad mesh: vertex(i, j) for 0 <= i <= m, 0 <= j <= n.
/// Face (i, j) has corners (i,j), (i+1,j), (i+1,j+1), (i,j+1) in some rotation/orientation.
struct GridLayout {
  int m = 0, n = 0;          ///< faces along i and along j
  std::vector<int> vertexOf; ///< (m+1)(n+1) entries, index i + (m+1) j
  int vertex(int i, int j) const { return vertexOf[i + (m + 1) * j]; }
};

/// The halfedge that continues h straight across its target (the opposite edge at an interior
/// valence-4 vertex, the other boundary edge at a boundary valence-3 vertex), or -1.
int straightContinuation(const MeshTopology& topo, int h);

/// The grid structure if the mesh is a single rectangle of quads without singular vertices
/// (four boundary corners of valence 2), else std::nullopt.
std::optional<GridLayout> detectGrid(const MeshTopology& topo);

} // namespace dupin
