// Curvature-line networks on analytic surfaces, judged against the exact principal directions.
#include "surface/curvature_network.h"

#include "cas/circularize.h"
#include "cas/cyclidic_cas.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/analytic_surfaces.h"
#include "surface/reference_surface.h"

#include "support/surface_distance.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace dupin {
namespace {

struct AngleErrors {
  double mean = 0, max = 0;
  int edges = 0;
};

/// Angle between every network edge and the exact principal direction it should follow at the
/// edge midpoint (u-edges: d1 of the field, which must be one of the two exact directions; the
/// v-edges the other one), in degrees. Also checks that u-edges keep to one principal family.
AngleErrors exactAngleErrors(const AnalyticSurface& surface, const NetworkResult& network) {
  AngleErrors errors;
  int familyOfU = -1; // 1 if u-edges follow the exact d1 family, 2 for d2
  double sum = 0;
  for (const auto& quad : network.quads.faces)
    for (int k = 0; k < 4; ++k) {
      const int a = quad[k], b = quad[(k + 1) % 4];
      if (a > b) continue; // each interior edge once (boundary edges in one direction only: fine)
      const Eigen::Vector3d mid = 0.5 * (network.quads.vertices[a] + network.quads.vertices[b]);
      const PrincipalCurvatures exact = surface.curvatures(mid);
      Eigen::Vector3d chord = network.quads.vertices[b] - network.quads.vertices[a];
      chord -= exact.normal.dot(chord) * exact.normal;
      chord.normalize();
      const bool alongU = network.gridIndex[a].y() == network.gridIndex[b].y();
      const double to1 = std::acos(std::min(1.0, std::abs(chord.dot(exact.d1)))) * 180 / M_PI;
      const double to2 = std::acos(std::min(1.0, std::abs(chord.dot(exact.d2)))) * 180 / M_PI;
      if (familyOfU < 0) familyOfU = (alongU == (to1 < to2)) ? 1 : 2;
      const bool wants1 = alongU == (familyOfU == 1);
      const double angle = wants1 ? to1 : to2;
      sum += angle;
      errors.max = std::max(errors.max, angle);
      ++errors.edges;
    }
  errors.mean = errors.edges ? sum / errors.edges : 0;
  return errors;
}

void expectManifoldDisk(const NetworkResult& network) {
  validateMesh(network.quads, MeshRequirements{4}, "network");
  const MeshTopology topology(network.quads);
  EXPECT_EQ(topology.numComponents(), 1);
  EXPECT_EQ(topology.boundaryLoops().size(), 1u);
  EXPECT_EQ(topology.eulerCharacteristic(), 1);
  EXPECT_EQ(network.parameters.size(), network.quads.vertices.size());
}

using test::distanceToSurface;

/// Network vertices lie on the triangle mesh of the surface, hence within the mesh's chordal
/// error of the analytic surface.
void expectOnSurface(const AnalyticSurface& surface, const NetworkResult& network, double tolerance) {
  double worst = 0;
  for (const auto& p : network.quads.vertices) {
    const Eigen::Vector3d n = surface.normal(p);
    // |F| / |∇F| approximates the distance to the zero set to first order.
    const double f = surface.implicitValue(p);
    const double step = 1e-6;
    const double slope = (surface.implicitValue(p + step * n) - surface.implicitValue(p - step * n)) / (2 * step);
    worst = std::max(worst, std::abs(f / slope));
  }
  EXPECT_LT(worst, tolerance);
}

struct Case {
  const char* name;
  const AnalyticSurface* surface;
  int resolution;
  int rows, cols;
};

/// The three analytic test surfaces (z is the middle axis of the ellipsoid: its four umbilics lie
/// on the equator, outside the cap), networked with the given grids.
struct AnalyticCases {
  EllipsoidCap cap{3, 1.5, 2, 1.0};
  HyperbolicParaboloid saddle{1.2, 1.6, 1.0};
  SurfaceOfRevolution catenoid = SurfaceOfRevolution::catenoid(1, -0.8, 1.2, 2.5);
  std::vector<Case> withGrids(int square, int rows, int cols) const {
    return {{"ellipsoid cap", &cap, 40, square, square},
            {"hyperbolic paraboloid", &saddle, 40, square, square},
            {"catenoid (surface of revolution)", &catenoid, 40, rows, cols}};
  }
};

NetworkResult networkOf(const Case& c, const PolygonMesh& mesh) {
  NetworkOptions options;
  options.rows = c.rows;
  options.cols = c.cols;
  return curvatureNetwork(mesh, options, c.name);
}

TEST(CurvatureNetwork, FollowsTheExactPrincipalDirectionsOnAnalyticSurfaces) {
  const AnalyticCases surfaces;
  for (const Case& c : surfaces.withGrids(16, 14, 20)) {
    SCOPED_TRACE(c.name);
    const PolygonMesh mesh = c.surface->mesh(c.resolution);
    const NetworkResult network = networkOf(c, mesh);
    expectManifoldDisk(network);
    EXPECT_GT(network.quads.numFaces(), c.rows * c.cols / 3);
    EXPECT_EQ(network.flippedTriangles, 0);
    EXPECT_EQ(network.umbilicRegions.size(), 0u);
    const AngleErrors errors = exactAngleErrors(*c.surface, network);
    std::printf("[ measure  ] %s: %d triangles -> %d quads; angle to the exact principal directions: mean %.3f°, "
                "max %.3f° (self-reported vs field: mean %.3f°, max %.3f°); %.3f s\n",
                c.name, mesh.numFaces(), network.quads.numFaces(), errors.mean, errors.max, network.meanAngleError,
                network.maxAngleError, network.seconds);
    EXPECT_LT(errors.mean, 0.5);
    EXPECT_LT(errors.max, 3.0);
  }
}

// Issue 5 end to end: network -> circularize (f_prox to the triangle mesh) -> cyclidic CAS; every
// patch (sampled at 5 × 5 parameters, arcs included) stays within 1% of the diagonal of Φ.
TEST(CurvatureNetwork, CyclidicCasFromTheNetworkStaysNearTheSurface) {
  const AnalyticCases surfaces;
  for (const Case& c : surfaces.withGrids(12, 10, 14)) {
    SCOPED_TRACE(c.name);
    const PolygonMesh mesh = c.surface->mesh(c.resolution);
    const NetworkResult network = networkOf(c, mesh);
    const auto reference = ReferenceSurface::fromMesh(mesh, c.name);
    const CircularizeResult circular = circularize(network.quads, reference.get(), CircularizeOptions());
    ASSERT_TRUE(circular.converged) << circular.message;
    EXPECT_LE(circular.maxCircularity, 1e-10);
    const CyclidicCas cas = buildCyclidicCas(circular.mesh, CasOptions());
    const double diagonal = reference->diagonal();
    double worstVertex = 0, worstPatch = 0;
    for (const auto& p : cas.mesh.vertices) worstVertex = std::max(worstVertex, distanceToSurface(*c.surface, p));
    for (const auto& patch : cas.patches)
      for (int i = 0; i <= 4; ++i)
        for (int j = 0; j <= 4; ++j)
          worstPatch = std::max(worstPatch, distanceToSurface(*c.surface, patch.point(i / 4.0, j / 4.0)));
    std::printf("[ measure  ] %s: %d quads circular to %.2g; vertices within %.2g, patches within %.2g of the "
                "diagonal; s_pl %.2g deg, s_cons %.2g\n",
                c.name, cas.mesh.numFaces(), circular.maxCircularity, worstVertex / diagonal, worstPatch / diagonal,
                cas.metrics.sPl, cas.metrics.sCons);
    EXPECT_LT(worstVertex / diagonal, 0.01);
    EXPECT_LT(worstPatch / diagonal, 0.01);
  }
}

TEST(CurvatureNetwork, SpacingGivesEdgesOfAboutThatLength) {
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  NetworkOptions options;
  options.spacing = 0.1;
  const NetworkResult network = curvatureNetwork(saddle.mesh(30), options, "saddle");
  expectManifoldDisk(network);
  double sum = 0;
  int count = 0;
  for (const auto& quad : network.quads.faces)
    for (int k = 0; k < 4; ++k) {
      sum += (network.quads.vertices[quad[k]] - network.quads.vertices[quad[(k + 1) % 4]]).norm();
      ++count;
    }
  EXPECT_NEAR(sum / count, 0.1, 0.02);
  expectOnSurface(saddle, network, 0.01);
}

TEST(CurvatureNetwork, RefusesSurfacesThatAreNotDisks) {
  const auto tube = SurfaceOfRevolution::cylinder(1.5, 4, 2 * M_PI);
  NetworkOptions options;
  options.rows = options.cols = 4;
  try {
    curvatureNetwork(tube.mesh(6), options, "tube.obj");
    FAIL() << "a cylinder must be refused";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "tube.obj");
    EXPECT_NE(error.reason().find("disk-like"), std::string::npos) << error.reason();
  }
}

