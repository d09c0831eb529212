#include "surface/parameterization.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/analytic_surfaces.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace dupin {
namespace {

/// A patch of the cylinder of radius r (exactly developable), triangulated on an n × m grid.
PolygonMesh cylinderPatch(double r, double sweep, double height, int n, int m) {
  PolygonMesh mesh;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) {
      const double t = sweep * (double(i) / n - 0.5);
      mesh.vertices.emplace_back(r * std::sin(t), height * double(j) / m, r * std::cos(t));
    }
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      mesh.faces.push_back({a, a + 1, a + n + 2});
      mesh.faces.push_back({a, a + n + 2, a + n + 1});
    }
  return mesh;
}

/// Largest relative change of an edge length from Φ to the parameter plane.
double lengthDistortion(const PolygonMesh& mesh, const std::vector<Eigen::Vector2d>& uv) {
  double worst = 0;
  for (const auto& f : mesh.faces)
    for (size_t i = 0; i < 3; ++i) {
      const int a = f[i], b = f[(i + 1) % 3];
      const double l3 = (mesh.vertices[a] - mesh.vertices[b]).norm(), l2 = (uv[a] - uv[b]).norm();
      worst = std::max(worst, std::abs(l2 - l3) / l3);
    }
  return worst;
}

/// Largest change of a triangle angle from Φ to the parameter plane (radians).
double angleDistortion(const PolygonMesh& mesh, const std::vector<Eigen::Vector2d>& uv) {
  double worst = 0;
  for (const auto& f : mesh.faces)
    for (size_t i = 0; i < 3; ++i) {
      const int p = f[i], q = f[(i + 1) % 3], r = f[(i + 2) % 3];
      const Eigen::Vector3d a = mesh.vertices[q] - mesh.vertices[p], b = mesh.vertices[r] - mesh.vertices[p];
      const Eigen::Vector2d c = uv[q] - uv[p], d = uv[r] - uv[p];
      const double angle3 = std::atan2(a.cross(b).norm(), a.dot(b));
      const double angle2 = std::atan2(std::abs(c.x() * d.y() - c.y() * d.x()), c.dot(d));
      worst = std::max(worst, std::abs(angle3 - angle2));
    }
  return worst;
}

TEST(Parameterization, ArapIsAnIsometryOfADevelopableSurface) {
  const PolygonMesh cylinder = cylinderPatch(2.0, 1.5, 2.0, 24, 16);
  EXPECT_LT(totalAbsoluteCurvature(cylinder), 1e-9);
  const auto arap = parameterizeDisk(cylinder, "cylinder", ParameterizationMethod::Arap);
  const double arapLength = lengthDistortion(cylinder, arap);
  std::printf("[ measure  ] cylinder patch: ARAP edge lengths within %.2g (relative)\n", arapLength);
  EXPECT_LT(arapLength, 1e-3);
}

TEST(Parameterization, LscmKeepsAnglesAndArapKeepsLengthsBetterOnACurvedSurface) {
  // A shallow spherical cap: not developable, so neither map is exact; LSCM is the conformal one,
  // ARAP the one closer to an isometry.
  const EllipsoidCap cap(3.0, 3.0, 3.0, 0.5);
  const PolygonMesh mesh = cap.mesh(16);
  const auto lscm = parameterizeDisk(mesh, "cap", ParameterizationMethod::Lscm);
  const auto arap = parameterizeDisk(mesh, "cap", ParameterizationMethod::Arap);
  const double lscmAngle = angleDistortion(mesh, lscm), arapAngle = angleDistortion(mesh, arap);
  const double lscmLength = lengthDistortion(mesh, lscm), arapLength = lengthDistortion(mesh, arap);
  std::printf("[ measure  ] spherical cap: angles LSCM %.2g, ARAP %.2g rad; lengths LSCM %.2g, ARAP %.2g\n", lscmAngle,
              arapAngle, lscmLength, arapLength);
  EXPECT_LT(lscmAngle, arapAngle);
  EXPECT_LT(arapLength, lscmLength);
  // Both are embeddings with the surface's area (normalization of parameterizeDisk).
  for (const auto* uv : {&lscm, &arap}) {
    double area2 = 0, area3 = 0;
    for (const auto& f : mesh.faces) {
      const Eigen::Vector2d c = (*uv)[f[1]] - (*uv)[f[0]], d = (*uv)[f[2]] - (*uv)[f[0]];
      const double a = 0.5 * (c.x() * d.y() - c.y() * d.x());
      EXPECT_GT(a, 0);
      area2 += a;
      area3 +=
          0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]).norm();
    }
    EXPECT_NEAR(area2, area3, 1e-9 * area3);
  }
}

TEST(Parameterization, TotalAbsoluteCurvatureFollowsGaussBonnet) {
  EXPECT_LT(totalAbsoluteCurvature(planarDisk(1.0, 6)), 1e-9);
  // A spherical cap (K > 0 everywhere): the interior angle defects add up to 2π minus the turning
  // of the boundary polygon (discrete Gauss–Bonnet for a disk, exact), and approach the smooth
  // ∫K dA = 2π (1 − cos θ) (the outer half ring is missing from the interior sum).
  for (double theta : {0.3, 0.8}) {
    const EllipsoidCap cap(2.0, 2.0, 2.0, theta);
    const PolygonMesh mesh = cap.mesh(24);
    const MeshTopology topo(mesh);
    std::vector<double> angleSum(mesh.numVertices(), 0.0);
    for (const auto& f : mesh.faces)
      for (size_t i = 0; i < 3; ++i) {
        const Eigen::Vector3d a = mesh.vertices[f[(i + 1) % 3]] - mesh.vertices[f[i]];
        const Eigen::Vector3d b = mesh.vertices[f[(i + 2) % 3]] - mesh.vertices[f[i]];
        angleSum[f[i]] += std::atan2(a.cross(b).norm(), a.dot(b));
      }
    double turning = 0;
    for (int v = 0; v < topo.numVertices(); ++v)
      if (topo.isBoundaryVertex(v)) turning += M_PI - angleSum[v];
    const double total = totalAbsoluteCurvature(mesh);
    EXPECT_NEAR(total, 2 * M_PI - turning, 1e-10);
    const double smooth = 2 * M_PI * (1 - std::cos(theta));
    EXPECT_NEAR(total, smooth, 0.06 * smooth);
  }
}

TEST(Parameterization, RefusesSurfacesThatAreNotDisks) {
  const EllipsoidCap sphere(1.0, 1.0, 1.0, M_PI);
  for (auto method : {ParameterizationMethod::Lscm, ParameterizationMethod::Arap}) {
    try {
      parameterizeDisk(sphere.mesh(4), "ball.obj", method);
      ADD_FAILURE() << "no error";
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), "ball.obj");
      EXPECT_NE(error.reason().find("disk"), std::string::npos) << error.reason();
    }
  }
}

} // namespace
} // namespace dupin
