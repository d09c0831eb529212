#include "surface/curvature.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/analytic_surfaces.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

namespace dupin {
namespace {

/// Angle in degrees between two lines (directions up to sign).
double lineAngleDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180 / M_PI;
}

double percentile(std::vector<double> x, double q) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  return x[std::min(x.size() - 1, static_cast<size_t>(q * (x.size() - 1) + 0.5))];
}

/// Errors of the fitted curvatures against the exact ones at the vertices selected by `use`.
struct Comparison {
  std::vector<double> curvatureError; ///< max(|Δk1|, |Δk2|) / max |k| of the surface
  std::vector<double> d1Angle;        ///< degrees, where the exact k1 − k2 >= 0.1 max |k|
  std::vector<double> normalAngle;    ///< degrees
  int umbilics = 0, compared = 0;
};

template <class Use>
Comparison compare(const AnalyticSurface& surface, const PolygonMesh& mesh, const std::vector<PrincipalCurvatures>& fit,
                   Use use) {
  Comparison c;
  const double kMax = surface.maxCurvature();
  for (int v = 0; v < mesh.numVertices(); ++v) {
    if (!use(v)) continue;
    const PrincipalCurvatures& f = fit[v];
    EXPECT_TRUE(f.fitted) << "vertex " << v;
    EXPECT_GE(f.k1, f.k2);
    EXPECT_NEAR((f.d1.cross(f.d2) - f.normal).norm(), 0, 1e-9);
    const PrincipalCurvatures e = surface.curvatures(mesh.vertices[v]);
    ++c.compared;
    c.umbilics += f.umbilic;
    c.curvatureError.push_back(std::max(std::abs(f.k1 - e.k1), std::abs(f.k2 - e.k2)) / kMax);
    c.normalAngle.push_back(lineAngleDegrees(f.normal, e.normal));
    EXPECT_GT(f.normal.dot(e.normal), 0) << "vertex " << v;
    if (e.k1 - e.k2 >= 0.1 * kMax) c.d1Angle.push_back(lineAngleDegrees(f.d1, e.d1));
  }
  return c;
}

void print(const char* name, const Comparison& c) {
  std::printf("[ measure  ] %s: %d vertices, curvature error / max|k|: median %.2e, 95%% %.2e, max %.2e; d1 angle "
              "(deg, %zu vertices): median %.3f, 95%% %.3f, max %.3f; normal angle max %.3f deg; %d umbilic\n",
              name, c.compared, percentile(c.curvatureError, 0.5), percentile(c.curvatureError, 0.95),
              percentile(c.curvatureError, 1), c.d1Angle.size(), percentile(c.d1Angle, 0.5),
              percentile(c.d1Angle, 0.95), percentile(c.d1Angle, 1), percentile(c.normalAngle, 1), c.umbilics);
}

TEST(PrincipalCurvatures, SphereIsUmbilicEverywhere) {
  const double r = 2;
  const EllipsoidCap sphere(r, r, r, M_PI);
  const PolygonMesh mesh = sphere.mesh(16);
  const auto fit = principalCurvatures(mesh);
  const Comparison c = compare(sphere, mesh, fit, [](int) { return true; });
  print("sphere R = 2 (geodesic, 2562 vertices)", c);
  EXPECT_EQ(c.umbilics, mesh.numVertices());
  EXPECT_LT(percentile(c.curvatureError, 1), 0.01); // k1 = k2 = −1/R within 1%
  for (const auto& f : fit) EXPECT_LT(f.k1, 0) << "outward normals: the sphere bends away";

  // Reversed faces flip the normal and the signs: k = +1/R.
  PolygonMesh reversed = mesh;
  for (auto& f : reversed.faces) std::reverse(f.begin(), f.end());
  const auto flipped = principalCurvatures(reversed);
  for (int v = 0; v < mesh.numVertices(); ++v) {
    EXPECT_NEAR(flipped[v].k1, -fit[v].k2, 1e-9);
    EXPECT_NEAR(flipped[v].k2, -fit[v].k1, 1e-9);
    EXPECT_LT(flipped[v].normal.dot(fit[v].normal), -0.999);
  }
}

