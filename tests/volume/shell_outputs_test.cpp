// Shell outputs: watertight tessellations of the exact cell boundaries, the self-intersection
// check, TetGen meshes and the refusals of the level-set writer. The level-set values themselves
// are read back by an independent reader (test_level_set.py, python3-openvdb).
#include "cas/cyclidic_cas.h"
#include "common/error.h"
#include "mesh/circular_nets.h"
#include "support/random.h"
#include "volume/level_set.h"
#include "volume/self_intersection.h"
#include "volume/tessellation.h"
#include "volume/tet_mesh.h"
#include "volume/volume_structure.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>

using namespace dupin;
using Eigen::Vector3d;

namespace {

VolumeStructure shellOver(const CircularNetSpec& spec, const std::vector<double>& thicknesses) {
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  return buildVolumeStructure(cas, constantOffsetLayers(cas, thicknesses));
}

CircularNetSpec domeSpec(bool invert = false) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  spec.m = 6;
  spec.n = 8;
  if (invert) spec.inversion = SphereInversion{Vector3d(13.0, -21.0, 17.0), 25.0};
  return spec;
}

/// Structures with different boundaries: an open half dome (one boundary loop), its Möbius image
/// (non-trivial weights), a closed hyperboloid ring (an annulus: two loops) and a cyclide vault.
std::vector<std::pair<std::string, VolumeStructure>> sampleShells() {
  std::vector<std::pair<std::string, VolumeStructure>> shells;
  shells.emplace_back("dome", shellOver(domeSpec(), {0.5, 0.5}));
  shells.emplace_back("inverted dome", shellOver(domeSpec(true), {0.2, 0.3, 0.2}));
  CircularNetSpec ring;
  ring.kind = CircularNetKind::Hyperboloid;
  ring.closed = true;
  ring.m = 4;
  ring.n = 10;
  shells.emplace_back("hyperboloid ring", shellOver(ring, {0.4}));
  CircularNetSpec cyclide;
  cyclide.kind = CircularNetKind::Cyclide;
  cyclide.m = 5;
  cyclide.n = 7;
  shells.emplace_back("cyclide", shellOver(cyclide, {0.3, 0.3}));
  return shells;
}

double exactVolume(const VolumeStructure& vol, int layerBegin, int layerEnd) {
  double v = 0.0;
  const int nf = vol.numBaseFaces();
  for (int c = layerBegin * nf; c < layerEnd * nf; ++c) v += vol.cells[c].volume(8);
  return v;
}

/// Every directed edge used exactly once and its reverse exactly once (closed, edge-manifold,
/// consistently oriented); no degenerate triangle.
::testing::AssertionResult isWatertight(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) {
      if (t[i] == t[(i + 1) % 3]) return ::testing::AssertionFailure() << "degenerate triangle";
      ++directed[{t[i], t[(i + 1) % 3]}];
    }
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1)
      return ::testing::AssertionFailure()
             << "edge " << edge.first << "-" << edge.second << " used " << count << " times in the same direction";
    const auto reverse = directed.find({edge.second, edge.first});
    if (reverse == directed.end())
      return ::testing::AssertionFailure() << "edge " << edge.first << "-" << edge.second << " is a border edge";
  }
  return ::testing::AssertionSuccess();
}

/// Parameters (u, v, s) of x in the cell by Newton's method from the centre.
Vector3d cellParameters(const CyclidicCell& cell, const Vector3d& x) {
  Vector3d q(0.5, 0.5, 0.5);
  for (int it = 0; it < 50; ++it) {
    Vector3d p, fu, fv, fs;
    cell.evaluate(q[0], q[1], q[2], &p, &fu, &fv, &fs);
    Eigen::Matrix3d j;
    j << fu, fv, fs;
    const Vector3d step = j.partialPivLu().solve(x - p);
    q += step;
    if (step.norm() < 1e-13) break;
  }
  return q;
}

TriangleMesh singleTriangles(const std::vector<Vector3d>& points, const std::vector<std::array<int, 3>>& triangles) {
  TriangleMesh m;
  m.vertices = points;
  m.triangles = triangles;
  m.triangleLayer.assign(triangles.size(), 0);
  m.triangleCell.assign(triangles.size(), 0);
  return m;
}

} // namespace

