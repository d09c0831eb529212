#include "geometry/mobius.h"

#include "support/random.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace dupin {
namespace {

/// Distance of d from the circle through a, b, c (computed here, independent of library code).
double distanceFromCircle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                          const Eigen::Vector3d& d) {
  const Eigen::Vector3d u = b - a, v = c - a, w = u.cross(v);
  const Eigen::Vector3d centre =
      a + (u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u)) / (2 * w.squaredNorm());
  const double radius = (a - centre).norm();
  const Eigen::Vector3d normal = w.normalized();
  const Eigen::Vector3d offset = d - centre;
  const double height = offset.dot(normal);
  const double inPlane = (offset - height * normal).norm();
  return std::hypot(height, inPlane - radius);
}

/// The sphere through four points, from the linear system 2⟨x_i − x_0, m⟩ = ‖x_i‖² − ‖x_0‖².
std::pair<Eigen::Vector3d, double> sphereThrough(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Matrix3d a;
  Eigen::Vector3d rhs;
  for (int i = 1; i < 4; ++i) {
    a.row(i - 1) = 2.0 * (p[i] - p[0]).transpose();
    rhs(i - 1) = p[i].squaredNorm() - p[0].squaredNorm();
  }
  const Eigen::Vector3d centre = a.fullPivLu().solve(rhs);
  return {centre, (p[0] - centre).norm()};
}

SphereInversion randomInversion(test::Rng& rng) {
  return {rng.point(5.0), rng.uniform(0.5, 3.0)};
}

TEST(SphereInversion, IsAnInvolution) {
  test::Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const SphereInversion inversion = randomInversion(rng);
    const Eigen::Vector3d x = rng.point(10.0);
    const Eigen::Vector3d image = inversion.apply(x);
    EXPECT_LE((inversion.apply(image) - x).norm(), 1e-12 * (1.0 + x.norm())) << "trial " << trial;
  }
}

TEST(SphereInversion, MatchesTheFormula) {
  const Eigen::Vector3d c(1.0, 2.0, 3.0);
  // x − c = (2, 0, 0), r = 4: image c + 16 · (2, 0, 0) / 4 = c + (8, 0, 0).
  EXPECT_LE((invertPoint(Eigen::Vector3d(3.0, 2.0, 3.0), c, 4.0) - Eigen::Vector3d(9.0, 2.0, 3.0)).norm(), 1e-15);
}

TEST(SphereInversion, FixesTheInversionSphere) {
  test::Rng rng(12);
  for (int trial = 0; trial < 100; ++trial) {
    const SphereInversion inversion = randomInversion(rng);
    const Eigen::Vector3d x = inversion.centre + inversion.radius * rng.unitVector();
    EXPECT_LE((inversion.apply(x) - x).norm(), 1e-14 * (1.0 + x.norm()));
  }
}

TEST(SphereInversion, SwapsInsideAndOutside) {
  const SphereInversion inversion{Eigen::Vector3d(0.5, -1.0, 2.0), 2.0};
  const Eigen::Vector3d inside = inversion.centre + Eigen::Vector3d(0.3, 0.4, -0.5);
  EXPECT_GT((inversion.apply(inside) - inversion.centre).norm(), inversion.radius);
}

TEST(SphereInversion, MapsCirclesToCircles) {
  test::Rng rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    const SphereInversion inversion = randomInversion(rng);
    const Eigen::Vector3d centre = rng.point(4.0);
    const double radius = rng.uniform(0.5, 3.0);
    const Eigen::Matrix3d frame = rng.rotation();
    std::vector<Eigen::Vector3d> images;
    for (int k = 0; k < 4; ++k) {
      const double angle = rng.uniform(0.0, 6.283185307179586);
      const Eigen::Vector3d x = centre + radius * (std::cos(angle) * frame.col(0) + std::sin(angle) * frame.col(1));
      if ((x - inversion.centre).norm() < 0.1) break; // too close to the centre: skip this trial
      images.push_back(inversion.apply(x));
    }
    if (images.size() < 4) continue;
    double scale = 0.0;
    for (const auto& p : images) scale = std::max(scale, (p - images[0]).norm());
    EXPECT_LE(distanceFromCircle(images[0], images[1], images[2], images[3]), 1e-9 * scale) << "trial " << trial;
  }
}

