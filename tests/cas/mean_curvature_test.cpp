// Mean curvature of CAS (paper §2.3, Lemma 3 and Definition 4) against analytic surfaces: every
// expected value here comes from the surface's own formulas, not from dupin.
#include "cas/mean_curvature.h"

#include "geometry/mobius.h"
#include "mesh/circular_nets.h"
#include "mesh/mesh_topology.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace dupin;
using Eigen::Vector3d;

namespace {

/// |H_v n_v − expected mean curvature vector| over all nodes, relative to |expected|; also fails
/// the test if a node's value is undefined.
template <class ExpectedVector>
double worstMeanCurvatureVectorError(const CyclidicCas& cas, ExpectedVector expected) {
  const std::vector<double> h = meanCurvature(cas);
  EXPECT_EQ(h.size(), cas.mesh.vertices.size());
  double worst = 0;
  for (size_t v = 0; v < h.size(); ++v) {
    EXPECT_TRUE(std::isfinite(h[v])) << "vertex " << v;
    const Vector3d want = expected(cas.mesh.vertices[v]);
    worst = std::max(worst, (h[v] * cas.frames[v].col(2) - want).norm() / want.norm());
  }
  return worst;
}

CyclidicCas casOf(const PolygonMesh& mesh) {
  CasOptions options;
  options.buildPatches = false; // the arcs are all mean curvature needs
  return buildCyclidicCas(mesh, options);
}

} // namespace

TEST(MeanCurvature, SphereGivesOneOverRadiusTowardTheCentre) {
  // Every arc of a CAS on a sphere lies on it, so κ_n = 1/R for every arc toward the centre: the
  // mean curvature vector H n_v is (c − v)/R² at every node, boundary and corners included.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Sphere;
  spec.sphere.radius = 3.0;
  spec.m = 6;
  spec.n = 9;
  const double r = spec.sphere.radius;
  const CyclidicCas cas = casOf(generateCircularNet(spec));
  EXPECT_LE(worstMeanCurvatureVectorError(cas, [&](const Vector3d& v) -> Vector3d { return -v / (r * r); }), 1e-9);
  // dupin orients a generated sphere with outward normals: H = −1/R (the documented sign).
  for (double h : meanCurvature(cas)) EXPECT_NEAR(h, -1.0 / r, 1e-9 / r);

  // Its image under an inversion is another sphere; centre and radius from the two image points of
  // the diameter through the inversion centre.
  const SphereInversion inv{Vector3d(5.0, -7.0, 4.0), 6.0};
  spec.inversion = inv;
  const Vector3d u = (Vector3d::Zero() - inv.centre).normalized();
  const double d = inv.centre.norm();
  const double near = inv.radius * inv.radius / (d - r), far = inv.radius * inv.radius / (d + r);
  const Vector3d centre = inv.centre + u * (near + far) / 2;
  const double radius = (near - far) / 2;
  const CyclidicCas image = casOf(generateCircularNet(spec));
  EXPECT_LE(worstMeanCurvatureVectorError(
                image, [&](const Vector3d& v) -> Vector3d { return (centre - v) / (radius * radius); }),
            1e-9);
}

TEST(MeanCurvature, TorusMatchesTheAnalyticMeanCurvature) {
  // Torus (ρ, z) = (R + r cos v, r sin v). With the normal N toward the tube's centre line the
  // principal curvatures are 1/r (tube circles) and cos v / (R + r cos v) (parallels), so
  // H = (R + 2 r cos v) / (2 r (R + r cos v)). A CAS on a torus net has the torus's curvature lines
  // as arcs (docs/cas-json.md), so Definition 4 is exact there.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Torus;
  spec.torus.majorRadius = 3.0; // R < 2r: H changes sign near the inner equator
  spec.torus.minorRadius = 2.0;
  spec.torus.tube = ParameterRange::degrees(-60, 200); // outer, crown and inner parts: H changes sign
  spec.m = 12;
  spec.n = 6;
  const double R = spec.torus.majorRadius, r = spec.torus.minorRadius;
  const CyclidicCas cas = casOf(generateCircularNet(spec));
  double hMin = 1e9, hMax = -1e9;
  const double worst = worstMeanCurvatureVectorError(cas, [&](const Vector3d& p) -> Vector3d {
    const double rho = std::hypot(p.x(), p.y()), cosV = (rho - R) / r;
    const Vector3d axisPoint(R * p.x() / rho, R * p.y() / rho, 0.0); // on the tube's centre line
    const double h = (R + 2 * r * cosV) / (2 * r * (R + r * cosV));
    hMin = std::min(hMin, h);
    hMax = std::max(hMax, h);
    return h * (axisPoint - p) / r;
  });
  EXPECT_LE(worst, 1e-9);
  EXPECT_LT(hMin, 0.0); // cos v < −R/(2r) near the inner equator: H < 0 toward the tube centre
  EXPECT_GT(hMax, 0.0);
}

