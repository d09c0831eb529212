// The cyclidic fit (issue 14, item 1) on analytic surfaces with exact normals: the targets of the
// issue measured by this test's own geometry (circumcircles, bisector reflections, Newton distance
// to the implicit surface, the exact normals), not by the fit's own metrics.
#include "cas/cyclidic_fit.h"

#include "geometry/reflection.h"
#include "mesh/mesh_topology.h"
#include "surface/analytic_surfaces.h"
#include "surface/reference_surface.h"

#include "support/random.h"
#include "support/surface_distance.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace dupin {
namespace {

using Vec3 = Eigen::Vector3d;

double degrees(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

/// Distance of the fourth corner from the circle through the first three (plane and radius).
double circleResidual(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 ab = b - a, ac = c - a, n = ab.cross(ac);
  const Vec3 centre = a + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2 * n.squaredNorm());
  const double radius = (a - centre).norm();
  const Vec3 u = n.normalized();
  const double plane = std::abs(u.dot(d - a));
  const Vec3 inPlane = d - u.dot(d - centre) * u;
  return std::max(plane, std::abs((inPlane - centre).norm() - radius));
}

double diagonalOf(const std::vector<Vec3>& p) {
  Vec3 lo = p[0], hi = p[0];
  for (const Vec3& x : p) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  return (hi - lo).norm();
}

struct Targets {
  double circularity = 0, symm = 0, cons = 0, maxTurning = 0, medianTurning = 0, vertexDistance = 0, patchDistance = 0,
         normalDeg = 0;
  int longArcs = 0;
};

Targets measure(const CyclidicFit& fit, const AnalyticSurface& surface, double surfaceDiagonal) {
  Targets t;
  const CyclidicCas& cas = fit.cas;
  const auto& p = cas.mesh.vertices;
  const double diagonal = diagonalOf(p);
  for (const auto& f : cas.mesh.faces)
    t.circularity = std::max(t.circularity, circleResidual(p[f[0]], p[f[1]], p[f[2]], p[f[3]]) / diagonal);
  std::vector<double> turning;
  for (const CasEdge& e : cas.edges) {
    const Vec3 d = p[e.v] - p[e.w];
    auto reflect = [&](const Vec3& x) { return Vec3(x - 2 * d.dot(x) / d.squaredNorm() * d); };
    t.symm = std::max(t.symm, (reflect(cas.frames[e.v].col(2)) - cas.frames[e.w].col(2)).norm());
    t.cons = std::max(t.cons, (reflect(e.avw) - e.awv).norm());
    const Vec3 chord = p[e.w] - p[e.v];
    if (e.avw.dot(chord) <= 0) ++t.longArcs;
    turning.push_back(degrees(e.avw, chord));
  }
  std::sort(turning.begin(), turning.end());
  t.maxTurning = turning.back();
  t.medianTurning = turning[turning.size() / 2];
  for (size_t v = 0; v < p.size(); ++v) {
    t.vertexDistance = std::max(t.vertexDistance, test::distanceToSurface(surface, p[v]) / surfaceDiagonal);
    t.normalDeg = std::max(t.normalDeg, degrees(cas.frames[v].col(2), surface.normal(p[v])));
  }
  for (const CyclidePatch& patch : cas.patches)
    for (double u : {0.25, 0.5, 0.75})
      for (double v : {0.25, 0.5, 0.75})
        t.patchDistance =
            std::max(t.patchDistance, test::distanceToSurface(surface, patch.point(u, v)) / surfaceDiagonal);
  return t;
}

void expectTargets(const CyclidicFit& fit, const AnalyticSurface& surface, double surfaceDiagonal) {
  ASSERT_TRUE(fit.exact()) << fit.problems.front();
  const Targets t = measure(fit, surface, surfaceDiagonal);
  EXPECT_LE(t.circularity, 1e-10);
  EXPECT_LE(t.symm, 1e-9);
  EXPECT_LE(t.cons, 1e-9);
  EXPECT_LE(t.maxTurning, 15.0);
  EXPECT_LE(t.medianTurning, 5.0);
  EXPECT_EQ(t.longArcs, 0);
  EXPECT_LE(t.vertexDistance, 0.005);
  EXPECT_LE(t.patchDistance, 0.01);
  EXPECT_LE(t.normalDeg, 5.0);
  // The exact CAS stayed at the optimum: its frames against the optimized ones.
  double drift = 0;
  for (size_t v = 0; v < fit.optimizedFrames.size(); ++v)
    drift = std::max(drift, (fit.cas.frames[v] - fit.optimizedFrames[v]).norm());
  EXPECT_LE(drift, 1e-3);
}

TEST(CyclidicFit, SaddleMeetsTheTargets) {
  const HyperbolicParaboloid saddle(1, 1, 1.2);
  const PolygonMesh surface = saddle.mesh(24);
  const auto reference = ReferenceSurface::fromMesh(surface);
  CyclidicFitOptions options;
  options.count = 150;
  const CyclidicFit fit = fitCyclidicCas(surface, *reference, options, "saddle");
  EXPECT_GE(fit.cas.mesh.numVertices(), 60);
  expectTargets(fit, saddle, reference->diagonal());
}

TEST(CyclidicFit, EllipsoidCapMeetsTheTargets) {
  const EllipsoidCap cap(1.2, 1.0, 0.8, M_PI / 3);
  const PolygonMesh surface = cap.mesh(20);
  const auto reference = ReferenceSurface::fromMesh(surface);
  CyclidicFitOptions options;
  options.count = 150;
  const CyclidicFit fit = fitCyclidicCas(surface, *reference, options, "cap");
  EXPECT_GE(fit.cas.mesh.numVertices(), 60);
  expectTargets(fit, cap, reference->diagonal());
}

TEST(CyclidicFit, AFrameDriftAboveTheLimitIsReportedNotHidden) {
  const HyperbolicParaboloid saddle(1, 1, 1.2);
  const PolygonMesh surface = saddle.mesh(16);
  const auto reference = ReferenceSurface::fromMesh(surface);
  CyclidicFitOptions options;
  options.count = 60;
  options.maxRounds = 1;           // the optimum stays far from a circular mesh ...
  options.maxFrameDriftDeg = 1e-6; // ... so the exact frames drift from it
  const CyclidicFit fit = fitCyclidicCas(surface, *reference, options, "saddle");
  ASSERT_FALSE(fit.exact());
  EXPECT_NE(fit.problems.front().find("drifted"), std::string::npos) << fit.problems.front();
}

TEST(CyclidicFit, BadOptionsAreRefused) {
  const HyperbolicParaboloid saddle(1, 1, 1.2);
  const PolygonMesh surface = saddle.mesh(8);
  const auto reference = ReferenceSurface::fromMesh(surface);
  CyclidicFitOptions options; // neither spacing nor count
  EXPECT_THROW(fitCyclidicCas(surface, *reference, options, "saddle"), std::invalid_argument);
  options.count = 50;
  options.network.spacing = 0.1;
  EXPECT_THROW(fitCyclidicCas(surface, *reference, options, "saddle"), std::invalid_argument);
}

bool jacobianMatches(const ceres::CostFunction& cost, const std::vector<const ceres::Manifold*>& manifolds,
                     std::vector<std::vector<double>> params, std::string* log) {
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-4;
  ceres::GradientChecker checker(&cost, &manifolds, nd);
  std::vector<double*> blocks;
  for (auto& p : params) blocks.push_back(p.data());
  ceres::GradientChecker::ProbeResults results;
  const bool ok = checker.Probe(blocks.data(), 1e-7, &results);
  *log = results.error_log;
  return ok;
}

std::vector<double> entries(const Eigen::Matrix3d& m) {
  return std::vector<double>(m.data(), m.data() + 9);
}
std::vector<double> entries(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

TEST(CyclidicFit, HandDerivedJacobiansMatchNumericDifferentiation) {
  test::Rng rng(7);
  const auto rotation = detail::makeRotationManifold();
  const double weight = 3.0;
  std::string log;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 v = rng.point(), w = rng.point();
    const Eigen::Matrix3d fv = Eigen::AngleAxisd(3 * rng.uniform(), rng.unitVector()).toRotationMatrix();
    const Eigen::Matrix3d fw = Eigen::AngleAxisd(3 * rng.uniform(), rng.unitVector()).toRotationMatrix();
    for (int axis = 0; axis < 2; ++axis) {
      auto symmetry = detail::makeSymmetryCost(&weight, axis);
      EXPECT_TRUE(jacobianMatches(*symmetry, {nullptr, nullptr, rotation.get(), rotation.get()},
                                  {entries(v), entries(w), entries(fv), entries(fw)}, &log))
          << log;
      auto chord = detail::makeChordCost(weight, axis, axis ? -1.0 : 1.0);
      EXPECT_TRUE(
          jacobianMatches(*chord, {nullptr, nullptr, rotation.get()}, {entries(v), entries(w), entries(fv)}, &log))
          << log;
    }
  }
}

TEST(CyclidicFit, RotationManifoldStaysOnSO3) {
  test::Rng rng(3);
  const auto rotation = detail::makeRotationManifold();
  Eigen::Matrix3d r = Eigen::AngleAxisd(1.0, rng.unitVector()).toRotationMatrix();
  for (int i = 0; i < 10; ++i) {
    const Vec3 delta = 0.5 * rng.point();
    Eigen::Matrix3d next;
    ASSERT_TRUE(rotation->Plus(r.data(), delta.data(), next.data()));
    EXPECT_LT((next.transpose() * next - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(next.determinant(), 1.0, 1e-12);
    Vec3 back;
    ASSERT_TRUE(rotation->Minus(next.data(), r.data(), back.data()));
    EXPECT_LT((back - delta).norm(), 1e-10);
    r = next;
  }
}

} // namespace
} // namespace dupin
