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

struct Fitted {
  GeneralCas cas;
  LatticeMesh initial;
  double diagonal = 0;
};

Fitted fitCatenoid(RadiusRepetitionMode mode, int groups, double transverseAngleWeight = 1, double goalAng = 0) {
  const PolygonMesh mesh = catenoid().mesh(24);
  const auto reference = ReferenceSurface::fromMesh(mesh, "catenoid");
  Fitted out;
  out.diagonal = reference->diagonal();
  const auto uv = alignRadiusLevelSets(mesh, conformalParameterization(mesh, "catenoid"), mode);
  LatticeOptions lattice;
  lattice.count = 100;
  out.initial = latticeOnSurface(mesh, uv, lattice, "catenoid");
  GeneralCasOptions options;
  options.radius.mode = mode;
  options.radius.groups = groups;
  options.radius.transverseAngleWeight = transverseAngleWeight;
  options.goals.ang = goalAng;
  out.cas = fitGeneralCas(out.initial, CasType::Quad, 90, *reference, options);
  return out;
}

/// The Figure 23 columns by this test's own measures: distance to the analytic surface, the angle
/// of each end tangent with the stored node normal, the mirror condition, the 90° between
/// consecutive arcs at interior valence-4 vertices.
struct Columns {
  double prox = 0, pl = 0, cons = 0, ang = 0;
};

Columns columns(const GeneralCas& cas, double diagonal) {
  Columns c;
  for (const auto& p : cas.mesh.vertices) c.prox = std::max(c.prox, test::distanceToSurface(catenoid(), p) / diagonal);
  for (const auto& e : cas.edges) {
    const Vec3 d = (cas.mesh.vertices[e.w] - cas.mesh.vertices[e.v]).normalized();
    c.cons = std::max(c.cons, (e.avw - 2 * d.dot(e.avw) * d - e.awv).norm());
    for (const auto& [v, a] : {std::make_pair(e.v, e.avw), std::make_pair(e.w, e.awv)})
      c.pl = std::max(c.pl, std::abs(std::asin(std::clamp(cas.normals[v].dot(a), -1.0, 1.0))) * 180 / M_PI);
  }
  const MeshTopology topo(cas.mesh);
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (topo.isBoundaryVertex(v) || topo.valence(v) != 4) continue;
    auto tangent = [&](int h) {
      const auto& e = cas.edges[topo.edge(h)];
      return e.v == v ? e.avw : e.awv;
    };
    const auto& fan = topo.fan(v);
    for (int i = 0; i < 4; ++i) c.ang = std::max(c.ang, std::abs(tangent(fan[i]).dot(tangent(fan[(i + 1) % 4]))));
  }
  return c;
}

/// Per group: the radii of its arcs from their centres; checks the spread and returns the mean radii.
std::vector<double> checkGroups(const GeneralCas& cas, double limit) {
  std::vector<double> means;
  EXPECT_EQ(cas.radius.groupOfEdge.size(), cas.edges.size());
  for (size_t g = 0; g < cas.radius.groups.size(); ++g) {
    std::vector<double> r;
    for (int e : cas.radius.groups[g].edges) {
      EXPECT_EQ(cas.radius.groupOfEdge[e], static_cast<int>(g));
      const auto& edge = cas.edges[e];
      r.push_back(radiusFromCentre(cas.mesh.vertices[edge.v], cas.mesh.vertices[edge.w], edge.avw));
    }
    const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
    double mean = 0;
    for (double x : r) mean += x / r.size();
    EXPECT_LE((*hi - *lo) / mean, limit) << "group " << g << " of " << r.size() << " arcs";
    means.push_back(mean);
  }
  return means;
}

/// Groups whose mean radii differ by more than 1e-6 relative.
int distinct(std::vector<double> radii) {
  std::sort(radii.begin(), radii.end());
  int n = 0;
  for (size_t i = 0; i < radii.size(); ++i)
    if (i == 0 || radii[i] - radii[i - 1] > 1e-6 * radii[i]) ++n;
  return n;
}

