// Planar panels of cyclidic CAS (cas/panels.h) against answers computed here: closed forms (a flat
// patch whose sides bow out by a known sagitta, spherical caps over the panel plane), dense samples
// of the analytic surface the patches lie on, with this file's own point-to-quad distance, and
// isometry / non-overlap of the cutting sheet checked with its own polygon geometry.
#include "cas/panels.h"
#include "common/error.h"
#include "mesh/circular_nets.h"
#include "support/nets.h"
#include "support/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace dupin;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = M_PI / 180.0;

/// Distance from x to the convex planar quad q (interior included), computed in 3D: the foot of the
/// perpendicular on the plane (Newell normal) if it is inside (same side of all four edges), else
/// the nearest of the four edge segments.
double quadDistance(const std::array<Vector3d, 4>& q, const Vector3d& x) {
  Vector3d n = Vector3d::Zero();
  for (int i = 0; i < 4; ++i) n += q[i].cross(q[(i + 1) % 4]);
  n.normalize();
  const Vector3d foot = x - (x - q[0]).dot(n) * n;
  bool inside = true;
  for (int i = 0; i < 4; ++i) inside = inside && (q[(i + 1) % 4] - q[i]).cross(foot - q[i]).dot(n) >= 0.0;
  if (inside) return std::abs((x - q[0]).dot(n));
  double d = INFINITY;
  for (int i = 0; i < 4; ++i) {
    const Vector3d a = q[i], ab = q[(i + 1) % 4] - a;
    const double t = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    d = std::min(d, (x - a - t * ab).norm());
  }
  return d;
}

/// Polar angle and azimuth of x.
double polar(const Vector3d& x) {
  return std::acos(x.z() / x.norm());
}
double azimuth(const Vector3d& x) {
  return std::atan2(x.y(), x.x());
}

/// Convex polygons a, b overlap (interiors intersect): no separating axis among their edge normals.
bool overlap(const std::array<Vector2d, 4>& a, const std::array<Vector2d, 4>& b) {
  for (const auto* poly : {&a, &b})
    for (int i = 0; i < 4; ++i) {
      const Vector2d e = (*poly)[(i + 1) % 4] - (*poly)[i];
      const Vector2d axis(-e.y(), e.x());
      double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
      for (const auto& p : a) amin = std::min(amin, p.dot(axis)), amax = std::max(amax, p.dot(axis));
      for (const auto& p : b) bmin = std::min(bmin, p.dot(axis)), bmax = std::max(bmax, p.dot(axis));
      if (amax <= bmin || bmax <= amin) return false;
    }
  return true;
}

CyclidicCas sphereCas(int m, int n, double radius) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Sphere;
  spec.m = m;
  spec.n = n;
  spec.sphere.radius = radius;
  spec.azimuth = ParameterRange::degrees(0, 90);
  return buildCyclidicCas(generateCircularNet(spec), CasOptions{});
}
} // namespace

TEST(Panels, DistanceToPanelAboveInsideAndBesideTheQuad) {
  const Panel p =
      makePanel({Vector3d(0, 0, 0), Vector3d(2, 0, 0), Vector3d(2, 1, 0), Vector3d(0, 1, 0)}, Vector3d::UnitZ(), 1.0);
  EXPECT_NEAR(distanceToPanel(p, Vector3d(0.5, 0.5, 2.0)), 2.0, 1e-15);
  EXPECT_NEAR(distanceToPanel(p, Vector3d(1.5, 0.2, -0.3)), 0.3, 1e-15);
  EXPECT_NEAR(distanceToPanel(p, Vector3d(3.0, 0.5, 1.0)), std::sqrt(2.0), 1e-15); // beside an edge
  EXPECT_NEAR(distanceToPanel(p, Vector3d(-3.0, -4.0, 0.0)), 5.0, 1e-15);          // beyond a corner
  EXPECT_EQ(distanceToPanel(p, Vector3d(1.0, 0.5, 0.0)), 0.0);
}

