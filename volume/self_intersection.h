#pragma once
/// Exact self-intersection test of triangle meshes, run before TetGen (which crashes on
/// self-intersecting input instead of reporting it). The only translation unit that includes CGAL.
#include "volume/tessellation.h"

#include <array>
#include <vector>

namespace dupin {

/// Pairs of triangles (t1 < t2) of `mesh` that intersect other than in a shared vertex or a
/// shared edge, at most `maxPairs` of them (the search stops there; order unspecified), plus
/// (t, t) for degenerate triangles (collinear corners). Sharing means sharing vertex indices, so
/// weld coincident vertices first. Same rules as CGAL::Polygon_mesh_processing::does_self_intersect,
/// which needs a manifold mesh, applied to a triangle soup (non-manifold edges, as between cell
/// walls, are allowed): two triangles with a common edge intersect iff they are coplanar and on
/// the same side of it; with a common vertex iff the edge opposite it in either triangle meets the
/// other; otherwise iff they meet at all. Exact predicates (CGAL::Epick).
std::vector<std::array<int, 2>> findSelfIntersections(const TriangleMesh& mesh, int maxPairs = 1);

} // namespace dupin
