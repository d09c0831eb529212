#include "cas/cyclidic_cas.h"
#include "common/error.h"
#include "geometry/mobius.h"
#include "mesh/mesh_topology.h"
#include "support/nets.h"
#include "support/oracles.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>

using namespace dupin;
using Eigen::Vector3d;

TEST(CyclidicCas, ExactNetsGiveExactStructures) {
  for (const CircularNetSpec& spec : test::oracleSpecs()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
    const CasMetrics& m = cas.metrics;
    SCOPED_TRACE(toString(spec.kind));
    EXPECT_LE(m.sCons, 1e-12);
    EXPECT_LE(m.sSymm, 1e-12);
    EXPECT_LE(m.sPl, 1e-12);
    EXPECT_LE(m.sAng, 1e-12);
    EXPECT_LE(m.holonomyFace, 1e-12);
    EXPECT_LE(m.maxPatchPurity, 1e-13);
    EXPECT_EQ(static_cast<int>(cas.patches.size()), mesh.numFaces());
  }
}

TEST(CyclidicCas, PatchCornersMeetTheNodeFramesAtRightAngles) {
  // s_pl and s_ang are measured on the arc tangents, which are frame columns by construction. Here
  // the tangents come from the patches instead (their Bernstein form, built from corners and three
  // tangents only): at every corner of every patch both boundary curves must lie in that node's
  // tangent plane (the frame propagated there, not the one the patch was built from) and meet at
  // 90 degrees, and the patch normal must be the node's normal.
  for (const CircularNetSpec& spec : test::oracleSpecs()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
    SCOPED_TRACE(toString(spec.kind));
    double worstPlane = 0, worstAngle = 0, worstNormal = 0;
    for (int f = 0; f < cas.mesh.numFaces(); ++f) {
      const std::vector<int>& face = cas.mesh.faces[f];
      const double corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (int k = 0; k < 4; ++k) {
        Vector3d x, fu, fv;
        cas.patches[f].evaluate(corners[k][0], corners[k][1], &x, &fu, &fv);
        const Vector3d n = cas.frames[face[k]].col(2);
        worstPlane = std::max({worstPlane, std::abs(fu.normalized().dot(n)), std::abs(fv.normalized().dot(n))});
        worstAngle = std::max(worstAngle, std::abs(fu.normalized().dot(fv.normalized())));
        worstNormal = std::max(worstNormal, (fu.cross(fv).normalized().cross(n)).norm());
        EXPECT_LE((x - cas.mesh.vertices[face[k]]).norm(), 1e-12 * cas.metrics.diagonal);
      }
    }
    EXPECT_LE(worstPlane, 1e-10);
    EXPECT_LE(worstAngle, 1e-10);
    EXPECT_LE(worstNormal, 1e-10);
  }
}