TEST(RadiusRepetition, AlongFlowLinesOfACatenoid) {
  const Fitted f = fitCatenoid(RadiusRepetitionMode::Along, 0);
  const GeneralCas& cas = f.cas;
  ASSERT_TRUE(cas.converged()) << cas.missedGoals().front();
  const std::vector<double> radii = checkGroups(cas, 1e-6);
  EXPECT_EQ(distinct(radii), static_cast<int>(radii.size()));
  EXPECT_GE(radii.size(), 5u);
  // Each group is one flow line: its edges form a path (connected, at most two edges per vertex),
  // and it continues straight across every interior vertex of valence 4 of the lattice.
  const MeshTopology topo(cas.mesh);
  for (const auto& g : cas.radius.groups) {
    std::map<int, int> degree;
    for (int e : g.edges) {
      ++degree[cas.edges[e].v];
      ++degree[cas.edges[e].w];
    }
    int ends = 0;
    for (const auto& [v, d] : degree) {
      EXPECT_LE(d, 2);
      ends += d == 1;
    }
    EXPECT_EQ(ends, 2) << "a path has two ends";
    EXPECT_EQ(degree.size(), g.edges.size() + 1) << "a path: one vertex more than edges";
  }
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (topo.isBoundaryVertex(v) || topo.valence(v) != 4 || !f.initial.latticeVertex[v]) continue;
    const auto& fan = topo.fan(v);
    for (int i = 0; i < 2; ++i) {
      const int a = cas.radius.groupOfEdge[topo.edge(fan[i])], b = cas.radius.groupOfEdge[topo.edge(fan[i + 2])];
      if (a >= 0 || b >= 0) {
        EXPECT_EQ(a, b) << "vertex " << v;
      }
    }
  }
  // The same lattice fitted without f_rad: the flow lines' radii then spread (the measure can fail).
  {
    const PolygonMesh mesh = catenoid().mesh(24);
    const auto reference = ReferenceSurface::fromMesh(mesh, "catenoid");
    const GeneralCas plain = fitGeneralCas(f.initial, CasType::Quad, 90, *reference, GeneralCasOptions());
    double worst = 0;
    for (const auto& g : cas.radius.groups) {
      std::vector<double> r;
      for (int e : g.edges) {
        const auto& edge = plain.edges[e];
        r.push_back(radiusFromCentre(plain.mesh.vertices[edge.v], plain.mesh.vertices[edge.w], edge.avw));
      }
      const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
      worst = std::max(worst, (*hi - *lo) / *lo);
    }
    std::printf("[ measure  ] the same lattice without f_rad: radius spread %.2g\n", worst);
    EXPECT_GT(worst, 1e-4);
  }
  const Columns c = columns(cas, f.diagonal);
  std::printf("[ measure  ] along: %zu groups, %d distinct radii, s_prox %.2g, s_pl %.2g deg, s_cons %.2g, s_ang "
              "%.2g, max spread %.2g\n",
              radii.size(), distinct(radii), c.prox, c.pl, c.cons, c.ang, cas.radius.maxSpread);
  EXPECT_LE(c.prox, 0.01);
  EXPECT_LE(c.pl, 1e-5);
  EXPECT_LE(c.cons, 1e-6);
  EXPECT_LE(c.ang, 7e-5);
}

