#include "geometry/cyclide_patch.h"
#include "geometry/reflection.h"
#include "support/oracles.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <array>
#include <vector>

using namespace dupin;
using Eigen::Vector3d;

namespace {
struct PatchCase {
  CyclidePatch patch;
  std::array<Vector3d, 4> corners; // p00 p10 p11 p01
  Vector3d t00_10, t00_01, t10_11;
  double scale;
};

/// A random principal patch of a torus or of its Möbius image (a generic Dupin cyclide).
PatchCase randomTorusPatch(test::Rng& rng, bool invert) {
  test::TorusOracle t;
  t.invert = invert;
  const double th0 = rng.uniform(0, 6), th1 = th0 + rng.uniform(0.1, 1.2);
  const double ph0 = rng.uniform(-3, 3), ph1 = ph0 + rng.uniform(0.1, 1.5);
  const std::array<Vector3d, 4> c = {t.point(th0, ph0), t.point(th1, ph0), t.point(th1, ph1), t.point(th0, ph1)};
  const Vector3d a = t.dTh(th0, ph0), b = t.dPh(th0, ph0), d = t.dPh(th1, ph0);
  double scale = 0;
  for (const auto& p : c) scale = std::max(scale, (p - c[0]).norm());
  return {CyclidePatch(c[0], c[1], c[2], c[3], a, b, d), c, a, b, d, scale};
}

void expectPrincipalPatch(const PatchCase& pc, test::Rng& rng, double tol) {
  const CyclidePatch& p = pc.patch;
  const double s = pc.scale;
  // corners
  EXPECT_LE((p.point(0, 0) - pc.corners[0]).norm(), tol * s);
  EXPECT_LE((p.point(1, 0) - pc.corners[1]).norm(), tol * s);
  EXPECT_LE((p.point(1, 1) - pc.corners[2]).norm(), tol * s);
  EXPECT_LE((p.point(0, 1) - pc.corners[3]).norm(), tol * s);
  // boundary = the arcs given by the corners and tangents
  const CircularArc e0(pc.corners[0], pc.corners[1], pc.t00_10);
  const CircularArc e3(pc.corners[0], pc.corners[3], pc.t00_01);
  const CircularArc e1(pc.corners[1], pc.corners[2], pc.t10_11);
  for (double t : {0.13, 0.5, 0.77}) {
    EXPECT_NEAR((p.point(t, 0) - e0.centre()).norm(), e0.radius(), tol * e0.radius());
    EXPECT_NEAR((p.point(0, t) - e3.centre()).norm(), e3.radius(), tol * e3.radius());
    EXPECT_NEAR((p.point(1, t) - e1.centre()).norm(), e1.radius(), tol * e1.radius());
  }
  // both iso-curve families are circles, and they meet at right angles
  for (int k = 0; k < 10; ++k) {
    const double u = rng.uniform(), v = rng.uniform();
    std::vector<Vector3d> isoU, isoV;
    for (double t : {0.0, 0.21, 0.5, 0.66, 1.0}) {
      isoU.push_back(p.point(u, t));
      isoV.push_back(p.point(t, v));
    }
    EXPECT_LE(test::maxDistanceFromCircle(isoU), tol * s);
    EXPECT_LE(test::maxDistanceFromCircle(isoV), tol * s);
    Vector3d x, fu, fv;
    p.evaluate(u, v, &x, &fu, &fv);
    EXPECT_LE(std::abs(fu.normalized().dot(fv.normalized())), tol);
    // the arcs returned as iso-curves agree with the sampled points
    const CircularArc au = p.isoCurveU(u);
    EXPECT_LE((au.end() - p.point(u, 1)).norm(), tol * s);
    EXPECT_NEAR((p.point(u, 0.4) - au.centre()).norm(), au.radius(), 10 * tol * au.radius());
  }
  // normals along the boundary equal the frames propagated by reflection
  const Vector3d n00 = pc.t00_10.cross(pc.t00_01);
  const Vector3d n10 = reflectInBisector(pc.corners[0], pc.corners[1], n00);
  const Vector3d n01 = reflectInBisector(pc.corners[0], pc.corners[3], n00);
  const Vector3d n11 = reflectInBisector(pc.corners[1], pc.corners[2], n10);
  EXPECT_LE((p.normal(0, 0) - n00).norm(), tol);
  EXPECT_LE((p.normal(1, 0) - n10).norm(), tol);
  EXPECT_LE((p.normal(0, 1) - n01).norm(), tol);
  EXPECT_LE((p.normal(1, 1) - n11).norm(), tol);
  EXPECT_LE(p.purityError(), tol);
}
} // namespace

TEST(CyclidePatch, TorusPatchesArePrincipalAndOnTheTorus) {
  test::Rng rng(21);
  test::TorusOracle torus;
  for (int k = 0; k < 50; ++k) {
    const PatchCase pc = randomTorusPatch(rng, false);
    EXPECT_FALSE(pc.patch.usedUmbilicFallback());
    expectPrincipalPatch(pc, rng, 1e-11);
    for (int s = 0; s < 10; ++s) EXPECT_LE(torus.residual(pc.patch.point(rng.uniform(), rng.uniform())), 1e-12);
  }
}

TEST(CyclidePatch, MoebiusImagesOfTorusPatchesAreExactCyclidePatches) {
  test::Rng rng(22);
  test::TorusOracle oracle;
  oracle.invert = true;
  for (int k = 0; k < 50; ++k) {
    const PatchCase pc = randomTorusPatch(rng, true);
    expectPrincipalPatch(pc, rng, 1e-10);
    for (int s = 0; s < 10; ++s) EXPECT_LE(oracle.residual(pc.patch.point(rng.uniform(), rng.uniform())), 1e-9);
  }
}