TEST(CyclidicCas, PatchesJoinTheArcsAndEachOther) {
  // Patch boundaries are the CAS arcs; neighbouring patches meet with the same normal.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = 5;
  spec.n = 6;
  const PolygonMesh mesh = generateCircularNet(spec);
  const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
  const MeshTopology topo(cas.mesh);
  const double diag = cas.metrics.diagonal;
  for (int f = 0; f < topo.numFaces(); ++f) {
    const CyclidePatch& p = cas.patches[f];
    const int h0 = topo.faceHalfedge(f);
    // the four boundary curves in patch parameters, as (halfedge, curve) pairs
    const int hs[4] = {h0, topo.next(h0), topo.next(topo.next(h0)), topo.prev(h0)};
    auto boundary = [&](int k, double t) -> Vector3d {
      switch (k) {
      case 0:
        return p.point(t, 0);
      case 1:
        return p.point(1, t);
      case 2:
        return p.point(1 - t, 1);
      default:
        return p.point(0, 1 - t);
      }
    };
    for (int k = 0; k < 4; ++k) {
      const CasEdge& e = cas.edges[topo.edge(hs[k])];
      const CircularArc arc(cas.mesh.vertices[e.v], cas.mesh.vertices[e.w], e.avw);
      for (double t : {0.2, 0.5, 0.8}) {
        const Vector3d x = boundary(k, t);
        if (arc.isStraight()) continue;
        EXPECT_NEAR((x - arc.centre()).norm(), arc.radius(), 1e-11 * diag);
        EXPECT_NEAR((x - arc.start()).dot(arc.planeNormal()), 0.0, 1e-11 * diag);
      }
    }
  }
  // Shared edges: the two patches meet along the same arc with the same normal (smooth union,
  // paper Prop. 7). Their parametrizations of the edge differ, so match points geometrically.
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e, g = 2 * e + 1;
    if (topo.face(h) < 0 || topo.face(g) < 0) continue;
    auto side = [&](int he) {
      const int f = topo.face(he);
      int k = 0;
      for (int x = topo.faceHalfedge(f); x != he; x = topo.next(x)) ++k;
      return std::make_pair(f, k);
    };
    auto uvOf = [](int k, double t) -> std::pair<double, double> {
      switch (k) {
      case 0:
        return {t, 0};
      case 1:
        return {1, t};
      case 2:
        return {1 - t, 1};
      default:
        return {0, 1 - t};
      }
    };
    const auto [fa, ka] = side(h);
    const auto [fb, kb] = side(g);
    for (double t : {0.25, 0.5, 0.75}) {
      const auto [ua, va] = uvOf(ka, t);
      const Vector3d xa = cas.patches[fa].point(ua, va);
      // closest point on B's edge: dense sampling, then golden-section refinement
      auto dist = [&](double s) {
        const auto [u, v] = uvOf(kb, s);
        return (cas.patches[fb].point(u, v) - xa).norm();
      };
      double best = 0;
      for (int i = 0; i <= 400; ++i)
        if (dist(i / 400.0) < dist(best)) best = i / 400.0;
      double lo = std::max(0.0, best - 1 / 400.0), hi = std::min(1.0, best + 1 / 400.0);
      for (int it = 0; it < 100; ++it) {
        const double m1 = lo + (hi - lo) * 0.382, m2 = lo + (hi - lo) * 0.618;
        (dist(m1) < dist(m2) ? hi : lo) = dist(m1) < dist(m2) ? m2 : m1;
      }
      const auto [ub, vb] = uvOf(kb, 0.5 * (lo + hi));
      EXPECT_LE(dist(0.5 * (lo + hi)), 1e-7 * diag); // golden section on a distance: sqrt(eps) accuracy
      EXPECT_LE((cas.patches[fa].normal(ua, va) - cas.patches[fb].normal(ub, vb)).norm(), 1e-6);
    }
  }
}

TEST(CyclidicCas, ConstantOffsetIsExactAndItsPatchesAreOffsetPatches) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  spec.inversion = SphereInversion{Vector3d(13.0, -21.0, 17.0), 25.0};
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  test::Rng rng(41);
  for (double d : {-0.3, 0.25, 0.8}) {
    const CyclidicCas off = offsetCas(cas, d);
    EXPECT_LE(off.metrics.maxCircularity, 1e-12);
    EXPECT_LE(off.metrics.sSymm, 1e-12);
    EXPECT_LE(off.metrics.holonomyFace, 1e-12);
    for (int f = 0; f < cas.mesh.numFaces(); f += 7)
      for (int s = 0; s < 5; ++s) {
        const double u = rng.uniform(), v = rng.uniform();
        const Vector3d expected = cas.patches[f].point(u, v) + d * cas.patches[f].normal(u, v);
        EXPECT_LE((off.patches[f].point(u, v) - expected).norm(), 1e-11 * cas.metrics.diagonal);
      }
  }
}

TEST(CyclidicCas, PatchesLieOnTheAnalyticCyclide) {
  // Möbius image of a torus grid: every patch point must satisfy the torus equation after inversion.
  test::TorusOracle oracle;
  oracle.invert = true;
  PolygonMesh mesh;
  const int m = 4, n = 5;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= n; ++j) mesh.vertices.push_back(oracle.point(0.3 + 0.25 * j, -0.4 + 0.35 * i));
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j;
      mesh.faces.push_back({a, a + 1, a + n + 2, a + n + 1});
    }
  // The CAS through a circular mesh has 3 free parameters (paper §6); with the analytic frame at one
  // vertex it must reproduce the cyclide itself.
  const MeshTopology topo(mesh);
  const int h0 = topo.fan(0)[0], h1 = topo.fan(0)[1];
  auto analyticTangent = [&](int target) { return target == 1 ? oracle.dTh(0.3, -0.4) : oracle.dPh(0.3, -0.4); };
  Frame start;
  start.col(0) = analyticTangent(topo.target(h0));
  start.col(1) = analyticTangent(topo.target(h1));
  start.col(2) = start.col(0).cross(start.col(1));
  const FrameField field = propagateFrames(mesh, topo, {0}, {start});
  const CyclidicCas cas = casFromFrames(mesh, field.frames, field.labels);
  EXPECT_LE(cas.metrics.sSymm, 1e-12);
  test::Rng rng(42);
  for (const auto& p : cas.patches)
    for (int s = 0; s < 10; ++s) EXPECT_LE(oracle.residual(p.point(rng.uniform(), rng.uniform())), 1e-9);
}

