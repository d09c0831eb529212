#include "cas/circularity.h"
#include "cas/cyclidic_cas.h"
#include "cas/frame_field.h"
#include "mesh/mesh_topology.h"
#include "mesh/vertex_normals.h"
#include "support/nets.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>

using namespace dupin;

namespace {
FrameField propagateBest(const PolygonMesh& mesh, const MeshTopology& topo) {
  const auto roots = chooseRoots(mesh, topo);
  return propagateFrames(mesh, topo, roots, bestStartFrames(mesh, topo, roots));
}
} // namespace

TEST(FrameField, FramesCloseUpOnEveryFaceAndCycleOfExactCircularNets) {
  for (const CircularNetSpec& spec : test::oracleSpecs()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    ASSERT_LE(measureCircularity(mesh).maxRelative, 1e-12) << toString(spec.kind);
    const MeshTopology topo(mesh);
    const FrameField field = propagateBest(mesh, topo);
    const HolonomyReport h = checkHolonomy(mesh, topo, field);
    EXPECT_LE(h.maxFace, 1e-12) << toString(spec.kind);
    EXPECT_LE(h.maxCycle, 1e-12) << toString(spec.kind);
    EXPECT_GT(h.numNonTreeEdges, 0);
    EXPECT_EQ(h.labelSeamEdges, 0);
    EXPECT_TRUE(h.singular.empty());
    for (const Frame& f : field.frames) EXPECT_LE(orthonormalityError(f), 1e-13);
  }
}

TEST(FrameField, PropagationIsPathIndependent) {
  // Start again from another vertex with the frame found there: all frames agree.
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = 7;
  spec.n = 10;
  const PolygonMesh mesh = generateCircularNet(spec);
  const MeshTopology topo(mesh);
  const FrameField a = propagateBest(mesh, topo);
  for (int root : {0, mesh.numVertices() - 1, 17}) {
    const FrameField b = propagateFrames(mesh, topo, {root}, {a.frames[root]});
    for (int v = 0; v < mesh.numVertices(); ++v)
      EXPECT_LE(frameMismatchModuloTangentPermutation(a.frames[v], b.frames[v]), 1e-12)
          << "root " << root << " v " << v;
  }
}

TEST(FrameField, MovingOneVertexBreaksHolonomyAroundIt) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  PolygonMesh mesh = generateCircularNet(spec);
  const int moved = 3 * (spec.n + 1) + 5; // an interior vertex
  const double edge = (mesh.vertices[moved] - mesh.vertices[moved + 1]).norm();
  mesh.vertices[moved] += 0.01 * edge * Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const MeshTopology topo(mesh);
  const FrameField field = propagateBest(mesh, topo);
  const HolonomyReport h = checkHolonomy(mesh, topo, field);
  EXPECT_GT(h.maxFace, 1e-5);
  int broken = 0;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const auto& face = mesh.faces[f];
    const bool touches = std::find(face.begin(), face.end(), moved) != face.end();
    if (touches)
      EXPECT_GT(h.perFace[f], 1e-5);
    else
      EXPECT_LE(h.perFace[f], 1e-12);
    broken += h.perFace[f] > 1e-5;
  }
  EXPECT_EQ(broken, 4);
}

namespace {
/// The objective that meshNormalStartFrames maximizes, evaluated on a propagated field.
double startFrameObjective(const PolygonMesh& mesh, const MeshTopology& topo, const FrameField& field) {
  const auto normals = vertexNormals(mesh);
  double j = 0;
  for (int v = 0; v < topo.numVertices(); ++v) {
    j += field.normal(v).dot(normals[v]);
    for (int h : topo.fan(v))
      j +=
          field.tangent(topo, h).dot((mesh.vertices[topo.target(h)] - mesh.vertices[v]).normalized()) / topo.valence(v);
  }
  return j;
}
} // namespace

TEST(FrameField, MeshNormalStartFrameIsTheClosedFormOptimumAndAlignsNormals) {
  test::Rng rng(31);
  for (const CircularNetSpec& spec : test::oracleSpecs()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    const MeshTopology topo(mesh);
    const auto roots = chooseRoots(mesh, topo);
    const auto normals = vertexNormals(mesh);
    // Coarse 6x9 nets: mesh normals are rough at the boundary, but no normal is flipped or far off,
    // with either choice of start frame.
    const FrameField chosen = propagateFrames(mesh, topo, roots, bestStartFrames(mesh, topo, roots));
    for (int v = 0; v < mesh.numVertices(); ++v) EXPECT_GT(chosen.normal(v).dot(normals[v]), std::cos(0.4)) << v;
    const auto best = meshNormalStartFrames(mesh, topo, roots);
    const FrameField field = propagateFrames(mesh, topo, roots, best);
    for (int v = 0; v < mesh.numVertices(); ++v) EXPECT_GT(field.normal(v).dot(normals[v]), std::cos(0.4)) << v;
    const double jBest = startFrameObjective(mesh, topo, field);
    for (int k = 0; k < 10; ++k) {
      const Eigen::Matrix3d q = Eigen::AngleAxisd(0.02, rng.unitVector()).toRotationMatrix();
      const FrameField other = propagateFrames(mesh, topo, roots, {q * best[0]});
      EXPECT_LT(startFrameObjective(mesh, topo, other), jBest);
    }
  }
}

TEST(FrameField, NormalDeviationFromMeshNormalsVanishesUnderRefinement) {
  for (CircularNetSpec spec : test::oracleSpecs()) {
    if (spec.closed) continue;
    double mean[2];
    for (int level = 0; level < 2; ++level) {
      spec.m = level ? 24 : 6;
      spec.n = level ? 36 : 9;
      const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
      mean[level] = cas.metrics.meanNormalDeviationDeg;
    }
    EXPECT_LT(mean[1], mean[0] / 4) << toString(spec.kind); // at least first order (observed: second)
    EXPECT_LT(mean[1], 1.0) << toString(spec.kind);
  }
}

TEST(FrameField, SingularVerticesHaveAQuarterTurnOfTangentsButConsistentNormals) {
  for (int k : {3, 5}) {
    const PolygonMesh mesh = test::kiteFan(k);
    ASSERT_LE(measureCircularity(mesh).maxRelative, 1e-14);
    const MeshTopology topo(mesh);
    const FrameField field = propagateBest(mesh, topo);
    const HolonomyReport h = checkHolonomy(mesh, topo, field);
    ASSERT_EQ(h.singular.size(), 1u);
    EXPECT_EQ(h.singular[0].vertex, 0);
    EXPECT_EQ(h.singular[0].valence, k);
    EXPECT_LE(h.singular[0].frameMismatch, 1e-13);
    EXPECT_GE(h.labelSeamEdges, 1);
    EXPECT_LE(h.maxFace, 1e-13);
  }
}
