#include "cas/circularize.h"
#include "common/error.h"
#include "mesh/circular_nets.h"
#include "support/oracles.h"
#include "support/random.h"
#include "surface/reference_surface.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

using namespace dupin;
using Eigen::Vector3d;

namespace {

/// Analytic reference surfaces with exact closest points (the CGAL one is tested elsewhere).
/// The sphere zone between polar angles [thetaMin, thetaMax] about `centre`; the full sphere when
/// the range is [0, π]. Its boundary consists of the circles at the two limits.
class SphereZone final : public ReferenceSurface {
public:
  SphereZone(Vector3d centre, double radius, double thetaMin = 0.0, double thetaMax = M_PI)
      : centre_(centre), radius_(radius), thetaMin_(thetaMin), thetaMax_(thetaMax) {}
  SurfacePoint closestPoint(const Vector3d& x) const override {
    const Vector3d d = x - centre_;
    const double theta = std::atan2(std::hypot(d.x(), d.y()), d.z());
    const double t = std::clamp(theta, thetaMin_, thetaMax_);
    const double phi = std::atan2(d.y(), d.x());
    const Vector3d n(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
    return {centre_ + radius_ * n, n, -1};
  }
  bool hasBoundary() const override { return thetaMin_ > 0.0 || thetaMax_ < M_PI; }
  BoundaryPoint closestBoundaryPoint(const Vector3d& x) const override {
    const Vector3d d = x - centre_;
    const double phi = std::atan2(d.y(), d.x());
    BoundaryPoint best;
    double bestDistance = INFINITY;
    for (double t : {thetaMin_, thetaMax_}) {
      const Vector3d p =
          centre_ + radius_ * Vector3d(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t));
      if ((p - x).norm() < bestDistance) {
        bestDistance = (p - x).norm();
        best = {p, Vector3d(-std::sin(phi), std::cos(phi), 0.0)};
      }
    }
    return best;
  }
  double diagonal() const override { return 2.0 * std::sqrt(3.0) * radius_; }

private:
  Vector3d centre_;
  double radius_, thetaMin_, thetaMax_;
};

/// The half-plane z = 0, y >= 0: its boundary is the x axis (a straight boundary, so the
/// tangent-line distance has an exact derivative).
class HalfPlane final : public ReferenceSurface {
public:
  SurfacePoint closestPoint(const Vector3d& x) const override {
    return {Vector3d(x.x(), std::max(0.0, x.y()), 0.0), Vector3d::UnitZ(), -1};
  }
  bool hasBoundary() const override { return true; }
  BoundaryPoint closestBoundaryPoint(const Vector3d& x) const override {
    return {Vector3d(x.x(), 0.0, 0.0), Vector3d::UnitX()};
  }
  double diagonal() const override { return 1.0; }
};

double medianEdge(const PolygonMesh& m) {
  std::vector<double> len;
  for (const auto& f : m.faces)
    for (size_t i = 0; i < f.size(); ++i) len.push_back((m.vertices[f[i]] - m.vertices[f[(i + 1) % f.size()]]).norm());
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  return len[len.size() / 2];
}

PolygonMesh cyclideNet(int verticesPerSide) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = verticesPerSide - 1;
  spec.n = verticesPerSide - 1;
  return generateCircularNet(spec);
}

/// Gaussian noise of sigma × the median edge on every coordinate.
PolygonMesh perturbed(const PolygonMesh& clean, double sigma, unsigned seed) {
  test::Rng rng(seed);
  PolygonMesh noisy = clean;
  const double s = sigma * medianEdge(clean);
  for (auto& p : noisy.vertices) p += Vector3d(rng.normal(s), rng.normal(s), rng.normal(s));
  return noisy;
}

/// Max over faces of the distance of any vertex from the circle through the first three, by the
/// independent oracle of tests/support, relative to the bounding-box diagonal.
double oracleCircularity(const PolygonMesh& m) {
  double worst = 0;
  for (const auto& f : m.faces) {
    const std::vector<Vector3d> pts = {m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]], m.vertices[f[3]]};
    worst = std::max(worst, test::maxDistanceFromCircle(pts));
  }
  return worst / boundingBoxDiagonal(m.vertices);
}

