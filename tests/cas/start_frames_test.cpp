// The 3 free parameters of a cyclidic CAS (issue 13): nets sampled from one Dupin cyclide get that
// cyclide back, and the choice commutes with Möbius maps. Oracles: the analytic surfaces of
// support/generated_surface.h and own circle geometry.
#include "cas/cyclidic_cas.h"
#include "cas/frame_field.h"
#include "geometry/mobius.h"
#include "mesh/mesh_topology.h"
#include "mesh/vertex_normals.h"
#include "support/generated_surface.h"
#include "support/nets.h"
#include "support/random.h"
#include "surface/reference_surface.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>

using namespace dupin;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = 180.0 / M_PI;

double angleDeg(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg;
}

std::string describe(const CircularNetSpec& spec) {
  return toString(spec.kind) + " " + std::to_string(spec.m) + "x" + std::to_string(spec.n) +
         (spec.inversion ? " inverted" : "");
}

/// The cyclide nets of issue 13: torus, cyclide, sphere and (spherical) dome at 3x3 and finer,
/// with and without a further inversion.
std::vector<CircularNetSpec> cyclideSpecs() {
  std::vector<CircularNetSpec> specs;
  for (auto kind : {CircularNetKind::Torus, CircularNetKind::Cyclide, CircularNetKind::Sphere, CircularNetKind::Dome})
    for (auto [m, n] : {std::pair{3, 3}, std::pair{7, 11}})
      for (bool invert : {false, true}) {
        CircularNetSpec s;
        s.kind = kind;
        s.m = m;
        s.n = n;
        if (invert) s.inversion = SphereInversion{Vector3d(13.0, -21.0, 17.0), 25.0};
        specs.push_back(s);
      }
  return specs;
}

/// Max over sampled patch points (a 5x5 grid including the sides) of the distance from the surface.
double maxPatchDistance(const CyclidicCas& cas, const test::GeneratedSurface& surface) {
  double worst = 0;
  for (const CyclidePatch& patch : cas.patches)
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; j <= 4; ++j) worst = std::max(worst, surface.distance(patch.point(0.25 * i, 0.25 * j)));
  return worst;
}

double maxNormalError(const CyclidicCas& cas, const test::GeneratedSurface& surface) {
  double worst = 0;
  for (int v = 0; v < cas.mesh.numVertices(); ++v)
    worst = std::max(worst, (cas.frames[v].col(2) - surface.normal(cas.mesh.vertices[v])).norm());
  return worst;
}

/// Tangent at b of the circle through a, b, c towards c, from the circumcentre (own formula).
Vector3d circumcircleTangent(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d n = (a - b).cross(c - b);
  if (n.norm() <= 1e-14 * (a - b).norm() * (c - b).norm()) return (c - a).normalized();
  Eigen::Matrix3d m;
  m.row(0) = (a - b).transpose();
  m.row(1) = (c - b).transpose();
  m.row(2) = n.transpose();
  const Vector3d centre =
      b + m.fullPivLu().solve(Vector3d(0.5 * (a - b).squaredNorm(), 0.5 * (c - b).squaredNorm(), 0));
  Vector3d t = n.cross(b - centre).normalized();
  // Of the two tangent directions, the one whose short way round reaches c before a.
  const double toC = std::atan2(((b - centre).cross(c - centre)).dot(n.normalized()), (b - centre).dot(c - centre));
  const double toA = std::atan2(((b - centre).cross(a - centre)).dot(n.normalized()), (b - centre).dot(a - centre));
  auto ccw = [](double x) { return x < 0 ? x + 2 * M_PI : x; };
  if (ccw(toC) > ccw(toA)) t = -t;
  return t;
}

