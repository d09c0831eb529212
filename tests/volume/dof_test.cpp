#include "volume/dof.h"

#include "common/error.h"
#include "mesh/circular_nets.h"
#include "support/nets.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using namespace dupin;

namespace {

PolygonMesh grid(CircularNetKind kind, int m, int n) {
  return test::quarterGrid(kind, m, n);
}
PolygonMesh ring(int m, int n) {
  return test::hyperboloidRing(m, n);
}

std::string label(const std::string& what, int m, int n) {
  return what + " " + std::to_string(m) + "x" + std::to_string(n);
}

/// The count is `expected`, measured on the constraint set, with a clear singular-value gap at the
/// threshold's rank (and no larger gap elsewhere in the spectrum).
void expectCount(const DofResult& r, int expected, const std::string& where) {
  EXPECT_EQ(r.dof, expected) << where;
  EXPECT_EQ(r.dof, r.unknowns - r.rank) << where;
  EXPECT_GT(r.gap, 1e4) << where;
  EXPECT_EQ(r.largestGapRank, r.rank) << where;
  EXPECT_LT(r.residual, 1e-12) << where;
}

const std::vector<std::pair<int, int>> kSizes = {{1, 1}, {2, 1}, {1, 2}, {2, 2}, {3, 2},
                                                 {4, 3}, {3, 5}, {5, 5}, {7, 4}, {8, 8}};

} // namespace

TEST(DofFromJacobian, RankGapAndKernelOfAKnownMatrix) {
  test::Rng rng(7);
  Eigen::MatrixXd a(6, 4), b(4, 9);
  for (int i = 0; i < a.size(); ++i) a.data()[i] = rng.normal();
  for (int i = 0; i < b.size(); ++i) b.data()[i] = rng.normal();
  const DofResult r = dofFromJacobian(a * b, 1e-8);
  EXPECT_EQ(r.unknowns, 9);
  EXPECT_EQ(r.equations, 6);
  EXPECT_EQ(r.rank, 4);
  EXPECT_EQ(r.dof, 5);
  EXPECT_EQ(r.largestGapRank, 4);
  EXPECT_GT(r.gap, 1e12);
  ASSERT_EQ(r.singularValues.size(), 6u);
  EXPECT_GE(r.singularValues[0], r.singularValues[1]);

  const DofResult zero = dofFromJacobian(Eigen::MatrixXd::Zero(3, 5), 1e-8);
  EXPECT_EQ(zero.rank, 0);
  EXPECT_EQ(zero.dof, 5);
}

TEST(DofLayer, GridsHaveThreePlusMPlusN) {
  // Paper §5: 3 + m + n (GEOMETRY.md: one free point, one circle parameter per strip along the
  // first row and the first column, Miquel fills in the rest).
  for (int m = 1; m <= 8; ++m)
    for (int n = 1; n <= 8; ++n)
      expectCount(layerDof(grid(CircularNetKind::Cyclide, m, n), 1), 3 + m + n, label("cyclide", m, n));
  for (auto kind : {CircularNetKind::Dome, CircularNetKind::Torus})
    for (auto [m, n] : kSizes) expectCount(layerDof(grid(kind, m, n), 1), 3 + m + n, label(toString(kind), m, n));
}

TEST(DofLayer, MobiusImagesAndGenericPointsGiveTheSameCount) {
  // The kernel dimension is Möbius invariant (inversions map circular quads to circular quads, so
  // they map the constraint set and its tangent spaces onto each other); the generic points are
  // random points of the set of next layers near the offsets.
  DofOptions inverted;
  inverted.inversion = SphereInversion{Eigen::Vector3d(1.2, -0.9, 0.7), 0.8};
  DofOptions generic;
  generic.genericStep = 0.05;
  DofOptions genericBase;
  genericBase.genericBase = true;
  for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {3, 2}, {5, 5}, {8, 8}}) {
    const PolygonMesh mesh = grid(CircularNetKind::Torus, m, n);
    expectCount(layerDof(mesh, 1, inverted), 3 + m + n, label("inverted", m, n));
    expectCount(layerDof(mesh, 1, generic), 3 + m + n, label("generic", m, n));
    expectCount(layerDof(mesh, 1, genericBase), 3 + m + n, label("generic base", m, n));
  }
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Sphere;
  spec.m = 4;
  spec.n = 6;
  spec.inversion = SphereInversion{Eigen::Vector3d(13.0, -21.0, 17.0), 25.0};
  expectCount(layerDof(generateCircularNet(spec), 1), 13, "inverted sphere 4x6");
}

