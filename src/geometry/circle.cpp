#include "geometry/circle.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace dupin {

double Circle::distance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = p - centre;
  const double h = q.dot(normal);
  const double rho = (q - h * normal).norm();
  return std::hypot(h, rho - radius);
}

std::optional<Circle> circumcircle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d u = b - a, v = c - a;
  const Eigen::Vector3d w = u.cross(v);
  const double w2 = w.squaredNorm();
  const double longest2 = std::max({u.squaredNorm(), v.squaredNorm(), (c - b).squaredNorm()});
  // Nearly collinear (sin of the flattest angle below ~1e-10): the fitted circle is ill-conditioned
  // and indistinguishable from the line at these scales; treat it as the straight limit.
  if (!(longest2 > 0.0) || w2 <= 1e-20 * longest2 * longest2) return std::nullopt;
  Circle circle;
  circle.centre = circumcentreT<double>(a, b, c);
  circle.radius = (circle.centre - a).norm();
  circle.normal = w / std::sqrt(w2);
  return circle;
}

double distanceFromCircleThrough(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                 const Eigen::Vector3d& d) {
  if (auto circle = circumcircle(a, b, c)) return circle->distance(d);
  // Straight-line limit: distance from the line through the two points farthest apart.
  Eigen::Vector3d p = a, q = b;
  if ((c - a).squaredNorm() > (q - p).squaredNorm()) q = c;
  if ((c - b).squaredNorm() > (q - p).squaredNorm()) {
    p = b;
    q = c;
  }
  const Eigen::Vector3d dir = q - p;
  const double len2 = dir.squaredNorm();
  if (!(len2 > 0.0)) return (d - p).norm();
  const Eigen::Vector3d r = d - p;
  return (r - (r.dot(dir) / len2) * dir).norm();
}

double concyclicityResidual(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& d) {
  return std::max({distanceFromCircleThrough(b, c, d, a), distanceFromCircleThrough(a, c, d, b),
                   distanceFromCircleThrough(a, b, d, c), distanceFromCircleThrough(a, b, c, d)});
}

double normalCurvature(const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Eigen::Vector3d& nv) {
  const Eigen::Vector3d c = w - v;
  return 2.0 * c.dot(nv) / c.squaredNorm();
}

double inverseRadius(const Eigen::Vector3d& u, const Eigen::Vector3d& v, const Eigen::Vector3d& auv) {
  const Eigen::Vector3d c = u - v;
  return 2.0 * auv.cross(c).norm() / (auv.norm() * c.squaredNorm());
}

} // namespace dupin
