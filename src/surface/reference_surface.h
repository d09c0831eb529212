#pragma once
/// Reference surfaces Φ: what a CAS is fitted to (paper §2.1, f_prox). dupin's own interface;
/// the triangle-mesh implementation uses CGAL inside one translation unit.
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <memory>
#include <string>

namespace dupin {

/// A point of Φ with its unit normal (interpolated, oriented like the mesh faces) — the tangent
/// plane T_π(v) of f_prox.
struct SurfacePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  int face = -1; ///< triangle index, or -1 for analytic surfaces
};

/// A point of the boundary ∂Φ with the unit tangent of the boundary curve there (T_π∂(v)).
struct BoundaryPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();
};

/// Closest-point queries on a reference surface. Thread-safe for concurrent const queries.
class ReferenceSurface {
public:
  virtual ~ReferenceSurface() = default;
  /// π(x): the closest point of Φ and the tangent plane there.
  virtual SurfacePoint closestPoint(const Eigen::Vector3d& x) const = 0;
  /// Whether Φ has a boundary.
  virtual bool hasBoundary() const = 0;
  /// π∂(x): the closest point of ∂Φ with the boundary tangent. Requires hasBoundary().
  virtual BoundaryPoint closestBoundaryPoint(const Eigen::Vector3d& x) const = 0;
  /// Bounding-box diagonal of Φ (mesh units).
  virtual double diagonal() const = 0;

  /// A triangle mesh as Φ (OBJ/OFF/PLY/STL; polygons are triangulated): CGAL AABB tree for π,
  /// the boundary polylines for π∂, normals interpolated from area-weighted vertex normals.
  /// Throws InputError naming `file` for empty, non-finite or degenerate input.
  static std::unique_ptr<ReferenceSurface> fromMesh(const PolygonMesh& mesh, const std::string& file = "");
  /// Reads the file and calls fromMesh.
  static std::unique_ptr<ReferenceSurface> read(const std::string& path);
};

} // namespace dupin
