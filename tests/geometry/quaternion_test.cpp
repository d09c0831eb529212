// edgeRatio and the linear QB curve it defines, checked against circles built here from elementary
// geometry (GEOMETRY.md, "Edge ratio").
#include "geometry/quaternion.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dupin;
using Eigen::Vector3d;

namespace {

/// The linear QB curve with weights (1, lambda) from p to q: f = N D^-1, N = (1-t) p + t q lambda,
/// D = (1-t) + t lambda, points as pure quaternions.
Vector3d linearQb(const Vector3d& p, const Vector3d& q, const Quat& lambda, double t) {
  const Quat n = (1 - t) * Quat::pure(p) + t * (Quat::pure(q) * lambda);
  const Quat d = Quat::real(1 - t) + t * lambda;
  const Quat f = n * d.inverse();
  EXPECT_LE(std::abs(f.w), 1e-12 * (1 + f.v.norm())); // a point of space: pure
  return f.v;
}

/// Centre of the circle through p with unit tangent t there and through q (the centre lies on the
/// normal line p + s (n x t) in the circle's plane, equidistant from p and q).
Vector3d circleCentre(const Vector3d& p, const Vector3d& q, const Vector3d& t) {
  const Vector3d d = q - p;
  const Vector3d inPlaneNormal = (t.cross(d)).cross(t).normalized(); // towards q's side
  const double s = d.squaredNorm() / (2 * d.dot(inPlaneNormal));
  return p + s * inPlaneNormal;
}

} // namespace

TEST(EdgeRatio, IsAUnitQuaternionBuiltFromChordAndTangent) {
  test::Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Vector3d p = rng.point(2), q = rng.point(2), t = rng.unitVector();
    const Quat l = edgeRatio(p, q, t);
    EXPECT_NEAR(l.norm2(), 1.0, 1e-14);
    const Vector3d d = q - p;
    // lambda is proportional to (d.t, -d x t): same direction in R^4, positive multiple
    const double scale = std::sqrt(d.dot(t) * d.dot(t) + d.cross(t).squaredNorm());
    EXPECT_NEAR(l.w * scale, d.dot(t), 1e-12 * scale);
    EXPECT_LE((l.v * scale + d.cross(t)).norm(), 1e-12 * scale);
  }
}

TEST(EdgeRatio, LinearQbCurveIsTheCircleWithThatStartTangent) {
  test::Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Vector3d p = rng.point(2), q = rng.point(2);
    Vector3d t = rng.unitVector();
    const Vector3d d = q - p;
    if (d.norm() < 0.3 || d.normalized().cross(t).norm() < 0.05) continue; // keep away from straight arcs
    SCOPED_TRACE(trial);
    const Quat lambda = edgeRatio(p, q, t);
    const Vector3d c = circleCentre(p, q, t);
    const double r = (p - c).norm();
    const Vector3d planeNormal = t.cross(d).normalized();
    EXPECT_LE((linearQb(p, q, lambda, 0) - p).norm(), 1e-13 * r);
    EXPECT_LE((linearQb(p, q, lambda, 1) - q).norm(), 1e-12 * r);
    for (double s : {0.1, 0.25, 0.5, 0.75, 0.9}) {
      const Vector3d x = linearQb(p, q, lambda, s);
      EXPECT_NEAR((x - c).norm(), r, 1e-11 * r);
      EXPECT_LE(std::abs((x - p).dot(planeNormal)), 1e-11 * r);
    }
    // The curve leaves p along +t (not -t: the other arc of the same circle).
    const Vector3d start = linearQb(p, q, lambda, 1e-6) - p;
    EXPECT_GT(start.normalized().dot(t), 1 - 1e-5);
    // A positive multiple of lambda traces the same arc (another parametrization): every point is
    // on the circle and leaves p along +t.
    const Quat scaled = 3.7 * lambda;
    for (double s : {0.2, 0.5, 0.8}) EXPECT_NEAR((linearQb(p, q, scaled, s) - c).norm(), r, 1e-11 * r);
    EXPECT_GT((linearQb(p, q, scaled, 1e-6) - p).normalized().dot(t), 1 - 1e-5);
    // The negated tangent gives the complementary arc: its midpoint is the antipode of the first
    // arc's midpoint through the chord's midpoint side, i.e. on the other side of the chord.
    const Vector3d m1 = linearQb(p, q, lambda, 0.5), m2 = linearQb(p, q, edgeRatio(p, q, -t), 0.5);
    const Vector3d mid = 0.5 * (p + q);
    EXPECT_LT((m1 - mid).dot(m2 - mid), 0.0);
  }
}