TEST(Tessellation, ShellAndLayerBoundariesAreWatertightAndOutward) {
  for (const auto& [name, vol] : sampleShells()) {
    SCOPED_TRACE(name);
    for (int k : {1, 2, 3}) {
      const TriangleMesh shell = tessellateBoundary(vol, 0, vol.numLayers, k);
      EXPECT_TRUE(isWatertight(shell)) << "shell, subdivisions " << k;
      EXPECT_GT(signedVolume(shell), 0.0);
      EXPECT_EQ(shell.triangleLayer.size(), shell.triangles.size());
      for (int layer = 0; layer < vol.numLayers; ++layer) {
        const TriangleMesh m = tessellateBoundary(vol, layer, layer + 1, Subdivisions{k, k + 1});
        EXPECT_TRUE(isWatertight(m)) << "layer " << layer << ", subdivisions " << k;
        EXPECT_GT(signedVolume(m), 0.0);
        for (int l : m.triangleLayer) EXPECT_EQ(l, layer);
      }
    }
  }
}

TEST(Tessellation, BoundaryPointsAreIdenticalAcrossNeighbouringFaces) {
  // Welding must find nothing: every shared point was produced once.
  for (const auto& [name, vol] : sampleShells()) {
    SCOPED_TRACE(name);
    TriangleMesh m = tessellateCellFaces(vol, Subdivisions{3, 2});
    const int before = m.numVertices();
    EXPECT_EQ(weldCoincidentVertices(m, 1e-9 * boundingBoxDiagonal(m.vertices)), 0);
    EXPECT_EQ(m.numVertices(), before);
  }
}

TEST(Tessellation, EnclosedVolumeConvergesToExactCellVolumes) {
  // Bound: every tessellation point lies on the exact surfaces and every triangle is within
  // chordErrorBound() of them, so |V_tess - V_exact| <= area * chordErrorBound(k); the chord error
  // falls like 1/k^2, and so does the volume error.
  for (const auto& [name, vol] : sampleShells()) {
    SCOPED_TRACE(name);
    const double exact = exactVolume(vol, 0, vol.numLayers);
    double previous = INFINITY;
    for (int k : {1, 2, 4, 8}) {
      const TriangleMesh m = tessellateBoundary(vol, 0, vol.numLayers, k);
      const double error = std::abs(signedVolume(m) - exact);
      const double bound = surfaceArea(m) * chordErrorBound(vol, Subdivisions{k, k});
      EXPECT_LE(error, bound) << "subdivisions " << k;
      if (k > 1) {
        EXPECT_LT(error, 0.4 * previous) << "subdivisions " << k; // ~1/4 per doubling
      }
      previous = error;
      std::printf("[ figures  ] %s: subdivisions %d: %d triangles, volume error %.3e (%.2e relative), bound %.3e\n",
                  name.c_str(), k, m.numTriangles(), error, error / exact, bound);
    }
    for (int layer = 0; layer < vol.numLayers; ++layer) {
      const TriangleMesh m = tessellateBoundary(vol, layer, layer + 1, 4);
      const double bound = surfaceArea(m) * chordErrorBound(vol, Subdivisions{4, 4});
      EXPECT_NEAR(signedVolume(m), exactVolume(vol, layer, layer + 1), bound) << "layer " << layer;
    }
  }
}

TEST(Tessellation, SubdivisionsMeetTheChordErrorGoal) {
  const VolumeStructure vol = shellOver(domeSpec(true), {0.2, 0.3});
  const double diagonal = vol.metrics.diagonal;
  for (double goal : {1e-2, 1e-3, 1e-4}) {
    bool capped = true;
    const Subdivisions s = subdivisionsForChordError(vol, goal * diagonal, 1000, &capped);
    EXPECT_FALSE(capped);
    EXPECT_LE(chordErrorBound(vol, s), goal * diagonal);
    if (s.horizontal > 1) {
      EXPECT_GT(chordErrorBound(vol, Subdivisions{s.horizontal - 1, s.vertical}), 0.5 * goal * diagonal);
    }
  }
  bool capped = false;
  const Subdivisions s = subdivisionsForChordError(vol, 1e-9 * diagonal, 8, &capped);
  EXPECT_TRUE(capped);
  EXPECT_EQ(s.horizontal, 8);
}

