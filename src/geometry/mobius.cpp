#include "geometry/mobius.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dupin {

namespace {

void checkRadius(double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("sphere inversion: radius must be positive and finite, got " + std::to_string(radius));
}

/// Unit direction from the centre to x; throws if x is the centre.
Eigen::Vector3d directionFromCentre(const Eigen::Vector3d& x, const Eigen::Vector3d& centre) {
  const Eigen::Vector3d d = x - centre;
  const double norm = d.norm();
  if (!(norm > 0.0)) throw std::invalid_argument("sphere inversion: the point is the centre of inversion");
  return d / norm;
}

} // namespace

Eigen::Vector3d invertPoint(const Eigen::Vector3d& x, const Eigen::Vector3d& centre, double radius) {
  checkRadius(radius);
  const Eigen::Vector3d d = x - centre;
  const double squaredNorm = d.squaredNorm();
  if (!(squaredNorm > 0.0)) throw std::invalid_argument("sphere inversion: the point is the centre of inversion");
  // Scale by (r/|d|)² written as a product of two ratios so that moderately large or small inputs
  // do not overflow in r² or |d|² alone.
  const double ratio = radius / std::sqrt(squaredNorm);
  const Eigen::Vector3d image = centre + (ratio * ratio) * d;
  if (!image.allFinite()) throw std::invalid_argument("sphere inversion: the image of the point is not finite");
  return image;
}

Eigen::Matrix3d SphereInversion::jacobian(const Eigen::Vector3d& x) const {
  checkRadius(radius);
  const Eigen::Vector3d d = directionFromCentre(x, centre);
  const double scale = radius * radius / (x - centre).squaredNorm();
  return scale * (Eigen::Matrix3d::Identity() - 2.0 * d * d.transpose());
}

Eigen::Vector3d SphereInversion::mapDirection(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const {
  const Eigen::Vector3d d = directionFromCentre(x, centre);
  return v - 2.0 * d.dot(v) * d;
}

} // namespace dupin
