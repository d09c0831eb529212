#include "cas/cyclidic_cas.h"
#include "mesh/circular_nets.h"
#include "mesh/mesh_topology.h"
#include "support/nets.h"
#include "support/oracles.h"
#include "support/random.h"
#include "volume/grid_layout.h"
#include "volume/layer_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>

using namespace dupin;
using Eigen::Vector3d;

namespace {
/// Layer k of a spherical block as a quad mesh (vertex (i, j) -> index i + ni * j).
PolygonMesh blockLayer(const HexNet& net, int k) {
  PolygonMesh mesh;
  for (int j = 0; j < net.nj; ++j)
    for (int i = 0; i < net.ni; ++i) mesh.vertices.push_back(net.vertices[net.index(i, j, k)]);
  for (int j = 0; j + 1 < net.nj; ++j)
    for (int i = 0; i + 1 < net.ni; ++i) {
      const int a = i + net.ni * j;
      // outward (increasing r) orientation: (theta, phi, r) is positively oriented
      mesh.faces.push_back({a, a + 1, a + 1 + net.ni, a + net.ni});
      if (net.reversed) std::reverse(mesh.faces.back().begin(), mesh.faces.back().end());
    }
  return mesh;
}

HexNet sampleBlock(int ci, int cj) {
  SphericalBlockSpec spec;
  spec.cellsI = ci;
  spec.cellsJ = cj;
  spec.cellsK = 1;
  spec.radius = {10.0, 10.8};
  spec.inversion = SphereInversion{Vector3d(3, -4, 25), 14};
  return generateSphericalBlock(spec);
}
} // namespace

TEST(GridLayout, DetectsGridsAndRejectsOthers) {
  CircularNetSpec spec;
  spec.m = 5;
  spec.n = 7;
  const MeshTopology topo(generateCircularNet(spec));
  const auto grid = detectGrid(topo);
  ASSERT_TRUE(grid);
  EXPECT_EQ(grid->m * grid->n, 35);
  EXPECT_EQ(grid->m + grid->n, 12);
  spec.closed = true;
  spec.kind = CircularNetKind::Hyperboloid;
  EXPECT_FALSE(detectGrid(MeshTopology(generateCircularNet(spec))));
}

TEST(LayerSolver, CauchyLayersAreCircularForAnyParameters) {
  const HexNet net = sampleBlock(6, 5);
  const PolygonMesh base = blockLayer(net, 0);
  const MeshTopology topo(base);
  const GridLayout grid = *detectGrid(topo);
  const CyclidicCas cas = buildCyclidicCas(base, CasOptions{});
  const std::vector<Vector3d> offset = offsetCas(cas, 0.5).mesh.vertices;
  std::vector<double> x = cauchyParameters(base.vertices, grid, offset);
  // the constant offset is reproduced from its own Cauchy data
  const auto again = buildCauchyLayer(base.vertices, grid, x);
  for (size_t v = 0; v < again.size(); ++v) EXPECT_LE((again[v] - offset[v]).norm(), 1e-11);
  test::Rng rng(61);
  for (double& p : x) p *= 1 + rng.uniform(-0.2, 0.2);
  const auto layer = buildCauchyLayer(base.vertices, grid, x);
  std::vector<std::pair<int, int>> edges;
  for (int e = 0; e < topo.numEdges(); ++e) edges.emplace_back(topo.origin(2 * e), topo.target(2 * e));
  EXPECT_LE(layerCircularity(base.vertices, layer, base.faces, edges), 1e-12);
}

TEST(LayerSolver, RecoversTheThicknessOfAKnownCircularNet) {
  const HexNet net = sampleBlock(8, 6);
  const PolygonMesh base = blockLayer(net, 0), top = blockLayer(net, 1);
  const MeshTopology topo(base);
  const GridLayout grid = *detectGrid(topo);
  ThicknessTarget wish;
  double mean = 0;
  for (size_t v = 0; v < base.vertices.size(); ++v) {
    wish.target.push_back((top.vertices[v] - base.vertices[v]).norm());
    mean += wish.target.back() / base.vertices.size();
  }
  const CyclidicCas cas = buildCyclidicCas(base, CasOptions{});
  const auto initial = offsetCas(cas, mean).mesh.vertices;
  const LayerSolveResult r = solveGridLayer(base.vertices, grid, initial, wish, LayerSolveOptions{});
  EXPECT_LE(r.maxThicknessError, 1e-10 * mean) << r.message;
  EXPECT_LE(r.maxCircularity, 1e-12);
  EXPECT_EQ(r.numParameters, 3 + grid.m + grid.n);
  for (size_t v = 0; v < base.vertices.size(); ++v) EXPECT_LE((r.layer[v] - top.vertices[v]).norm(), 1e-8);
}

