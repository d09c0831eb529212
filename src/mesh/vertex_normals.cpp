#include "mesh/vertex_normals.h"

#include <Eigen/Geometry>

namespace dupin {

Eigen::Vector3d faceVectorArea(const PolygonMesh& mesh, int face) {
  const auto& f = mesh.faces[face];
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  const Eigen::Vector3d& o = mesh.vertices[f[0]];
  for (size_t i = 1; i + 1 < f.size(); ++i) a += (mesh.vertices[f[i]] - o).cross(mesh.vertices[f[i + 1]] - o);
  return 0.5 * a;
}

std::vector<Eigen::Vector3d> vertexNormals(const PolygonMesh& mesh) {
  std::vector<Eigen::Vector3d> n(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3d a = faceVectorArea(mesh, f);
    for (int v : mesh.faces[f]) n[v] += a;
  }
  for (auto& x : n) {
    const double len = x.norm();
    if (len > 0) x /= len;
  }
  return n;
}

} // namespace dupin
