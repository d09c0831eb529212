#pragma once
/// Vertex normals of a polygon mesh from its oriented faces.
#include "mesh/polygon_mesh.h"

#include <vector>

namespace dupin {

/// Unit vertex normals: the normalized sum of the vector areas of the incident faces (for a
/// polygon, half the sum of p_i x p_{i+1}). Orientation follows the faces' vertex order
/// (counter-clockwise = normal toward the viewer). Zero vector for vertices without faces.
std::vector<Eigen::Vector3d> vertexNormals(const PolygonMesh& mesh);

/// Vector area of one face: its unit normal times its (projected) area.
Eigen::Vector3d faceVectorArea(const PolygonMesh& mesh, int face);

} // namespace dupin
