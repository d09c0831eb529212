#pragma once
/// Miquel closure of a combinatorial cube of circles (GEOMETRY.md, "3D cyclidic structures").
#include "geometry/circle.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace dupin {

namespace detail {
template <class T>
Eigen::Matrix<T, 3, 1> invertUnitSphere(const Eigen::Matrix<T, 3, 1>& x) {
  return x / x.squaredNorm();
}
} // namespace detail

/// Given seven vertices of a combinatorial cube whose three faces through p000 are circular,
/// returns the eighth vertex p111 that makes the other three faces circular (Miquel's theorem).
/// Closed form: invert in the unit sphere centred at p000, where the three faces through p000
/// become three coplanar lines; p111' is the second intersection of the circles
/// (p100', p110', p101') and (p010', p110', p011'), i.e. the mirror image of p110' in the line
/// through their centres; invert back. Templated so that ceres::Jet gives exact derivatives.
/// Degenerate configurations give non-finite results (see miquelPoint for a checked version).
template <class T>
Eigen::Matrix<T, 3, 1> miquelPointT(const Eigen::Matrix<T, 3, 1>& p000, const Eigen::Matrix<T, 3, 1>& p100,
                                    const Eigen::Matrix<T, 3, 1>& p010, const Eigen::Matrix<T, 3, 1>& p110,
                                    const Eigen::Matrix<T, 3, 1>& p101, const Eigen::Matrix<T, 3, 1>& p011) {
  using V = Eigen::Matrix<T, 3, 1>;
  const V q100 = detail::invertUnitSphere<T>(p100 - p000), q010 = detail::invertUnitSphere<T>(p010 - p000);
  const V q110 = detail::invertUnitSphere<T>(p110 - p000), q101 = detail::invertUnitSphere<T>(p101 - p000);
  const V q011 = detail::invertUnitSphere<T>(p011 - p000);
  const V c1 = circumcentreT<T>(q100, q110, q101);
  const V c2 = circumcentreT<T>(q010, q110, q011);
  const V axis = c2 - c1;
  const V foot = c1 + ((q110 - c1).dot(axis) / axis.squaredNorm()) * axis;
  const V q111 = T(2) * foot - q110;
  return p000 + detail::invertUnitSphere<T>(q111);
}

/// Checked double version of miquelPointT; p001 is not needed by the construction but completes
/// the cube. Throws std::domain_error for degenerate configurations.
Eigen::Vector3d miquelPoint(const Eigen::Vector3d& p000, const Eigen::Vector3d& p100, const Eigen::Vector3d& p010,
                            const Eigen::Vector3d& p001, const Eigen::Vector3d& p110, const Eigen::Vector3d& p101,
                            const Eigen::Vector3d& p011);

} // namespace dupin
