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
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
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
      // Edges to a corner moved onto the boundary follow the boundary, not a curvature line.
      if (network.onSurfaceBoundary[a] || network.onSurfaceBoundary[b] || network.onFoldBoundary[a] ||
          network.onFoldBoundary[b])
        continue;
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

/// Independent coverage of the saddle z = (x²/a² − y²/b²)/2 over the unit disk (a graph): the
/// area element √(1 + f_x² + f_y²) integrated on a fine polar grid of the disk, counting the points
/// whose (x, y) lies in the (x, y) shadow of a network quad (both triangulations of the quad
/// tried: the quads are nearly planar). Over the exact surface, not the triangle mesh.
double saddleCoverage(const NetworkResult& network, double a, double b) {
  auto inTriangle = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q0, const Eigen::Vector2d& q1,
                       const Eigen::Vector2d& q2) {
    auto side = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v, const Eigen::Vector2d& w) {
      return (v - u).x() * (w - u).y() - (v - u).y() * (w - u).x();
    };
    const double s0 = side(q0, q1, p), s1 = side(q1, q2, p), s2 = side(q2, q0, p);
    return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
  };
  std::vector<std::array<Eigen::Vector2d, 4>> shadows;
  for (const auto& quad : network.quads.faces) {
    std::array<Eigen::Vector2d, 4> q;
    for (int k = 0; k < 4; ++k) q[k] = network.quads.vertices[quad[k]].head<2>();
    shadows.push_back(q);
  }
  double total = 0, covered = 0;
  const int radial = 200, angular = 400;
  for (int i = 0; i < radial; ++i)
    for (int j = 0; j < angular; ++j) {
      const double r = (i + 0.5) / radial, t = 2 * M_PI * (j + 0.5) / angular;
      const Eigen::Vector2d p(r * std::cos(t), r * std::sin(t));
      const double fx = p.x() / (a * a), fy = -p.y() / (b * b);
      const double dA = r * std::sqrt(1 + fx * fx + fy * fy);
      total += dA;
      for (const auto& q : shadows)
        if (inTriangle(p, q[0], q[1], q[2]) || inTriangle(p, q[0], q[2], q[3]) || inTriangle(p, q[0], q[1], q[3]) ||
            inTriangle(p, q[1], q[2], q[3])) {
          covered += dA;
          break;
        }
    }
  return covered / total;
}

// Issue 14: the network reaches the boundary (cut cells kept, corners moved onto ∂Φ), its
// coverage is reported honestly, and the flagged boundary vertices lie on ∂Φ.
TEST(CurvatureNetwork, CoversTheSurfaceUpToItsBoundary) {
  const double a = 1.2, b = 1.6;
  const HyperbolicParaboloid saddle(a, b, 1.0);
  const PolygonMesh mesh = saddle.mesh(40);
  NetworkOptions options;
  options.spacing = 0.15;
  const NetworkResult network = curvatureNetwork(mesh, options, "saddle");
  options.boundaryCells = false;
  const NetworkResult staircase = curvatureNetwork(mesh, options, "saddle");
  expectManifoldDisk(network);
  expectManifoldDisk(staircase);
  const double exact = saddleCoverage(network, a, b), exactStaircase = saddleCoverage(staircase, a, b);
  std::printf("[ measure  ] saddle, spacing 0.15: whole cells cover %.1f %% (reported %.1f %%), with the cut cells "
              "%.1f %% (reported %.1f %%; %d cut cells)\n",
              100 * exactStaircase, 100 * staircase.coveredAreaFraction, 100 * exact, 100 * network.coveredAreaFraction,
              network.boundaryQuads);
  EXPECT_NEAR(network.coveredAreaFraction, exact, 0.01);
  EXPECT_NEAR(staircase.coveredAreaFraction, exactStaircase, 0.01);
  EXPECT_GE(exact, 0.9);
  EXPECT_GT(exact, exactStaircase + 0.05);
  EXPECT_GT(network.boundaryQuads, 0);
  // No folds on the saddle: all the uncovered area is at the rim.
  EXPECT_EQ(network.uncoveredByFolds, 0.0);
  EXPECT_NEAR(network.uncoveredInDomain, 1 - exact, 0.01);
  // Flagged vertices lie on the rim x² + y² = 1 (up to the chords of the mesh's boundary polygon);
  // most boundary vertices of the network are flagged (the others sit at notches where a
  // degenerate cut cell was dropped).
  const MeshTopology topology(network.quads);
  int boundary = 0, flagged = 0;
  for (int v = 0; v < network.quads.numVertices(); ++v) {
    const Eigen::Vector3d& p = network.quads.vertices[v];
    EXPECT_EQ(network.onFoldBoundary[v], 0);
    if (network.onSurfaceBoundary[v]) {
      EXPECT_TRUE(topology.isBoundaryVertex(v)) << v;
      EXPECT_NEAR(p.head<2>().norm(), 1.0, 2e-3) << v;
      ++flagged;
    } else {
      EXPECT_LT(p.head<2>().norm(), 1.0 - 0.2 * options.spacing) << v;
    }
    boundary += topology.isBoundaryVertex(v);
  }
  EXPECT_GE(flagged, 0.5 * boundary);
  // The interior edges still follow the exact principal directions.
  const AngleErrors errors = exactAngleErrors(saddle, network);
  EXPECT_LT(errors.max, 3.0);
}