TEST(Tessellation, RefusesBadArguments) {
  const VolumeStructure vol = shellOver(domeSpec(), {0.5});
  EXPECT_THROW(tessellateBoundary(vol, 0, 2, 2), InputError);
  EXPECT_THROW(tessellateBoundary(vol, 1, 1, 2), InputError);
  EXPECT_THROW(tessellateBoundary(vol, 0, 1, 0), InputError);
  VolumeStructure noCells = vol;
  noCells.cells.clear();
  EXPECT_THROW(tessellateBoundary(noCells, 0, 1, 2), InputError);
}

TEST(Tessellation, WeldMergesNearbyVertices) {
  TriangleMesh m = singleTriangles(
      {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(1e-13, 0, 0), Vector3d(0, 0, 1)},
      {{0, 1, 2}, {3, 1, 4}});
  EXPECT_EQ(weldCoincidentVertices(m, 1e-12), 1);
  EXPECT_EQ(m.numVertices(), 4);
  EXPECT_EQ(m.triangles[1][0], m.triangles[0][0]);
  TriangleMesh exact = singleTriangles({Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 0, 0)}, {{0, 1, 2}});
  EXPECT_EQ(weldCoincidentVertices(exact, 0.0), 1);
  EXPECT_EQ(exact.triangles[0][2], 0); // degenerate now: kept for the caller to refuse
}

TEST(SelfIntersection, CraftedTriangles) {
  // Crossing without shared vertices.
  EXPECT_EQ(findSelfIntersections(singleTriangles({Vector3d(0, 0, 0), Vector3d(2, 0, 0), Vector3d(0, 2, 0),
                                                   Vector3d(0.5, 0.5, -1), Vector3d(0.5, 0.5, 1), Vector3d(3, 3, 0)},
                                                  {{0, 1, 2}, {3, 4, 5}}))
                .size(),
            1u);
  // Apart.
  EXPECT_TRUE(findSelfIntersections(singleTriangles({Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0),
                                                     Vector3d(0, 0, 1), Vector3d(1, 0, 1), Vector3d(0, 1, 1)},
                                                    {{0, 1, 2}, {3, 4, 5}}))
                  .empty());
  // A shared edge at an angle: no intersection; folded flat onto each other: intersection.
  const std::vector<Vector3d> hinge = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0.5, 1, 0), Vector3d(0.5, 0, 1),
                                       Vector3d(0.3, 0.5, 0)};
  EXPECT_TRUE(findSelfIntersections(singleTriangles(hinge, {{0, 1, 2}, {1, 0, 3}})).empty());
  EXPECT_EQ(findSelfIntersections(singleTriangles(hinge, {{0, 1, 2}, {1, 0, 4}})).size(), 1u);
  // Coplanar neighbours on opposite sides of their edge: fine.
  const std::vector<Vector3d> flat = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0.5, 1, 0), Vector3d(0.5, -1, 0)};
  EXPECT_TRUE(findSelfIntersections(singleTriangles(flat, {{0, 1, 2}, {1, 0, 3}})).empty());
  // A shared vertex: one triangle passes through the other.
  const std::vector<Vector3d> fan = {Vector3d(0, 0, 0),  Vector3d(2, -1, 0), Vector3d(2, 1, 0),
                                     Vector3d(2, 0, -1), Vector3d(2, 0, 1),  Vector3d(-1, 0, 1)};
  EXPECT_EQ(findSelfIntersections(singleTriangles(fan, {{0, 1, 2}, {0, 3, 4}})).size(), 1u);
  EXPECT_TRUE(findSelfIntersections(singleTriangles(fan, {{0, 1, 2}, {0, 4, 5}})).empty());
  // A closed tetrahedron surface and a non-manifold fin inside it along an edge: clean.
  const std::vector<Vector3d> tet = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 0, 1),
                                     Vector3d(0.2, 0.2, 0.2)};
  EXPECT_TRUE(
      findSelfIntersections(singleTriangles(tet, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}, {0, 1, 4}}), 10).empty());
  // A degenerate triangle is reported as (t, t).
  const auto degenerate =
      findSelfIntersections(singleTriangles({Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(2, 0, 0)}, {{0, 1, 2}}));
  ASSERT_EQ(degenerate.size(), 1u);
  EXPECT_EQ(degenerate[0][0], degenerate[0][1]);
}