/// A degree-2 jet over a neighbourhood of radius ρ overestimates the curvature of a circle by
/// about (κ ρ)² / 4 (the quartic term of the arc), so the error is O(h²): halving h divides it by
/// about 4. Directions follow the axis (k1 = 0) and the circle (k2 = −1/R).
TEST(PrincipalCurvatures, CylinderFollowsAxisAndCircle) {
  const double r = 1.5, height = 4;
  const auto cylinder = SurfaceOfRevolution::cylinder(r, height, 2 * M_PI);
  double previous = 0;
  for (int resolution : {24, 48}) {
    const PolygonMesh mesh = cylinder.mesh(resolution);
    const auto fit = principalCurvatures(mesh);
    auto interior = [&](int v) { return mesh.vertices[v].z() > 1e-9 && mesh.vertices[v].z() < height - 1e-9; };
    const Comparison inside = compare(cylinder, mesh, fit, interior);
    const Comparison rim = compare(cylinder, mesh, fit, [&](int v) { return !interior(v); });
    print(resolution == 24 ? "cylinder R = 1.5, 24 rows, interior" : "cylinder R = 1.5, 48 rows, interior", inside);
    print(resolution == 24 ? "cylinder R = 1.5, 24 rows, boundary rows" : "cylinder R = 1.5, 48 rows, boundary rows",
          rim);
    EXPECT_EQ(inside.umbilics + rim.umbilics, 0);
    EXPECT_LT(percentile(inside.curvatureError, 1), 0.02);
    EXPECT_LT(percentile(inside.d1Angle, 1), 0.1);
    EXPECT_LT(percentile(rim.curvatureError, 1), 0.02);
    EXPECT_LT(percentile(rim.d1Angle, 1), 0.5);
    for (int v = 0; v < mesh.numVertices(); ++v) {
      if (!interior(v)) continue;
      EXPECT_NEAR(fit[v].k1, 0, 1e-3 / r);
      EXPECT_NEAR(fit[v].k2, -1 / r, 0.02 / r);
      const Eigen::Vector3d circle = Eigen::Vector3d::UnitZ().cross(mesh.vertices[v]).normalized();
      EXPECT_LT(lineAngleDegrees(fit[v].d2, circle), 0.1);
    }
    if (previous > 0) {
      EXPECT_LT(percentile(inside.curvatureError, 1), previous / 3) << "not O(h²)";
    }
    previous = percentile(inside.curvatureError, 1);
  }
}

/// At the saddle the mesh neighbourhood is symmetric and the surface is a quadric graph over the
/// tangent plane, so the degree-2 jet is exact up to rounding.
TEST(PrincipalCurvatures, HyperbolicParaboloidSaddle) {
  const double a = 1.5, b = 2;
  const HyperbolicParaboloid saddle(a, b, 1.2);
  const PolygonMesh mesh = saddle.mesh(20);
  const auto fit = principalCurvatures(mesh);
  ASSERT_TRUE(mesh.vertices[0].isZero());
  const PrincipalCurvatures& o = fit[0];
  EXPECT_NEAR(o.k1, 1 / (a * a), 1e-9);
  EXPECT_NEAR(o.k2, -1 / (b * b), 1e-9);
  EXPECT_NEAR(std::abs(o.d1.x()), 1, 1e-9);
  EXPECT_NEAR(o.normal.z(), 1, 1e-12);
  EXPECT_FALSE(o.umbilic);
  std::printf("[ measure  ] saddle a = %g, b = %g: k1 = %.12f (1/a^2 = %.12f), k2 = %.12f (-1/b^2 = %.12f)\n", a, b,
              o.k1, 1 / (a * a), o.k2, -1 / (b * b));
  const Comparison c = compare(saddle, mesh, fit, [&](int v) { return mesh.vertices[v].head<2>().norm() < 1.1; });
  print("hyperbolic paraboloid (interior)", c);
  EXPECT_LT(percentile(c.curvatureError, 1), 0.02);
  EXPECT_LT(percentile(c.d1Angle, 1), 1.0);
}