TEST(LayerSolver, UnreachableTargetsAreReportedNotHidden) {
  // Thickness growing linearly with height cannot be met exactly by a 3 + m + n family; the result
  // stays exactly circular and the error is reported.
  CircularNetSpec spec;
  spec.m = 6;
  spec.n = 10;
  const PolygonMesh base = generateCircularNet(spec);
  const MeshTopology topo(base);
  ThicknessTarget wish;
  for (const auto& p : base.vertices) wish.target.push_back(0.4 + 0.05 * p.z() + 0.02 * p.x());
  const CyclidicCas cas = buildCyclidicCas(base, CasOptions{});
  const LayerSolveResult r = solveLayer(base, topo, offsetCas(cas, 0.6).mesh.vertices, wish, {});
  EXPECT_LE(r.maxCircularity, 1e-12);
  EXPECT_GT(r.maxThicknessError, 1e-4);
  EXPECT_LT(r.rmsThicknessError, 0.1);
  // better than the best constant offset
  double best = 1e300;
  for (double d = 0.1; d < 1.0; d += 0.01) {
    double sum = 0;
    for (size_t v = 0; v < base.vertices.size(); ++v) {
      const double e = d - wish.target[v];
      sum += e * e;
    }
    best = std::min(best, std::sqrt(sum / base.vertices.size()));
  }
  EXPECT_LT(r.rmsThicknessError, best);
}

TEST(LayerSolver, BoundsAreRespectedWhenFeasible) {
  CircularNetSpec spec;
  spec.m = 5;
  spec.n = 8;
  const PolygonMesh base = generateCircularNet(spec);
  const MeshTopology topo(base);
  ThicknessTarget wish;
  wish.lower.assign(base.vertices.size(), 0.3);
  wish.upper.assign(base.vertices.size(), 0.6);
  const CyclidicCas cas = buildCyclidicCas(base, CasOptions{});
  const LayerSolveResult r = solveLayer(base, topo, offsetCas(cas, 0.9).mesh.vertices, wish, {});
  EXPECT_LE(r.maxCircularity, 1e-12);
  EXPECT_LE(r.maxThicknessError, 1e-9);
  for (size_t v = 0; v < base.vertices.size(); ++v) {
    const double t = (r.layer[v] - base.vertices[v]).norm();
    EXPECT_GE(t, 0.3 - 1e-9);
    EXPECT_LE(t, 0.6 + 1e-9);
  }
}

TEST(LayerSolver, SingularVerticesAreHandledByTheConstrainedSolve) {
  // A kite fan with a valence-5 vertex is no grid; the general solve keeps every face circular.
  const PolygonMesh base = test::kiteFan(5, 3.0);
  const MeshTopology topo(base);
  CasOptions torn; // around the valence-5 vertex the CAS is torn; the layer solve does not use its patches
  torn.allowTornEdges = true;
  const CyclidicCas cas = buildCyclidicCas(base, torn);
  ThicknessTarget wish;
  for (const auto& p : base.vertices) wish.target.push_back(0.3 + 0.05 * p.x());
  const LayerSolveResult r = solveLayer(base, topo, offsetCas(cas, 0.3).mesh.vertices, wish, {});
  EXPECT_NE(r.method.find("constrained"), std::string::npos);
  EXPECT_LE(r.maxCircularity, 1e-12);
  EXPECT_TRUE(r.converged);
}

TEST(LayerSolver, GridFitReportsItsOwnCircularityHonestly) {
  // The Cauchy construction amplifies rounding along the grid for strongly varying data; its
  // result must say so (solveLayer then falls back to the constrained solve).
  CircularNetSpec spec;
  spec.m = 5;
  spec.n = 8;
  const PolygonMesh base = generateCircularNet(spec);
  const MeshTopology topo(base);
  const GridLayout grid = *detectGrid(topo);
  ThicknessTarget wish;
  wish.lower.assign(base.vertices.size(), 0.3);
  wish.upper.assign(base.vertices.size(), 0.6);
  const CyclidicCas cas = buildCyclidicCas(base, CasOptions{});
  const LayerSolveResult r = solveGridLayer(base.vertices, grid, offsetCas(cas, 0.9).mesh.vertices, wish, {});
  std::vector<std::pair<int, int>> edges;
  for (int e = 0; e < topo.numEdges(); ++e) edges.emplace_back(topo.origin(2 * e), topo.target(2 * e));
  // Measured here, independently of layerCircularity: every top face and every vertical quad
  // (p_v, p_w, q_w, q_v) against the circle through three of its corners, relative to the diagonal
  // of both layers. The reported value must not hide a larger one (a factor for the different
  // residual definitions, and rounding), nor invent one.
  std::vector<Vector3d> all = base.vertices;
  all.insert(all.end(), r.layer.begin(), r.layer.end());
  Eigen::AlignedBox3d box;
  for (const auto& p : all) box.extend(p);
  const double diag = box.diagonal().norm();
  double worst = 0;
  for (const auto& f : base.faces)
    worst = std::max(worst, test::maxDistanceFromCircle(
                                std::vector<Vector3d>{r.layer[f[0]], r.layer[f[1]], r.layer[f[2]], r.layer[f[3]]}));
  for (const auto& [v, w] : edges)
    worst = std::max(worst, test::maxDistanceFromCircle(
                                std::vector<Vector3d>{base.vertices[v], base.vertices[w], r.layer[w], r.layer[v]}));
  worst /= diag;
  constexpr double kRounding = 1e-15;
  EXPECT_LE(worst, 10.0 * std::max(r.maxCircularity, kRounding));
  EXPECT_LE(r.maxCircularity, 10.0 * std::max(worst, kRounding));
}
