// Compiled with -frounding-math (volume/CMakeLists.txt): CGAL's interval filters change the
// rounding mode. CGAL is header-only here and not linked to dupin_volume (it would add the flag
// to every translation unit).
#include "volume/self_intersection.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>

namespace dupin {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Segment = Kernel::Segment_3;
using Triangle = Kernel::Triangle_3;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int>;

struct EnoughPairs {};

/// True if triangles a and b (vertex indices ta, tb) intersect other than in shared vertices or
/// a shared edge (the rules of CGAL's do_faces_intersect in Polygon_mesh_processing).
bool trianglesIntersect(const std::vector<Point>& p, const std::array<int, 3>& ta, const std::array<int, 3>& tb) {
  int shared = 0, ia = -1, ib = -1; // ia, ib: positions of one shared vertex
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (ta[i] == tb[j]) {
        ++shared;
        ia = i;
        ib = j;
      }
  if (shared == 3) return true; // the same triangle twice
  if (shared == 2) {
    // shared edge (u, w); the third corners x (of a) and y (of b)
    int x = -1, y = -1;
    for (int i = 0; i < 3; ++i) {
      if (std::find(tb.begin(), tb.end(), ta[i]) == tb.end()) x = ta[i];
      if (std::find(ta.begin(), ta.end(), tb[i]) == ta.end()) y = tb[i];
    }
    int u = -1, w = -1;
    for (int i = 0; i < 3; ++i)
      if (ta[i] != x) (u < 0 ? u : w) = ta[i];
    return CGAL::coplanar(p[u], p[w], p[x], p[y]) &&
           CGAL::coplanar_orientation(p[u], p[w], p[x], p[y]) == CGAL::POSITIVE;
  }
  const Triangle a(p[ta[0]], p[ta[1]], p[ta[2]]), b(p[tb[0]], p[tb[1]], p[tb[2]]);
  if (shared == 1) {
    const Segment oppositeA(p[ta[(ia + 1) % 3]], p[ta[(ia + 2) % 3]]);
    const Segment oppositeB(p[tb[(ib + 1) % 3]], p[tb[(ib + 2) % 3]]);
    return CGAL::do_intersect(a, oppositeB) || CGAL::do_intersect(b, oppositeA);
  }
  return CGAL::do_intersect(a, b);
}

} // namespace

std::vector<std::array<int, 2>> findSelfIntersections(const TriangleMesh& mesh, int maxPairs) {
  std::vector<std::array<int, 2>> pairs;
  if (maxPairs <= 0) return pairs;
  std::vector<Point> p;
  p.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) p.emplace_back(v.x(), v.y(), v.z());
  std::vector<Box> boxes;
  boxes.reserve(mesh.triangles.size());
  for (int t = 0; t < mesh.numTriangles(); ++t) {
    const auto& tri = mesh.triangles[t];
    if (CGAL::collinear(p[tri[0]], p[tri[1]], p[tri[2]])) {
      pairs.push_back({t, t});
      if (static_cast<int>(pairs.size()) >= maxPairs) return pairs;
      continue;
    }
    boxes.emplace_back(p[tri[0]].bbox() + p[tri[1]].bbox() + p[tri[2]].bbox(), t);
  }
  try {
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& a, const Box& b) {
      const int ta = a.info(), tb = b.info();
      if (!trianglesIntersect(p, mesh.triangles[ta], mesh.triangles[tb])) return;
      pairs.push_back({std::min(ta, tb), std::max(ta, tb)});
      if (static_cast<int>(pairs.size()) >= maxPairs) throw EnoughPairs{};
    });
  } catch (const EnoughPairs&) {
  }
  return pairs;
}

} // namespace dupin
