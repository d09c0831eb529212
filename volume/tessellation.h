#pragma once
/// Watertight triangle meshes of the exact cell boundaries of a 3D cyclidic structure: the input
/// of the level sets (volume/level_set.h) and of the tetrahedral mesher (volume/tet_mesh.h).
///
/// Every face of a cell is a principal Dupin-cyclide patch (CyclidicCell::face) sampled on a
/// (ka + 1) x (kb + 1) grid. Points on the boundary arcs of the patches come from the shared arc
/// itself (CircularArc from the smaller to the larger global vertex index, arc-length fractions),
/// so they are identical in neighbouring patches, which parametrize a shared arc differently;
/// they are welded by (arc, index). Corners are the structure's vertices; interior grid points
/// are the patch evaluated at (i / ka, j / kb). All points lie on the exact surfaces; the chord
/// error is bounded by chordErrorBound().
#include "volume/volume_structure.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace dupin {

/// A triangle mesh with per-triangle labels. Triangles are counter-clockwise seen from the side
/// their normal points to; for a closed boundary (tessellateBoundary) the normals point outward.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices; ///< mesh units
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangleLayer; ///< layer of the cell whose face the triangle samples
  std::vector<int> triangleCell;  ///< that cell's index (layer * F + face of the CAS)

  int numVertices() const { return static_cast<int>(vertices.size()); }
  int numTriangles() const { return static_cast<int>(triangles.size()); }
};

/// Samples per arc: horizontal arcs (edges of a vertex layer, along the CAS) and vertical arcs
/// (between consecutive layers). A horizontal face gets horizontal x horizontal grid cells, a
/// vertical face horizontal x vertical.
struct Subdivisions {
  int horizontal = 2; ///< >= 1
  int vertical = 2;   ///< >= 1
};

/// Boundary of the solid made of the cell layers [layerBegin, layerEnd): the bottom faces of layer
/// layerBegin, the top faces of layer layerEnd - 1 and the vertical faces over the boundary edges
/// of the CAS, outward normals. Closed and edge-manifold when the CAS is a disk or an annulus (a
/// closed ring); every edge is then used by exactly two triangles, once in each direction.
/// Requires built cells; throws InputError for an empty or out-of-range layer range or subdivisions < 1.
TriangleMesh tessellateBoundary(const VolumeStructure& volume, int layerBegin, int layerEnd,
                                const Subdivisions& subdivisions);
/// The same with `subdivisions` along every arc.
TriangleMesh tessellateBoundary(const VolumeStructure& volume, int layerBegin, int layerEnd, int subdivisions);

/// Every face of every cell exactly once: the boundary of the shell plus the internal layer
/// interfaces and cell walls (a non-manifold piecewise linear complex, every cell closed). Boundary
/// triangles face outward; an interior face is oriented as the boundary of the cell it is labelled
/// with (the cell below a layer interface, either neighbour of a wall).
TriangleMesh tessellateCellFaces(const VolumeStructure& volume, const Subdivisions& subdivisions);

/// Upper bound of the distance between the tessellation with `subdivisions` and the exact
/// surfaces, from the arcs of all cell edges: the largest sagitta R (1 - cos(sweep / 2k)) of a
/// horizontal arc plus that of a vertical arc (a grid triangle deviates from a doubly curved patch
/// by about the sum of the chord errors along its two directions). Mesh units.
double chordErrorBound(const VolumeStructure& volume, const Subdivisions& subdivisions);

/// Subdivisions with a chord error of at most `maxError` (mesh units) and the fewest triangles:
/// the error is bounded by ch / kh^2 + cv / kv^2 with c = max R sweep^2 / 8 over the horizontal or
/// vertical arcs (>= k^2 times their sagitta), and the budget is split between kh and kv to
/// minimize about F kh^2 + B kh kv triangles (F CAS faces, B boundary edges); straight vertical
/// arcs (constant offsets) give kv = 1. Each is at most `maxSubdivisions`; if the goal cannot be
/// met within that, half the budget each, capped, and `capped` (may be null) is set.
Subdivisions subdivisionsForChordError(const VolumeStructure& volume, double maxError, int maxSubdivisions,
                                       bool* capped = nullptr);

/// Signed enclosed volume sum over triangles of det(a, b, c) / 6 (mesh units^3); positive for a
/// closed mesh with outward normals.
double signedVolume(const TriangleMesh& mesh);
/// Sum of the triangle areas (mesh units^2).
double surfaceArea(const TriangleMesh& mesh);

/// Merges vertices closer than `tolerance` (mesh units) into the first of them, renumbers the
/// triangles and drops the unused vertices. Returns the number of vertices merged. Triangles that
/// become degenerate (two equal corners) are kept, for the caller to refuse.
int weldCoincidentVertices(TriangleMesh& mesh, double tolerance);

} // namespace dupin