TEST(DofLayer, TwoLayersDoubleTheCount) {
  // The Jacobian is block lower triangular, [A1 0; B A2], so dim ker = dim ker A2 + dim{x1 in ker A1 :
  // B x1 in range A2}. Layer 1 is itself a circular m×n grid, and every nearby circular layer 1 (a
  // (3+m+n)-dimensional family) carries a (3+m+n)-dimensional family of second layers, so every
  // first-order deformation of layer 1 extends: 2 (3 + m + n).
  for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {3, 2}, {4, 3}, {8, 8}})
    expectCount(layerDof(grid(CircularNetKind::Cyclide, m, n), 2), 2 * (3 + m + n), label("two layers", m, n));
  expectCount(layerDof(grid(CircularNetKind::Cyclide, 3, 2), 3), 3 * 8, "three layers 3x2");
}

TEST(DofLayer, SingularVertexOfTheKiteFan) {
  // k kites around a valence-k vertex c. Construction of a next layer: c' is free (3); on each of
  // the k spokes (c, mid_i) the new vertex lies on the circle through c, mid_i, c' (1 each); the
  // corner of kite i is the Miquel point of its cube (three circular faces through c), and it
  // belongs to no other face. So 3 + k, the Miquel count 3V - 2E + F = 3(2k+1) - 6k + k, also
  // over a generic circular kite fan.
  for (int k : {3, 5, 6}) {
    expectCount(layerDof(test::kiteFan(k), 1), 3 + k, "kite fan " + std::to_string(k));
    DofOptions genericBase;
    genericBase.genericBase = true;
    expectCount(layerDof(test::kiteFan(k), 1, genericBase), 3 + k, "generic kite fan " + std::to_string(k));
  }
}

TEST(DofLayer, ClosedRingOfRevolution) {
  // Cylinder topology, m rows of faces, n faces around. The Miquel count 3V - 2E + F with
  // V = (m+1) n, E = (2m+1) n, F = m n is n: build the layer parallel by parallel; the chain of
  // vertical quads over a closed parallel is a product of Möbius maps w_j -> w_{j+1} (one real
  // parameter each), and w_0 must be a fixed point of their product (isolated fixed points: n
  // parameters); each further row adds one circle parameter on a meridian and one closing
  // condition. On a surface of revolution (and on its Möbius images) every parallel is a circle C;
  // the Möbius maps fixing C pointwise (a one-parameter group) commute with the chain maps, so the
  // fixed points come in circles and each of the m + 1 parallels gives one more: n + m + 1.
  // Moving the base to a generic circular ring (genericBase) brings it down to n.
  for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 5}, {3, 5}, {1, 12}, {3, 11}, {5, 12}}) {
    expectCount(layerDof(ring(m, n), 1), n + m + 1, label("ring", m, n));
    expectCount(layerDof(ring(m, n), 2), 2 * (n + m + 1), label("ring, two layers", m, n));
  }
  DofOptions genericBase;
  genericBase.genericBase = true;
  for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 11}, {3, 12}})
    expectCount(layerDof(ring(m, n), 1, genericBase), n, label("generic ring", m, n));
}

TEST(DofCyclidicCas, OneFramePropagatedGivesThree) {
  // Paper §6: one start frame (3 parameters) determines all frames by reflection.
  DofOptions generic;
  generic.genericStep = 0.05;
  for (auto [m, n] : kSizes) {
    expectCount(cyclidicCasDof(grid(CircularNetKind::Cyclide, m, n)), 3, label("cyclide", m, n));
    expectCount(cyclidicCasDof(grid(CircularNetKind::Dome, m, n), generic), 3, label("generic dome", m, n));
  }
  expectCount(cyclidicCasDof(test::kiteFan(5)), 3, "kite fan 5");
  // Around a ring the start frame's increment must be invariant under the loop map: n reflections
  // in the (meridian) bisector planes, each with a sign flip (delta omega_w = -H delta omega_v).
  // For even n that is a rotation by 2 pi (3 left); for odd n minus a reflection, a half turn
  // about one axis (1 left).
  expectCount(cyclidicCasDof(ring(3, 12)), 3, "ring 3x12");
  expectCount(cyclidicCasDof(ring(3, 11)), 1, "ring 3x11");
}