/// The same oracle per face.
std::vector<double> oracleCircularityPerFace(const PolygonMesh& m) {
  std::vector<double> out;
  const double diag = boundingBoxDiagonal(m.vertices);
  for (const auto& f : m.faces) {
    const std::vector<Vector3d> pts = {m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]], m.vertices[f[3]]};
    out.push_back(test::maxDistanceFromCircle(pts) / diag);
  }
  return out;
}

double rmsDistance(const PolygonMesh& a, const PolygonMesh& b) {
  double sum = 0;
  for (int v = 0; v < a.numVertices(); ++v) sum += (a.vertices[v] - b.vertices[v]).squaredNorm();
  return std::sqrt(sum / a.numVertices());
}

double maxDistance(const PolygonMesh& a, const PolygonMesh& b) {
  double worst = 0;
  for (int v = 0; v < a.numVertices(); ++v) worst = std::max(worst, (a.vertices[v] - b.vertices[v]).norm());
  return worst;
}

void expectJacobianMatches(const ceres::CostFunction& cost, const std::vector<const ceres::Manifold*>* manifolds,
                           std::vector<std::vector<double>> params, double precision = 1e-7) {
  ceres::NumericDiffOptions nd;
  // Ridders' default first step (1e-2 relative) is too coarse for ‖u − v‖-based residuals on unit
  // boxes: it reports errors of 1e-4 where plain central differences agree to 1e-10.
  nd.ridders_relative_initial_step_size = 1e-4;
  ceres::GradientChecker checker(&cost, manifolds, nd);
  std::vector<double*> blocks;
  for (auto& p : params) blocks.push_back(p.data());
  // The results hold Eigen matrices allocated inside libceres and freed here: fine under ASan too,
  // as the sanitizer build keeps Eigen's allocation ABI (EIGEN_MALLOC_ALREADY_ALIGNED, CMakeLists.txt).
  ceres::GradientChecker::ProbeResults results;
  if (!checker.Probe(blocks.data(), precision, &results)) ADD_FAILURE() << results.error_log;
}

} // namespace

TEST(Circularize, CostFunctionJacobiansAreExact) {
  test::Rng rng(11);
  const double scale = 7.0, weight = 0.3;
  ceres::SphereManifold<3> sphere;
  const std::vector<const ceres::Manifold*> circleManifolds = {nullptr, nullptr, &sphere};
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3d v = rng.point(), c = rng.point(), n = rng.unitVector();
    auto circle = detail::makeCircleIncidenceCost(scale);
    expectJacobianMatches(*circle, &circleManifolds,
                          {{v.x(), v.y(), v.z()}, {c.x(), c.y(), c.z(), rng.uniform(0.2, 1.0)}, {n.x(), n.y(), n.z()}});

    const double target[3] = {0.1, -0.2, 0.3};
    auto close = detail::makeClosenessCost(&weight, scale, target);
    expectJacobianMatches(*close, nullptr, {{v.x(), v.y(), v.z()}});

    const Vector3d u = rng.point(), w = rng.point();
    auto fair = detail::makeFairnessCost(&weight, scale);
    expectJacobianMatches(*fair, nullptr, {{u.x(), u.y(), u.z()}, {v.x(), v.y(), v.z()}, {w.x(), w.y(), w.z()}});

    // Corner angle (cosine) at v between u and w, against a target cosine.
    auto corner = detail::makeCornerAngleCost(&weight, 0.1);
    expectJacobianMatches(*corner, nullptr, {{u.x(), u.y(), u.z()}, {v.x(), v.y(), v.z()}, {w.x(), w.y(), w.z()}});

    // Edge safeguard inside its active range (the residual is C¹ at the activation length).
    const Vector3d d = rng.unitVector() * rng.uniform(0.1, 0.9);
    auto guard = detail::makeEdgeSafeguardCost(3.0, 1.0);
    expectJacobianMatches(*guard, nullptr, {{u.x(), u.y(), u.z()}, {u.x() + d.x(), u.y() + d.y(), u.z() + d.z()}});
  }
}