/// sum over regular vertices and opposite halfedge pairs of cos(angle(a_vw, t_vw)), computed here
/// from the frames and the vertices only (opposite neighbours found by angle, not by the labels).
double flowCircleObjective(const CyclidicCas& cas) {
  const MeshTopology topo(cas.mesh);
  const auto& p = cas.mesh.vertices;
  double sum = 0;
  for (const CasEdge& e : cas.edges) {
    for (int side = 0; side < 2; ++side) {
      const int v = side ? e.w : e.v, w = side ? e.v : e.w;
      const Vector3d a = side ? e.awv : e.avw;
      // The neighbour u of v whose arc leaves v in the direction -a (the continuing flow line).
      int u = -1;
      for (const CasEdge& f : cas.edges) {
        if (f.v == v && f.w != w && (f.avw + a).norm() < 1e-9) u = f.w;
        if (f.w == v && f.v != w && (f.awv + a).norm() < 1e-9) u = f.v;
      }
      const bool regular = topo.isBoundaryVertex(v) ? topo.valence(v) == 3 : topo.valence(v) == 4;
      if (u < 0 || !regular) continue;
      sum += a.dot(circumcircleTangent(p[u], p[v], p[w]));
    }
  }
  return sum;
}

} // namespace

TEST(StartFrames, CyclideNetsGetTheirSurfaceNormalsAndPatches) {
  for (const CircularNetSpec& spec : cyclideSpecs()) {
    SCOPED_TRACE(describe(spec));
    const test::GeneratedSurface surface(spec);
    const PolygonMesh mesh = generateCircularNet(spec);
    const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
    const double diag = cas.metrics.diagonal;
    EXPECT_LE(maxNormalError(cas, surface), 1e-9);
    EXPECT_LE(maxPatchDistance(cas, surface), 1e-9 * diag);
    if (spec.m == 3 && !spec.inversion) {
      CasOptions old;
      old.startFrames = StartFrameChoice::MeshNormals;
      const CyclidicCas before = buildCyclidicCas(mesh, old);
      double worstDeg = 0;
      for (int v = 0; v < mesh.numVertices(); ++v)
        worstDeg = std::max(worstDeg, angleDeg(before.frames[v].col(2), surface.normal(mesh.vertices[v])));
      std::printf("[ measure  ] %s: normals off by %.3g deg, patches %.3g m from the surface with the mesh-normal "
                  "fit; %.2g and %.2g m now\n",
                  describe(spec).c_str(), worstDeg, maxPatchDistance(before, surface), maxNormalError(cas, surface),
                  maxPatchDistance(cas, surface));
    }
  }
}

TEST(StartFrames, TheGeneratorsOwnTangentsAreTheArcsTangents) {
  // Not only the normals: the arcs run along the curvature lines the net was sampled on, so each
  // start tangent is the tangent of the circle through the vertex and its two flow-line neighbours.
  for (const CircularNetSpec& spec : cyclideSpecs()) {
    if (spec.kind == CircularNetKind::Sphere || spec.kind == CircularNetKind::Dome) continue; // umbilic
    SCOPED_TRACE(describe(spec));
    const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
    const int cols = spec.n + 1;
    const auto& p = cas.mesh.vertices;
    const MeshTopology topo(cas.mesh);
    for (int i = 1; i < spec.m; ++i)
      for (int j = 1; j < spec.n; ++j) {
        const int v = i * cols + j;
        for (int w : {v + 1, v - 1, v + cols, v - cols}) {
          const int u = 2 * v - w; // the opposite neighbour in the grid
          const int h = topo.findHalfedge(v, w);
          const CasEdge& e = cas.edges[topo.edge(h)];
          const Vector3d a = e.v == v ? e.avw : e.awv;
          EXPECT_LE((a - circumcircleTangent(p[u], p[v], p[w])).norm(), 1e-9);
        }
      }
  }
}