TEST(MeanCurvature, CatenoidTendsToZeroWithTheEdgeLength) {
  // The catenoid ρ(z) = c cosh(z / c) is minimal. Sampled along meridians × parallels it is a
  // circular net (isosceles trapezoids); the CAS arcs along the meridians only approximate the
  // catenary, so |H| at interior nodes is a discretization error that must shrink with h.
  const double c = 1.0;
  double previous = 0;
  std::vector<double> orders;
  for (int k : {6, 12, 24}) {
    PolygonMesh mesh;
    const int m = k, n = k; // faces along z in [−c, c] and along the azimuth in [0, 90°]
    for (int i = 0; i <= m; ++i)
      for (int j = 0; j <= n; ++j) {
        const double z = -c + 2 * c * i / m, u = 0.5 * M_PI * j / n, rho = c * std::cosh(z / c);
        mesh.vertices.emplace_back(rho * std::cos(u), rho * std::sin(u), z);
      }
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) {
        const int a = i * (n + 1) + j;
        mesh.faces.push_back({a, a + 1, a + n + 2, a + n + 1});
      }
    const CyclidicCas cas = casOf(mesh);
    const MeshTopology topo(cas.mesh);
    const std::vector<double> h = meanCurvature(cas);
    double worst = 0;
    for (int v = 0; v < topo.numVertices(); ++v) {
      ASSERT_TRUE(std::isfinite(h[v])) << "vertex " << v;
      if (!topo.isBoundaryVertex(v)) worst = std::max(worst, std::abs(h[v]));
    }
    worst *= c; // relative to the largest principal curvature 1/c (at the waist)
    std::printf("catenoid %dx%d faces: max |H| c at interior nodes %.3e", m, n, worst);
    if (previous > 0) {
      orders.push_back(std::log2(previous / worst));
      std::printf(", order %.2f", orders.back());
    }
    std::printf("\n");
    previous = worst;
  }
  for (double order : orders) EXPECT_GE(order, 0.9);
  EXPECT_LT(previous, 1e-2);
}

namespace {
/// A circle through the origin with unit tangent t there and curvature vector k (k ⊥ t): the point
/// at arc length s and the unit tangent there pointing back toward the origin.
std::pair<Vector3d, Vector3d> circlePoint(const Vector3d& t, const Vector3d& k, double s) {
  const double kappa = k.norm();
  const Vector3d nrm = k / kappa;
  const Vector3d p = std::sin(kappa * s) / kappa * t + (1 - std::cos(kappa * s)) / kappa * nrm;
  const Vector3d back = -(std::cos(kappa * s) * t + std::sin(kappa * s) * nrm);
  return {p, back};
}

/// A general CAS with one node at `origin` and arcs in the tangent directions ψ (radians, in the
/// principal frame of a surface point with principal curvatures κ1, κ2 and normal along the frame's
/// z axis). Each arc has the normal curvature of Euler's formula, a random geodesic curvature, and
/// ends after arc length `length`. The whole picture is rotated by `rot` and moved to `origin`.
GeneralCas star(const std::vector<double>& psi, double k1, double k2, const Eigen::Matrix3d& rot,
                const Vector3d& origin, test::Rng& rng, double length = 0.3) {
  GeneralCas cas;
  cas.type = psi.size() == 3 ? CasType::Hex : CasType::Quad;
  cas.mesh.vertices.push_back(origin);
  const Vector3d n = rot.col(2);
  cas.normals.push_back(n);
  for (double a : psi) {
    const Vector3d t = rot * Vector3d(std::cos(a), std::sin(a), 0);
    const double kn = k1 * std::cos(a) * std::cos(a) + k2 * std::sin(a) * std::sin(a); // Euler
    const Vector3d k = kn * n + rng.uniform(-0.5, 0.5) * n.cross(t);
    const auto [p, back] = circlePoint(t, k, length);
    cas.mesh.vertices.push_back(origin + p);
    cas.normals.push_back(n); // the end nodes have one arc each: undefined whatever the normal
    GeneralCas::Edge e;
    e.v = 0;
    e.w = static_cast<int>(cas.mesh.vertices.size()) - 1;
    e.avw = t;
    e.awv = back;
    cas.edges.push_back(e);
  }
  return cas;
}
} // namespace