TEST(DofOrthogonalCas, TwoComponentsMeetAtTheCyclidicCas) {
  // The paper (§6) counts 4 ("edge vectors in 2 neighbouring vertices determine the remaining").
  // Measured: near the cyclidic CAS the orthogonal quad CAS through a circular m×n grid form two
  // families, the CAS whose row edges are all symmetric (3 + m: one frame per row of vertices, a
  // rotation about the first column edge for each further row) and those whose column edges are
  // (3 + n). They meet in the 3-dimensional family of cyclidic CAS, where the tangent space is
  // the sum, 3 + m + n; a generic point lies on one of them. Only the 1×1 grid gives the paper's 4.
  for (auto [m, n] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {3, 2}, {4, 3}, {5, 5}}) {
    const PolygonMesh mesh = grid(CircularNetKind::Cyclide, m, n);
    expectCount(orthogonalCasDof(mesh), 3 + m + n, label("at the cyclidic CAS", m, n));
    for (unsigned seed : {1u, 2u}) {
      DofOptions generic;
      generic.genericStep = 0.1;
      generic.seed = seed;
      const DofResult r = orthogonalCasDof(mesh, generic);
      EXPECT_TRUE(r.dof == 3 + m || r.dof == 3 + n) << label("generic", m, n) << ": " << r.dof;
      EXPECT_GT(r.gap, 1e4);
      EXPECT_LT(r.residual, 1e-12);
    }
  }
  EXPECT_THROW(orthogonalCasDof(test::kiteFan(5)), InputError);
}

TEST(DofInput, IsRefusedWhenBad) {
  PolygonMesh bent = grid(CircularNetKind::Dome, 3, 3);
  bent.vertices[5] += Eigen::Vector3d(0.0, 0.0, 0.3);
  EXPECT_THROW(layerDof(bent, 1, {}, "bent.obj"), InputError);
  EXPECT_THROW(cyclidicCasDof(bent), InputError);
  EXPECT_THROW(orthogonalCasDof(bent), InputError);
  try {
    layerDof(bent, 1, {}, "bent.obj");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bent.obj");
    EXPECT_NE(e.reason().find("not circular"), std::string::npos) << e.reason();
  }

  DofOptions small;
  small.maxUnknowns = 100;
  EXPECT_THROW(layerDof(grid(CircularNetKind::Dome, 8, 8), 1, small), InputError);
  EXPECT_THROW(layerDof(grid(CircularNetKind::Dome, 2, 2), 0), std::invalid_argument);
  DofOptions badThreshold;
  badThreshold.threshold = 0.0;
  EXPECT_THROW(layerDof(grid(CircularNetKind::Dome, 2, 2), 1, badThreshold), std::invalid_argument);

  PolygonMesh triangle;
  triangle.vertices = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)};
  triangle.faces = {{0, 1, 2}};
  EXPECT_THROW(layerDof(triangle, 1), InputError);
}

TEST(DofDetectGrid, FindsTopologicalRectanglesOnly) {
  for (auto [m, n] : kSizes) {
    const auto shape = gridShape(grid(CircularNetKind::Dome, m, n));
    ASSERT_TRUE(shape.has_value()) << label("grid", m, n);
    EXPECT_EQ(shape->m, std::min(m, n));
    EXPECT_EQ(shape->n, std::max(m, n));
  }
  EXPECT_FALSE(gridShape(ring(3, 12)).has_value());
  EXPECT_FALSE(gridShape(test::kiteFan(5)).has_value());
  const auto fourKites = gridShape(test::kiteFan(4)); // four kites around a valence-4 vertex: a 2x2 grid
  ASSERT_TRUE(fourKites.has_value());
  EXPECT_EQ(fourKites->m, 2);
  EXPECT_EQ(fourKites->n, 2);
}
