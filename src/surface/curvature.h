#pragma once
/// Principal curvatures and directions of a triangle mesh per vertex, from the Monge form of a
/// polynomial (jet) fitted by least squares to a vertex neighbourhood (Cazals & Pouget, "Estimating
/// differential quantities using polynomial fitting of osculating jets", SGP 2003; CGAL's
/// Monge_via_jet_fitting, used inside curvature.cpp only).
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dupin {

/// Principal curvatures at a surface point with unit normal `normal`.
/// Sign convention: a normal curvature is positive where the surface bends toward the normal (the
/// surface is z = (k1 x² + k2 y²) / 2 + O(3) in the frame (d1, d2, normal)); a sphere of radius R
/// with outward normals has k1 = k2 = -1/R. k1 >= k2; (d1, d2, normal) is a right-handed
/// orthonormal frame. At umbilics d1 and d2 are arbitrary.
struct PrincipalCurvatures {
  double k1 = 0.0;                               ///< maximal principal curvature, 1 / mesh units
  double k2 = 0.0;                               ///< minimal principal curvature, 1 / mesh units
  Eigen::Vector3d d1 = Eigen::Vector3d::UnitX(); ///< unit direction of k1
  Eigen::Vector3d d2 = Eigen::Vector3d::UnitY(); ///< unit direction of k2, normal × d1
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  bool umbilic = false; ///< |k1 - k2| <= umbilicTolerance · max(|k1|, |k2|, 1 / diagonal)
  /// False if no jet could be fitted at this vertex (too few neighbours within maxRings rings, a
  /// degenerate neighbourhood, or a vertex used by no face): then k1 = k2 = 0, umbilic = false and
  /// normal is the vertex normal (zero for a vertex without faces).
  bool fitted = true;
};

/// Options of principalCurvatures().
struct CurvatureOptions {
  /// Neighbourhood of a vertex: the vertices within `rings` steps through shared faces (the
  /// 2-ring by default), the vertex itself first.
  int rings = 2;
  /// Grow the neighbourhood ring by ring beyond `rings` until it has at least this many points
  /// (and at least the (d + 1)(d + 2) / 2 coefficients of a jet of degree d), up to maxRings.
  int minPoints = 6;
  int maxRings = 5;
  /// Degree d of the fitted jet, 2 to 4. Degree 2 is exact for quadrics through the vertex;
  /// higher degrees need larger neighbourhoods and are more sensitive to noise.
  int jetDegree = 2;
  /// Relative tolerance of the umbilic test (see PrincipalCurvatures::umbilic). The default
  /// accepts the scatter of a degree-2 fit on moderately fine meshes of a sphere.
  double umbilicTolerance = 0.05;

  /// Empty if usable, else the reason (e.g. "jetDegree must be 2, 3 or 4, got 5").
  std::string validate() const;
};

/// Principal curvatures at every vertex of a mesh (polygons are allowed; neighbourhoods follow
/// shared faces). The jet's normal is oriented like the area-weighted vertex normal
/// (vertexNormals(), i.e. by the faces' counter-clockwise order). Results are in vertex order.
/// Throws InputError (empty file name) for a mesh without faces, NaN/Inf coordinates or invalid
/// face indices, and std::invalid_argument for invalid options.
std::vector<PrincipalCurvatures> principalCurvatures(const PolygonMesh& mesh,
                                                     const CurvatureOptions& options = CurvatureOptions());

} // namespace dupin