// Issue 14: circularize keeps a principal net principal. On the saddle's network, with the cut
// cells at the boundary, the corners of the whole cells stay within a few degrees of 90°, the
// faces become circular to 1e-10, and the vertices stay near the surface; without the corner
// term and with every boundary vertex pulled to ∂Φ (the behaviour before) they skewed.
TEST(CurvatureNetwork, CircularizeKeepsTheCornersOfAPrincipalNet) {
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  const PolygonMesh mesh = saddle.mesh(40);
  const auto reference = ReferenceSurface::fromMesh(mesh, "saddle");
  for (const bool cutCells : {false, true}) {
    SCOPED_TRACE(cutCells ? "with cut cells" : "whole cells");
    NetworkOptions networkOptions;
    networkOptions.spacing = 0.2;
    networkOptions.boundaryCells = cutCells;
    const NetworkResult network = curvatureNetwork(mesh, networkOptions, "saddle");
    auto wholeCellAngles = [&](const PolygonMesh& m) {
      double worst = 0;
      for (const auto& q : m.faces) {
        bool cut = false;
        for (int v : q) cut |= network.onSurfaceBoundary[v] != 0;
        if (cut) continue;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d e0 = m.vertices[q[(k + 1) % 4]] - m.vertices[q[k]];
          const Eigen::Vector3d e1 = m.vertices[q[(k + 3) % 4]] - m.vertices[q[k]];
          const double angle = std::atan2(e0.cross(e1).norm(), e0.dot(e1)) * 180 / M_PI;
          worst = std::max(worst, std::abs(angle - 90));
        }
      }
      return worst;
    };
    const double before = wholeCellAngles(network.quads);
    const CircularizeResult circular = circularize(network.quads, reference.get(), CircularizeOptions());
    ASSERT_TRUE(circular.converged) << circular.message;
    const double after = wholeCellAngles(circular.mesh);
    const CircularityCheck check = checkCircularity(circular.mesh, 1e-10);
    double worstDistance = 0;
    for (const auto& p : circular.mesh.vertices) worstDistance = std::max(worstDistance, distanceToSurface(saddle, p));
    CircularizeOptions old;
    old.angleWeight = 0;
    old.boundaryReach = std::numeric_limits<double>::infinity();
    const CircularizeResult skewed = circularize(network.quads, reference.get(), old);
    std::printf("[ measure  ] saddle network (%s): whole-cell corners off 90° by %.2f° before, %.2f° after "
                "circularize (%.2f° without the corner term, all boundary vertices on ∂Φ); all corners %.1f-%.1f° -> "
                "%.1f-%.1f°; circularity %.2g; vertices within %.2g of the diagonal\n",
                cutCells ? "cut cells kept" : "whole cells", before, after, wholeCellAngles(skewed.mesh),
                circular.inputCornerAngles[0], circular.inputCornerAngles[1], circular.cornerAngles[0],
                circular.cornerAngles[1], check.maxCircularity, worstDistance / reference->diagonal());
    EXPECT_LE(check.maxCircularity, 1e-10);
    EXPECT_LT(after, before + 3.0);
    EXPECT_LT(worstDistance / reference->diagonal(), 0.01);
    EXPECT_LE(circular.cornerAngles[0], circular.cornerAngles[1]);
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