TEST(SelfIntersection, CellComplexOfAShellIsClean) {
  for (const auto& [name, vol] : sampleShells()) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(findSelfIntersections(tessellateCellFaces(vol, Subdivisions{2, 2}), 5).empty());
  }
}

namespace {
/// A dome whose normals point to its centre and whose single layer (thicker than the radius 10)
/// goes through the centre: every cell folds through the focal point, the cells overlap.
VolumeStructure foldedDome() {
  PolygonMesh mesh = generateCircularNet(domeSpec());
  for (auto& f : mesh.faces) std::reverse(f.begin(), f.end());
  const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
  return buildVolumeStructure(cas, constantOffsetLayers(cas, {12.0}));
}
} // namespace

TEST(SelfIntersection, FoldedLayerIsDetected) {
  const VolumeStructure vol = foldedDome();
  ASSERT_LT(vol.base.frames[0].col(2).dot(vol.base.mesh.vertices[0]), 0.0) << "normals should point to the centre";
  EXPECT_FALSE(findSelfIntersections(tessellateCellFaces(vol, Subdivisions{2, 2})).empty());
}

TEST(TetMesh, RefusesASelfIntersectingShell) {
  try {
    tetrahedralizeShell(foldedDome(), TetMeshOptions{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("intersect"), std::string::npos) << e.what();
  }
}

TEST(TetMesh, RefusesBadOptions) {
  const VolumeStructure vol = shellOver(domeSpec(), {0.5});
  TetMeshOptions o;
  o.switches = "pq1.414V"; // verbose: would print
  EXPECT_THROW(tetrahedralizeShell(vol, o), InputError);
  o.switches = "q1.414"; // no 'p'
  EXPECT_THROW(tetrahedralizeShell(vol, o), InputError);
  o = TetMeshOptions{};
  o.subdivisions = 0;
  EXPECT_THROW(tetrahedralizeShell(vol, o), InputError);
  o = TetMeshOptions{};
  o.maxVolume = -1;
  EXPECT_THROW(tetrahedralizeShell(vol, o), InputError);
}

namespace {
/// Checks a tet mesh of `vol` against its exact cells: no inversion, consistent labels, every
/// centroid within `tolerance` (mesh units) of the cell it is labelled with (the tessellated cells
/// differ from the exact ones by the chord error). Returns the largest centroid distance.
double checkTetsAgainstCells(const VolumeStructure& vol, const TetMesh& tets, double tolerance) {
  EXPECT_GT(tets.numTets(), 0);
  EXPECT_EQ(invertedTets(tets), 0);
  int outside = 0;
  double worst = 0.0;
  std::vector<double> cellVolume(vol.cells.size(), 0.0);
  for (int t = 0; t < tets.numTets(); ++t) {
    const int cell = tets.tetCell[t];
    EXPECT_GE(cell, 0);
    EXPECT_LT(cell, static_cast<int>(vol.cells.size()));
    if (cell < 0 || cell >= static_cast<int>(vol.cells.size())) return INFINITY;
    EXPECT_EQ(tets.tetLayer[t], cell / vol.numBaseFaces());
    cellVolume[cell] += tetSignedVolume(tets, t);
    Vector3d centroid = Vector3d::Zero();
    for (int i : tets.tets[t]) centroid += 0.25 * tets.vertices[i];
    // the cell is triply orthogonal: clamping the parameters gives the nearest point to first order
    const Vector3d q = cellParameters(vol.cells[cell], centroid).cwiseMax(0.0).cwiseMin(1.0);
    const double d = (vol.cells[cell].point(q[0], q[1], q[2]) - centroid).norm();
    worst = std::max(worst, d);
    if (d > tolerance) ++outside;
  }
  EXPECT_EQ(outside, 0) << "centroids farther than " << tolerance << " from their cell; worst " << worst;
  for (size_t c = 0; c < vol.cells.size(); ++c) EXPECT_GT(cellVolume[c], 0.0) << "cell " << c << " has no tets";
  return worst;
}
} // namespace

TEST(TetMesh, ShellTetsFillTheCellsWithoutInversion) {
  for (const auto& [name, vol] : sampleShells()) {
    SCOPED_TRACE(name);
    TetMeshOptions options;
    const auto t0 = std::chrono::steady_clock::now();
    const TetMesh tets = tetrahedralizeShell(vol, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // TetGen keeps the input points and adds points only on the flat input triangles; with "p"
    // alone it may flip edges between facets at more than 179.9 degrees, which moves the surface
    // by less than the chord error. So the tets fill the tessellated shell (to a small fraction of
    // the chord error bound), which differs from the exact cells by at most area * chord error.
    const Subdivisions s{options.subdivisions, options.subdivisions};
    const TriangleMesh shell = tessellateBoundary(vol, 0, vol.numLayers, s);
    const double exact = exactVolume(vol, 0, vol.numLayers), chord = chordErrorBound(vol, s);
    EXPECT_NEAR(tetVolume(tets), signedVolume(shell), 0.05 * surfaceArea(shell) * chord);
    EXPECT_NEAR(tetVolume(tets), exact, surfaceArea(shell) * chord);
    const double worst = checkTetsAgainstCells(vol, tets, chord);
    std::printf("[ figures  ] %s: %zu cells, %d tets, %d points, %.2f s; volume %.6f, tessellated %.6f, exact %.6f; "
                "worst centroid distance from its cell %.2e = %.2f chord error bounds\n",
                name.c_str(), vol.cells.size(), tets.numTets(), tets.numVertices(), seconds, tetVolume(tets),
                signedVolume(shell), exact, worst, worst / chord);
  }
}

TEST(TetMesh, KeepingEveryEdgeFillsTheTessellationExactly) {
  // p180: no facets are merged, so the tets fill exactly the tessellated cells.
  const VolumeStructure vol = shellOver(domeSpec(true), {0.2, 0.3, 0.2});
  TetMeshOptions options;
  options.switches = "p180q1.414a";
  const TetMesh tets = tetrahedralizeShell(vol, options);
  const Subdivisions s{options.subdivisions, options.subdivisions};
  const double tessellated = signedVolume(tessellateBoundary(vol, 0, vol.numLayers, s));
  EXPECT_NEAR(tetVolume(tets), tessellated, 1e-9 * tessellated);
  // every tet lies in its tessellated cell, hence within the chord error of the exact one
  checkTetsAgainstCells(vol, tets, chordErrorBound(vol, s));
  std::printf("[ figures  ] inverted dome, p180: %d tets\n", tets.numTets());
}

TEST(TetMesh, VolumeBoundRefines) {
  const VolumeStructure vol = shellOver(domeSpec(), {0.5, 0.5});
  const TetMesh coarse = tetrahedralizeShell(vol, TetMeshOptions{});
  TetMeshOptions fine;
  fine.maxVolume = 0.02;
  const TetMesh refined = tetrahedralizeShell(vol, fine);
  EXPECT_GT(refined.numTets(), coarse.numTets());
  double largest = 0.0;
  for (int t = 0; t < refined.numTets(); ++t) largest = std::max(largest, tetSignedVolume(refined, t));
  EXPECT_LE(largest, fine.maxVolume * (1 + 1e-9));
  EXPECT_EQ(invertedTets(refined), 0);
  EXPECT_NEAR(tetVolume(refined), tetVolume(coarse), 1e-9 * tetVolume(coarse));
}

TEST(LevelSet, RefusesAbsurdOrBadVoxelSizes) {
  const VolumeStructure vol = shellOver(domeSpec(), {0.5, 0.5});
  const std::string path = ::testing::TempDir() + "dupin_refused.vdb";
  std::remove(path.c_str());
  LevelSetOptions o;
  o.voxelSize = 1e-4 * vol.metrics.diagonal * 1e-2;
  try {
    writeShellLevelSets(path, vol, o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("at least"), std::string::npos) << e.what();
  }
  for (double bad : {0.0, -1.0, std::nan("")}) {
    o.voxelSize = bad;
    EXPECT_THROW(writeShellLevelSets(path, vol, o), InputError);
  }
  FILE* written = std::fopen(path.c_str(), "rb");
  EXPECT_EQ(written, nullptr) << "nothing may be written when refusing";
  if (written) std::fclose(written);
}

TEST(LevelSet, UnwritablePathIsAnOutputError) {
  const VolumeStructure vol = shellOver(domeSpec(), {0.5});
  LevelSetOptions o;
  o.voxelSize = 0.25;
  EXPECT_THROW(writeShellLevelSets("/nonexistent-folder/shell.vdb", vol, o), OutputError);
}