TEST(CyclidicCas, RefusesNonCircularAndNonQuadInput) {
  CircularNetSpec spec;
  PolygonMesh mesh = generateCircularNet(spec);
  mesh.vertices[20] += Vector3d(0.01, 0.02, -0.03);
  try {
    buildCyclidicCas(mesh, CasOptions{}, "bumpy.obj");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bumpy.obj");
    EXPECT_NE(e.reason().find("not circular"), std::string::npos) << e.what();
  }
  // A tolerance above the bump accepts the faces, but the patches around the bump do not meet in
  // common arcs (the frames do not close up around a non-circular face): refused as torn, and
  // written only when that is accepted too.
  CasOptions loose;
  loose.tolerance = 1e-2;
  try {
    buildCyclidicCas(mesh, loose, "bumpy.obj");
    FAIL() << "expected ComputationError (torn edges)";
  } catch (const ComputationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("torn"), std::string::npos) << what;
    EXPECT_NE(what.find("not exactly circular"), std::string::npos) << what;
    EXPECT_NE(what.find("--allow-torn-edges"), std::string::npos) << what;
  }
  loose.allowTornEdges = true;
  const CyclidicCas torn = buildCyclidicCas(mesh, loose, "bumpy.obj");
  EXPECT_GT(torn.metrics.numTornEdges, 0);

  PolygonMesh tri;
  tri.vertices = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)};
  tri.faces = {{0, 1, 2}};
  EXPECT_THROW(buildCyclidicCas(tri, CasOptions{}, "tri.obj"), InputError);

  PolygonMesh nan = generateCircularNet(spec);
  nan.vertices[3].x() = std::nan("");
  EXPECT_THROW(buildCyclidicCas(nan, CasOptions{}, "nan.obj"), InputError);
}

TEST(CyclidicCas, InconsistentlyOrientedFacesAreFixed) {
  CircularNetSpec spec;
  PolygonMesh mesh = generateCircularNet(spec);
  std::reverse(mesh.faces[5].begin(), mesh.faces[5].end());
  const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
  EXPECT_LE(cas.metrics.sCons, 1e-12);
  EXPECT_LE(cas.metrics.holonomyFace, 1e-12);
}

namespace {
/// Largest distance from samples of curve a to curve b: the nearest of 400 samples of b, refined
/// by golden-section search between its neighbours.
double curveDistance(const std::function<Vector3d(double)>& a, const std::function<Vector3d(double)>& b) {
  const int n = 400;
  std::vector<Vector3d> dense;
  for (int i = 0; i <= n; ++i) dense.push_back(b(double(i) / n));
  double worst = 0.0;
  for (int i = 0; i <= 20; ++i) {
    const Vector3d x = a(i / 20.0);
    int best = 0;
    for (int j = 1; j <= n; ++j)
      if ((x - dense[j]).norm() < (x - dense[best]).norm()) best = j;
    double lo = std::max(0, best - 1) / double(n), hi = std::min(n, best + 1) / double(n);
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int it = 0; it < 80; ++it) {
      const double c = hi - g * (hi - lo), d = lo + g * (hi - lo);
      if ((b(c) - x).norm() < (b(d) - x).norm())
        hi = d;
      else
        lo = c;
    }
    worst = std::max(worst, (b(0.5 * (lo + hi)) - x).norm());
  }
  return worst;
}

/// The side of face f's patch that runs along halfedge h of the face, as a curve from origin(h).
std::function<Vector3d(double)> patchSide(const CyclidicCas& cas, const MeshTopology& topo, int f, int h) {
  const CyclidePatch& p = cas.patches[f];
  const int h0 = topo.faceHalfedge(f);
  int k = 0;
  for (int g = h0; g != h; g = topo.next(g)) ++k;
  switch (k) {
  case 0:
    return [&p](double t) { return p.point(t, 0); };
  case 1:
    return [&p](double t) { return p.point(1, t); };
  case 2:
    return [&p](double t) { return p.point(1 - t, 1); };
  default:
    return [&p](double t) { return p.point(0, 1 - t); };
  }
}
} // namespace

