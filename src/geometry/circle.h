#pragma once
/// Circles through points, concyclicity of four points, and the curvature expressions of the paper.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>

namespace dupin {

/// A circle in space: centre, unit normal of its plane, radius.
struct Circle {
  Eigen::Vector3d centre;
  Eigen::Vector3d normal;
  double radius = 0.0;
  /// Euclidean distance from a point to the circle (as a curve in space).
  double distance(const Eigen::Vector3d& p) const;
};

/// Centre of the circle through three points, a + ((|u|^2 v - |v|^2 u) x w) / (2 |w|^2) with u = b - a,
/// v = c - a, w = u x v; any scalar type (double or ceres::Jet, for exact derivatives). No check:
/// collinear points give non-finite values (circumcircle() checks).
template <class T>
Eigen::Matrix<T, 3, 1> circumcentreT(const Eigen::Matrix<T, 3, 1>& a, const Eigen::Matrix<T, 3, 1>& b,
                                     const Eigen::Matrix<T, 3, 1>& c) {
  const Eigen::Matrix<T, 3, 1> u = b - a, v = c - a;
  const Eigen::Matrix<T, 3, 1> w = u.cross(v);
  return a + (u.squaredNorm() * v - v.squaredNorm() * u).cross(w) / (T(2) * w.squaredNorm());
}

/// The circle through three points; std::nullopt when they are (nearly) collinear — twice the
/// triangle's area below 1e-10 times its longest edge squared, where a fitted circle would be
/// ill-conditioned and the straight line is the right limit — or two coincide.
std::optional<Circle> circumcircle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Distance of `d` from the circle through a, b, c; for collinear a, b, c from the line through
/// them (the straight-line limit of a circle); for coincident points from the point.
double distanceFromCircleThrough(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                 const Eigen::Vector3d& d);

/// Concyclicity residual of four points (a quad's circularity): the largest distance of one of
/// them from the circle through the other three. 0 iff concyclic (or collinear). Same unit as
/// the coordinates; divide by a reference length (e.g. the bounding-box diagonal) for relative values.
double concyclicityResidual(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& d);

/// Normal curvature of the arc from v to w that is tangent at v to the plane with unit normal n_v:
/// kappa_n = 2 <(w - v) / |w - v|^2, n_v> (paper Lemma 3). Independent of the arc's tangent.
double normalCurvature(const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Eigen::Vector3d& nv);

/// The inverse radius of the arc from u to v with start tangent a_uv (not necessarily unit):
/// 2 |a_uv x (u - v)| / (|a_uv| |u - v|^2). The bracket of the paper's f_rad (§3) is
/// 1/r_i minus this value.
double inverseRadius(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& auv);

/// Residual of f_rad for one edge: 1/r_target - inverseRadius(u, v, a_uv).
inline double radiusResidual(double inverseTargetRadius, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& auv) {
  return inverseTargetRadius - inverseRadius(u, v, auv);
}

} // namespace dupin
