#include "surface/parameterization.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>

#include <CGAL/Eigen_solver_traits.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <cmath>
#include <sstream>

namespace dupin {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = Mesh::Vertex_index;
} // namespace

const char* toString(ParameterizationMethod method) {
  return method == ParameterizationMethod::Arap ? "arap" : "lscm";
}

double totalAbsoluteCurvature(const PolygonMesh& triangles) {
  const MeshTopology topology(triangles);
  std::vector<double> angleSum(triangles.numVertices(), 0.0);
  for (const auto& face : triangles.faces)
    for (size_t i = 0; i < face.size(); ++i) {
      const Eigen::Vector3d& p = triangles.vertices[face[i]];
      const Eigen::Vector3d a = triangles.vertices[face[(i + 1) % face.size()]] - p;
      const Eigen::Vector3d b = triangles.vertices[face[(i + face.size() - 1) % face.size()]] - p;
      angleSum[face[i]] += std::atan2(a.cross(b).norm(), a.dot(b));
    }
  double total = 0;
  for (int v = 0; v < topology.numVertices(); ++v)
    if (!topology.isBoundaryVertex(v)) total += std::abs(2 * M_PI - angleSum[v]);
  return total;
}

std::vector<Eigen::Vector2d> conformalParameterization(const PolygonMesh& triangles, const std::string& file,
                                                       double maxFoldedFraction) {
  return parameterizeDisk(triangles, file, ParameterizationMethod::Lscm, maxFoldedFraction);
}

std::vector<Eigen::Vector2d> parameterizeDisk(const PolygonMesh& triangles, const std::string& file,
                                              ParameterizationMethod method, double maxFoldedFraction,
                                              ParameterizationQuality* quality) {
  const MeshTopology topology(triangles, file);
  const auto loops = topology.boundaryLoops();
  if (topology.numComponents() != 1 || loops.size() != 1 || topology.eulerCharacteristic() != 1) {
    std::ostringstream why;
    why << "a parameterization needs a connected disk-like surface (one boundary loop, Euler "
           "characteristic 1); this one has "
        << topology.numComponents() << " component(s), " << loops.size() << " boundary loop(s), Euler characteristic "
        << topology.eulerCharacteristic();
    throw InputError(file, why.str());
  }
  Mesh mesh;
  std::vector<VertexIndex> handle(triangles.numVertices());
  for (int v = 0; v < triangles.numVertices(); ++v) {
    const Eigen::Vector3d& p = triangles.vertices[v];
    handle[v] = mesh.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z()));
  }
  for (int f = 0; f < triangles.numFaces(); ++f) {
    const auto& face = triangles.faces[f];
    if (face.size() != 3) throw InputError(file, "face " + std::to_string(f) + " is not a triangle");
    if (mesh.add_face(handle[face[0]], handle[face[1]], handle[face[2]]) == Mesh::null_face())
      throw InputError(file, "triangle " + std::to_string(f) + " makes the surface non-manifold");
  }
  namespace SMP = CGAL::Surface_mesh_parameterization;
  const auto border = CGAL::Polygon_mesh_processing::longest_border(mesh).first;
  auto uvMap = mesh.add_property_map<VertexIndex, Kernel::Point_2>("v:uv").first;
  // CGAL's default solver is Eigen's simplicial LDLT; CHOLMOD's supernodal Cholesky of the same
  // symmetric (lower-triangle) normal equations is several times faster on large surfaces.
  using Solver = CGAL::Eigen_solver_traits<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>>>;
  using Lscm = SMP::LSCM_parameterizer_3<Mesh, SMP::Two_vertices_parameterizer_3<Mesh>, Solver>;
  const SMP::Error_code status = method == ParameterizationMethod::Arap
                                     ? SMP::parameterize(mesh, SMP::ARAP_parameterizer_3<Mesh>(), border, uvMap)
                                     : SMP::parameterize(mesh, Lscm(), border, uvMap);
  if (status != SMP::OK)
    throw InputError(file, std::string("the ") + toString(method) +
                               " parameterization failed: " + SMP::get_error_message(status));

  std::vector<Eigen::Vector2d> uv(triangles.numVertices());
  for (int v = 0; v < triangles.numVertices(); ++v) uv[v] = Eigen::Vector2d(uvMap[handle[v]].x(), uvMap[handle[v]].y());
  // Orientation, area scale and centre.
  double area3 = 0, area2 = 0;
  int folded = 0;
  for (const auto& face : triangles.faces) {
    const Eigen::Vector3d& a = triangles.vertices[face[0]];
    area3 += 0.5 * (triangles.vertices[face[1]] - a).cross(triangles.vertices[face[2]] - a).norm();
    const Eigen::Vector2d e1 = uv[face[1]] - uv[face[0]], e2 = uv[face[2]] - uv[face[0]];
    area2 += 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
  }
  if (!(std::abs(area2) > 0) || !std::isfinite(area2))
    throw InputError(file, std::string("the ") + toString(method) + " parameterization is degenerate");
  const double flip = area2 < 0 ? -1.0 : 1.0;
  const double scale = std::sqrt(area3 / std::abs(area2));
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (auto& p : uv) {
    p = scale * Eigen::Vector2d(p.x(), flip * p.y());
    centre += p;
  }
  centre /= static_cast<double>(uv.size());
  for (auto& p : uv) p -= centre;
  for (const auto& face : triangles.faces) {
    const Eigen::Vector2d e1 = uv[face[1]] - uv[face[0]], e2 = uv[face[2]] - uv[face[0]];
    folded += (e1.x() * e2.y() - e1.y() * e2.x()) <= 0;
  }
  if (quality) {
    quality->flippedTriangles = folded;
    quality->oneToOne = Lscm().is_one_to_one_mapping(mesh, border, uvMap);
  }
  if (folded > maxFoldedFraction * triangles.numFaces())
    throw InputError(file, std::string("the ") + toString(method) + " parameterization folds over in " +
                               std::to_string(folded) + " of " + std::to_string(triangles.numFaces()) + " triangles");
  return uv;
}

} // namespace dupin