/// A general (non-symmetric) ellipsoid: the fit against the analytic principal curvatures. The
/// d1 angle is compared where the exact k1 − k2 >= 0.1 max |k| (away from the four umbilics).
TEST(PrincipalCurvatures, EllipsoidMatchesAnalyticPrincipalDirections) {
  const EllipsoidCap ellipsoid(3, 2, 1.5, M_PI);
  const PolygonMesh mesh = ellipsoid.mesh(24);
  const auto fit = principalCurvatures(mesh);
  const Comparison c = compare(ellipsoid, mesh, fit, [](int) { return true; });
  print("ellipsoid 3 x 2 x 1.5 (geodesic, 5762 vertices)", c);
  EXPECT_LT(percentile(c.curvatureError, 1), 0.01);
  EXPECT_LT(percentile(c.d1Angle, 0.95), 0.5);
  EXPECT_LT(percentile(c.d1Angle, 1), 1.5);
  EXPECT_LT(percentile(c.normalAngle, 1), 0.5);
  EXPECT_LT(c.umbilics, c.compared / 50); // only around the four umbilics
}

/// The ellipsoid cap, meshed by the azimuthal map of the hexagonal disk (irregular, stretched
/// triangles, unlike the geodesic ellipsoid): the degree-2 jet error is O(h) inside (vertices at
/// least two rings from the boundary, full 2-rings) and larger, but also O(h), on the last two
/// rings, whose 2-rings are one-sided.
TEST(PrincipalCurvatures, EllipsoidCapInsideAndAtTheBoundary) {
  const double capAngle = 1.2;
  const EllipsoidCap cap(3, 2, 1.5, capAngle);
  double previousInside = 0, previousRim = 0;
  for (int rings : {16, 32}) {
    const PolygonMesh mesh = cap.mesh(rings);
    const auto fit = principalCurvatures(mesh);
    // Polar angle θ of a vertex: its disk ring is θ / capAngle · rings.
    auto ring = [&](int v) {
      const Eigen::Vector3d& p = mesh.vertices[v];
      return static_cast<int>(std::lround(std::acos(std::clamp(p.z() / 1.5, -1.0, 1.0)) / capAngle * rings));
    };
    const Comparison inside = compare(cap, mesh, fit, [&](int v) { return ring(v) <= rings - 2; });
    const Comparison rim = compare(cap, mesh, fit, [&](int v) { return ring(v) > rings - 2; });
    print(rings == 16 ? "ellipsoid cap, 16 rings, inside" : "ellipsoid cap, 32 rings, inside", inside);
    print(rings == 16 ? "ellipsoid cap, 16 rings, last two rings" : "ellipsoid cap, 32 rings, last two rings", rim);
    EXPECT_LT(percentile(inside.curvatureError, 1), 0.05);
    EXPECT_LT(percentile(inside.d1Angle, 0.95), 0.6);
    EXPECT_LT(percentile(inside.d1Angle, 1), 2.0);
    EXPECT_LT(percentile(rim.curvatureError, 1), 0.2);
    if (previousRim > 0) {
      EXPECT_LT(percentile(inside.curvatureError, 1), 0.7 * previousInside) << "not O(h)";
      EXPECT_LT(percentile(rim.curvatureError, 1), 0.7 * previousRim) << "not O(h)";
    }
    previousInside = percentile(inside.curvatureError, 1);
    previousRim = percentile(rim.curvatureError, 1);
  }
}

