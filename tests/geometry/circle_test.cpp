#include "geometry/circle.h"
#include "geometry/reflection.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

using namespace dupin;
using Eigen::Vector3d;

TEST(Circle, CircumcircleIsEquidistantAndCoplanar) {
  test::Rng rng(11);
  for (int k = 0; k < 500; ++k) {
    const Vector3d a = rng.point(3), b = rng.point(3), c = rng.point(3);
    const auto circle = circumcircle(a, b, c);
    ASSERT_TRUE(circle);
    for (const Vector3d& p : {a, b, c}) {
      EXPECT_NEAR((p - circle->centre).norm(), circle->radius, 1e-10 * circle->radius);
      EXPECT_NEAR((p - circle->centre).dot(circle->normal), 0.0, 1e-10 * circle->radius);
      EXPECT_LE(circle->distance(p), 1e-10 * circle->radius);
    }
  }
}

TEST(Circle, CollinearPointsHaveNoCircumcircle) {
  const Vector3d a(0, 0, 0), b(1, 1, 1), c(3, 3, 3);
  EXPECT_FALSE(circumcircle(a, b, c).has_value());
  EXPECT_FALSE(circumcircle(a, a, c).has_value());
  // distance from the line through them instead
  EXPECT_NEAR(distanceFromCircleThrough(a, b, c, Vector3d(1, 0, 0)), std::sqrt(2.0 / 3.0), 1e-15);
}

TEST(Circle, ConcyclicPointsHaveZeroResidualAndPerturbedOnesDoNot) {
  test::Rng rng(12);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Matrix3d rot = rng.rotation();
    const Vector3d centre = rng.point(10);
    const double r = rng.uniform(0.1, 5);
    Vector3d p[4];
    double angle = 0;
    for (auto& x : p) {
      angle += rng.uniform(0.2, 1.4);
      x = centre + rot * Vector3d(r * std::cos(angle), r * std::sin(angle), 0);
    }
    EXPECT_LE(concyclicityResidual(p[0], p[1], p[2], p[3]), 1e-12 * (r + centre.norm()));
    // a normal displacement of size eps gives a residual of about eps
    const double eps = 1e-4 * r;
    const Vector3d moved = p[2] + eps * rot.col(2);
    const double res = concyclicityResidual(p[0], p[1], moved, p[3]);
    EXPECT_GT(res, 0.3 * eps);
    EXPECT_LT(res, 30 * eps);
  }
}

TEST(Circle, NormalCurvatureOnASphereIsMinusInverseRadius) {
  // Lemma 3: every arc tangent to a sphere with outward normal has kappa_n = -1/R.
  test::Rng rng(13);
  const Vector3d c(1, -2, 0.5);
  const double R = 2.5;
  for (int k = 0; k < 200; ++k) {
    const Vector3d v = c + R * rng.unitVector(), w = c + R * rng.unitVector();
    EXPECT_NEAR(normalCurvature(v, w, (v - c) / R), -1.0 / R, 1e-12);
  }
}

TEST(Circle, RadiusResidualVanishesExactlyForTheTargetRadius) {
  test::Rng rng(14);
  for (int k = 0; k < 100; ++k) {
    const Vector3d u = rng.point(), v = rng.point();
    const Vector3d a = rng.unitVector() * rng.uniform(0.5, 2); // f_rad normalizes a_uv
    const double inv = inverseRadius(u, v, a);
    EXPECT_NEAR(radiusResidual(inv, u, v, a), 0.0, 1e-12 * inv);
    EXPECT_GT(std::abs(radiusResidual(inv * 1.01, u, v, a)), 1e-3 * inv);
  }
}

TEST(Reflection, BisectorReflectionSwapsTheEndsAndIsAnInvolution) {
  test::Rng rng(15);
  for (int k = 0; k < 300; ++k) {
    const Vector3d v = rng.point(), w = rng.point(), x = rng.point();
    EXPECT_LE((reflectInBisector(v, w, w - v) - (v - w)).norm(), 1e-14 * (v - w).norm());
    EXPECT_LE((reflectInBisector(v, w, reflectInBisector(v, w, x)) - x).norm(), 1e-14 * (1 + x.norm()));
    EXPECT_NEAR(reflectInBisector(v, w, x).norm(), x.norm(), 1e-14 * (1 + x.norm()));
    const Vector3d perp = (w - v).cross(x);
    EXPECT_LE((reflectInBisector(v, w, perp) - perp).norm(), 1e-14 * (1 + perp.norm()));
  }
}

TEST(Reflection, FrameTransportKeepsFramesOrthonormalAndHanded) {
  test::Rng rng(16);
  for (int k = 0; k < 300; ++k) {
    const Frame f = rng.rotation();
    const Vector3d v = rng.point(), w = rng.point();
    const Frame r = reflectFrame(v, w, f);
    EXPECT_LE(orthonormalityError(r), 1e-14);
    EXPECT_NEAR(r.determinant(), -1.0, 1e-13);
    const Frame g = transportFrame(v, w, f, k % 3);
    EXPECT_LE(orthonormalityError(g), 1e-14);
    EXPECT_NEAR(g.determinant(), 1.0, 1e-13);
  }
}

TEST(Reflection, BestRotationRecoversARotation) {
  test::Rng rng(17);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Matrix3d r = rng.rotation();
    const Eigen::Matrix3d m = r * Eigen::Vector3d(rng.uniform(1, 3), rng.uniform(1, 3), rng.uniform(1, 3)).asDiagonal();
    EXPECT_LE((bestRotation(m) - r).norm(), 1e-12);
    // with a reflection hidden in m the answer still is a rotation
    const Eigen::Matrix3d q = bestRotation(-m);
    EXPECT_NEAR(q.determinant(), 1.0, 1e-12);
    EXPECT_LE(orthonormalityError(q), 1e-13);
  }
}
