#pragma once
/// The analytic surface that generateCircularNet() samples, for tests: the torus or sphere of the
/// spec (spherical domes included) followed by its inversions, with exact normals and projection,
/// computed from the formulas of circular_nets.h and not from the library's generator.
#include "mesh/circular_nets.h"

#include <Eigen/Core>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace dupin::test {

class GeneratedSurface {
public:
  /// Torus, Cyclide, Sphere, or a Dome with height == radius (a spherical cap); throws otherwise.
  explicit GeneratedSurface(const CircularNetSpec& spec) {
    switch (spec.kind) {
    case CircularNetKind::Torus:
    case CircularNetKind::Cyclide:
      torus_ = true;
      majorRadius_ = spec.torus.majorRadius;
      minorRadius_ = spec.torus.minorRadius;
      if (spec.kind == CircularNetKind::Cyclide) inversions_.push_back(spec.cyclide.mobius);
      break;
    case CircularNetKind::Sphere:
      sphereRadius_ = spec.sphere.radius;
      break;
    case CircularNetKind::Dome:
      if (spec.dome.height != spec.dome.radius) throw std::invalid_argument("GeneratedSurface: ellipsoidal dome");
      sphereRadius_ = spec.dome.radius;
      break;
    default:
      throw std::invalid_argument("GeneratedSurface: not a Dupin cyclide");
    }
    if (spec.inversion) inversions_.push_back(*spec.inversion);
  }

  /// The unit normal at a point p of the surface: the outward normal of the torus (away from the
  /// tube's centre line) or sphere, carried through the inversions by their differentials.
  Eigen::Vector3d normal(const Eigen::Vector3d& p) const {
    const std::vector<Eigen::Vector3d> x = preimages(p);
    Eigen::Vector3d n = baseNormal(x[0]);
    for (size_t i = 0; i < inversions_.size(); ++i) n = reflect(inversions_[i], x[i], n);
    return n.normalized();
  }

  /// Distance of p from the surface, to second order: |p - M(proj(M^-1 p))| with proj the exact
  /// closest point on the torus or sphere (M the chain of inversions).
  double distance(const Eigen::Vector3d& p) const {
    Eigen::Vector3d q = baseProject(preimages(p)[0]);
    for (const SphereInversion& inv : inversions_) q = invert(inv, q);
    return (q - p).norm();
  }

private:
  static Eigen::Vector3d invert(const SphereInversion& inv, const Eigen::Vector3d& x) {
    const Eigen::Vector3d d = x - inv.centre;
    return inv.centre + (inv.radius * inv.radius / d.squaredNorm()) * d;
  }
  /// Image direction of t at x (the reflection part of the inversion's differential).
  static Eigen::Vector3d reflect(const SphereInversion& inv, const Eigen::Vector3d& x, const Eigen::Vector3d& t) {
    const Eigen::Vector3d u = (x - inv.centre).normalized();
    return t - 2.0 * u.dot(t) * u;
  }
  /// x[0] on the torus or sphere, x[i + 1] = inversions_[i](x[i]), x.back() = p.
  std::vector<Eigen::Vector3d> preimages(const Eigen::Vector3d& p) const {
    std::vector<Eigen::Vector3d> x(inversions_.size() + 1);
    x.back() = p;
    for (size_t i = inversions_.size(); i-- > 0;) x[i] = invert(inversions_[i], x[i + 1]); // involutions
    return x;
  }
  Eigen::Vector3d coreCircle(const Eigen::Vector3d& x) const {
    const double rho = std::hypot(x.x(), x.y());
    return Eigen::Vector3d(majorRadius_ * x.x() / rho, majorRadius_ * x.y() / rho, 0.0);
  }
  Eigen::Vector3d baseNormal(const Eigen::Vector3d& x) const {
    return torus_ ? Eigen::Vector3d((x - coreCircle(x)).normalized()) : Eigen::Vector3d(x.normalized());
  }
  Eigen::Vector3d baseProject(const Eigen::Vector3d& x) const {
    if (torus_) {
      const Eigen::Vector3d c = coreCircle(x);
      return c + minorRadius_ * (x - c).normalized();
    }
    return sphereRadius_ * x.normalized();
  }

  bool torus_ = false;
  double majorRadius_ = 0, minorRadius_ = 0, sphereRadius_ = 0;
  std::vector<SphereInversion> inversions_; ///< applied in this order to the base surface
};

} // namespace dupin::test
