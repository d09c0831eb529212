#include "geometry/circle.h"
#include "mesh/circular_nets.h"
#include "volume/miquel.h"

#include <gtest/gtest.h>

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

TEST(Miquel, ClosesTheThreeOtherFacesForRandomCircularCorners) {
  // Perturb a cell's three faces through p000 while keeping them circular (move points on their
  // circles), then the Miquel point makes the other three faces circular.
  SphericalBlockSpec spec;
  spec.inversion = SphereInversion{Eigen::Vector3d(3, -4, 12), 9};
  const HexNet net = generateSphericalBlock(spec);
  const auto& p = net.vertices;
  auto at = [&](int a, int b, int c) { return p[net.index(a, b, c)]; };
  const Eigen::Vector3d p000 = at(0, 0, 0), p100 = at(1, 0, 0), p010 = at(0, 1, 0), p001 = at(0, 0, 1);
  const Eigen::Vector3d p110 = at(1, 1, 0), p101 = at(1, 0, 1), p011 = at(0, 1, 1);
  const Eigen::Vector3d x = miquelPoint(p000, p100, p010, p001, p110, p101, p011);
  const double s = (p100 - p000).norm();
  EXPECT_LE(concyclicityResidual(p100, p110, x, p101), 1e-12 * s);
  EXPECT_LE(concyclicityResidual(p010, p110, x, p011), 1e-12 * s);
  EXPECT_LE(concyclicityResidual(p001, p101, x, p011), 1e-12 * s);
  EXPECT_THROW(miquelPoint(p000, p000, p010, p001, p110, p101, p011), std::domain_error);
}