TEST(RadiusRepetition, AcrossStripsAndFewRadii) {
  for (int k : {0, 2}) {
    SCOPED_TRACE(k);
    const Fitted f = fitCatenoid(RadiusRepetitionMode::Across, k);
    const GeneralCas& cas = f.cas;
    ASSERT_TRUE(cas.converged()) << cas.missedGoals().front();
    const std::vector<double> radii = checkGroups(cas, 1e-6);
    EXPECT_EQ(distinct(radii), static_cast<int>(radii.size()));
    if (k > 0) {
      EXPECT_EQ(radii.size(), static_cast<size_t>(k));
    }
    // Across: opposite edges of a quad are in the same group (a strip between two flow lines).
    const MeshTopology topo(cas.mesh);
    for (int face = 0; face < topo.numFaces(); ++face) {
      if (cas.mesh.faces[face].size() != 4) continue;
      int h = topo.faceHalfedge(face);
      int e[4];
      for (int i = 0; i < 4; ++i, h = topo.next(h)) e[i] = topo.edge(h);
      for (int i = 0; i < 2; ++i) {
        const int a = cas.radius.groupOfEdge[e[i]], b = cas.radius.groupOfEdge[e[i + 2]];
        if (a >= 0 && b >= 0) {
          EXPECT_EQ(a, b) << "face " << face;
        }
      }
    }
    const Columns c = columns(cas, f.diagonal);
    std::printf("[ measure  ] across, K = %d: %zu groups, %d distinct radii, s_prox %.2g, s_pl %.2g deg, s_cons %.2g, "
                "s_ang %.2g\n",
                k, radii.size(), distinct(radii), c.prox, c.pl, c.cons, c.ang);
    EXPECT_LE(c.prox, 0.01);
    EXPECT_LE(c.pl, 1e-5);
    EXPECT_LE(c.cons, 1e-6);
    EXPECT_LE(c.ang, 7e-5);
  }
}

TEST(RadiusRepetition, RelaxedTransverseAnglesDriftButRadiiHold) {
  // The paper's Figure 13 relaxes the angle terms of the transverse edges: the radii still hold,
  // the angles are allowed to move (and do, by far more than with the full weight).
  const Fitted full = fitCatenoid(RadiusRepetitionMode::Across, 0);
  const Fitted relaxed = fitCatenoid(RadiusRepetitionMode::Across, 0, 0.01, 1e-3);
  ASSERT_TRUE(relaxed.cas.converged()) << relaxed.cas.missedGoals().front();
  checkGroups(relaxed.cas, 1e-6);
  const Columns a = columns(full.cas, full.diagonal), b = columns(relaxed.cas, relaxed.diagonal);
  std::printf("[ measure  ] across, transverse angle weight 1: s_ang %.2g; 0.01: s_ang %.2g\n", a.ang, b.ang);
  EXPECT_GT(b.ang, 10 * a.ang);
  EXPECT_LE(b.ang, 1e-3);
  EXPECT_LE(b.cons, 1e-6);
  EXPECT_LE(b.pl, 1e-5);
}

TEST(RadiusRepetition, BadOptionsAreRefused) {
  const PolygonMesh mesh = catenoid().mesh(8);
  const auto reference = ReferenceSurface::fromMesh(mesh, "catenoid");
  LatticeOptions lattice;
  lattice.count = 30;
  const LatticeMesh initial = latticeOnSurface(mesh, conformalParameterization(mesh, "catenoid"), lattice, "c");
  GeneralCasOptions options;
  options.radius.mode = RadiusRepetitionMode::Along;
  options.radius.groups = -1;
  EXPECT_THROW(fitGeneralCas(initial, CasType::Quad, 90, *reference, options), std::invalid_argument);
  options.radius.groups = 0;
  options.radius.maxSpread = 0;
  EXPECT_THROW(fitGeneralCas(initial, CasType::Quad, 90, *reference, options), std::invalid_argument);
  options.radius.maxSpread = 1e-6;
  EXPECT_THROW(fitGeneralCas(initial, CasType::Hex, 120, *reference, options), std::invalid_argument);
  LatticeMesh given = initial;
  given.uv.clear(); // a user-supplied mesh: no lattice directions
  EXPECT_THROW(fitGeneralCas(given, CasType::Quad, 90, *reference, options), InputError);
}

} // namespace
} // namespace dupin
