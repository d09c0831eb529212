#include "geometry/reflection.h"
#include "mesh/circular_nets.h"
#include "support/oracles.h"
#include "support/random.h"
#include "volume/cyclidic_cell.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <vector>

using namespace dupin;
using Eigen::Vector3d;

namespace {
HexNet block(bool invert) {
  SphericalBlockSpec spec;
  spec.cellsI = 3;
  spec.cellsJ = 3;
  spec.cellsK = 2;
  if (invert) spec.inversion = SphereInversion{Vector3d(3, -4, 25), 14};
  return generateSphericalBlock(spec);
}

std::array<Vector3d, 8> cellCorners(const HexNet& net, int i, int j, int k) {
  std::array<Vector3d, 8> c;
  for (int q = 0; q < 8; ++q) c[q] = net.vertices[net.index(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1))];
  return c;
}

/// A frame at p000 whose first two axes point roughly toward p100 and p010: the exact
/// spherical-coordinate frame is one choice; any rotation of a valid frame gives a generic cell.
Frame roughFrame(const std::array<Vector3d, 8>& c) {
  Eigen::Matrix3d m;
  m.col(0) = c[1] - c[0];
  m.col(1) = c[2] - c[0];
  m.col(2) = c[4] - c[0];
  Frame f = nearestOrthonormal(m);
  if (f.determinant() < 0) f.col(2) = -f.col(2);
  return f;
}

void expectExactCell(const CyclidicCell& cell, const std::array<Vector3d, 8>& c, test::Rng& rng, double scale) {
  for (int q = 0; q < 8; ++q)
    EXPECT_LE((cell.point(q & 1, (q >> 1) & 1, (q >> 2) & 1) - c[q]).norm(), 1e-12 * scale) << "corner " << q;
  EXPECT_LE(cell.purityError(), 1e-13);
  EXPECT_LE(cell.orthogonalityError(4), 1e-9);
  for (int s = 0; s < 8; ++s) {
    const double u = rng.uniform(), v = rng.uniform(), w = rng.uniform();
    // coordinate lines are circles
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<Vector3d> pts;
      for (double t : {0.0, 0.3, 0.55, 1.0}) {
        double a[3] = {u, v, w};
        a[axis] = t;
        pts.push_back(cell.point(a[0], a[1], a[2]));
      }
      EXPECT_LE(test::maxDistanceFromCircle(pts), 1e-10 * scale);
    }
    // faces agree with the cell
    EXPECT_LE((cell.face(0).point(v, w) - cell.point(0, v, w)).norm(), 1e-12 * scale);
    EXPECT_LE((cell.face(1).point(v, w) - cell.point(1, v, w)).norm(), 1e-12 * scale);
    EXPECT_LE((cell.face(3).point(u, w) - cell.point(u, 1, w)).norm(), 1e-12 * scale);
    EXPECT_LE((cell.face(5).point(u, v) - cell.point(u, v, 1)).norm(), 1e-12 * scale);
  }
  EXPECT_GT(cell.volume(), 0.0);
}
} // namespace

TEST(CyclidicCell, VtkBezierHexahedronIndexIsAPermutation) {
  std::vector<int> seen(27, 0);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) ++seen[vtkBezierHexIndex(i, j, k)];
  for (int s : seen) EXPECT_EQ(s, 1);
  EXPECT_EQ(vtkBezierHexIndex(0, 0, 0), 0);
  EXPECT_EQ(vtkBezierHexIndex(2, 2, 2), 6);
  EXPECT_EQ(vtkBezierHexIndex(1, 1, 1), 26);
}

TEST(CyclidicCell, CellsOfSphericalBlocksAreTriplyOrthogonalForAnyStartFrame) {
  test::Rng rng(51);
  for (bool invert : {false, true}) {
    const HexNet net = block(invert);
    const double scale = boundingBoxDiagonal(net.vertices);
    for (int i = 0; i < net.cellsI(); ++i)
      for (int k = 0; k < net.cellsK(); ++k) {
        const auto c = cellCorners(net, i, 1, k);
        const Frame f = roughFrame(c);
        // rotated frames too: a generic cyclidic cell over the same circular cube
        for (double angle : {0.0, 0.1, -0.25}) {
          const Frame r = Eigen::AngleAxisd(angle, rng.unitVector()).toRotationMatrix() * f;
          const CyclidicCell cell(c, r.col(0), r.col(1), r.col(2));
          SCOPED_TRACE(testing::Message() << "invert " << invert << " cell " << i << "," << k << " angle " << angle);
          // the corner tangents of the cell are the frame
          Vector3d fu, fv, fs;
          cell.evaluate(0, 0, 0, nullptr, &fu, &fv, &fs);
          EXPECT_LE((fu.normalized() - r.col(0)).norm(), 1e-12);
          EXPECT_LE((fs.normalized() - r.col(2)).norm(), 1e-12);
          expectExactCell(cell, c, rng, scale);
        }
      }
  }
}

