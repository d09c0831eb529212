// Principal curvatures by jet fitting (CGAL Monge_via_jet_fitting). The second CGAL translation
// unit of dupin_core (see reference_surface_cgal.cpp); compiled with -frounding-math and
// CGAL_EIGEN3_ENABLED (Eigen's SVD and eigen-solver inside the fit), src/surface/CMakeLists.txt.
#include "surface/curvature.h"

#include "common/error.h"
#include "mesh/vertex_normals.h"

#include <CGAL/Monge_via_jet_fitting.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dupin {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using JetFitting = CGAL::Monge_via_jet_fitting<Kernel>;

Eigen::Vector3d toEigen(const Kernel::Vector_3& v) {
  return {v.x(), v.y(), v.z()};
}

/// Vertices sharing a face with each vertex (compressed rows, sorted, without the vertex itself).
void faceNeighbours(const PolygonMesh& mesh, std::vector<int>& start, std::vector<int>& neighbours) {
  const int n = mesh.numVertices();
  std::vector<std::vector<int>> lists(n);
  for (const auto& face : mesh.faces)
    for (int u : face)
      for (int w : face)
        if (u != w) lists[u].push_back(w);
  start.assign(n + 1, 0);
  neighbours.clear();
  for (int v = 0; v < n; ++v) {
    auto& l = lists[v];
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
    neighbours.insert(neighbours.end(), l.begin(), l.end());
    start[v + 1] = static_cast<int>(neighbours.size());
  }
}

} // namespace

std::string CurvatureOptions::validate() const {
  if (rings < 1) return "rings must be >= 1, got " + std::to_string(rings);
  if (maxRings < rings) return "maxRings must be >= rings, got " + std::to_string(maxRings);
  if (jetDegree < 2 || jetDegree > 4) return "jetDegree must be 2, 3 or 4, got " + std::to_string(jetDegree);
  if (minPoints < 1) return "minPoints must be >= 1, got " + std::to_string(minPoints);
  if (!(umbilicTolerance >= 0) || !std::isfinite(umbilicTolerance))
    return "umbilicTolerance must be finite and >= 0, got " + std::to_string(umbilicTolerance);
  return {};
}

std::vector<PrincipalCurvatures> principalCurvatures(const PolygonMesh& mesh, const CurvatureOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty())
    throw std::invalid_argument("principalCurvatures: " + problem);
  if (mesh.faces.empty()) throw InputError("", "the mesh has no faces");
  if (const std::string problem = detail::checkFaceIndices(mesh, false); !problem.empty())
    throw InputError("", problem);
  for (int v = 0; v < mesh.numVertices(); ++v)
    if (!mesh.vertices[v].allFinite())
      throw InputError("", "vertex " + std::to_string(v) + " has a non-finite coordinate");

  const std::vector<Eigen::Vector3d> normals = vertexNormals(mesh);
  const double diagonal = boundingBoxDiagonal(mesh.vertices);
  const double curvatureScale = diagonal > 0 ? 1 / diagonal : 0;
  std::vector<int> start, neighbours;
  faceNeighbours(mesh, start, neighbours);
  const int d = options.jetDegree;
  const size_t required = std::max<size_t>(options.minPoints, (d + 1) * (d + 2) / 2);

  std::vector<PrincipalCurvatures> result(mesh.vertices.size());
  std::vector<int> visited(mesh.vertices.size(), -1); // the vertex whose neighbourhood saw it last
  std::vector<int> ring, next, members;
  std::vector<Kernel::Point_3> points;
  for (int v = 0; v < mesh.numVertices(); ++v) {
    PrincipalCurvatures& c = result[v];
    c.normal = normals[v];
    c.fitted = false;
    if (start[v] == start[v + 1]) continue; // no faces

    // Breadth-first rings: the first `rings`, then more until there are enough points.
    members.assign(1, v);
    visited[v] = v;
    ring.assign(1, v);
    for (int r = 0; r < options.maxRings && (r < options.rings || members.size() < required); ++r) {
      next.clear();
      for (int u : ring)
        for (int i = start[u]; i < start[u + 1]; ++i) {
          const int w = neighbours[i];
          if (visited[w] == v) continue;
          visited[w] = v;
          next.push_back(w);
        }
      if (next.empty()) break;
      members.insert(members.end(), next.begin(), next.end());
      ring.swap(next);
    }
    if (members.size() < required) continue;

    points.clear();
    for (int u : members) points.emplace_back(mesh.vertices[u].x(), mesh.vertices[u].y(), mesh.vertices[u].z());
    JetFitting fitting;
    JetFitting::Monge_form monge = fitting(points.begin(), points.end(), d, 2);
    if (normals[v].squaredNorm() > 0)
      monge.comply_wrt_given_normal(Kernel::Vector_3(normals[v].x(), normals[v].y(), normals[v].z()));
    double k1 = monge.principal_curvatures(0), k2 = monge.principal_curvatures(1);
    Eigen::Vector3d n = toEigen(monge.normal_direction());
    Eigen::Vector3d d1 = toEigen(monge.maximal_principal_direction());
    if (k1 < k2) {
      std::swap(k1, k2);
      d1 = toEigen(monge.minimal_principal_direction());
    }
    // Re-orthonormalize (the fit's frame is orthonormal up to rounding) with d2 = n × d1.
    n.normalize();
    d1 = (d1 - d1.dot(n) * n).normalized();
    if (!std::isfinite(k1) || !std::isfinite(k2) || !n.allFinite() || !d1.allFinite()) continue;
    c.k1 = k1;
    c.k2 = k2;
    c.normal = n;
    c.d1 = d1;
    c.d2 = n.cross(d1);
    c.umbilic = k1 - k2 <= options.umbilicTolerance * std::max({std::abs(k1), std::abs(k2), curvatureScale});
    c.fitted = true;
  }
  return result;
}

} // namespace dupin