namespace {
/// For every vertex, each frame column of b equals the image of some column of a up to sign
/// (inversions reverse orientation, and the inverted net may label its axes differently); the
/// normals must agree with the sign the inversion gives them.
double frameImageError(const CyclidicCas& a, const CyclidicCas& b, const SphereInversion& inv, double* normalError) {
  double worst = 0;
  *normalError = 0;
  for (int v = 0; v < a.mesh.numVertices(); ++v) {
    const Vector3d x = a.mesh.vertices[v];
    for (int k = 0; k < 3; ++k) {
      double best = 1e9;
      for (int l = 0; l < 3; ++l) {
        const Vector3d img = inv.mapDirection(x, a.frames[v].col(l));
        best = std::min({best, (b.frames[v].col(k) - img).norm(), (b.frames[v].col(k) + img).norm()});
      }
      worst = std::max(worst, best);
    }
    *normalError = std::max(*normalError, (b.frames[v].col(2) - inv.mapDirection(x, a.frames[v].col(2))).norm());
  }
  return worst;
}

/// Max distance of the images of sampled points of a's arcs from the circles of b's arcs.
double arcImageError(const CyclidicCas& a, const CyclidicCas& b, const SphereInversion& inv) {
  double worst = 0;
  for (size_t e = 0; e < a.edges.size(); ++e) {
    const CasEdge& ea = a.edges[e];
    const CasEdge& eb = b.edges[e];
    const CircularArc arcA(a.mesh.vertices[ea.v], a.mesh.vertices[ea.w], ea.avw);
    const Vector3d bv = b.mesh.vertices[eb.v], bw = b.mesh.vertices[eb.w];
    // b's circle: through bv with tangent eb.avw, through bw (own formula: centre on the normal line).
    const Vector3d chord = bw - bv;
    const Vector3d inward = (chord - chord.dot(eb.avw) * eb.avw);
    for (double t : {0.25, 0.5, 0.75}) {
      const Vector3d q = inv.apply(arcA.pointAt(t));
      if (inward.norm() < 1e-12 * chord.norm()) { // straight
        worst = std::max(worst, ((q - bv) - (q - bv).dot(eb.avw) * eb.avw).norm());
        continue;
      }
      const double radius = chord.squaredNorm() / (2 * inward.norm());
      const Vector3d centre = bv + radius * inward.normalized();
      const Vector3d n = eb.avw.cross(inward).normalized();
      const double h = (q - centre).dot(n);
      worst = std::max(worst, std::hypot(h, ((q - centre) - h * n).norm() - radius));
    }
  }
  return worst;
}
} // namespace

TEST(StartFrames, CasOfTheInvertedNetIsTheInvertedCas) {
  // Exact for every circular net, not only cyclide nets: each term of the criterion is an angle
  // between two circles. The hyperboloid and the ellipsoidal dome lie on no Dupin cyclide.
  std::vector<CircularNetSpec> specs = cyclideSpecs();
  for (auto kind : {CircularNetKind::Hyperboloid, CircularNetKind::Dome})
    for (int m : {3, 6}) {
      CircularNetSpec s;
      s.kind = kind;
      s.m = m;
      s.n = m + 2;
      s.dome.height = 6.0; // an ellipsoid of revolution
      specs.push_back(s);
    }
  const SphereInversion inv{Vector3d(-17.0, 9.0, 23.0), 19.0};
  for (CircularNetSpec spec : specs) {
    if (spec.inversion) continue;
    SCOPED_TRACE(describe(spec));
    const PolygonMesh mesh = generateCircularNet(spec);
    spec.inversion = inv;
    const PolygonMesh inverted = generateCircularNet(spec);
    for (int v = 0; v < mesh.numVertices(); ++v)
      ASSERT_LE((inverted.vertices[v] - inv.apply(mesh.vertices[v])).norm(), 1e-12 * (1 + inverted.vertices[v].norm()));
    const CyclidicCas a = buildCyclidicCas(mesh, CasOptions{});
    const CyclidicCas b = buildCyclidicCas(inverted, CasOptions{});
    double normalError = 0;
    EXPECT_LE(frameImageError(a, b, inv, &normalError), 1e-9);
    EXPECT_LE(normalError, 1e-9);
    EXPECT_LE(arcImageError(a, b, inv), 1e-9 * b.metrics.diagonal);
  }
}

