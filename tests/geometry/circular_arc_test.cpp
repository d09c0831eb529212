#include "geometry/circle.h"
#include "geometry/circular_arc.h"
#include "geometry/reflection.h"
#include "support/oracles.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace dupin;
using Eigen::Vector3d;

namespace {
/// Random arcs with the chord angle below `maxAlpha`.
std::vector<CircularArc> randomArcs(unsigned seed, int count, double maxAlpha = 3.0) {
  test::Rng rng(seed);
  std::vector<CircularArc> arcs;
  while (static_cast<int>(arcs.size()) < count) {
    const Vector3d v = rng.point(5), w = rng.point(5);
    const Vector3d t = rng.unitVector();
    const double alpha = std::acos(std::clamp(t.dot((w - v).normalized()), -1.0, 1.0));
    if (alpha > maxAlpha) continue;
    arcs.emplace_back(v, w, t);
  }
  return arcs;
}
} // namespace

TEST(CircularArc, PassesThroughBothEndsAndStaysOnItsCircle) {
  for (const CircularArc& arc : randomArcs(1, 500)) {
    const double scale = arc.chordLength();
    EXPECT_LE((arc.pointAt(0) - arc.start()).norm(), 1e-12 * scale);
    EXPECT_LE((arc.pointAt(1) - arc.end()).norm(), 1e-12 * scale);
    const Vector3d c = arc.centre();
    for (double t : {0.1, 0.37, 0.5, 0.81}) {
      const Vector3d p = arc.pointAt(t);
      EXPECT_NEAR((p - c).norm(), arc.radius(), 1e-11 * arc.radius());
      EXPECT_NEAR((p - arc.start()).dot(arc.planeNormal()), 0.0, 1e-12 * scale);
      // the tangent is perpendicular to the radius
      EXPECT_NEAR(arc.tangentAt(t).dot((p - c).normalized()), 0.0, 1e-11);
    }
  }
}

TEST(CircularArc, EndTangentIsTheBisectorReflectionOfTheStartTangent) {
  for (const CircularArc& arc : randomArcs(2, 500)) {
    const Vector3d expected = reflectInBisector(arc.start(), arc.end(), arc.startTangent());
    EXPECT_LE((arc.endTangent() - expected).norm(), 1e-14);
    // a_wv points back along the arc: minus the direction of motion at the end
    EXPECT_LE((arc.endTangent() + arc.tangentAt(1.0)).norm(), 1e-11);
  }
}

TEST(CircularArc, CurvatureMatchesCircumcircleAndPaperFormula) {
  for (const CircularArc& arc : randomArcs(3, 300, 2.5)) {
    const auto circle = circumcircle(arc.start(), arc.pointAt(0.5), arc.end());
    ASSERT_TRUE(circle.has_value());
    EXPECT_NEAR(arc.radius(), circle->radius, 1e-9 * circle->radius);
    // 1/r = 2 |a_vw x (w - v)| / |w - v|^2
    const Vector3d c = arc.end() - arc.start();
    EXPECT_NEAR(arc.curvature(), 2 * arc.startTangent().cross(c).norm() / c.squaredNorm(), 1e-12 * arc.curvature());
    EXPECT_NEAR(arc.curvature(), inverseRadius(arc.start(), arc.end(), arc.startTangent()), 1e-12 * arc.curvature());
    EXPECT_NEAR(arc.length(), arc.radius() * arc.sweepAngle(), 1e-10 * arc.length());
  }
}

TEST(CircularArc, SignedCurvatureIsLemma3NormalCurvature) {
  test::Rng rng(4);
  for (int k = 0; k < 200; ++k) {
    const Vector3d v = rng.point(), w = rng.point();
    const Vector3d t = rng.unitVector();
    if (t.dot((w - v).normalized()) < -0.9) continue;
    const CircularArc arc(v, w, t);
    Vector3d n = rng.unitVector();
    n = (n - n.dot(t) * t).normalized(); // a unit normal of a plane containing the tangent
    EXPECT_NEAR(arc.signedCurvature(n), normalCurvature(v, w, n), 1e-10 * (1 + arc.curvature()));
  }
}

TEST(CircularArc, StraightSegmentLimitHasNoNaN) {
  const Vector3d v(1, 2, 3), w(4, -2, 3);
  const CircularArc arc(v, w, (w - v).normalized());
  EXPECT_TRUE(arc.isStraight());
  EXPECT_EQ(arc.curvature(), 0.0);
  EXPECT_TRUE(std::isinf(arc.radius()));
  for (double t : {0.0, 0.25, 0.5, 1.0}) {
    EXPECT_LE((arc.pointAt(t) - (v + t * (w - v))).norm(), 1e-14 * 5);
    EXPECT_TRUE(arc.tangentAt(t).allFinite());
  }
  EXPECT_LE((arc.endTangent() - (v - w).normalized()).norm(), 1e-15);
  const auto pieces = arc.toRationalBezier();
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_DOUBLE_EQ(pieces[0].w1, 1.0);
  EXPECT_TRUE(arc.planeNormal().allFinite());
  // a nearly straight arc (alpha = 1e-9) is finite and close to the chord
  const Vector3d t = (Vector3d(3, -4, 1e-9 * 5)).normalized();
  const CircularArc nearly(v, w, t);
  for (double s : {0.3, 0.7}) {
    EXPECT_TRUE(nearly.pointAt(s).allFinite());
    EXPECT_LE((nearly.pointAt(s) - (v + s * (w - v))).norm(), 1e-8);
  }
}

TEST(CircularArc, RationalBezierIsExactAndSplitsLongArcs) {
  for (const CircularArc& arc : randomArcs(5, 300, 3.1)) {
    const auto pieces = arc.toRationalBezier();
    if (arc.isHalfCircleOrMore()) {
      EXPECT_GE(pieces.size(), 2u);
    }
    EXPECT_LE((pieces.front().p0 - arc.start()).norm(), 1e-12 * arc.chordLength());
    EXPECT_LE((pieces.back().p2 - arc.end()).norm(), 1e-11 * arc.chordLength());
    if (arc.isStraight()) continue;
    const Vector3d c = arc.centre();
    for (const auto& q : pieces)
      for (double t : {0.2, 0.5, 0.9}) EXPECT_NEAR((q.evaluate(t) - c).norm(), arc.radius(), 1e-10 * arc.radius());
  }
}

TEST(CircularArc, TangentIntersectionIsEquidistantFromTheEnds) {
  for (const CircularArc& arc : randomArcs(6, 300, 1.4)) {
    const Vector3d s = arc.tangentIntersection();
    EXPECT_NEAR((s - arc.start()).norm(), (s - arc.end()).norm(),
                1e-10 * arc.chordLength() / std::cos(arc.chordAngle()));
    // s lies on the end tangent line too: s - w is parallel to a_wv
    EXPECT_LE((s - arc.end()).normalized().cross(arc.endTangent()).norm(), 1e-9);
  }
}

TEST(CircularArc, RefusesDegenerateInput) {
  const Vector3d v(0, 0, 0), w(1, 0, 0);
  EXPECT_THROW(CircularArc(v, v, Vector3d::UnitX()), std::invalid_argument);
  EXPECT_THROW(CircularArc(v, w, Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(CircularArc(v, w, -Vector3d::UnitX()), std::invalid_argument);
  EXPECT_THROW(CircularArc(v, w, Vector3d(NAN, 0, 0)), std::invalid_argument);
}
