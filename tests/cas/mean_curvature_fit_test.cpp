// The mean-curvature term of `dupin fit --mean-curvature` (mean_curvature_fit.h): its templated
// formula against the per-node mean curvature of mean_curvature.h (computed from CircularArc, a
// different code path), against a sphere, its AutoDiff Jacobian against numeric differentiation,
// and the range parser.
#include "cas/mean_curvature_fit.h"

#include "cas/mean_curvature.h"
#include "geometry/circular_arc.h"
#include "support/random.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace dupin;
using Eigen::Vector3d;

namespace {

/// A node at `v` with normal `n` and k arcs with tangents in the tangent plane at the angles
/// `phase + 2πi/k`, each ending at w_i: the point of the circle through v tangent to the tangent
/// with curvature vector κ_i m_i (m_i ⊥ tangent, a random tilt out of the normal) after arc length s_i.
struct Node {
  Vector3d v, n;
  std::vector<Vector3d> w, a;
};

Node randomNode(test::Rng& rng, int k) {
  Node node;
  node.v = rng.point(2.0);
  node.n = rng.unitVector();
  const Vector3d x = node.n.unitOrthogonal(), y = node.n.cross(x);
  const double phase = rng.uniform(0, 2 * M_PI);
  for (int i = 0; i < k; ++i) {
    const double angle = phase + 2 * M_PI * i / k;
    const Vector3d t = std::cos(angle) * x + std::sin(angle) * y;
    const Vector3d side = node.n.cross(t);
    const double tilt = rng.uniform(-0.6, 0.6), kappa = rng.uniform(-1.5, 1.5), s = rng.uniform(0.2, 0.8);
    const Vector3d m = std::cos(tilt) * node.n + std::sin(tilt) * side; // principal normal of the circle
    // Point at arc length s on the circle through v with tangent t and curvature vector κ m.
    const Vector3d w = std::abs(kappa) < 1e-9
                           ? Vector3d(node.v + s * t)
                           : Vector3d(node.v + std::sin(kappa * s) / kappa * t + (1 - std::cos(kappa * s)) / kappa * m);
    node.w.push_back(w);
    node.a.push_back(t);
  }
  return node;
}

double templated(const Node& node, double orientation) {
  const int k = static_cast<int>(node.w.size());
  std::vector<const double*> w, a;
  for (int i = 0; i < k; ++i) {
    w.push_back(node.w[i].data());
    a.push_back(node.a[i].data());
  }
  return nodeMeanCurvatureT(node.v.data(), w.data(), a.data(), k, orientation);
}

} // namespace

TEST(MeanCurvatureFit, TemplatedFormulaAgreesWithTheReportedMeanCurvature) {
  // Hex nodes (3 arcs at 120°) and right-angled quad nodes (4 arcs at 90°): the fit's formula and
  // nodeMeanCurvature() on the CircularArc of each arc give the same H.
  test::Rng rng(17);
  for (int k : {3, 4}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Node node = randomNode(rng, k);
      std::vector<ArcAtNode> arcs;
      for (int i = 0; i < k; ++i) {
        const CircularArc arc(node.v, node.w[i], node.a[i]);
        arcs.push_back({arc.startTangent(), arc.signedCurvature(node.n)});
      }
      const double reported = nodeMeanCurvature(arcs, node.n);
      ASSERT_TRUE(std::isfinite(reported));
      // The fit's normal is the normalized sum of consecutive cross products: ±n; orient it.
      const Vector3d crossSum = node.a[0].cross(node.a[1]);
      const double orientation = crossSum.dot(node.n) < 0 ? -1.0 : 1.0;
      EXPECT_NEAR(templated(node, orientation), reported, 1e-11 * (1 + std::abs(reported))) << "k " << k;
    }
  }
}

TEST(MeanCurvatureFit, SphereNodeGivesOneOverRadius) {
  // Three points on a sphere of radius R around v at 120° on the tangent plane, tangents of the great
  // circles: H = 1/R toward the centre (n pointing to the centre).
  const double r = 2.5;
  const Vector3d c(0.3, -0.2, 1.0), n(0, 0, 1), v = c - r * n;
  Node node;
  node.v = v;
  node.n = n;
  for (int i = 0; i < 3; ++i) {
    const double angle = 2 * M_PI * i / 3, s = 0.4 + 0.1 * i;
    const Vector3d t(std::cos(angle), std::sin(angle), 0);
    node.a.push_back(t);
    node.w.push_back(c + r * (std::sin(s / r) * t - std::cos(s / r) * n));
  }
  EXPECT_NEAR(templated(node, 1.0), 1.0 / r, 1e-12);
  EXPECT_NEAR(templated(node, -1.0), -1.0 / r, 1e-12);
}

TEST(MeanCurvatureFit, AutoDiffJacobianMatchesNumericDifferentiation) {
  test::Rng rng(5);
  ceres::SphereManifold<3> sphere;
  const double weight = 3.0;
  for (int k : {3, 4}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Node node = randomNode(rng, k);
      const auto cost = detail::makeMeanCurvatureCost(k, 1.0, 0.2, &weight);
      std::vector<Vector3d> params{node.v};
      for (const auto& w : node.w) params.push_back(w);
      for (const auto& a : node.a) params.push_back(a);
      std::vector<const ceres::Manifold*> manifolds(1 + k, nullptr);
      for (int i = 0; i < k; ++i) manifolds.push_back(&sphere);
      ceres::NumericDiffOptions nd;
      nd.ridders_relative_initial_step_size = 1e-4;
      ceres::GradientChecker checker(cost.get(), &manifolds, nd);
      std::vector<double*> blocks;
      for (auto& p : params) blocks.push_back(p.data());
      ceres::GradientChecker::ProbeResults results;
      EXPECT_TRUE(checker.Probe(blocks.data(), 1e-6, &results)) << results.error_log;
      // The residual itself: √weight (H_v − target).
      EXPECT_NEAR(results.residuals[0], std::sqrt(weight) * (templated(node, 1.0) - 0.2), 1e-12);
    }
  }
}

TEST(MeanCurvatureFit, RangeParser) {
  const std::vector<double> r = parseMeanCurvatureRange("0:0.5:0.1");
  ASSERT_EQ(r.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r[i], 0.1 * i, 1e-15);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(parseMeanCurvatureRange("0.25"), std::vector<double>{0.25});
  EXPECT_EQ(parseMeanCurvatureRange("1:0:-0.5").size(), 3u);
  for (const char* bad : {"", "x", "0:1", "0:1:0", "0:1:-0.1", "0:1:1e-9", "nan", "0:1:0.1:2"})
    EXPECT_THROW(parseMeanCurvatureRange(bad), std::invalid_argument) << bad;
}