TEST(Circularize, ProximityJacobiansAreExactOnSmoothSurfaces) {
  test::Rng rng(12);
  const double weight = 0.7, scale = 3.0, diagonal = 2.5;
  const double origin[3] = {0.4, -1.0, 2.0};
  const SphereZone sphere(Vector3d(1.0, 2.0, -0.5), 1.5);
  const HalfPlane plane;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3d v = rng.point(0.8);
    auto prox = detail::makeProximityCost(&sphere, origin, diagonal, &weight, scale, false);
    expectJacobianMatches(*prox, nullptr, {{v.x(), v.y(), v.z()}});
    auto boundary = detail::makeProximityCost(&plane, origin, diagonal, &weight, scale, true);
    expectJacobianMatches(*boundary, nullptr, {{v.x(), v.y(), v.z()}});
  }
}

TEST(Circularize, NoisyNetReturnsToCircularNearTheCleanNet) {
  const PolygonMesh clean = cyclideNet(24);
  const double sigma = 0.01;
  const PolygonMesh noisy = perturbed(clean, sigma, 3);
  std::vector<std::string> lines;
  const LogFn log = [&](LogLevel, const std::string& m) { lines.push_back(m); };
  const CircularizeResult r = circularize(noisy, nullptr, CircularizeOptions{}, log);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_TRUE(r.failedFaces.empty());
  EXPECT_LE(r.maxCircularity, 1e-10);
  EXPECT_LE(oracleCircularity(r.mesh), 1e-10);
  EXPECT_GT(oracleCircularity(noisy), 1e-4);
  // Circular again, and closer to the exact net than the noisy input was (f_Δ removes noise).
  const double h = medianEdge(clean);
  EXPECT_LT(rmsDistance(r.mesh, clean), 0.75 * rmsDistance(noisy, clean));
  EXPECT_LT(maxDistance(r.mesh, clean), 6 * sigma * h);
  EXPECT_EQ(r.mesh.faces, noisy.faces);
  EXPECT_TRUE(std::isnan(r.sProx));
  EXPECT_NEAR(r.maxMove, maxDistance(r.mesh, noisy) / boundingBoxDiagonal(noisy.vertices), 1e-12);
  // One progress line per iteration (plus the initial state).
  ASSERT_EQ(lines.size(), r.history.size());
  EXPECT_EQ(static_cast<int>(lines.size()), r.iterations + 1);
  EXPECT_NE(lines.back().find("max circularity"), std::string::npos);
  EXPECT_LE(r.history.back().maxCircularity, 1e-10);
}

TEST(Circularize, ExactNetIsAFixedPoint) {
  for (auto kind : {CircularNetKind::Cyclide, CircularNetKind::Dome, CircularNetKind::Hyperboloid}) {
    CircularNetSpec spec;
    spec.kind = kind;
    spec.m = 9;
    spec.n = 12;
    spec.inversion = SphereInversion{Vector3d(13.0, -21.0, 17.0), 25.0};
    const PolygonMesh exact = generateCircularNet(spec);
    const CircularizeResult r = circularize(exact, nullptr, CircularizeOptions{});
    SCOPED_TRACE(toString(kind));
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(maxDistance(r.mesh, exact), 0.0);
    EXPECT_EQ(r.maxMove, 0.0);
  }
}

