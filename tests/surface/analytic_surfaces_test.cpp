#include "surface/analytic_surfaces.h"

#include "mesh/mesh_topology.h"
#include "mesh/vertex_normals.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace dupin {
namespace {

/// Every vertex on the surface, every face counter-clockwise about the exact normal, and the
/// mesh manifold with Euler characteristic `euler`.
void expectGoodMesh(const AnalyticSurface& surface, const PolygonMesh& mesh, int euler) {
  validateMesh(mesh, MeshRequirements{3}, "analytic");
  for (const auto& v : mesh.vertices) EXPECT_NEAR(surface.implicitValue(v), 0.0, 1e-12) << v.transpose();
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3d a = faceVectorArea(mesh, f);
    EXPECT_GT(a.norm(), 0);
    EXPECT_GT(a.normalized().dot(surface.normal(mesh.vertices[mesh.faces[f][0]])), 0.5) << "face " << f;
  }
  EXPECT_EQ(MeshTopology(mesh).eulerCharacteristic(), euler);
}

void expectFrame(const PrincipalCurvatures& c) {
  EXPECT_NEAR(c.d1.norm(), 1, 1e-12);
  EXPECT_NEAR(c.normal.norm(), 1, 1e-12);
  EXPECT_NEAR(c.d1.dot(c.normal), 0, 1e-12);
  EXPECT_NEAR((c.d1.cross(c.d2) - c.normal).norm(), 0, 1e-12);
  EXPECT_GE(c.k1, c.k2);
}

TEST(AnalyticSurface, MeshesLieOnTheirSurfacesAndFollowTheNormal) {
  const EllipsoidCap cap(3, 2, 1.5, 1.2), closed(3, 2, 1.5, M_PI);
  const HyperbolicParaboloid saddle(1.5, 2, 1);
  const auto tube = SurfaceOfRevolution::cylinder(1.5, 4, 2 * M_PI);
  const auto arc = SurfaceOfRevolution::catenoid(1, -1, 1.5, 2.0);
  expectGoodMesh(cap, cap.mesh(5), 1);
  expectGoodMesh(closed, closed.mesh(5), 2);
  expectGoodMesh(saddle, saddle.mesh(5), 1);
  expectGoodMesh(tube, tube.mesh(5), 0);
  expectGoodMesh(arc, arc.mesh(5), 1);
  EXPECT_EQ(planarDisk(1, 4).numVertices(), 1 + 3 * 4 * 5);
  EXPECT_EQ(planarDisk(1, 4).numFaces(), 6 * 4 * 4);
  EXPECT_EQ(closed.mesh(4).numFaces(), 20 * 16);
  for (double s : {0.0, 0.3, 1.0})
    for (double t : {0.0, 0.7}) {
      EXPECT_NEAR(cap.implicitValue(cap.point(s, t)), 0, 1e-12);
      EXPECT_NEAR(saddle.implicitValue(saddle.point(s, t)), 0, 1e-12);
      EXPECT_NEAR(arc.implicitValue(arc.point(s, t)), 0, 1e-12);
    }
}