TEST(Panels, CyclicQuadIsFlattenedIsometricallyWithItsAreaAndCircle) {
  // Four points on a circle of radius r in a random plane: the outline keeps all six distances,
  // the area is the sum of the four triangles to the centre, the circumradius is r.
  test::Rng rng(16);
  for (int trial = 0; trial < 20; ++trial) {
    const double r = rng.uniform(0.1, 10.0);
    std::array<double, 4> angle = {rng.uniform(0, 1.5), rng.uniform(1.6, 3.1), rng.uniform(3.2, 4.6),
                                   rng.uniform(4.7, 6.2)};
    const Eigen::Matrix3d R = rng.rotation();
    const Vector3d t = rng.point(20.0);
    std::array<Vector3d, 4> c;
    double area = 0.0;
    for (int i = 0; i < 4; ++i) {
      c[i] = R * Vector3d(r * std::cos(angle[i]), r * std::sin(angle[i]), 0.0) + t;
      area += 0.5 * r * r * std::sin(angle[(i + 1) % 4] - angle[i] + (i == 3 ? 2 * M_PI : 0.0));
    }
    const Panel p = makePanel(c, R.col(2), 100.0);
    EXPECT_LE(p.planarity, 1e-15);
    EXPECT_NEAR(p.normal.dot(R.col(2)), 1.0, 1e-12); // oriented along `up`
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        EXPECT_NEAR((p.outline[i] - p.outline[j]).norm(), (c[i] - c[j]).norm(), 1e-12 * r);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(p.edgeLengths[i], (c[(i + 1) % 4] - c[i]).norm(), 1e-14 * r);
    EXPECT_NEAR(p.area, area, 1e-12 * r * r);
    EXPECT_NEAR(p.circumradius, r, 1e-11 * r);
    EXPECT_FALSE(p.crossed);
    // The plane is turned the other way when `up` is.
    EXPECT_NEAR(makePanel(c, -R.col(2), 100.0).normal.dot(R.col(2)), -1.0, 1e-12);
  }
  // Crossed: the corners in the order 0, 2, 1, 3 on their circle.
  const Panel bowTie =
      makePanel({Vector3d(1, 0, 0), Vector3d(-1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, -1, 0)}, Vector3d::UnitZ(), 1.0);
  EXPECT_TRUE(bowTie.crossed);
}

