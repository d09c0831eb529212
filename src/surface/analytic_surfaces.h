#pragma once
/// Smooth analytic surface patches with triangle meshes whose vertices lie exactly on them, and
/// their exact normals and principal curvatures: reference surfaces for users (examples) and
/// oracles for tests. No CGAL.
///
/// Each patch is part of the zero set of an implicit function F and oriented by ∇F; mesh faces
/// are counter-clockwise about that normal. Principal curvatures follow the convention of
/// PrincipalCurvatures (positive where the surface bends toward the normal) and are computed from
/// the Hessian of F restricted to the tangent plane: k(v) = -vᵀ H v / |∇F| for unit tangents v.
#include "mesh/polygon_mesh.h"
#include "surface/curvature.h"

#include <Eigen/Core>

#include <functional>

namespace dupin {

/// An analytic surface patch. Lengths in mesh units, angles in radians.
class AnalyticSurface {
public:
  virtual ~AnalyticSurface() = default;

  /// The point of the patch with parameters (s, t) in [0, 1]²: s runs from the centre (or the
  /// first end) outward, t around (t = 0 and t = 1 coincide for closed patches).
  virtual Eigen::Vector3d point(double s, double t) const = 0;
  /// A triangle mesh of the patch with all vertices on the surface; `resolution` >= 1 is the
  /// number of edges along s (see the subclasses). Throws std::invalid_argument for resolution < 1.
  virtual PolygonMesh mesh(int resolution) const = 0;

  /// F(p): zero on the surface (for checking that points lie on it; not a distance).
  double implicitValue(const Eigen::Vector3d& p) const;
  /// Exact unit normal ∇F / |∇F| at a point p of the surface.
  Eigen::Vector3d normal(const Eigen::Vector3d& p) const;
  /// Exact principal curvatures and directions at a point p of the surface; umbilic when
  /// |k1 - k2| <= 1e-9 · max(|k1|, |k2|).
  PrincipalCurvatures curvatures(const Eigen::Vector3d& p) const;
  /// The largest |k1|, |k2| over point(s, t) on a 101 × 101 parameter grid: an estimate of the
  /// curvature bound, for discretization error estimates.
  double maxCurvature() const;

protected:
  /// F, ∇F and the Hessian of F at p.
  virtual double implicit(const Eigen::Vector3d& p, Eigen::Vector3d& gradient, Eigen::Matrix3d& hessian) const = 0;
};

/// The cap of the ellipsoid x²/a² + y²/b² + z²/c² = 1 around +z with polar angle θ <= capAngle in
/// the parametrization (a sin θ cos φ, b sin θ sin φ, c cos θ); capAngle = π is the closed
/// ellipsoid. Outward normal. point(s, t): θ = s · capAngle, φ = 2π t.
class EllipsoidCap final : public AnalyticSurface {
public:
  /// Throws std::invalid_argument unless a, b, c > 0 and 0 < capAngle <= π.
  EllipsoidCap(double a, double b, double c, double capAngle);
  Eigen::Vector3d point(double s, double t) const override;
  /// capAngle < π: the triangulated unit disk (planarDisk() with `resolution` rings) mapped by
  /// (ρ, φ) -> θ = ρ · capAngle; capAngle = π: a geodesic icosahedron with `resolution` edges per
  /// icosahedron edge, projected radially to the unit sphere and scaled by (a, b, c).
  PolygonMesh mesh(int resolution) const override;

protected:
  double implicit(const Eigen::Vector3d& p, Eigen::Vector3d& gradient, Eigen::Matrix3d& hessian) const override;

private:
  double a_, b_, c_, capAngle_;
};

/// The hyperbolic paraboloid z = (x²/a² − y²/b²) / 2 over the disk x² + y² <= radius², with the
/// upward normal (positive z component). At the saddle (origin): k1 = 1/a² along x, k2 = −1/b²
/// along y. point(s, t): (x, y) = s · radius · (cos 2πt, sin 2πt).
class HyperbolicParaboloid final : public AnalyticSurface {
public:
  /// Throws std::invalid_argument unless a, b, radius > 0.
  HyperbolicParaboloid(double a, double b, double radius);
  Eigen::Vector3d point(double s, double t) const override;
  /// The disk of planarDisk(radius, resolution) lifted to the graph.
  PolygonMesh mesh(int resolution) const override;

protected:
  double implicit(const Eigen::Vector3d& p, Eigen::Vector3d& gradient, Eigen::Matrix3d& hessian) const override;

private:
  double a_, b_, radius_;
};

/// The surface of revolution about the z axis with radius ρ = r(z) > 0 for z in [zBegin, zEnd],
/// swept over the azimuth φ in [0, sweep] (from +x toward +y); normal pointing away from the
/// axis. point(s, t): z = zBegin + s (zEnd − zBegin), φ = t · sweep.
class SurfaceOfRevolution final : public AnalyticSurface {
public:
  /// The profile r with its first and second derivatives. Throws std::invalid_argument unless
  /// zBegin < zEnd, 0 < sweep <= 2π and r(z) > 0 at both ends and the middle.
  SurfaceOfRevolution(std::function<double(double)> r, std::function<double(double)> dr,
                      std::function<double(double)> ddr, double zBegin, double zEnd, double sweep);
  /// The cylinder of radius `radius` over z in [0, height]: k = 0 along the axis, −1/radius
  /// along the circle.
  static SurfaceOfRevolution cylinder(double radius, double height, double sweep);
  /// The catenoid r(z) = c cosh(z / c) over z in [zBegin, zEnd] (a minimal surface: k1 = −k2).
  static SurfaceOfRevolution catenoid(double c, double zBegin, double zEnd, double sweep);

  Eigen::Vector3d point(double s, double t) const override;
  /// A grid of `resolution` rows along z and about resolution · sweep · r̄ / (zEnd − zBegin)
  /// columns (at least 3; r̄ the mean radius) so that the quads are near squares, each split into
  /// two triangles; closed around the axis when sweep = 2π (two boundary loops).
  PolygonMesh mesh(int resolution) const override;

protected:
  double implicit(const Eigen::Vector3d& p, Eigen::Vector3d& gradient, Eigen::Matrix3d& hessian) const override;

private:
  std::function<double(double)> r_, dr_, ddr_;
  double zBegin_, zEnd_, sweep_;
};

/// The disk of radius `radius` in the plane z = 0 (normal +z), triangulated in `rings` concentric
/// rings: ring k has 6k vertices at radius k · radius / rings (1 + 3 rings (rings + 1) vertices,
/// near-equilateral triangles). The boundary is the regular (6 · rings)-gon inscribed in the
/// circle. Throws std::invalid_argument unless radius > 0 and rings >= 1.
PolygonMesh planarDisk(double radius, int rings);

} // namespace dupin
