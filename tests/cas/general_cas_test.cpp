// General CAS fitted to analytic reference surfaces (issue 6): the paper's Figure 23 columns, read
// off the result by this test's own measures, against the thresholds.
#include "cas/general_cas.h"
#include "cas/lattice.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/analytic_surfaces.h"
#include "surface/parameterization.h"
#include "surface/reference_surface.h"

#include "support/random.h"
#include "support/surface_distance.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

namespace dupin {
namespace {

using test::distanceToSurface;

struct Measured {
  double prox = 0, pl = 0, cons = 0, ang = 0;
};

/// The Figure 23 columns measured independently of the optimizer's own bookkeeping: distances to
/// the analytic surface, tangent planes from the stored normals, arcs rebuilt from (v, w, a_vw).
Measured measure(const GeneralCas& cas, const AnalyticSurface& surface, double diagonal, CasType type,
                 double angleDeg) {
  Measured m;
  for (const auto& p : cas.mesh.vertices) m.prox = std::max(m.prox, distanceToSurface(surface, p) / diagonal);
  const std::vector<CircularArc> arcs = cas.arcs();
  const MeshTopology topo(cas.mesh);
  for (size_t e = 0; e < cas.edges.size(); ++e) {
    const auto& edge = cas.edges[e];
    const CircularArc& arc = arcs[e];
    // The rebuilt arc passes through both vertices with the stored tangents.
    EXPECT_LT((arc.pointAt(0.0) - cas.mesh.vertices[edge.v]).norm(), 1e-12 * diagonal);
    EXPECT_LT((arc.pointAt(1.0) - cas.mesh.vertices[edge.w]).norm(), 1e-9 * diagonal);
    EXPECT_LT((arc.startTangent() - edge.avw).norm(), 1e-12);
    m.cons = std::max(m.cons, (arc.endTangent() - edge.awv).norm());
    for (const auto& [v, a] : {std::make_pair(edge.v, edge.avw), std::make_pair(edge.w, edge.awv)}) {
      const double angle = std::acos(std::clamp(cas.normals[v].dot(a), -1.0, 1.0)) * 180 / M_PI;
      m.pl = std::max(m.pl, std::abs(90 - angle));
    }
  }
  // Angles between consecutive arcs at interior vertices of the lattice's valence.
  const int regular = type == CasType::Quad ? 4 : type == CasType::Tri ? 6 : 3;
  const double alpha = angleDeg * M_PI / 180;
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (topo.isBoundaryVertex(v) || topo.valence(v) != regular) continue;
    const auto& fan = topo.fan(v);
    for (int i = 0; i < regular; ++i) {
      auto tangent = [&](int h) {
        const int e = topo.edge(h);
        return cas.edges[e].v == v ? cas.edges[e].avw : cas.edges[e].awv;
      };
      const double c = tangent(fan[i]).dot(tangent(fan[(i + 1) % regular]));
      double best = 1e300;
      if (type == CasType::Quad)
        best = std::min(std::abs(c - std::cos(alpha)), std::abs(c - std::cos(M_PI - alpha)));
      else
        best = std::abs(c - std::cos(type == CasType::Hex ? 2 * M_PI / 3 : M_PI / 3));
      m.ang = std::max(m.ang, best);
    }
  }
  return m;
}

struct FitCase {
  const char* name;
  const AnalyticSurface* surface;
  CasType type;
  double angleDeg;
  int count;
};

GeneralCas fit(const FitCase& c, double& diagonal, LatticeMesh* initialOut = nullptr, int resolution = 30) {
  const PolygonMesh mesh = c.surface->mesh(resolution);
  const auto reference = ReferenceSurface::fromMesh(mesh, c.name);
  diagonal = reference->diagonal();
  const auto uv = conformalParameterization(mesh, c.name);
  LatticeOptions lattice;
  lattice.type = c.type;
  lattice.angleDeg = c.angleDeg;
  lattice.count = c.count;
  const LatticeMesh initial = latticeOnSurface(mesh, uv, lattice, c.name);
  if (initialOut) *initialOut = initial;
  return fitGeneralCas(initial, c.type, c.angleDeg, *reference, GeneralCasOptions());
}

bool jacobianMatches(const ceres::CostFunction& cost, const std::vector<const ceres::Manifold*>& manifolds,
                     std::vector<Eigen::Vector3d> params, std::string* log) {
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

TEST(GeneralCas, HandDerivedJacobiansMatchNumericDifferentiation) {
  test::Rng rng(23);
  ceres::SphereManifold<3> sphere;
  const double weight = 7.0;
  std::string log;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Vector3d v = rng.point(), w = rng.point();
    auto cons = detail::makeConsistencyCost(&weight);
    EXPECT_TRUE(
        jacobianMatches(*cons, {nullptr, nullptr, &sphere, &sphere}, {v, w, rng.unitVector(), rng.unitVector()}, &log))
        << log;
    // Tangent points along a gently curved polyline (a·d well above the floor) ...
    std::vector<Eigen::Vector3d> p(4), a(3);
    for (int i = 0; i < 4; ++i) p[i] = Eigen::Vector3d(i, 0.2 * i * i, 0.1 * i) + 0.1 * rng.point();
    for (int i = 0; i < 3; ++i) a[i] = ((p[i + 1] - p[i]).normalized() + 0.3 * rng.unitVector()).normalized();
    auto tangent = detail::makeTangentPointCost(weight);
    const std::vector<const ceres::Manifold*> manifolds = {nullptr, nullptr, nullptr, nullptr,
                                                           &sphere, &sphere, &sphere};
    EXPECT_TRUE(jacobianMatches(*tangent, manifolds, {p[0], p[1], p[2], p[3], a[0], a[1], a[2]}, &log)) << log;
    // ... and with one arc beyond a half circle, where the denominator is held at its floor.
    a[1] = (-(p[2] - p[1]).normalized() + 0.2 * rng.unitVector()).normalized();
    EXPECT_TRUE(jacobianMatches(*tangent, manifolds, {p[0], p[1], p[2], p[3], a[0], a[1], a[2]}, &log)) << log;
  }
}

TEST(GeneralCas, QuadAndHexMeetThePapersFiguresOnAnalyticSurfaces) {
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  const EllipsoidCap cap(3, 2, 1.5, 1.0);
  const auto catenoid = SurfaceOfRevolution::catenoid(1, -0.8, 1.2, 2.5);
  const FitCase cases[] = {
      {"saddle, quad 90°", &saddle, CasType::Quad, 90, 400}, {"saddle, quad 60°", &saddle, CasType::Quad, 60, 400},
      {"saddle, hex", &saddle, CasType::Hex, 120, 400},      {"ellipsoid cap, quad 90°", &cap, CasType::Quad, 90, 400},
      {"ellipsoid cap, hex", &cap, CasType::Hex, 120, 400},  {"catenoid, quad 90°", &catenoid, CasType::Quad, 90, 400}};
  for (const FitCase& c : cases) {
    SCOPED_TRACE(c.name);
    double diagonal = 0;
    const GeneralCas cas = fit(c, diagonal);
    const Measured m = measure(cas, *c.surface, diagonal, c.type, c.angleDeg);
    std::printf("[ measure  ] %s: |V| %d, s_prox %.2g, s_pl %.2g deg, s_cons %.2g, s_ang %.2g (own: %.2g %.2g "
                "%.2g %.2g), %d iterations, %.2f s\n",
                c.name, cas.metrics.numVertices, m.prox, m.pl, m.cons, m.ang, cas.metrics.sProx, cas.metrics.sPlDeg,
                cas.metrics.sCons, cas.metrics.sAng, cas.metrics.iterations, cas.metrics.seconds);
    EXPECT_GT(cas.metrics.numVertices, 200);
    // The paper's Figure 23 rows (3a quad: s_pl 1e-5°, s_cons 1e-6, s_ang 7e-5; 3b hex: 7e-6°,
    // 2e-7, 1e-4), dupin's documented goals for these types.
    const bool hex = c.type == CasType::Hex;
    EXPECT_LE(m.pl, hex ? 7e-6 : 1e-5);
    EXPECT_LE(m.cons, hex ? 2e-7 : 1e-6);
    EXPECT_LE(m.ang, hex ? 1e-4 : 7e-5);
    EXPECT_LE(m.prox, 0.01);
    EXPECT_TRUE(cas.converged()) << cas.missedGoals().front();
    EXPECT_TRUE(cas.foldedFaces.empty());
    // The optimizer reports what it reached (no better than measured here, up to rounding).
    EXPECT_NEAR(cas.metrics.sCons, m.cons, 1e-9 + 1e-6 * m.cons);
  }
}

TEST(GeneralCas, TriangularWithinThePapersLooserFigures) {
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  const FitCase c{"saddle, tri", &saddle, CasType::Tri, 60, 300};
  double diagonal = 0;
  const GeneralCas cas = fit(c, diagonal);
  const Measured m = measure(cas, saddle, diagonal, c.type, c.angleDeg);
  std::printf("[ measure  ] %s: |V| %d, s_prox %.2g, s_pl %.2g deg, s_cons %.2g, s_ang %.2g\n", c.name,
              cas.metrics.numVertices, m.prox, m.pl, m.cons, m.ang);
  // dupin's documented goals for triangular CAS (s_pl 2e-3°, s_cons 2e-4, s_ang 1e-3; Figure 23, row
  // 3c: s_prox 0.04, s_pl 0.16°, s_cons 2e-3, s_ang 0.09).
  EXPECT_LE(m.prox, 0.04);
  EXPECT_LE(m.pl, 2e-3);
  EXPECT_LE(m.cons, 2e-4);
  EXPECT_LE(m.ang, 1e-3);
  EXPECT_TRUE(cas.converged());
}

TEST(GeneralCas, QuadAtTheFigure23SizeReachesThePapersFigures) {
  // The size of the paper's quad CAS (6008 vertices) and of tools/bench/run_fit_bench.sh, where
  // the steps are inexact (conjugate gradients): the goals hold all the same, measured here.
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  const FitCase c{"saddle, quad 90°, 6000", &saddle, CasType::Quad, 90, 6000};
  double diagonal = 0;
  const GeneralCas cas = fit(c, diagonal, nullptr, 80); // the benchmark's reference mesh (19 441 vertices)
  const Measured m = measure(cas, saddle, diagonal, c.type, c.angleDeg);
  std::printf("[ measure  ] %s: |V| %d, s_prox %.2g, s_pl %.2g deg, s_cons %.2g, s_ang %.2g, %d iterations in %d "
              "rounds, %.2f s\n",
              c.name, cas.metrics.numVertices, m.prox, m.pl, m.cons, m.ang, cas.metrics.iterations, cas.metrics.rounds,
              cas.metrics.seconds);
  EXPECT_GT(cas.metrics.numVertices, 5500);
  EXPECT_LE(m.pl, 1e-5);
  EXPECT_LE(m.cons, 1e-6);
  EXPECT_LE(m.ang, 7e-5);
  EXPECT_LE(m.prox, 0.01);
  EXPECT_TRUE(cas.foldedFaces.empty());
}

/// A planar n × n grid of unit quads in z = 0, counter-clockwise seen from +z.
PolygonMesh quadGrid(int n) {
  PolygonMesh grid;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) grid.vertices.emplace_back(i, j, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      grid.faces.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  return grid;
}

TEST(GeneralCas, FoldedAndSelfCrossingFacesAreFound) {
  // Reference: the plane z = 0 (triangles of a larger grid), normal +z.
  PolygonMesh plane = quadGrid(8);
  for (auto& p : plane.vertices) p = 2 * p - Eigen::Vector3d(4, 4, 0);
  const auto reference = ReferenceSurface::fromMesh(triangulateFaces(plane), "plane");
  PolygonMesh mesh = quadGrid(4);
  for (auto& p : mesh.vertices) p += Eigen::Vector3d(-2, -2, 0.1 * p.x() * p.y() / 16);
  EXPECT_TRUE(foldedFaces(mesh, *reference).empty());
  // Faces with a non-positive area in the xy plane or two crossing edges, by this test's own
  // shoelace formula and segment test.
  auto expected = [&](const PolygonMesh& m) {
    std::vector<int> out;
    auto cross2 = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
      return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    };
    for (int f = 0; f < m.numFaces(); ++f) {
      const auto& face = m.faces[f];
      const int k = static_cast<int>(face.size());
      double area = 0;
      bool crossing = false;
      for (int i = 0; i < k; ++i) {
        const Eigen::Vector3d &a = m.vertices[face[i]], &b = m.vertices[face[(i + 1) % k]];
        area += a.x() * b.y() - b.x() * a.y();
        for (int j = i + 2; j < k; ++j) {
          if (i == 0 && j == k - 1) continue;
          const Eigen::Vector3d &c = m.vertices[face[j]], &d = m.vertices[face[(j + 1) % k]];
          crossing = crossing || (cross2(a, b, c) * cross2(a, b, d) < 0 && cross2(c, d, a) * cross2(c, d, b) < 0);
        }
      }
      if (area <= 0 || crossing) out.push_back(f);
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  auto found = [&](const PolygonMesh& m) {
    std::vector<int> f = foldedFaces(m, *reference);
    std::sort(f.begin(), f.end());
    return f;
  };
  // An interior vertex pushed past its right-hand neighbour: the faces around it fold over.
  PolygonMesh pushed = mesh;
  pushed.vertices[2 * 5 + 2].x() += 1.6;
  EXPECT_FALSE(expected(pushed).empty());
  EXPECT_EQ(found(pushed), expected(pushed));
  // A face turned clockwise, and a bow tie (two corners swapped).
  PolygonMesh turned = mesh;
  std::reverse(turned.faces[5].begin(), turned.faces[5].end());
  EXPECT_EQ(found(turned), std::vector<int>{5});
  // A figure eight with a positive area (the third edge crosses the first) next to a good face.
  PolygonMesh eight;
  eight.vertices = {{-2, -1, 0}, {2, -1, 0}, {-2, 0, 0}, {-1, -1.5, 0}, {-2, 1, 0}, {2, 1, 0}, {-2, 2, 0}};
  eight.faces = {{0, 1, 2, 3}, {2, 1, 5, 4}, {4, 5, 6}};
  EXPECT_EQ(expected(eight), std::vector<int>{0});
  EXPECT_EQ(found(eight), std::vector<int>{0});
}

TEST(GeneralCas, LatticeVerticesLieOnTheSurfaceAndBoundaryVerticesOnItsBoundary) {
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  const PolygonMesh mesh = saddle.mesh(30);
  const auto uv = conformalParameterization(mesh, "saddle");
  for (CasType type : {CasType::Quad, CasType::Hex, CasType::Tri}) {
    LatticeOptions options;
    options.type = type;
    options.size = 0.15;
    const LatticeMesh lattice = latticeOnSurface(mesh, uv, options, "saddle");
    validateMesh(lattice.mesh, MeshRequirements{}, "lattice");
    const MeshTopology topo(lattice.mesh);
    EXPECT_EQ(topo.numComponents(), 1);
    int boundary = 0;
    for (int v = 0; v < lattice.mesh.numVertices(); ++v) {
      const Eigen::Vector3d& p = lattice.mesh.vertices[v];
      EXPECT_LT(std::abs(saddle.implicitValue(p)), 0.01);
      if (lattice.onBoundary[v]) {
        ++boundary;
        EXPECT_NEAR(std::hypot(p.x(), p.y()), 1.0, 0.01) << "boundary vertex off the disk's rim";
      }
    }
    EXPECT_GT(boundary, 10);
    // Every face of the planar lattice that lies inside keeps its lattice shape: edges of length
    // `size` between lattice vertices in the parameter plane.
    for (const auto& face : lattice.mesh.faces)
      for (size_t i = 0; i < face.size(); ++i) {
        const int a = face[i], b = face[(i + 1) % face.size()];
        if (lattice.latticeVertex[a] && lattice.latticeVertex[b]) {
          EXPECT_NEAR((lattice.uv[a] - lattice.uv[b]).norm(), 0.15, 1e-9);
        }
      }
  }
}

/// A planar quad mesh of `sectors` grids (n × n quads each) around the origin, so the centre is a
/// singular vertex of valence `sectors`; lifted onto the hyperbolic paraboloid.
PolygonMesh starOfQuads(int sectors, int n, double radius, const HyperbolicParaboloid& surface, double a, double b) {
  PolygonMesh mesh;
  std::map<std::pair<long, long>, int> index;
  auto vertex = [&](const Eigen::Vector2d& q) {
    const std::pair<long, long> key(std::lround(q.x() * 1e9), std::lround(q.y() * 1e9));
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const double z = 0.5 * (q.x() * q.x() / (a * a) - q.y() * q.y() / (b * b));
    mesh.vertices.emplace_back(q.x(), q.y(), z);
    EXPECT_LT(std::abs(surface.implicitValue(mesh.vertices.back())), 1e-12);
    return index[key] = mesh.numVertices() - 1;
  };
  auto at = [](double angle, double r) { return Eigen::Vector2d(r * std::cos(angle), r * std::sin(angle)); };
  for (int i = 0; i < sectors; ++i) {
    const double t0 = 2 * M_PI * i / sectors, t1 = 2 * M_PI * (i + 1) / sectors;
    const Eigen::Vector2d o(0, 0), p = at(t0, radius), r = at(t1, radius), q = at(0.5 * (t0 + t1), radius);
    auto point = [&](int si, int ti) {
      const double s = double(si) / n, t = double(ti) / n;
      return vertex((1 - s) * (1 - t) * o + s * (1 - t) * p + s * t * q + (1 - s) * t * r);
    };
    for (int si = 0; si < n; ++si)
      for (int ti = 0; ti < n; ++ti)
        mesh.faces.push_back({point(si, ti), point(si + 1, ti), point(si + 1, ti + 1), point(si, ti + 1)});
  }
  return mesh;
}

TEST(GeneralCas, UserMeshWithASingularVertexGetsAnglesOf360OverK) {
  const double a = 1.2, b = 1.6;
  const HyperbolicParaboloid saddle(a, b, 1.0);
  const PolygonMesh surfaceMesh = saddle.mesh(30);
  const auto reference = ReferenceSurface::fromMesh(surfaceMesh, "saddle");
  for (int sectors : {3, 5}) {
    const PolygonMesh star = starOfQuads(sectors, 6, 0.8, saddle, a, b);
    const LatticeMesh initial = meshOnSurface(star, CasType::Quad, *reference, "star.obj");
    for (char boundary : initial.onBoundary) EXPECT_FALSE(boundary); // ∂Φ is the unit circle, the star ends at 0.8
    const GeneralCas cas = fitGeneralCas(initial, CasType::Quad, 90, *reference, GeneralCasOptions());
    EXPECT_EQ(cas.metrics.singularVertices, 1);
    const Measured m = measure(cas, saddle, reference->diagonal(), CasType::Quad, 90);
    std::printf("[ measure  ] star of %d quad grids: |V| %d, s_prox %.2g, s_pl %.2g deg, s_cons %.2g, s_ang %.2g\n",
                sectors, cas.metrics.numVertices, m.prox, m.pl, m.cons, m.ang);
    EXPECT_LT(m.pl, 1e-4);
    EXPECT_LT(m.cons, 1e-6);
    EXPECT_LT(m.ang, 1e-4);
    EXPECT_LT(m.prox, 0.01);
    // The singular vertex: the only interior vertex of valence `sectors`; its arcs leave it at
    // 360°/k from each other.
    const MeshTopology topo(cas.mesh);
    int found = 0;
    for (int v = 0; v < topo.numVertices(); ++v) {
      if (topo.isBoundaryVertex(v) || topo.valence(v) == 4) continue;
      ++found;
      ASSERT_EQ(topo.valence(v), sectors);
      const auto& fan = topo.fan(v);
      auto tangent = [&](int h) {
        const auto& edge = cas.edges[topo.edge(h)];
        return edge.v == v ? edge.avw : edge.awv;
      };
      for (int i = 0; i < sectors; ++i) {
        const double angle = std::acos(std::clamp(tangent(fan[i]).dot(tangent(fan[(i + 1) % sectors])), -1.0, 1.0));
        EXPECT_NEAR(angle * 180 / M_PI, 360.0 / sectors, 1e-3);
      }
    }
    EXPECT_EQ(found, 1);
  }
}

TEST(GeneralCas, HexFromTheDualOfATriangleMesh) {
  const double a = 1.2, b = 1.6;
  const HyperbolicParaboloid saddle(a, b, 1.0);
  const PolygonMesh surfaceMesh = saddle.mesh(30);
  const auto reference = ReferenceSurface::fromMesh(surfaceMesh, "saddle");
  const LatticeMesh initial = meshOnSurface(dualMesh(saddle.mesh(10)), CasType::Hex, *reference, "dual");
  const GeneralCas cas = fitGeneralCas(initial, CasType::Hex, 120, *reference, GeneralCasOptions());
  const Measured m = measure(cas, saddle, reference->diagonal(), CasType::Hex, 120);
  std::printf("[ measure  ] hex from a dual: |V| %d, s_prox %.2g, s_pl %.2g deg, s_cons %.2g, s_ang %.2g\n",
              cas.metrics.numVertices, m.prox, m.pl, m.cons, m.ang);
  EXPECT_EQ(cas.metrics.singularVertices, 0);
  EXPECT_LT(m.pl, 1e-4);
  EXPECT_LT(m.cons, 1e-6);
  EXPECT_LT(m.ang, 1e-4);
  EXPECT_LT(m.prox, 0.01);
}

TEST(GeneralCas, UserMeshFarFromTheSurfaceIsRefused) {
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  const auto reference = ReferenceSurface::fromMesh(saddle.mesh(20), "saddle");
  PolygonMesh lifted = saddle.mesh(6);
  for (auto& p : lifted.vertices) p.z() += 0.5; // 0.5 above a surface of diagonal ~2.8
  try {
    meshOnSurface(lifted, CasType::Tri, *reference, "lifted.obj");
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "lifted.obj");
    EXPECT_NE(error.reason().find("from the surface"), std::string::npos) << error.reason();
  }
}

TEST(GeneralCas, RefusesBadInput) {
  const auto tube = SurfaceOfRevolution::cylinder(1.5, 4, 2 * M_PI);
  EXPECT_THROW(conformalParameterization(tube.mesh(6), "tube.obj"), InputError);
  const HyperbolicParaboloid saddle(1.2, 1.6, 1.0);
  const PolygonMesh mesh = saddle.mesh(10);
  const auto uv = conformalParameterization(mesh, "saddle");
  LatticeOptions none;
  EXPECT_THROW(latticeOnSurface(mesh, uv, none, "saddle"), std::invalid_argument);
  LatticeOptions huge;
  huge.size = 100;
  EXPECT_THROW(latticeOnSurface(mesh, uv, huge, "saddle"), InputError);
  LatticeOptions flat;
  flat.angleDeg = 180;
  flat.size = 0.1;
  EXPECT_THROW(latticeOnSurface(mesh, uv, flat, "saddle"), std::invalid_argument);
}

} // namespace
} // namespace dupin
