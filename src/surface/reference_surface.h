#pragma once
/// Reference surfaces Φ: what a CAS is fitted to (paper §2.1, f_prox). dupin's own interface;
/// the triangle-mesh implementation uses CGAL inside one translation unit.
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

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
  /// π(x) given an earlier result for a nearby point (e.g. the same vertex one iteration ago):
  /// the same point, found faster (the search is pruned by the distance to the hint). The default
  /// ignores the hint.
  virtual SurfacePoint closestPoint(const Eigen::Vector3d& x, const SurfacePoint& hint) const {
    (void)hint;
    return closestPoint(x);
  }
  /// Whether Φ has a boundary.
  virtual bool hasBoundary() const = 0;
  /// π∂(x): the closest point of ∂Φ with the boundary tangent. Requires hasBoundary().
  virtual BoundaryPoint closestBoundaryPoint(const Eigen::Vector3d& x) const = 0;
  /// Bounding-box diagonal of Φ (mesh units).
  virtual double diagonal() const = 0;

  /// A triangle mesh as Φ (OBJ/OFF/PLY/STL; polygons are triangulated): CGAL AABB tree for π,
  /// the boundary polylines for π∂, normals interpolated from area-weighted vertex normals.
  /// Throws InputError naming `file` for empty, non-finite or degenerate input.
  /// Details: triangles as triangulateFaces() (SurfacePoint::face indexes them); faces of an
  /// inconsistently oriented component are flipped to agree with its first face; triangles
  /// without area take no part in the queries. ∂Φ is made of the edges used by one face; its
  /// tangent runs with Φ on the left (counter-clockwise about the normal), is the bisector of the
  /// two edges at a boundary vertex and is interpolated linearly (then normalized) along an edge.
  static std::unique_ptr<ReferenceSurface> fromMesh(const PolygonMesh& mesh, const std::string& file = "");
  /// Reads the file (readMesh(), or readStl() for .stl) and calls fromMesh.
  static std::unique_ptr<ReferenceSurface> read(const std::string& path);
};

/// The triangles that SurfacePoint::face indexes: each face with k >= 3 vertices becomes the k − 2
/// triangles (f0, f_i, f_i+1) of a fan from its first vertex (right for the convex, planar or
/// nearly planar polygons dupin writes), consecutive and in face order. `sourceFace`, if given,
/// receives the face of each triangle. Throws InputError (empty file name) for faces with fewer
/// than 3 vertices or out-of-range indices.
PolygonMesh triangulateFaces(const PolygonMesh& mesh, std::vector<int>* sourceFace = nullptr);

/// Reads an STL file (ASCII or binary; binary when the size is 84 + 50 n for the facet count n in
/// the header, whatever the first bytes say) as a triangle mesh, merging corners with identical
/// coordinates into one vertex so that the mesh is connected (STL stores every triangle on its
/// own). Facet normals are ignored; orientation follows the corner order. Throws InputError naming
/// `name` for malformed or truncated data (with the line or facet number) and NaN/Inf.
PolygonMesh readStl(std::istream& in, const std::string& name);

/// Reads a surface file as a mesh: readMesh() for OBJ/OFF/PLY, readStl() for .stl.
PolygonMesh readSurfaceMesh(const std::string& path);

} // namespace dupin