TEST(StartFrames, TheChoiceMaximizesTheFlowCircleObjectiveOnGeneralNets) {
  // On nets that lie on no cyclide the objective is not at its upper bound; the chosen frame must
  // still be its maximum: small rotations of the start frame lower it.
  test::Rng rng(7);
  std::vector<PolygonMesh> meshes;
  for (const CircularNetSpec& spec : test::oracleSpecs()) meshes.push_back(generateCircularNet(spec));
  for (const char* name : {"roof_moebius_8x16.obj", "tower_ring_10x36.obj"})
    meshes.push_back(readMesh(std::string(DUPIN_DATA_DIR) + "/nets/" + name));
  for (const PolygonMesh& mesh : meshes) {
    const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
    const double best = flowCircleObjective(cas);
    const MeshTopology topo(cas.mesh);
    const std::vector<int> roots = chooseRoots(cas.mesh, topo);
    ASSERT_EQ(roots.size(), 1u);
    for (int k = 0; k < 6; ++k) {
      const Eigen::Matrix3d q = Eigen::AngleAxisd(0.01, rng.unitVector()).toRotationMatrix();
      const FrameField other = propagateFrames(cas.mesh, topo, roots, {q * cas.frames[roots[0]]});
      EXPECT_LT(flowCircleObjective(casFromFrames(cas.mesh, other.frames, other.labels, false)), best);
    }
    // Sane: the normals are on the mesh's side and close to its vertex normals.
    const auto normals = vertexNormals(cas.mesh);
    for (int v = 0; v < cas.mesh.numVertices(); ++v) EXPECT_GT(cas.frames[v].col(2).dot(normals[v]), std::cos(0.4));
  }
}

TEST(StartFrames, StripsAndSingleFacesUseTheMeshNormalFitForTheFreeRotation) {
  // A strip one face wide constrains one frame axis only, a single face none: the rotation left
  // free is taken from the mesh-normal fit, so normals are still sane.
  for (auto [m, n] : {std::pair{1, 1}, std::pair{1, 6}, std::pair{5, 1}}) {
    CircularNetSpec spec;
    spec.kind = CircularNetKind::Cyclide;
    spec.m = m;
    spec.n = n;
    spec.azimuth = ParameterRange::degrees(0, 15 * n); // faces of 15° x 20°
    spec.torus.tube = ParameterRange::degrees(40, 40 + 20 * m);
    SCOPED_TRACE(describe(spec));
    const PolygonMesh mesh = generateCircularNet(spec);
    const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
    const auto normals = vertexNormals(cas.mesh);
    for (int v = 0; v < mesh.numVertices(); ++v) {
      ASSERT_TRUE(cas.frames[v].allFinite());
      EXPECT_GT(cas.frames[v].col(2).dot(normals[v]), std::cos(0.25)); // 11.5° at worst: coarse mesh normals
    }
    if (m > 1 || n > 1) {
      // The long direction is constrained: its arcs are the cyclide's curvature circles.
      const MeshTopology topo(cas.mesh);
      const int cols = n + 1;
      const int v = m > 1 ? 1 * cols : 1, w = m > 1 ? 2 * cols : 2, u = 0;
      const int h = topo.findHalfedge(v, w);
      const CasEdge& e = cas.edges[topo.edge(h)];
      const Vector3d a = e.v == v ? e.avw : e.awv;
      EXPECT_LE((a - circumcircleTangent(cas.mesh.vertices[u], cas.mesh.vertices[v], cas.mesh.vertices[w])).norm(),
                1e-9);
    }
  }
}

namespace {
/// A fine triangle mesh of the generating surface (the same generator, 12x denser, triangulated by
/// the reference-surface reader), covering the net with a margin.
std::unique_ptr<ReferenceSurface> fineReference(CircularNetSpec spec) {
  spec.m = 72;
  spec.n = 96;
  spec.azimuth = ParameterRange{spec.azimuth.begin - 0.2, spec.azimuth.end + 0.2};
  spec.torus.tube = ParameterRange{spec.torus.tube.begin - 0.2, spec.torus.tube.end + 0.2};
  return ReferenceSurface::fromMesh(generateCircularNet(spec));
}
} // namespace