TEST(SphereInversion, MapsSpheresToSpheres) {
  test::Rng rng(14);
  for (int trial = 0; trial < 100; ++trial) {
    const SphereInversion inversion = randomInversion(rng);
    const Eigen::Vector3d centre = rng.point(4.0);
    const double radius = rng.uniform(0.5, 3.0);
    const double power = (centre - inversion.centre).squaredNorm() - radius * radius;
    if (std::abs(power) < 0.5) continue; // the sphere (nearly) passes through the centre: its image is (nearly) a plane
    std::vector<Eigen::Vector3d> images;
    for (int k = 0; k < 8; ++k) images.push_back(inversion.apply(centre + radius * rng.unitVector()));
    // Closed form of the image sphere: centre c + r² (m − c) / p, radius r² s / |p|, p the power of c.
    const double r2 = inversion.radius * inversion.radius;
    const Eigen::Vector3d imageCentre = inversion.centre + r2 * (centre - inversion.centre) / power;
    const double imageRadius = r2 * radius / std::abs(power);
    const auto [fitCentre, fitRadius] = sphereThrough(images);
    const double tol = 1e-9 * (1.0 + imageRadius + imageCentre.norm());
    EXPECT_LE((fitCentre - imageCentre).norm(), tol) << "trial " << trial;
    EXPECT_NEAR(fitRadius, imageRadius, tol) << "trial " << trial;
    for (const auto& p : images) EXPECT_NEAR((p - imageCentre).norm(), imageRadius, tol) << "trial " << trial;
  }
}

TEST(SphereInversion, JacobianIsAScaledReflection) {
  test::Rng rng(15);
  for (int trial = 0; trial < 50; ++trial) {
    const SphereInversion inversion = randomInversion(rng);
    Eigen::Vector3d x = rng.point(5.0);
    if ((x - inversion.centre).norm() < 0.5) x += Eigen::Vector3d(2.0, 0.0, 0.0);
    const Eigen::Matrix3d jac = inversion.jacobian(x);
    const double h = 1e-6;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
      const Eigen::Vector3d central = (inversion.apply(x + h * e) - inversion.apply(x - h * e)) / (2 * h);
      EXPECT_LE((central - jac.col(axis)).norm(), 1e-6 * (1.0 + jac.norm())) << "trial " << trial;
    }
    EXPECT_LT(jac.determinant(), 0.0); // orientation reversing
    // Conformal: jac = s Q with Q orthogonal, and mapDirection applies Q.
    const double scale = std::cbrt(-jac.determinant());
    EXPECT_LE(((jac / scale).transpose() * (jac / scale) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    const Eigen::Vector3d v = rng.point(2.0);
    EXPECT_LE((inversion.mapDirection(x, v) - jac * v / scale).norm(), 1e-12 * (1.0 + v.norm()));
  }
}

TEST(SphereInversion, RejectsTheCentreAndBadRadii) {
  const Eigen::Vector3d c(1.0, 2.0, 3.0);
  EXPECT_THROW(invertPoint(c, c, 1.0), std::invalid_argument);
  EXPECT_THROW(invertPoint(Eigen::Vector3d::Zero(), c, 0.0), std::invalid_argument);
  EXPECT_THROW(invertPoint(Eigen::Vector3d::Zero(), c, -1.0), std::invalid_argument);
  EXPECT_THROW(invertPoint(Eigen::Vector3d::Zero(), c, std::nan("")), std::invalid_argument);
  const SphereInversion inversion{c, 2.0};
  EXPECT_THROW(inversion.apply(c), std::invalid_argument);
  EXPECT_THROW(inversion.jacobian(c), std::invalid_argument);
  EXPECT_THROW(inversion.mapDirection(c, Eigen::Vector3d::UnitX()), std::invalid_argument);
}

} // namespace
} // namespace dupin
