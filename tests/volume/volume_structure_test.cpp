#include "cas/cyclidic_cas.h"
#include "common/error.h"
#include "mesh/circular_nets.h"
#include "mesh/mesh_topology.h"
#include "support/nets.h"
#include "support/oracles.h"
#include "support/random.h"
#include "volume/design.h"
#include "volume/layer_solver.h"
#include "volume/volume_structure.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>

using namespace dupin;
using Eigen::Vector3d;

namespace {
CyclidicCas sampleCas(CircularNetKind kind, bool invert) {
  CircularNetSpec spec;
  spec.kind = kind;
  spec.m = 4;
  spec.n = 6;
  if (invert) spec.inversion = SphereInversion{Vector3d(13.0, -21.0, 17.0), 25.0};
  return buildCyclidicCas(generateCircularNet(spec), CasOptions{});
}

} // namespace

TEST(VolumeStructure, ConstantOffsetsAreExactTriplyOrthogonalStructures) {
  test::Rng rng(71);
  for (auto kind : {CircularNetKind::Dome, CircularNetKind::Cyclide, CircularNetKind::Hyperboloid})
    for (bool invert : {false, true}) {
      const CyclidicCas cas = sampleCas(kind, invert);
      VolumeStructure vol = buildVolumeStructure(cas, constantOffsetLayers(cas, {0.3, 0.2, 0.4}));
      computeVolumeMetrics(vol, 4, 3);
      SCOPED_TRACE(toString(kind) + (invert ? " inverted" : ""));
      EXPECT_EQ(vol.metrics.numCells, 3 * cas.mesh.numFaces());
      EXPECT_LE(vol.metrics.maxFaceCircularity, 1e-12);
      EXPECT_LE(vol.metrics.maxHolonomy, 1e-12);
      EXPECT_LE(vol.metrics.maxCellOrthogonalityError, 1e-9);
      EXPECT_LE(vol.metrics.maxCellPurityError, 1e-13);
      EXPECT_GT(vol.metrics.minCellVolume, 0.0);
      EXPECT_NEAR(vol.metrics.layerThicknessMin[2], 0.4, 1e-12);
      EXPECT_NEAR(vol.metrics.layerThicknessMax[1], 0.2, 1e-12);
      // the bottom face of every first-layer cell is the CAS patch (same surface)
      for (int f = 0; f < cas.mesh.numFaces(); f += 5)
        for (int s = 0; s < 4; ++s) {
          const double u = rng.uniform(), v = rng.uniform();
          EXPECT_LE(test::distanceToPatch(cas.patches[f], vol.cells[f].point(u, v, 0), u, v),
                    1e-10 * vol.metrics.diagonal);
        }
    }
}

TEST(VolumeStructure, CellsOfAVariableLayerStayExactAndNeighboursShareFaces) {
  const CyclidicCas cas = sampleCas(CircularNetKind::Dome, true);
  const MeshTopology topo(cas.mesh);
  ThicknessTarget wish;
  for (const auto& p : cas.mesh.vertices) wish.target.push_back(0.3 + 0.01 * p.z());
  ConstrainedLayerOptions options;
  const LayerSolveResult layer = solveLayer(cas.mesh, topo, offsetCas(cas, 0.35).mesh.vertices, wish, options);
  ASSERT_LE(layer.maxCircularity, 1e-10);
  VolumeStructure vol = buildVolumeStructure(cas, {layer.layer});
  computeVolumeMetrics(vol, 4, 3);
  EXPECT_LE(vol.metrics.maxFaceCircularity, 1e-10);
  EXPECT_LE(vol.metrics.maxHolonomy, 1e-9);
  EXPECT_LE(vol.metrics.maxCellOrthogonalityError, 1e-8);
  test::Rng rng(72);
  const double diag = vol.metrics.diagonal;
  // neighbouring cells across every interior edge agree on their shared vertical face
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e;
    if (topo.face(h) < 0 || topo.face(h ^ 1) < 0) continue;
    const int fa = topo.face(h), fb = topo.face(h ^ 1);
    for (int s = 0; s < 3; ++s) {
      // a point on cell A's face over halfedge h: find which side of the cell it is
      int k = 0;
      for (int x = topo.faceHalfedge(fa); x != h; x = topo.next(x)) ++k;
      const double t = rng.uniform(), w = rng.uniform();
      const double uv[4][2] = {{t, 0}, {1, t}, {1 - t, 1}, {0, 1 - t}};
      const Vector3d x = vol.cells[fa].point(uv[k][0], uv[k][1], w);
      int kb = 0;
      for (int y = topo.faceHalfedge(fb); y != (h ^ 1); y = topo.next(y)) ++kb;
      const int faceOfSide[4] = {2, 1, 3, 0}; // side k of the base quad -> CyclidicCell face index
      const CyclidePatch fbPatch = vol.cells[fb].face(faceOfSide[kb]);
      const double init[4][2] = {{1 - t, w}, {1 - t, w}, {t, w}, {t, w}};
      EXPECT_LE(test::distanceToPatch(fbPatch, x, init[kb][0], init[kb][1]), 1e-9 * diag) << "edge " << e;
    }
  }
}

