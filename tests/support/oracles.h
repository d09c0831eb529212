#pragma once
/// Analytic oracles for tests: torus patches and their Möbius images with exact tangents.
#include "geometry/cyclide_patch.h"
#include "geometry/reflection.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>

namespace dupin::test {

/// A torus about z with major radius R and tube radius r, parametrized by azimuth th and tube
/// angle ph, optionally followed by the inversion in the sphere (centre, radius).
struct TorusOracle {
  double R = 3.0, r = 1.0;
  bool invert = false;
  Eigen::Vector3d centre = Eigen::Vector3d(0.7, -2.0, 5.0);
  double radius = 4.0;

  Eigen::Vector3d torus(double th, double ph) const {
    return {(R + r * std::cos(ph)) * std::cos(th), (R + r * std::cos(ph)) * std::sin(th), r * std::sin(ph)};
  }
  Eigen::Vector3d point(double th, double ph) const { return map(torus(th, ph)); }
  Eigen::Vector3d map(const Eigen::Vector3d& x) const {
    if (!invert) return x;
    return centre + radius * radius * (x - centre) / (x - centre).squaredNorm();
  }
  /// Unit tangent of the image of direction t at torus point x (the inversion's differential is a
  /// reflection times a scale).
  Eigen::Vector3d mapDirection(const Eigen::Vector3d& x, const Eigen::Vector3d& t) const {
    if (!invert) return t.normalized();
    const Eigen::Vector3d u = (x - centre).normalized();
    return (t - 2 * u.dot(t) * u).normalized();
  }
  /// Unit tangent along the parallel (increasing th) and the meridian (increasing ph).
  Eigen::Vector3d dTh(double th, double ph) const {
    return mapDirection(torus(th, ph), Eigen::Vector3d(-std::sin(th), std::cos(th), 0));
  }
  Eigen::Vector3d dPh(double th, double ph) const {
    return mapDirection(torus(th, ph),
                        Eigen::Vector3d(-std::sin(ph) * std::cos(th), -std::sin(ph) * std::sin(th), std::cos(ph)));
  }
  /// Distance-like residual of a point from the surface: | |(rho - R, z)| - r | after undoing the map.
  double residual(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d x = map(p); // the inversion is an involution
    return std::abs(std::hypot(std::hypot(x.x(), x.y()) - R, x.z()) - r);
  }
};

/// Largest distance of points[k] from the circle through points[0], points[1], points[2], computed
/// here independently of the library (centre from the perpendicular-bisector equations).
template <class Container>
double maxDistanceFromCircle(const Container& pts) {
  const Eigen::Vector3d a = pts[0], b = pts[1], c = pts[2];
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double span = std::max((b - a).norm(), (c - a).norm());
  if (n.norm() <= 1e-9 * span * span) { // collinear: a straight line is the limit of a circle
    const Eigen::Vector3d dir = ((b - a).norm() > (c - a).norm() ? b - a : c - a).normalized();
    double worst = 0;
    for (const auto& p : pts) worst = std::max(worst, ((p - a) - (p - a).dot(dir) * dir).norm());
    return worst;
  }
  Eigen::Matrix3d m;
  m.row(0) = (b - a).transpose();
  m.row(1) = (c - a).transpose();
  m.row(2) = n.transpose();
  const Eigen::Vector3d rhs(0.5 * (b - a).squaredNorm(), 0.5 * (c - a).squaredNorm(), 0.0);
  const Eigen::Vector3d centre = a + m.fullPivLu().solve(rhs);
  const double radius = (a - centre).norm();
  const Eigen::Vector3d nn = n.normalized();
  double worst = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = p - centre;
    const double h = q.dot(nn);
    worst = std::max(worst, std::hypot(h, (q - h * nn).norm() - radius));
  }
  return worst;
}

/// Distance from x to a patch: Gauss-Newton on |f(u, v) - x|^2 from (u, v) (independent of the
/// library's evaluation order; converges quadratically near the patch).
inline double distanceToPatch(const CyclidePatch& p, const Eigen::Vector3d& x, double u, double v) {
  for (int it = 0; it < 60; ++it) {
    Eigen::Vector3d y, fu, fv;
    p.evaluate(u, v, &y, &fu, &fv);
    Eigen::Matrix<double, 3, 2> j;
    j << fu, fv;
    const Eigen::Vector2d step = (j.transpose() * j).ldlt().solve(j.transpose() * (x - y));
    u += step[0];
    v += step[1];
    if (step.norm() < 1e-15) break;
  }
  return (p.point(u, v) - x).norm();
}

} // namespace dupin::test