TEST(CyclidicCas, TornEdgesAroundSingularVerticesAreFoundAndRefused) {
  // Around an interior vertex of valence 3 or 5 the arcs of a cyclidic CAS cannot all meet at right
  // angles: some edge gets two different arcs from its two faces. Found by sampling the two patches'
  // side curves here (not by the code under test), on a flat fan and on its image under an inversion.
  for (int k : {3, 5})
    for (bool inverted : {false, true}) {
      PolygonMesh mesh = test::kiteFan(k);
      if (inverted)
        for (auto& x : mesh.vertices) x = invertPoint(x, Vector3d(1.0, -2.0, 3.0), 4.0);
      try {
        buildCyclidicCas(mesh, CasOptions{}, "fan.obj");
        FAIL() << "expected ComputationError, valence " << k;
      } catch (const ComputationError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("fan.obj"), std::string::npos) << what;
        EXPECT_NE(what.find("0 (valence " + std::to_string(k) + ")"), std::string::npos) << what;
        EXPECT_NE(what.find("--allow-torn-edges"), std::string::npos) << what;
      }
      CasOptions allow;
      allow.allowTornEdges = true;
      const CyclidicCas cas = buildCyclidicCas(mesh, allow, "fan.obj");
      const MeshTopology topo(cas.mesh);
      const double diag = cas.metrics.diagonal;
      ASSERT_GT(cas.metrics.numTornEdges, 0);
      int seenTorn = 0;
      for (int e = 0; e < topo.numEdges(); ++e) {
        const int h = 2 * e, fa = topo.face(h), fb = topo.face(topo.twin(h));
        if (fa < 0 || fb < 0) continue;
        const auto a = patchSide(cas, topo, fa, h);
        const auto bReversed = patchSide(cas, topo, fb, topo.twin(h));
        const auto b = [&](double t) { return bReversed(1.0 - t); };
        const double gap = std::max(curveDistance(a, b), curveDistance(b, a));
        const bool torn = std::binary_search(cas.metrics.tornEdges.begin(), cas.metrics.tornEdges.end(), e);
        if (torn) {
          EXPECT_GT(gap, 1e-3 * diag) << "edge " << e;
          ++seenTorn;
        } else {
          EXPECT_LT(gap, 1e-9 * diag) << "edge " << e;
        }
      }
      EXPECT_GT(seenTorn, 0);
    }
}

TEST(CyclidicCas, PatchOrthogonalityIsMeasuredAndSeesAWrongPatch) {
  // Every patch of a CAS over an exact circular net is principal (f_u . f_v = 0 on its grid),
  // spherical faces included (their weight scale comes from the orthogonality fallback). A patch
  // replaced by one with a wrong w11 scale keeps its corners but is seen by the metric.
  for (const CircularNetSpec& spec : test::oracleSpecs()) {
    CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
    SCOPED_TRACE(toString(spec.kind));
    EXPECT_LE(cas.metrics.maxPatchOrthogonalityError, 1e-9);
    EXPECT_EQ(cas.metrics.numUmbilicRootsNotFound, 0);
    const auto& f = cas.mesh.faces[0];
    const auto& w = cas.patches[0].quaternionWeights();
    const auto& p = cas.mesh.vertices;
    cas.patches[0] =
        CyclidePatch::fromQuaternionWeights(p[f[0]], p[f[1]], p[f[2]], p[f[3]], w[0], w[1], w[2], w[3] * 1.2);
    const CasMetrics m = computeCasMetrics(cas, MeshTopology(cas.mesh));
    EXPECT_GT(m.maxPatchOrthogonalityError, 1e-3);
  }
}

TEST(CyclidicCas, ExactNetsHaveNoTornEdges) {
  for (const CircularNetSpec& spec : test::oracleSpecs()) {
    const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
    EXPECT_EQ(cas.metrics.numTornEdges, 0) << toString(spec.kind) << (spec.closed ? " closed" : "");
    EXPECT_LE(cas.metrics.maxPatchSideMismatch, 1e-9) << toString(spec.kind);
  }
}