TEST(VolumeStructure, RefusesLayersOnTheWrongSide) {
  const CyclidicCas cas = sampleCas(CircularNetKind::Dome, false);
  EXPECT_THROW(buildVolumeStructure(cas, constantOffsetLayers(cas, {-0.2})), InputError);
}

TEST(VolumeStructure, SphericalCoordinateBlocksPropagateConsistentlyIn3D) {
  // Layers taken from an exact 3D circular net (a spherical block and its Möbius image) over the
  // CAS of its bottom layer: frames close up around every face, cells are exact.
  for (bool invert : {false, true}) {
    SphericalBlockSpec spec;
    spec.cellsI = 4;
    spec.cellsJ = 5;
    spec.cellsK = 3;
    if (invert) spec.inversion = SphereInversion{Vector3d(3, -4, 25), 14};
    const HexNet net = generateSphericalBlock(spec);
    auto layerOf = [&](int k) {
      std::vector<Vector3d> pts;
      for (int j = 0; j < net.nj; ++j)
        for (int i = 0; i < net.ni; ++i) pts.push_back(net.vertices[net.index(i, j, k)]);
      return pts;
    };
    PolygonMesh base;
    base.vertices = layerOf(0);
    for (int j = 0; j + 1 < net.nj; ++j)
      for (int i = 0; i + 1 < net.ni; ++i) {
        const int a = i + net.ni * j;
        base.faces.push_back({a, a + 1, a + 1 + net.ni, a + net.ni});
        if (net.reversed) std::reverse(base.faces.back().begin(), base.faces.back().end());
      }
    const CyclidicCas cas = buildCyclidicCas(base, CasOptions{});
    VolumeStructure vol = buildVolumeStructure(cas, {layerOf(1), layerOf(2), layerOf(3)});
    computeVolumeMetrics(vol, 4, 3);
    SCOPED_TRACE(invert ? "inverted" : "plain");
    EXPECT_LE(vol.metrics.maxHolonomy, 1e-12);
    EXPECT_LE(vol.metrics.maxFaceCircularity, 1e-13);
    EXPECT_LE(vol.metrics.maxCellOrthogonalityError, 1e-9);
    EXPECT_LE(vol.metrics.maxIsoCurveCircularity, 1e-11);
  }
}

TEST(VolumeStructure, VariableLayerOverACyclideStacksWithoutFolding) {
  // Regression: the Cauchy fit once met these thicknesses by sliding the layer sideways, which
  // inverted cells (found by TetGen). Every cell must have positive volume and every vertical
  // chord must stay close to the layer normal.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = 6;
  spec.n = 8;
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  LayerWish first;
  first.value = 0.4;
  LayerWish second;
  second.kind = LayerWish::Kind::Expression;
  second.expression = "0.3 + 0.01*h";
  const VolumeStructure vol = buildLayeredStructure(cas, {first, second}, StackOptions{}, nullptr);
  EXPECT_GT(vol.metrics.minCellVolume, 0.0);
  EXPECT_LE(vol.metrics.maxFaceCircularity, 1e-10);
  const int n = cas.mesh.numVertices();
  for (int v = 0; v < n; ++v) {
    const Vector3d chord = vol.vertices[vol.vertexIndex(2, v)] - vol.vertices[vol.vertexIndex(1, v)];
    EXPECT_GT(chord.normalized().dot(vol.frames[vol.vertexIndex(1, v)].col(2)), std::cos(30.0 * M_PI / 180.0)) << v;
  }
}