TEST(StartFrames, AReferenceSurfaceChoosesTheFramesClosestToIt) {
  // From the mesh-normal fit (11° off on this 3x3 torus net) the reference term must find the
  // torus's own frame, up to the reference's triangulation error.
  for (auto kind : {CircularNetKind::Torus, CircularNetKind::Cyclide}) {
    CircularNetSpec spec;
    spec.kind = kind;
    spec.m = 3;
    spec.n = 3;
    spec.torus.tube = ParameterRange::degrees(20, 160);
    SCOPED_TRACE(describe(spec));
    const test::GeneratedSurface surface(spec);
    const PolygonMesh mesh = generateCircularNet(spec);
    const auto reference = fineReference(spec);
    CasOptions options;
    options.startFrames = StartFrameChoice::MeshNormals;
    const CyclidicCas before = buildCyclidicCas(mesh, options);
    options.reference = reference.get();
    const CyclidicCas after = buildCyclidicCas(mesh, options);
    const double diag = after.metrics.diagonal;
    std::printf("[ measure  ] %s with a reference: normals %.3g -> %.3g, patches %.3g -> %.3g of the diagonal\n",
                describe(spec).c_str(), maxNormalError(before, surface), maxNormalError(after, surface),
                maxPatchDistance(before, surface) / diag, maxPatchDistance(after, surface) / diag);
    EXPECT_GT(maxNormalError(before, surface), 0.15); // 11°
    EXPECT_LE(maxNormalError(after, surface), 1e-3);
    EXPECT_LE(maxPatchDistance(after, surface), 1e-4 * diag);
  }
}

TEST(StartFrames, OnAnEllipsoidAReferenceBringsThePatchesCloser) {
  // An ellipsoidal dome lies on no cyclide: no frame reproduces it, the flow-circle choice is fair,
  // and the reference term trades some of that for closeness. Measured against the ellipsoid
  // (rho/a)^2 + (z/c)^2 = 1 itself: distance to first order |F| / |grad F|.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  spec.dome.height = 6.0;
  spec.m = 4;
  spec.n = 6;
  const double a = spec.dome.radius, c = spec.dome.height;
  auto distance = [&](const Vector3d& p) {
    const double f = (p.x() * p.x() + p.y() * p.y()) / (a * a) + p.z() * p.z() / (c * c) - 1.0;
    const Vector3d g(2 * p.x() / (a * a), 2 * p.y() / (a * a), 2 * p.z() / (c * c));
    return std::abs(f) / g.norm();
  };
  auto maxDistance = [&](const CyclidicCas& cas) {
    double worst = 0;
    for (const CyclidePatch& patch : cas.patches)
      for (int i = 0; i <= 4; ++i)
        for (int j = 0; j <= 4; ++j) worst = std::max(worst, distance(patch.point(0.25 * i, 0.25 * j)));
    return worst;
  };
  const PolygonMesh mesh = generateCircularNet(spec);
  CircularNetSpec fine = spec;
  fine.m = 64;
  fine.n = 96;
  fine.dome.polar = ParameterRange::degrees(10, 95);
  fine.azimuth = ParameterRange::degrees(-10, 190);
  const auto reference = ReferenceSurface::fromMesh(generateCircularNet(fine));
  CasOptions options;
  const CyclidicCas plain = buildCyclidicCas(mesh, options);
  options.reference = reference.get();
  const CyclidicCas fitted = buildCyclidicCas(mesh, options);
  const double diag = plain.metrics.diagonal;
  std::printf("[ measure  ] ellipsoidal dome 4x6: patches %.3g (flow circles) -> %.3g (reference) of the diagonal\n",
              maxDistance(plain) / diag, maxDistance(fitted) / diag);
  EXPECT_LT(maxDistance(fitted), maxDistance(plain));
  EXPECT_LE(fitted.metrics.sSymm, 1e-12); // still an exact cyclidic CAS
}
