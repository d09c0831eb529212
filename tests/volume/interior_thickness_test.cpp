// Issue 13: thickness is a property of the cell, not of the vertex chord. The layer solves fit the
// wish inside the cells (mid-edges and centres) as well as at the vertices; the result is judged
// here on a finer grid of each cell than the solver sees, against the wish evaluated by the test.
#include "cas/cyclidic_cas.h"
#include "mesh/circular_nets.h"
#include "volume/design.h"
#include "volume/layer_solver.h"
#include "volume/volume_structure.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>

using namespace dupin;
using Eigen::Vector3d;

namespace {
struct InsideError {
  double corners = 0.0; ///< max |thickness - wish| at the cell corners
  double inside = 0.0;  ///< the same at the other points of a 9 x 9 grid of every cell's (u, v)
};

/// |thickness - wish| over layer k's cells, the thickness being the chord of each vertical
/// coordinate line and the wish `field` at the point where it leaves the layer below.
InsideError measure(const VolumeStructure& vol, int k, const std::function<double(const Vector3d&)>& field) {
  InsideError e;
  const int nf = vol.numBaseFaces();
  constexpr int n = 8;
  for (int f = 0; f < nf; ++f) {
    const CyclidicCell& cell = vol.cells[k * nf + f];
    for (int a = 0; a <= n; ++a)
      for (int b = 0; b <= n; ++b) {
        const double u = double(a) / n, v = double(b) / n;
        const Vector3d bottom = cell.point(u, v, 0.0), top = cell.point(u, v, 1.0);
        const double err = std::abs((top - bottom).norm() - field(bottom));
        double& slot = (a % n == 0 && b % n == 0) ? e.corners : e.inside;
        slot = std::max(slot, err);
      }
  }
  return e;
}

CyclidicCas cyclideCas(CircularNetKind kind, int m, int n) {
  CircularNetSpec spec;
  spec.kind = kind;
  spec.m = m;
  spec.n = n;
  return buildCyclidicCas(generateCircularNet(spec), CasOptions{});
}
} // namespace

/// Builds one solved layer over `cas` for the expression wish, with and without the interior wishes.
struct Pair {
  InsideError vertexOnly, withInterior;
};
Pair solveBoth(const CyclidicCas& cas, const std::string& expression,
               const std::function<double(const Vector3d&, double)>& field) {
  double zmin = INFINITY;
  for (const auto& p : cas.mesh.vertices) zmin = std::min(zmin, p.z());
  LayerWish w;
  w.kind = LayerWish::Kind::Expression;
  w.expression = expression;
  Pair out;
  for (bool interior : {false, true}) {
    StackOptions o;
    o.interiorWishes = interior;
    const VolumeStructure vol = buildLayeredStructure(cas, {w}, o, nullptr);
    (interior ? out.withInterior : out.vertexOnly) = measure(vol, 0, [&](const Vector3d& p) { return field(p, zmin); });
  }
  return out;
}