TEST(VolumeStructure, ConstantOffsetCellsAreAsThickInsideAsAtTheirCorners) {
  // Offsets of a cyclide patch along its normals are parallel surfaces: every vertical coordinate
  // line of a constant-offset cell is a straight normal segment of the offset length.
  for (auto kind : {CircularNetKind::Dome, CircularNetKind::Cyclide})
    for (bool invert : {false, true}) {
      const CyclidicCas cas = sampleCas(kind, invert);
      VolumeStructure vol = buildVolumeStructure(cas, constantOffsetLayers(cas, {0.3, 0.2}));
      computeVolumeMetrics(vol);
      SCOPED_TRACE(toString(kind) + (invert ? " inverted" : ""));
      EXPECT_EQ(vol.metrics.numFoldedCells, 0);
      EXPECT_EQ(vol.metrics.numPinchedCells, 0);
      EXPECT_GT(vol.metrics.minJacobianRatio, 0.0);
      EXPECT_LE(vol.metrics.maxVerticalTurningDeg, 1e-6);
      const int nf = cas.mesh.numFaces();
      for (size_t c = 0; c < vol.cells.size(); ++c) {
        const double d = c < static_cast<size_t>(nf) ? 0.3 : 0.2;
        EXPECT_NEAR(vol.cellMetrics[c].minThickness, d, 1e-10);
        EXPECT_NEAR(vol.cellMetrics[c].maxThickness, d, 1e-10);
      }
    }
}

TEST(VolumeStructure, ShapeFindsAFoldBetweenTheCornersThatTheVolumeMisses) {
  // Issue 13: over a small dome a nearly constant expression layer (0.2 .. 0.26), fitted by the
  // thickness wish alone (slide weight 0), is met at the vertices by a circular layer that slides
  // sideways and folds between them. The Jacobian is checked here by central differences of
  // point() (not evaluate()'s derivatives). With the default slide weight the stack makes a layer
  // without folds or pinches that meets the wish as closely.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  spec.m = 4;
  spec.n = 6;
  spec.dome.radius = 10;
  spec.dome.height = 6;
  spec.dome.polar = {15 * M_PI / 180, 75 * M_PI / 180};
  spec.azimuth = {0, 120 * M_PI / 180};
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  LayerWish first;
  first.value = 0.3;
  LayerWish second;
  second.kind = LayerWish::Kind::Expression;
  second.expression = "0.2 + 0.01 * h";
  std::vector<LayerReport> reports;
  const VolumeStructure good = buildLayeredStructure(cas, {first, second}, StackOptions{}, &reports);
  EXPECT_EQ(good.metrics.numFoldedCells, 0);
  EXPECT_GT(good.metrics.minThicknessRatio, 0.9);
  EXPECT_LT(good.metrics.maxVerticalTurningDeg, 1.0);
  EXPECT_LT(reports.at(1).maxThicknessError, 1e-4);
  // The same layer solved without the slide term, measured cell by cell.
  const std::vector<double> targets(cas.mesh.numVertices(), 0.0);
  std::vector<Vector3d> layer1(cas.mesh.numVertices());
  for (int v = 0; v < cas.mesh.numVertices(); ++v) layer1[v] = cas.mesh.vertices[v] + 0.3 * cas.frames[v].col(2);
  double zmin = INFINITY;
  for (const auto& p : cas.mesh.vertices) zmin = std::min(zmin, p.z());
  const ThicknessTarget target = thicknessTargets(second, layer1, zmin, 1);
  VolumeStructure one = buildVolumeStructure(cas, {layer1});
  PolygonMesh below = cas.mesh;
  below.vertices = layer1;
  std::vector<Vector3d> initial(layer1.size());
  double mean = 0;
  for (double t : target.target) mean += t / target.target.size();
  for (size_t v = 0; v < layer1.size(); ++v)
    initial[v] = layer1[v] + mean * one.frames[one.vertexIndex(1, static_cast<int>(v))].col(2);
  ConstrainedLayerOptions wishAlone;
  wishAlone.slideWeight = 0.0;
  const LayerSolveResult r = solveLayer(below, MeshTopology(below), initial, target, wishAlone);
  VolumeStructure vol = buildVolumeStructure(cas, {layer1, r.layer});
  computeVolumeMetrics(vol);
  EXPECT_GT(vol.metrics.numFoldedCells, 0);
  EXPECT_GT(vol.metrics.minCellVolume, 0.0) << "the volumes alone look fine";
  const int c = vol.metrics.worstJacobianCell;
  const CyclidicCell::Shape shape = vol.cells[c].shape(4);
  const Vector3d w = shape.worstParameter;
  const double h = 1e-6;
  auto partial = [&](int axis) {
    Vector3d lo = w, hi = w;
    lo[axis] = std::max(0.0, w[axis] - h);
    hi[axis] = std::min(1.0, w[axis] + h);
    return Vector3d((vol.cells[c].point(hi[0], hi[1], hi[2]) - vol.cells[c].point(lo[0], lo[1], lo[2])) /
                    (hi[axis] - lo[axis]));
  };
  const double det = partial(0).dot(partial(1).cross(partial(2)));
  EXPECT_LT(det, 0.0);
  EXPECT_NEAR(det, shape.minJacobian, 1e-4 * std::abs(shape.minJacobian));
}