TEST(Panels, PlanarityIsTheDistanceFromTheBestFitPlane) {
  // (±1, ±1, ±h) alternating: the least-squares plane is z = 0, every corner h away from it.
  const double h = 1e-3, diagonal = 7.0;
  const Panel p = makePanel({Vector3d(-1, -1, h), Vector3d(1, -1, -h), Vector3d(1, 1, h), Vector3d(-1, 1, -h)},
                            Vector3d::UnitZ(), diagonal);
  EXPECT_NEAR(p.planeDistance, h, 1e-15);
  EXPECT_NEAR(p.planarity, h / diagonal, 1e-16);
  EXPECT_NEAR(p.normal.z(), 1.0, 1e-15);
  std::vector<Panel> panels = {p};
  EXPECT_EQ(nonPlanarPanels(panels, 1e-9).size(), 1u);
  EXPECT_TRUE(nonPlanarPanels(panels, 2 * h / diagonal).empty());
  try {
    refuseBadPanels(panels, 1e-9, false, "edited.json");
    ADD_FAILURE() << "not refused";
  } catch (const ComputationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("edited.json"), std::string::npos) << what;
    EXPECT_NE(what.find("L0 F-1"), std::string::npos) << what;
    EXPECT_NE(what.find("--max-planarity"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(refuseBadPanels(panels, 1e-3, false, "edited.json"));
}

TEST(Panels, GapOfAFlatPatchIsTheSagittaOfItsOutwardSides) {
  // The rectangle [-a, a] x [-b, b] in z = 0 with arcs turning by phi (the start tangents are the
  // chords rotated by +phi at corners 0 and 2, by -phi at 1 and 3): the bottom and top arcs bow
  // into the rectangle, the left and right ones out of it by the sagitta b tan(phi / 2). The patch
  // is flat: sag 0, gap = that sagitta, found at the middle of a side.
  const double a = 1.0, b = 0.7;
  const std::array<Vector3d, 4> p = {Vector3d(-a, -b, 0), Vector3d(a, -b, 0), Vector3d(a, b, 0), Vector3d(-a, b, 0)};
  auto rotZ = [](double angle, const Vector3d& x) { return Eigen::AngleAxisd(angle, Vector3d::UnitZ()) * x; };
  for (double phiDeg : {0.0, 5.0, 20.0, 40.0}) {
    SCOPED_TRACE(phiDeg);
    const double phi = phiDeg * kDeg;
    const CyclidePatch patch(p[0], p[1], p[2], p[3], rotZ(phi, (p[1] - p[0]).normalized()),
                             rotZ(phi, (p[3] - p[0]).normalized()), rotZ(-phi, (p[2] - p[1]).normalized()));
    Panel panel = makePanel(p, Vector3d::UnitZ(), 1.0);
    measurePanelGap(panel, patch);
    EXPECT_LE(panel.sag, 1e-14);
    EXPECT_NEAR(panel.gap, b * std::tan(phi / 2), 1e-12);
    if (phi > 0) {
      EXPECT_NEAR(panel.gapParameter.y(), 0.5, 1e-3); // mid-side of a u = const side
    }
  }
}

TEST(Panels, SphereNetPanelsAreFlatAndTheirGapIsMeasuredOnTheSphere) {
  // A spherical-coordinate net: every patch is the (θ, φ) rectangle on the sphere of radius R,
  // its panel the plane through the four corners. Sag: the cap height R − (distance of the centre
  // from the plane). Gap: the largest distance of the sphere region from the quad, here from
  // 121 × 121 samples of (θ, φ) and this file's own distance.
  const double R = 10.0;
  const CyclidicCas cas = sphereCas(3, 4, R);
  const std::vector<Panel> panels = casPanels(cas);
  ASSERT_EQ(panels.size(), 12u);
  const double diagonal = boundingBoxDiagonal(cas.mesh.vertices);
  for (const Panel& p : panels) {
    SCOPED_TRACE(p.face);
    EXPECT_LE(p.planarity, 1e-12);
    const auto& face = cas.mesh.faces[p.face];
    std::array<Vector3d, 4> q;
    for (int i = 0; i < 4; ++i) {
      q[i] = cas.mesh.vertices[face[i]];
      EXPECT_EQ(p.vertexIds[i], face[i]);
      EXPECT_EQ(p.vertices[i], q[i]);
    }
    // Preconditions: the patch lies on the sphere and its sides are the parallels and meridians.
    const CyclidePatch& patch = cas.patches[p.face];
    EXPECT_NEAR(patch.point(0.3, 0.6).norm(), R, 1e-9 * R);
    const Vector3d sides[4] = {patch.point(0.5, 0), patch.point(1, 0.5), patch.point(0.5, 1), patch.point(0, 0.5)};
    for (int s = 0; s < 4; ++s) {
      const Vector3d &x = q[s], &y = q[(s + 1) % 4], &mid = sides[s];
      if (std::abs(polar(x) - polar(y)) < 1e-12)
        EXPECT_NEAR(polar(mid), polar(x), 1e-9);
      else
        EXPECT_NEAR(azimuth(mid), azimuth(x), 1e-9);
    }
    Vector3d n = Vector3d::Zero();
    for (int i = 0; i < 4; ++i) n += q[i].cross(q[(i + 1) % 4]);
    n.normalize();
    const double planeFromCentre = std::abs(q[0].dot(n));
    EXPECT_NEAR(p.sag, R - planeFromCentre, 1e-9 * R);
    EXPECT_NEAR(std::abs(p.normal.dot(n)), 1.0, 1e-12);
    EXPECT_GT(p.normal.dot(cas.frames[face[0]].col(2)), 0.0); // the side of the frame normals
    double t0 = INFINITY, t1 = -INFINITY, f0 = INFINITY, f1 = -INFINITY;
    for (const auto& x : q) {
      t0 = std::min(t0, polar(x)), t1 = std::max(t1, polar(x));
      f0 = std::min(f0, azimuth(x)), f1 = std::max(f1, azimuth(x));
    }
    double oracle = 0.0;
    const int k = 120;
    for (int i = 0; i <= k; ++i)
      for (int j = 0; j <= k; ++j) {
        const double t = t0 + (t1 - t0) * i / k, f = f0 + (f1 - f0) * j / k;
        oracle = std::max(
            oracle, quadDistance(q, R * Vector3d(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f), std::cos(t))));
      }
    EXPECT_LE(oracle, p.gap * (1 + 1e-9));
    EXPECT_NEAR(p.gap, oracle, 2e-4 * oracle);
    EXPECT_GE(p.gap, p.sag * (1 - 1e-12));
  }
  const PanelSummary s = summarizePanels(panels, diagonal);
  EXPECT_EQ(s.numPanels, 12);
  EXPECT_EQ(s.numLayers, 1);
  const auto worst = std::max_element(panels.begin(), panels.end(), [](auto& a, auto& b) { return a.gap < b.gap; });
  EXPECT_EQ(s.maxGap, worst->gap);
  EXPECT_EQ(s.worstGapPanel, static_cast<int>(worst - panels.begin()));
}

TEST(Panels, GeneratedNetsGivePanelsPlanarTo1e12) {
  for (const CircularNetSpec& spec : test::oracleSpecs()) {
    SCOPED_TRACE(toString(spec.kind) + (spec.inversion ? " inverted" : "") + (spec.closed ? " closed" : ""));
    const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
    const std::vector<Panel> panels = casPanels(cas);
    ASSERT_EQ(static_cast<int>(panels.size()), cas.mesh.numFaces());
    const PanelSummary s = summarizePanels(panels, boundingBoxDiagonal(cas.mesh.vertices));
    EXPECT_LE(s.maxPlanarity, 1e-12);
    EXPECT_EQ(s.numCrossed, 0);
    EXPECT_NO_THROW(refuseBadPanels(panels, 1e-9, false, ""));
    for (const Panel& p : panels) EXPECT_GT(p.gap, 0.0);
  }
}

TEST(Panels, SheetKeepsLengthsAndPlacesPanelsWithoutOverlaps) {
  // Panels of very different sizes and shapes (a dome net and its inversion), laid out on the
  // automatic sheet and on narrow and wide ones: outlines congruent to the 3D quads, inside the
  // sheet, pairwise disjoint (separating axes), every layer below its heading.
  for (bool inverted : {false, true}) {
    CircularNetSpec spec;
    spec.kind = CircularNetKind::Dome;
    spec.m = 5;
    spec.n = 7;
    if (inverted) spec.inversion = SphereInversion{Vector3d(13.0, -21.0, 17.0), 25.0};
    const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
    std::vector<Panel> panels = casPanels(cas);
    // A second "layer": the same panels again, for the headings and shelves per layer.
    const size_t n = panels.size();
    for (size_t i = 0; i < n; ++i) {
      panels.push_back(panels[i]);
      panels.back().layer = 1;
    }
    double widest = 0.0;
    for (const Panel& p : panels)
      widest = std::max(widest, *std::max_element(p.edgeLengths.begin(), p.edgeLengths.end()));
    for (double width : {0.0, 0.5 * widest, 3.0 * widest, 50.0 * widest}) {
      SCOPED_TRACE(width);
      PanelSheetOptions options;
      options.width = width;
      const PanelSheet sheet = layoutPanelSheet(panels, options);
      ASSERT_EQ(sheet.placements.size(), panels.size());
      ASSERT_EQ(sheet.headings.size(), 2u);
      EXPECT_GE(sheet.width, width);
      for (size_t i = 0; i < panels.size(); ++i) {
        const auto& o = sheet.placements[i].outline;
        for (int a = 0; a < 4; ++a) {
          EXPECT_GE(o[a].x(), 0.0);
          EXPECT_LE(o[a].x(), sheet.width);
          EXPECT_GE(o[a].y(), sheet.headings[panels[i].layer].y);
          EXPECT_LE(o[a].y(), sheet.height);
          for (int b = a + 1; b < 4; ++b) {
            const double d3 = (panels[i].vertices[a] - panels[i].vertices[b]).norm();
            EXPECT_NEAR((o[a] - o[b]).norm(), d3, 1e-12 * d3);
          }
        }
        // Not mirrored: the outline turns the same way as the panel seen from its normal (y down).
        const double turn = (o[1] - o[0]).x() * (o[2] - o[1]).y() - (o[1] - o[0]).y() * (o[2] - o[1]).x();
        EXPECT_LT(turn, 0.0);
        for (size_t j = 0; j < i; ++j) EXPECT_FALSE(overlap(o, sheet.placements[j].outline)) << i << " " << j;
      }
      EXPECT_GT(sheet.headings[1].y, sheet.headings[0].y);
    }
  }
}