TEST(Circularize, ResultsScaleWithTheInput) {
  // Normalization inside: millimetres, metres or kilometres give the same mesh, scaled.
  const PolygonMesh noisy = perturbed(cyclideNet(14), 0.02, 5);
  const CircularizeResult base = circularize(noisy, nullptr, CircularizeOptions{});
  ASSERT_TRUE(base.converged) << base.message;
  const double diag = boundingBoxDiagonal(noisy.vertices);
  for (double s : {1e-3, 1e3}) {
    PolygonMesh scaled = noisy;
    for (auto& p : scaled.vertices) p = s * p + Vector3d(3.0, -7.0, 11.0) * s;
    const CircularizeResult r = circularize(scaled, nullptr, CircularizeOptions{});
    SCOPED_TRACE(s);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.iterations, base.iterations);
    double worst = 0;
    for (int v = 0; v < noisy.numVertices(); ++v)
      worst = std::max(worst, (r.mesh.vertices[v] / s - Vector3d(3.0, -7.0, 11.0) - base.mesh.vertices[v]).norm());
    EXPECT_LE(worst / diag, 1e-9);
    EXPECT_NEAR(r.maxMove, base.maxMove, 1e-9);
    EXPECT_NEAR(r.shortestEdge, base.shortestEdge, 1e-9);
  }
}

TEST(Circularize, HardCaseIsCircularOrReportedAndNeverCollapses) {
  // σ = 14% of the median edge: nearest "circular" quads would collapse an edge.
  const PolygonMesh noisy = perturbed(cyclideNet(24), 0.14, 7);
  const CircularizeOptions options;
  const CircularizeResult r = circularize(noisy, nullptr, options);
  const std::set<int> failed(r.failedFaces.begin(), r.failedFaces.end());
  EXPECT_EQ(failed.size(), r.failedFaces.size());
  EXPECT_TRUE(std::is_sorted(r.failedFaces.begin(), r.failedFaces.end()));
  // No face is hidden: a face not listed is circular by the independent oracle (its measure and
  // dupin's differ by a bounded factor, hence the margin of 10).
  const std::vector<double> oracle = oracleCircularityPerFace(r.mesh);
  for (int f = 0; f < r.mesh.numFaces(); ++f)
    EXPECT_TRUE(oracle[f] <= 10 * options.tolerance || failed.count(f)) << "face " << f << " hidden";
  // The safeguard: no edge below min(minEdgeFraction × median input edge, half its input length).
  const double h = medianEdge(noisy);
  for (const auto& f : noisy.faces)
    for (int i = 0; i < 4; ++i) {
      const int a = f[i], b = f[(i + 1) % 4];
      const double bound = std::min(options.minEdgeFraction * h, 0.5 * (noisy.vertices[a] - noisy.vertices[b]).norm());
      EXPECT_GE((r.mesh.vertices[a] - r.mesh.vertices[b]).norm(), bound);
    }
  EXPECT_GE(r.shortestEdge, 0.5 * options.minEdgeFraction);
  // For this input dupin succeeds on every face.
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.converged, r.failedFaces.empty());
}

TEST(Circularize, ReportsFacesItCannotFix) {
  // An iteration budget of one leaves faces unfinished: they are listed, never hidden.
  const PolygonMesh noisy = perturbed(cyclideNet(10), 0.05, 9);
  CircularizeOptions options;
  options.iterations = 1;
  const CircularizeResult r = circularize(noisy, nullptr, options);
  EXPECT_FALSE(r.converged);
  ASSERT_FALSE(r.failedFaces.empty());
  // Listed faces are really not circular, unlisted ones really are (independent oracle).
  const std::vector<double> oracle = oracleCircularityPerFace(r.mesh);
  const std::set<int> failed(r.failedFaces.begin(), r.failedFaces.end());
  for (int f = 0; f < r.mesh.numFaces(); ++f) {
    if (failed.count(f))
      EXPECT_GT(oracle[f], 0.1 * options.tolerance) << "face " << f;
    else
      EXPECT_LE(oracle[f], 10 * options.tolerance) << "face " << f;
  }
  EXPECT_NE(r.message.find("not circular"), std::string::npos);
  EXPECT_NE(r.message.find(std::to_string(r.failedFaces.front())), std::string::npos);
}