TEST(InteriorThickness, ExpressionWishesHoldInsideTheCellsNotOnlyAtTheVertices) {
  // Over a dome and a coarse torus the circular layer that meets 0.3 + c h at the vertices (to
  // 1e-11) is 0.9e-3 .. 2e-3 off it inside its cells (over a closed ring 0.026); fitting the mid-edges and centres too
  // brings the whole cell (a 9 x 9 grid, finer than the solver's samples) to the wish.
  struct Case {
    CircularNetKind kind;
    int m, n;
    double slope;
  };
  for (const Case& c : {Case{CircularNetKind::Dome, 6, 6, 0.05}, Case{CircularNetKind::Torus, 3, 3, 0.02}}) {
    SCOPED_TRACE(toString(c.kind));
    const Pair e = solveBoth(cyclideCas(c.kind, c.m, c.n), "0.3 + " + std::to_string(c.slope) + " * h",
                             [&](const Vector3d& p, double zmin) { return 0.3 + c.slope * (p.z() - zmin); });
    EXPECT_LT(e.vertexOnly.corners, 1e-9);
    EXPECT_GT(e.vertexOnly.inside, 5e-4) << "the vertex fit alone is off inside (the defect)";
    EXPECT_LT(e.withInterior.inside, 5e-5);
    EXPECT_LT(e.withInterior.inside, 0.05 * e.vertexOnly.inside);
    EXPECT_LT(e.withInterior.corners, 5e-5);
  }
  // A closed ring is not a grid: the layer is solved over all vertex positions (the constrained
  // solve), with the interior wishes as residual blocks of their cells.
  {
    SCOPED_TRACE("closed dome ring");
    CircularNetSpec spec;
    spec.kind = CircularNetKind::Dome;
    spec.m = 3;
    spec.n = 8;
    spec.closed = true;
    const Pair e = solveBoth(buildCyclidicCas(generateCircularNet(spec), CasOptions{}), "0.3 + 0.05 * h",
                             [](const Vector3d& p, double zmin) { return 0.3 + 0.05 * (p.z() - zmin); });
    EXPECT_LT(e.vertexOnly.corners, 1e-9);
    EXPECT_GT(e.vertexOnly.inside, 0.01) << "the vertex fit alone is 0.026 off inside";
    EXPECT_LT(e.withInterior.inside, 5e-5);
    EXPECT_LT(e.withInterior.corners, 5e-5);
  }
  // Where no circular layer meets the wish (a coarse cyclide), the compromise is better inside.
  const Pair e = solveBoth(cyclideCas(CircularNetKind::Cyclide, 4, 6), "0.3 + 0.05 * h",
                           [](const Vector3d& p, double zmin) { return 0.3 + 0.05 * (p.z() - zmin); });
  EXPECT_LT(e.withInterior.inside, 0.6 * e.vertexOnly.inside);
  EXPECT_LT(std::max(e.withInterior.inside, e.withInterior.corners),
            std::max(e.vertexOnly.inside, e.vertexOnly.corners));
}

TEST(InteriorThickness, PerVertexThicknessesStayWithinTheirCornersInside) {
  // Per-vertex thicknesses (a field file) say nothing about the inside of a cell but that it lies
  // between the values at its corners: the solve keeps the cells there (bounds inside). A smooth
  // field of 0.29 .. 0.31 over a torus net: the vertex fit alone leaves cells 0.03 outside their
  // corners' range, the fit with the interior bounds less than half of that.
  const CyclidicCas cas = cyclideCas(CircularNetKind::Torus, 6, 8);
  LayerWish w;
  w.kind = LayerWish::Kind::Field;
  for (const Vector3d& p : cas.mesh.vertices) w.field.push_back(0.3 + 0.01 * std::sin(0.4 * p.x() + 0.3 * p.y()));
  double outside[2] = {0, 0};
  for (bool interior : {false, true}) {
    StackOptions o;
    o.interiorWishes = interior;
    o.thicknessTolerance = 1.0; // the comparison, not the gate, is the point here
    o.minThicknessRatio = 0.0;
    const VolumeStructure vol = buildLayeredStructure(cas, {w}, o, nullptr);
    for (int f = 0; f < vol.numBaseFaces(); ++f) {
      double lo = INFINITY, hi = 0;
      for (int v : cas.mesh.faces[f]) {
        lo = std::min(lo, w.field[v]);
        hi = std::max(hi, w.field[v]);
      }
      const CyclidicCell& cell = vol.cells[f];
      for (int a = 0; a <= 8; ++a)
        for (int b = 0; b <= 8; ++b) {
          const double t = (cell.point(a / 8.0, b / 8.0, 1) - cell.point(a / 8.0, b / 8.0, 0)).norm();
          outside[interior] = std::max({outside[interior], lo - t, t - hi});
        }
    }
  }
  EXPECT_GT(outside[0], 0.01);
  EXPECT_LT(outside[1], 0.5 * outside[0]);
}