TEST(AnalyticSurface, RefusesBadParameters) {
  EXPECT_THROW(EllipsoidCap(0, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(EllipsoidCap(1, 1, 1, 4), std::invalid_argument);
  EXPECT_THROW(HyperbolicParaboloid(1, -1, 1), std::invalid_argument);
  EXPECT_THROW(SurfaceOfRevolution::cylinder(1, 0, 1), std::invalid_argument);
  EXPECT_THROW(SurfaceOfRevolution::cylinder(-1, 1, 1), std::invalid_argument);
  EXPECT_THROW(planarDisk(1, 0), std::invalid_argument);
  EXPECT_THROW(EllipsoidCap(1, 1, 1, 1).mesh(0), std::invalid_argument);
}

TEST(AnalyticSurface, CurvaturesAtKnownPoints) {
  const double r = 2;
  const EllipsoidCap sphere(r, r, r, M_PI);
  for (double s : {0.0, 0.4, 1.0}) {
    const PrincipalCurvatures c = sphere.curvatures(sphere.point(s, 0.3));
    expectFrame(c);
    EXPECT_NEAR(c.k1, -1 / r, 1e-14);
    EXPECT_NEAR(c.k2, -1 / r, 1e-14);
    EXPECT_TRUE(c.umbilic);
  }
  // Ellipsoid at the end of its a-axis: normal curvatures −a/b² (along y) and −a/c² (along z).
  const double a = 3, b = 2, cz = 1.5;
  const EllipsoidCap ellipsoid(a, b, cz, M_PI);
  const PrincipalCurvatures e = ellipsoid.curvatures({a, 0, 0});
  expectFrame(e);
  EXPECT_NEAR(e.k1, -a / (b * b), 1e-14);
  EXPECT_NEAR(e.k2, -a / (cz * cz), 1e-14);
  EXPECT_NEAR(std::abs(e.d1.y()), 1, 1e-14);
  EXPECT_NEAR((e.normal - Eigen::Vector3d::UnitX()).norm(), 0, 1e-14);

  const double pa = 1.5, pb = 2;
  const HyperbolicParaboloid saddle(pa, pb, 1);
  const PrincipalCurvatures h = saddle.curvatures(Eigen::Vector3d::Zero());
  EXPECT_NEAR(h.k1, 1 / (pa * pa), 1e-15);
  EXPECT_NEAR(h.k2, -1 / (pb * pb), 1e-15);
  EXPECT_NEAR(std::abs(h.d1.x()), 1, 1e-15);
  EXPECT_NEAR(h.normal.z(), 1, 1e-15);

  const double rc = 1.5;
  const auto cylinder = SurfaceOfRevolution::cylinder(rc, 4, 2 * M_PI);
  const Eigen::Vector3d p = cylinder.point(0.3, 0.2);
  const PrincipalCurvatures y = cylinder.curvatures(p);
  expectFrame(y);
  EXPECT_NEAR(y.k1, 0, 1e-15);
  EXPECT_NEAR(y.k2, -1 / rc, 1e-15);
  EXPECT_NEAR(std::abs(y.d1.z()), 1, 1e-15);
  EXPECT_NEAR((y.normal - Eigen::Vector3d(p.x(), p.y(), 0) / rc).norm(), 0, 1e-15);
  EXPECT_FALSE(y.umbilic);
}

/// Gaussian curvatures K = k1 k2 against independent closed forms at random points.
TEST(AnalyticSurface, GaussianCurvatureMatchesClosedForms) {
  test::Rng rng(7);
  const double a = 3, b = 2, c = 1.5;
  const EllipsoidCap ellipsoid(a, b, c, M_PI);
  const HyperbolicParaboloid saddle(1.5, 2, 1);
  const auto catenoid = SurfaceOfRevolution::catenoid(1.2, -1, 1, 2 * M_PI);
  for (int i = 0; i < 100; ++i) {
    const double s = rng.uniform(), t = rng.uniform();
    const Eigen::Vector3d p = ellipsoid.point(s, t);
    const PrincipalCurvatures e = ellipsoid.curvatures(p);
    expectFrame(e);
    const double q = p.x() * p.x() / std::pow(a, 4) + p.y() * p.y() / std::pow(b, 4) + p.z() * p.z() / std::pow(c, 4);
    EXPECT_NEAR(e.k1 * e.k2, 1 / (a * a * b * b * c * c * q * q), 1e-12);
    EXPECT_LT(e.k1, 0); // convex with outward normals

    const Eigen::Vector3d h = saddle.point(s, t);
    const PrincipalCurvatures hc = saddle.curvatures(h);
    expectFrame(hc);
    const double w = 1 + h.x() * h.x() / std::pow(1.5, 4) + h.y() * h.y() / std::pow(2.0, 4);
    EXPECT_NEAR(hc.k1 * hc.k2, -1 / (1.5 * 1.5 * 2 * 2 * w * w), 1e-12);

    // Catenoid: minimal (k1 = −k2 = 1 / (c cosh²(z / c))).
    const PrincipalCurvatures m = catenoid.curvatures(catenoid.point(s, t));
    const double z = catenoid.point(s, t).z();
    EXPECT_NEAR(m.k1, 1 / (1.2 * std::pow(std::cosh(z / 1.2), 2)), 1e-12);
    EXPECT_NEAR(m.k1 + m.k2, 0, 1e-12);
  }
  EXPECT_NEAR(ellipsoid.maxCurvature(), a / (c * c), 1e-2);
}

} // namespace
} // namespace dupin