TEST(CyclidePatch, OffsetPatchIsTheOffsetOfThePatch) {
  test::Rng rng(23);
  for (int k = 0; k < 20; ++k) {
    const PatchCase pc = randomTorusPatch(rng, true);
    const double d = rng.uniform(-0.3, 0.3) * pc.scale;
    const Vector3d n00 = pc.t00_10.cross(pc.t00_01);
    const Vector3d n10 = reflectInBisector(pc.corners[0], pc.corners[1], n00);
    const Vector3d n01 = reflectInBisector(pc.corners[0], pc.corners[3], n00);
    const Vector3d n11 = reflectInBisector(pc.corners[1], pc.corners[2], n10);
    const CyclidePatch off(pc.corners[0] + d * n00, pc.corners[1] + d * n10, pc.corners[2] + d * n11,
                           pc.corners[3] + d * n01, pc.t00_10, pc.t00_01, pc.t10_11);
    for (int s = 0; s < 20; ++s) {
      const double u = rng.uniform(), v = rng.uniform();
      EXPECT_LE((off.point(u, v) - (pc.patch.point(u, v) + d * pc.patch.normal(u, v))).norm(), 1e-11 * pc.scale);
    }
  }
}

TEST(CyclidePatch, SphericalFacesUseTheOrthogonalityFallback) {
  // Faces of a sphere are umbilic: the centre condition is 0 = 0. Frames rotated about the normal
  // by tiny and large angles must all give exact patches on the sphere (GEOMETRY.md, degenerate case).
  test::Rng rng(24);
  auto sph = [](double th, double ph) {
    return Vector3d(std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph));
  };
  for (double eps : {0.0, 5e-10, 1e-6, 0.05}) {
    const double th0 = 0.2, th1 = 0.7, ph0 = 0.3, ph1 = 0.9;
    const std::array<Vector3d, 4> c = {sph(th0, ph0), sph(th1, ph0), sph(th1, ph1), sph(th0, ph1)};
    Frame f;
    const Vector3d n = c[0];
    const Vector3d e1 = Vector3d(-std::sin(th0), std::cos(th0), 0);
    f.col(0) = e1;
    f.col(1) = n.cross(e1);
    f.col(2) = n;
    const Frame rot = Eigen::AngleAxisd(eps, n).toRotationMatrix() * f;
    const Frame f10 = transportFrame(c[0], c[1], rot, 0);
    const CyclidePatch p(c[0], c[1], c[2], c[3], rot.col(0), rot.col(1), f10.col(1));
    // c[2] and c[3] are only corners of an exact patch when eps = 0; otherwise compute the corners the
    // rotated arcs reach: use the patch itself and check it is principal and spherical.
    if (eps == 0.0) {
      EXPECT_TRUE(p.usedUmbilicFallback());
    }
    for (int s = 0; s < 30; ++s) {
      const double u = rng.uniform(), v = rng.uniform();
      Vector3d x, fu, fv;
      p.evaluate(u, v, &x, &fu, &fv);
      EXPECT_NEAR(x.norm(), 1.0, 1e-12) << "eps " << eps;
      EXPECT_LE(std::abs(fu.normalized().dot(fv.normalized())), 1e-9) << "eps " << eps;
    }
  }
}

TEST(CyclidePatch, PlanarRectangleIsTheBilinearPatch) {
  const Vector3d p00(0, 0, 0), p10(2, 0, 0), p11(2, 1, 0), p01(0, 1, 0);
  const CyclidePatch p(p00, p10, p11, p01, Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitY());
  EXPECT_TRUE(p.usedUmbilicFallback());
  for (double u : {0.1, 0.5, 0.9})
    for (double v : {0.2, 0.6}) EXPECT_LE((p.point(u, v) - Vector3d(2 * u, v, 0)).norm(), 1e-12);
}

TEST(CyclidePatch, RootFinderSaysWhenItFindsNoSignChange) {
  bool bracketed = false;
  // a root far from the start: found by stepping out, refined to rounding
  EXPECT_NEAR(findRootInLogScale([](double s) { return std::tanh(s - 7.3); }, 0.0, &bracketed), 7.3, 1e-12);
  EXPECT_TRUE(bracketed);
  // no sign change anywhere: the start comes back, flagged
  EXPECT_EQ(findRootInLogScale([](double s) { return 1.0 + s * s; }, 0.4, &bracketed), 0.4);
  EXPECT_FALSE(bracketed);
  // a root exactly at the start
  EXPECT_EQ(findRootInLogScale([](double s) { return s - 2.0; }, 2.0, &bracketed), 2.0);
  EXPECT_TRUE(bracketed);
}

TEST(CyclidePatch, OrthogonalityErrorSeesAWrongWeightScale) {
  // A principal patch is orthogonal on its whole grid; the same corners and weights with w11 off by
  // 20 % are still a bilinear QB patch through the same corners, but not a principal one.
  test::Rng rng(5);
  for (bool invert : {false, true}) {
    const PatchCase pc = randomTorusPatch(rng, invert);
    EXPECT_LE(pc.patch.orthogonalityError(6), 1e-10);
    EXPECT_FALSE(pc.patch.umbilicRootNotFound());
    const auto& w = pc.patch.quaternionWeights();
    const CyclidePatch wrong = CyclidePatch::fromQuaternionWeights(pc.corners[0], pc.corners[1], pc.corners[2],
                                                                   pc.corners[3], w[0], w[1], w[2], w[3] * 1.2);
    EXPECT_LE((wrong.point(1, 1) - pc.corners[2]).norm(), 1e-12 * pc.scale);
    EXPECT_GT(wrong.orthogonalityError(6), 1e-3);
  }
}