TEST(MeanCurvature, Lemma3AndDefinition4GiveTheMeanOfThePrincipalCurvatures) {
  test::Rng rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    const double k1 = rng.uniform(-2, 2), k2 = rng.uniform(-2, 2), phi = rng.uniform(0, M_PI);
    const Eigen::Matrix3d rot = rng.rotation();
    const Vector3d origin = rng.point(5);
    const double want = (k1 + k2) / 2;
    SCOPED_TRACE(trial);
    // Hexagonal CAS: three arcs at 120° (Lemma 3).
    const std::vector<double> hex =
        meanCurvature(star({phi, phi + 2 * M_PI / 3, phi + 4 * M_PI / 3}, k1, k2, rot, origin, rng));
    EXPECT_NEAR(hex[0], want, 1e-12);
    for (size_t v = 1; v < hex.size(); ++v) EXPECT_TRUE(std::isnan(hex[v])) << "an end node has one arc";
    // Right-angled quad CAS, interior node and boundary node of valence 3 (Definition 4).
    EXPECT_NEAR(meanCurvature(star({phi, phi + M_PI / 2, phi + M_PI, phi + 3 * M_PI / 2}, k1, k2, rot, origin, rng))[0],
                want, 1e-12);
    EXPECT_NEAR(meanCurvature(star({phi, phi + M_PI / 2, phi + M_PI}, k1, k2, rot, origin, rng, 0.2))[0], want, 1e-12);
    // Triangular CAS: six arcs at 60° (three families).
    std::vector<double> six;
    for (int j = 0; j < 6; ++j) six.push_back(phi + j * M_PI / 3);
    EXPECT_NEAR(meanCurvature(star(six, k1, k2, rot, origin, rng))[0], want, 1e-12);
    // Arrangements the mean curvature is not determined by: a hex boundary node (two arcs at 120°),
    // a quad CAS at 60°.
    EXPECT_TRUE(std::isnan(meanCurvature(star({phi, phi + 2 * M_PI / 3}, k1, k2, rot, origin, rng))[0]));
    EXPECT_TRUE(std::isnan(
        meanCurvature(star({phi, phi + M_PI / 3, phi + M_PI, phi + 4 * M_PI / 3}, k1, k2, rot, origin, rng))[0]));
  }
}

TEST(MeanCurvature, SummarySkipsUndefinedNodes) {
  const MeanCurvatureSummary s = summarizeMeanCurvature({2.0, NAN, -1.0, 0.5});
  EXPECT_EQ(s.defined, 3);
  EXPECT_EQ(s.undefined, 1);
  EXPECT_DOUBLE_EQ(s.min, -1.0);
  EXPECT_DOUBLE_EQ(s.max, 2.0);
  EXPECT_DOUBLE_EQ(s.mean, 0.5);
  const nlohmann::json j = meanCurvatureToJson({1.5, NAN});
  EXPECT_EQ(j.dump(), "[1.5,null]");
}

TEST(MeanCurvature, MeanCurvatureSphereIsMobiusInvariant) {
  // Paper §2.3: encoded as the sphere tangent to the node's plane with centre v + n_v / H_v, the
  // mean curvature of a CAS is a Möbius invariant. The CAS of an inverted circular net is the
  // inverted CAS (docs/cas-json.md), so the inversion of each node's sphere must be the sphere of
  // the image node. An ellipsoidal dome lies on no cyclide (H varies, the arcs are not curvature
  // lines); both its principal curvatures are positive, so no sphere degenerates to a plane.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  spec.dome.height = 6.0;
  spec.m = 6;
  spec.n = 9;
  const CyclidicCas cas = casOf(generateCircularNet(spec));
  const SphereInversion inv{Vector3d(13.0, -21.0, 17.0), 25.0};
  spec.inversion = inv;
  const CyclidicCas image = casOf(generateCircularNet(spec));
  const std::vector<double> h = meanCurvature(cas), hImage = meanCurvature(image);
  ASSERT_EQ(h.size(), hImage.size());
  double worst = 0, hMin = 1e9, hMax = 0;
  for (size_t v = 0; v < h.size(); ++v) {
    ASSERT_TRUE(std::isfinite(h[v]) && std::isfinite(hImage[v])) << "vertex " << v;
    hMin = std::min(hMin, std::abs(h[v]));
    hMax = std::max(hMax, std::abs(h[v]));
    // The sphere (C, r) and its image (C', r') under x ↦ c + ρ²(x − c)/‖x − c‖², for ‖C − c‖ ≠ r.
    const Vector3d C = cas.mesh.vertices[v] + cas.frames[v].col(2) / h[v];
    const double r = 1.0 / std::abs(h[v]), d2 = (C - inv.centre).squaredNorm();
    const double rho2 = inv.radius * inv.radius;
    const Vector3d imageCentre = inv.centre + rho2 * (C - inv.centre) / (d2 - r * r);
    const double imageRadius = rho2 * r / std::abs(d2 - r * r);
    const Vector3d p = image.mesh.vertices[v];
    ASSERT_LE((p - inv.apply(cas.mesh.vertices[v])).norm(), 1e-9 * inv.radius) << "same vertex order";
    // Mean curvature vector of the image sphere at p against H' n' of the image CAS.
    const Vector3d want = (imageCentre - p) / (imageRadius * imageRadius);
    worst = std::max(worst, (hImage[v] * image.frames[v].col(2) - want).norm() / want.norm());
  }
  EXPECT_LE(worst, 1e-8);
  EXPECT_GT(hMax / hMin, 1.1); // H does vary over the dome
}
