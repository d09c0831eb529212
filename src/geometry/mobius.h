#pragma once
/// Möbius transformations of 3-space: inversion in a sphere. Inversions map spheres and planes to
/// spheres and planes and circles and lines to circles and lines, so they map circular nets to
/// circular nets and Dupin cyclides to Dupin cyclides (GEOMETRY.md, "Exact oracle nets").
#include <Eigen/Core>

namespace dupin {

/// Inversion of the point `x` in the sphere with centre `centre` and radius `radius`:
/// x ↦ c + r² (x − c) / ‖x − c‖². Points on the sphere are fixed; the map is an involution and
/// reverses orientation. Units: those of the input (metres in dupin).
/// Throws std::invalid_argument if `x == centre` (its image is the point at infinity), if the
/// radius is not positive and finite, or if the image overflows.
Eigen::Vector3d invertPoint(const Eigen::Vector3d& x, const Eigen::Vector3d& centre, double radius);

/// A sphere inversion as a value: the map x ↦ c + r² (x − c) / ‖x − c‖².
struct SphereInversion {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(); ///< centre c of the inversion sphere, m
  double radius = 1.0;                              ///< radius r of the inversion sphere, m; > 0

  /// Image of a point; see invertPoint() for the exceptions.
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return invertPoint(x, centre, radius); }

  /// Differential at `x`: (r² / ‖x − c‖²) (I − 2 d dᵀ) with d = (x − c) / ‖x − c‖, a scaled
  /// reflection (determinant < 0). Throws std::invalid_argument if `x == centre`.
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& x) const;

  /// Direction of the image of the tangent vector `v` at `x`: v − 2 ⟨d, v⟩ d (the reflection
  /// part of the differential, so lengths are kept and unit frames stay unit frames; angles are
  /// kept, orientation is reversed). Throws std::invalid_argument if `x == centre`.
  Eigen::Vector3d mapDirection(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const;
};

} // namespace dupin
