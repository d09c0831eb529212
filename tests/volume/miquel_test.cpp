#include "geometry/circle.h"
#include "mesh/circular_nets.h"
#include "volume/miquel.h"

#include "support/oracles.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace dupin;

TEST(Miquel, EighthVertexOfSphericalCoordinateCellsIsRecovered) {
  for (bool invert : {false, true}) {
    SphericalBlockSpec spec;
    if (invert) spec.inversion = SphereInversion{Eigen::Vector3d(3, -4, 12), 9};
    const HexNet net = generateSphericalBlock(spec);
    const auto& p = net.vertices;
    double diag = boundingBoxDiagonal(p);
    for (int k = 0; k + 1 < net.nk; ++k)
      for (int j = 0; j + 1 < net.nj; ++j)
        for (int i = 0; i + 1 < net.ni; ++i) {
          auto at = [&](int a, int b, int c) { return p[net.index(i + a, j + b, k + c)]; };
          const Eigen::Vector3d x =
              miquelPoint(at(0, 0, 0), at(1, 0, 0), at(0, 1, 0), at(0, 0, 1), at(1, 1, 0), at(1, 0, 1), at(0, 1, 1));
          EXPECT_LE((x - at(1, 1, 1)).norm(), 1e-11 * diag);
        }
  }
}

namespace {
/// A point on the circle through a, b, c at angle t from a, built here from the circle's centre and
/// plane (perpendicular-bisector equations), independently of the library.
Eigen::Vector3d onCircle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, double t) {
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  Eigen::Matrix3d m;
  m.row(0) = (b - a).transpose();
  m.row(1) = (c - a).transpose();
  m.row(2) = n.transpose();
  const Eigen::Vector3d centre =
      a + m.fullPivLu().solve(Eigen::Vector3d(0.5 * (b - a).squaredNorm(), 0.5 * (c - a).squaredNorm(), 0.0));
  const Eigen::Vector3d e1 = a - centre, e2 = n.cross(e1);
  return centre + std::cos(t) * e1 + std::sin(t) * e2;
}
} // namespace

TEST(Miquel, ClosesTheThreeOtherFacesForRandomCircularCorners) {
  // Random cells: p000 and its three neighbours anywhere, and p110, p101, p011 at random angles on
  // the circles of the three faces through p000 (so those faces are circular and nothing else is
  // special). The Miquel point must make the three other faces circular, measured by the distance
  // of each face's fourth point from the circle through its other three (tests/support/oracles.h).
  test::Rng rng(20261218);
  int cells = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d p000 = rng.point(), p100 = rng.point(), p010 = rng.point(), p001 = rng.point();
    const double s = std::min({(p100 - p000).norm(), (p010 - p000).norm(), (p001 - p000).norm()});
    if (s < 0.2) continue; // keep the cells away from degenerate corners
    const Eigen::Vector3d p110 = onCircle(p000, p100, p010, rng.uniform(0.5, 5.8));
    const Eigen::Vector3d p101 = onCircle(p000, p100, p001, rng.uniform(0.5, 5.8));
    const Eigen::Vector3d p011 = onCircle(p000, p010, p001, rng.uniform(0.5, 5.8));
    const Eigen::Vector3d x = miquelPoint(p000, p100, p010, p001, p110, p101, p011);
    if (!(x.norm() < 1e3)) continue; // the eighth point can be near infinity for random cells
    SCOPED_TRACE(trial);
    const double scale = std::max(1.0, x.norm());
    EXPECT_LE(test::maxDistanceFromCircle(std::vector<Eigen::Vector3d>{p100, p110, p101, x}), 1e-9 * scale);
    EXPECT_LE(test::maxDistanceFromCircle(std::vector<Eigen::Vector3d>{p010, p110, p011, x}), 1e-9 * scale);
    EXPECT_LE(test::maxDistanceFromCircle(std::vector<Eigen::Vector3d>{p001, p101, p011, x}), 1e-9 * scale);
    // and it is not simply one of the given points
    EXPECT_GT(std::min({(x - p110).norm(), (x - p101).norm(), (x - p011).norm()}), 1e-6);
    ++cells;
  }
  EXPECT_GE(cells, 100);
  SphericalBlockSpec spec;
  const HexNet net = generateSphericalBlock(spec);
  const auto& p = net.vertices;
  auto at = [&](int a, int b, int c) { return p[net.index(a, b, c)]; };
  EXPECT_THROW(miquelPoint(at(0, 0, 0), at(0, 0, 0), at(0, 1, 0), at(0, 0, 1), at(1, 1, 0), at(1, 0, 1), at(0, 1, 1)),
               std::domain_error);
}
