// Radius-repetitive quad CAS (issue 17; paper §3, Definition 6): the groups, the level-set
// initialization and the fit, measured by this test's own geometry (circle centres from the end
// points and the start tangent, tangent planes from the stored normals), not by dupin's circle code.
#include "cas/radius_repetition.h"

#include "cas/general_cas.h"
#include "cas/lattice.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/analytic_surfaces.h"
#include "surface/parameterization.h"
#include "surface/reference_surface.h"

#include "support/surface_distance.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace dupin {
namespace {

using Vec3 = Eigen::Vector3d;

/// Radius of the circle through v and w tangent to `a` at v, from its centre: the centre lies on
/// the line through v perpendicular to a in the plane of a and w − v, at equal distance from v and w.
double radiusFromCentre(const Vec3& v, const Vec3& w, const Vec3& a) {
  const Vec3 t = a.normalized(), d = w - v;
  Vec3 m = d - d.dot(t) * t; // toward the centre
  if (m.norm() < 1e-14 * d.norm()) return INFINITY;
  m.normalize();
  // |v + s m − w|² = s²  ⇒  s = |d|² / (2 d·m).
  const double s = d.squaredNorm() / (2 * d.dot(m));
  const Vec3 centre = v + s * m;
  EXPECT_NEAR((centre - w).norm(), (centre - v).norm(), 1e-9 * std::abs(s));
  return (centre - v).norm();
}

/// The mean angle (area-weighted, degrees) between the lattice direction e1 = (1, 0) of `uv` and
/// the parallels z = const of a surface of revolution about z.
double angleToParallels(const PolygonMesh& mesh, const std::vector<Eigen::Vector2d>& uv) {
  double sum = 0, area = 0;
  for (const auto& f : mesh.faces) {
    Eigen::Matrix2d m;
    m << uv[f[1]].x() - uv[f[0]].x(), uv[f[1]].y() - uv[f[0]].y(), uv[f[2]].x() - uv[f[0]].x(),
        uv[f[2]].y() - uv[f[0]].y();
    const Eigen::Vector2d dz(mesh.vertices[f[1]].z() - mesh.vertices[f[0]].z(),
                             mesh.vertices[f[2]].z() - mesh.vertices[f[0]].z());
    const Eigen::Vector2d g = m.inverse() * dz; // ∇z in the parameter plane; parallels ⟂ g
    const double a = std::abs(m.determinant());
    sum += a * std::asin(std::min(1.0, std::abs(g.x()) / g.norm())) * 180 / M_PI;
    area += a;
  }
  return sum / area;
}

const SurfaceOfRevolution& catenoid() {
  static const SurfaceOfRevolution surface = SurfaceOfRevolution::catenoid(1, -0.6, 0.6, 2.1);
  return surface;
}

TEST(RadiusRepetition, LevelSetsOfASurfaceOfRevolutionAreItsParallels) {
  // Parallels of a surface of revolution have constant curvature (along) and constant normal
  // curvature across them (across); the initialization must turn the lattice onto them.
  const PolygonMesh mesh = catenoid().mesh(24);
  const auto uv = conformalParameterization(mesh, "catenoid");
  for (RadiusRepetitionMode mode : {RadiusRepetitionMode::Along, RadiusRepetitionMode::Across}) {
    SCOPED_TRACE(toString(mode));
    RadiusLevelSets info;
    const auto turned = alignRadiusLevelSets(mesh, uv, mode, &info);
    const double before = angleToParallels(mesh, uv), after = angleToParallels(mesh, turned);
    std::printf("[ measure  ] %s: lattice turned by %.3g deg; e1 vs the parallels %.3g deg before, %.3g after\n",
                toString(mode), info.angleDeg, before, after);
    EXPECT_LT(after, 3.0);
    EXPECT_LE(info.objective, info.objectiveAt0);
  }
}

}  // namespace
}  // namespace dupin