TEST(CurvatureNetwork, RefusesBadOptionsAndTooLargeSpacing) {
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  NetworkOptions none;
  EXPECT_THROW(curvatureNetwork(saddle.mesh(8), none, "s"), std::invalid_argument);
  NetworkOptions both;
  both.spacing = 0.1;
  both.rows = both.cols = 3;
  EXPECT_THROW(curvatureNetwork(saddle.mesh(8), both, "s"), std::invalid_argument);
  NetworkOptions huge;
  huge.spacing = 10;
  EXPECT_THROW(curvatureNetwork(saddle.mesh(8), huge, "s"), InputError);
  NetworkOptions tiny;
  tiny.spacing = 1e-7;
  EXPECT_THROW(curvatureNetwork(saddle.mesh(8), tiny, "s"), InputError);
}

TEST(CurvatureNetwork, ReportsUmbilicRegions) {
  // A triaxial ellipsoid cap around its shortest axis contains two of the four umbilics
  // (in the plane y = 0 of the longest and shortest axes, at x = ±a √((a² − b²)/(a² − c²))).
  const double a = 3, b = 2, c = 1.5;
  const EllipsoidCap cap(a, b, c, 1.3);
  NetworkOptions options;
  options.rows = options.cols = 12;
  const NetworkResult network = curvatureNetwork(cap.mesh(40), options, "cap");
  // The network avoids the folds of the (u, v) map around the umbilics: it may have holes there.
  validateMesh(network.quads, MeshRequirements{4}, "network");
  EXPECT_EQ(MeshTopology(network.quads).numComponents(), 1);
  ASSERT_GE(network.umbilicRegions.size(), 2u);
  const double ux = a * std::sqrt((a * a - b * b) / (a * a - c * c));
  const double uz = c * std::sqrt((b * b - c * c) / (a * a - c * c));
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d centroid = network.umbilicRegions[k].centroid;
    const double toNearest =
        std::min((centroid - Eigen::Vector3d(ux, 0, uz)).norm(), (centroid - Eigen::Vector3d(-ux, 0, uz)).norm());
    EXPECT_LT(toNearest, 0.3) << centroid.transpose();
  }
}

} // namespace
} // namespace dupin