/// Quad meshes are accepted (neighbourhoods through shared faces). On a coarse quad cylinder
/// (9° per column) the degree-2 bias (κ ρ)² / 4 is visible; degree 3 has the same (the cubic terms
/// vanish by symmetry), degree 4 fits the quartic term and removes most of it.
TEST(PrincipalCurvatures, HigherJetDegreesAndQuadMeshes) {
  const auto cylinder = SurfaceOfRevolution::cylinder(1, 2, 2 * M_PI);
  PolygonMesh quads;
  const int m = 40, n = 12;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i < m; ++i)
      quads.vertices.emplace_back(std::cos(2 * M_PI * i / m), std::sin(2 * M_PI * i / m), 2.0 * j / n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i)
      quads.faces.push_back({j * m + i, j * m + (i + 1) % m, (j + 1) * m + (i + 1) % m, (j + 1) * m + i});
  double error[5] = {};
  for (int degree : {2, 3, 4}) {
    CurvatureOptions options;
    options.jetDegree = degree;
    const auto fit = principalCurvatures(quads, options);
    const Comparison c = compare(cylinder, quads, fit, [&](int v) { return v >= 2 * m && v < (n - 1) * m; });
    error[degree] = percentile(c.curvatureError, 1);
    EXPECT_LT(percentile(c.d1Angle, 1), 0.1) << "degree " << degree;
  }
  std::printf("[ measure  ] quad cylinder, 9 deg columns: max curvature error / max|k| for jet degree 2, 3, 4: "
              "%.2e, %.2e, %.2e\n",
              error[2], error[3], error[4]);
  const double theta = 2 * 2 * M_PI / m; // the 2-ring's angular radius
  EXPECT_NEAR(error[2], theta * theta / 4, 0.3 * theta * theta / 4);
  EXPECT_LT(error[4], error[2] / 10);
}

TEST(PrincipalCurvatures, RefusesBadInputAndReportsUnfittableVertices) {
  EXPECT_THROW(principalCurvatures(PolygonMesh()), InputError);
  PolygonMesh nan = planarDisk(1, 3);
  nan.vertices[5].z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(principalCurvatures(nan), InputError);
  PolygonMesh bad = planarDisk(1, 3);
  bad.faces[0][0] = -1;
  EXPECT_THROW(principalCurvatures(bad), InputError);
  CurvatureOptions options;
  options.jetDegree = 5;
  EXPECT_THROW(principalCurvatures(planarDisk(1, 3), options), std::invalid_argument);
  options = CurvatureOptions();
  options.maxRings = 1;
  EXPECT_NE(options.validate(), "");

  // A lone triangle (3 points < 6) and an unused vertex are reported, not refused; a plane has
  // k1 = k2 = 0 and is umbilic (|k1 − k2| <= tolerance / diagonal).
  PolygonMesh mesh = planarDisk(1, 3);
  const int first = mesh.numVertices();
  mesh.vertices.insert(mesh.vertices.end(), {{5, 0, 0}, {6, 0, 0}, {5, 1, 0}, {9, 9, 9}});
  mesh.faces.push_back({first, first + 1, first + 2});
  const auto fit = principalCurvatures(mesh);
  for (int v = 0; v < first; ++v) {
    EXPECT_TRUE(fit[v].fitted);
    EXPECT_NEAR(fit[v].k1, 0, 1e-9);
    EXPECT_NEAR(fit[v].k2, 0, 1e-9);
    EXPECT_TRUE(fit[v].umbilic);
    EXPECT_NEAR(fit[v].normal.z(), 1, 1e-12);
  }
  for (int v = first; v < first + 4; ++v) {
    EXPECT_FALSE(fit[v].fitted);
    EXPECT_FALSE(fit[v].umbilic);
    EXPECT_EQ(fit[v].k1, 0);
  }
  EXPECT_NEAR(fit[first].normal.z(), 1, 1e-12);
  EXPECT_TRUE(fit[first + 3].normal.isZero());
}

} // namespace
} // namespace dupin