TEST(CyclidicCell, ExactPropertiesOnGenericCells) {
  test::Rng rng(52);
  for (bool invert : {false, true}) {
    const HexNet net = block(invert);
    const double scale = boundingBoxDiagonal(net.vertices);
    for (int i = 0; i < net.cellsI(); ++i)
      for (int j = 0; j < net.cellsJ(); ++j) {
        const auto c = cellCorners(net, i, j, 0);
        const Frame f = Eigen::AngleAxisd(0.2, rng.unitVector()).toRotationMatrix() * roughFrame(c);
        const CyclidicCell cell(c, f.col(0), f.col(1), f.col(2));
        SCOPED_TRACE(testing::Message() << "invert " << invert << " cell " << i << "," << j);
        expectExactCell(cell, c, rng, scale);
      }
  }
}

TEST(CyclidicCell, ExactFrameGivesTheSphericalCoordinateCellAndItsVolume) {
  SphericalBlockSpec spec;
  spec.cellsI = 2;
  spec.cellsJ = 2;
  spec.cellsK = 1;
  const HexNet net = generateSphericalBlock(spec);
  const double r0 = spec.radius.begin, r1 = spec.radius.end;
  const double dth = (spec.polar.end - spec.polar.begin) / spec.cellsI;
  const double dph = (spec.azimuth.end - spec.azimuth.begin) / spec.cellsJ;
  test::Rng rng(53);
  for (int i = 0; i < 2; ++i) {
    const double th = spec.polar.begin + i * dth, ph = spec.azimuth.begin;
    const auto c = cellCorners(net, i, 0, 0);
    const Vector3d t1(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), -std::sin(th));
    const Vector3d t2(-std::sin(ph), std::cos(ph), 0);
    const Vector3d t3 = c[0].normalized();
    const CyclidicCell cell(c, t1, t2, t3);
    expectExactCell(cell, c, rng, boundingBoxDiagonal(net.vertices));
    // the r = const faces lie on spheres, the phi = const faces in planes
    for (int s = 0; s < 10; ++s) {
      const double u = rng.uniform(), v = rng.uniform(), w = rng.uniform();
      EXPECT_NEAR(cell.point(u, v, 0).norm(), r0, 1e-12 * r0);
      EXPECT_NEAR(cell.point(u, v, 1).norm(), r1, 1e-12 * r1);
      const Vector3d x = cell.point(u, 0, w);
      EXPECT_NEAR(x.dot(t2), 0.0, 1e-12 * r1);
    }
    const double exact = (r1 * r1 * r1 - r0 * r0 * r0) / 3 * (std::cos(th) - std::cos(th + dth)) * dph;
    EXPECT_NEAR(cell.volume(8), exact, 1e-7 * exact);
  }
}

TEST(CyclidicCell, NeighbouringCellsShareTheirFace) {
  const HexNet net = block(true);
  const double scale = boundingBoxDiagonal(net.vertices);
  const auto ca = cellCorners(net, 0, 1, 0);
  const auto cb = cellCorners(net, 1, 1, 0); // its p000 is ca's p100
  const Frame fa = roughFrame(ca);
  const Frame fb = transportFrame(ca[0], ca[1], fa, 0);
  const CyclidicCell a(ca, fa.col(0), fa.col(1), fa.col(2));
  const CyclidicCell b(cb, fb.col(0), fb.col(1), fb.col(2));
  test::Rng rng(54);
  for (int s = 0; s < 20; ++s) {
    const double v = rng.uniform(), w = rng.uniform();
    EXPECT_LE(test::distanceToPatch(b.face(0), a.point(1, v, w), v, w), 1e-11 * scale);
  }
}