TEST(Circularize, StaysNearASphereReference) {
  // A spherical-coordinate net on a sphere, perturbed off it; the exact sphere as Φ.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Sphere;
  spec.m = 10;
  spec.n = 14;
  const PolygonMesh clean = generateCircularNet(spec);
  const PolygonMesh noisy = perturbed(clean, 0.02, 13);
  const SphereZone sphere(Vector3d::Zero(), spec.sphere.radius);
  double inputProx = 0;
  for (const auto& p : noisy.vertices) inputProx = std::max(inputProx, std::abs(p.norm() - spec.sphere.radius));
  inputProx /= boundingBoxDiagonal(noisy.vertices);
  const CircularizeResult r = circularize(noisy, &sphere, CircularizeOptions{});
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LE(oracleCircularity(r.mesh), 1e-10);
  double prox = 0;
  for (const auto& p : r.mesh.vertices) prox = std::max(prox, std::abs(p.norm() - spec.sphere.radius));
  prox /= boundingBoxDiagonal(noisy.vertices);
  EXPECT_NEAR(r.sProx, prox, 1e-12);
  EXPECT_LT(r.sProx, 0.6 * inputProx);
  EXPECT_LT(r.sProx, 2e-3);
}

TEST(Circularize, BoundaryVerticesFollowTheReferenceBoundary) {
  // A closed ring of the sphere between two parallels; Φ is the same zone, with those parallels as
  // its boundary. Boundary vertices are pulled back towards them (paper, f_prox boundary term).
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Sphere;
  spec.m = 6;
  spec.n = 16;
  spec.closed = true;
  const PolygonMesh clean = generateCircularNet(spec);
  const PolygonMesh noisy = perturbed(clean, 0.03, 17);
  const SphereZone zone(Vector3d::Zero(), spec.sphere.radius, spec.sphere.polar.begin, spec.sphere.polar.end);
  const int cols = spec.n;
  auto boundaryDistance = [&](const PolygonMesh& m) {
    double worst = 0;
    for (int v = 0; v < m.numVertices(); ++v)
      if (v < cols || v >= m.numVertices() - cols)
        worst = std::max(worst, (zone.closestBoundaryPoint(m.vertices[v]).point - m.vertices[v]).norm());
    return worst;
  };
  CircularizeOptions withBoundary;
  const CircularizeResult r = circularize(noisy, &zone, withBoundary);
  EXPECT_TRUE(r.converged) << r.message;
  const SphereZone sphere(Vector3d::Zero(), spec.sphere.radius); // same surface, no boundary
  const CircularizeResult free = circularize(noisy, &sphere, withBoundary);
  EXPECT_TRUE(free.converged) << free.message;
  EXPECT_LT(boundaryDistance(r.mesh), boundaryDistance(noisy));
  EXPECT_LT(boundaryDistance(r.mesh), boundaryDistance(free.mesh));
}

TEST(Circularize, CollapsedFacesFailTheCheck) {
  // A "circular" face whose fourth vertex doubles the third is a triangle, not a circular quad.
  PolygonMesh m;
  m.vertices = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(1, 1, 0), Vector3d(1 + 1e-7, 1, 0), Vector3d(0, 1, 0)};
  m.faces = {{0, 1, 2, 4}, {0, 1, 2, 3}}; // vertex 3 is within 1e-7 of a circle through 0, 1, 2
  const CircularityCheck check = checkCircularity(m, 1e-6);
  EXPECT_LE(check.perFace[0], 1e-15);
  EXPECT_TRUE(std::isinf(check.perFace[1]));
  EXPECT_EQ(check.collapsedFaces, 1);
  EXPECT_EQ(check.failedFaces, std::vector<int>{1});
  EXPECT_EQ(check.worstFace, 1);
}

TEST(Circularize, RefusesBadInputAndOptions) {
  PolygonMesh tri;
  tri.vertices = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)};
  tri.faces = {{0, 1, 2}};
  EXPECT_THROW(circularize(tri, nullptr, CircularizeOptions{}), InputError);
  CircularizeOptions bad;
  bad.tolerance = 0;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(circularize(cyclideNet(4), nullptr, bad), std::invalid_argument);
  bad = CircularizeOptions{};
  bad.decay = 1.5;
  EXPECT_FALSE(bad.validate().empty());
  bad = CircularizeOptions{};
  bad.minEdgeFraction = 0.7;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_TRUE(CircularizeOptions{}.validate().empty());
}
