// Quality measures and gates of a cyclidic CAS on constructed cases with answers known in closed
// form: planar "pinwheel" rectangles whose arcs all turn by a chosen angle, a reversed face (its
// patch points against the frames), a bow-tie quad, and a planar reference surface.
#include "cas/cas_quality.h"
#include "common/error.h"
#include "mesh/circular_nets.h"
#include "surface/reference_surface.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

using namespace dupin;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = M_PI / 180.0;

Vector3d rotZ(double angle, const Vector3d& x) {
  return Eigen::AngleAxisd(angle, Vector3d::UnitZ()) * x;
}

/// The rectangle [-a, a] x [-b, b] in z = 0 (face 0 1 2 3 counter-clockwise about +z) whose arcs
/// all turn by phi: the start tangents are the chords rotated by +phi at vertices 0 and 2 and by
/// -phi at 1 and 3 (so each arc's end tangent is the other end's rotated chord; the corners stay
/// right-angled). Bottom and top arcs bulge inward, left and right ones outward. With
/// `reversed` the face is 0 3 2 1 (clockwise about the frame normals +z).
CyclidicCas pinwheel(double a, double b, double phi, bool reversed = false) {
  CyclidicCas cas;
  cas.mesh.vertices = {{-a, -b, 0}, {a, -b, 0}, {a, b, 0}, {-a, b, 0}};
  const auto& p = cas.mesh.vertices;
  auto sign = [](int v) { return v % 2 == 0 ? 1.0 : -1.0; };
  for (int v = 0; v < 4; ++v) {
    Frame f;
    f.col(0) = rotZ(sign(v) * phi, Vector3d::UnitX());
    f.col(1) = rotZ(sign(v) * phi, Vector3d::UnitY());
    f.col(2) = Vector3d::UnitZ();
    cas.frames.push_back(f);
  }
  auto tangent = [&](int v, int w) { return rotZ(sign(v) * phi, (p[w] - p[v]).normalized()); };
  for (auto [v, w] : {std::pair{0, 1}, {1, 2}, {2, 3}, {3, 0}})
    cas.edges.push_back({v, w, tangent(v, w), tangent(w, v)});
  const std::vector<int> face = reversed ? std::vector<int>{0, 3, 2, 1} : std::vector<int>{0, 1, 2, 3};
  cas.mesh.faces = {face};
  cas.patches.emplace_back(p[face[0]], p[face[1]], p[face[2]], p[face[3]], tangent(face[0], face[1]),
                           tangent(face[0], face[3]), tangent(face[1], face[2]));
  return cas;
}

/// Applies a rigid motion x -> R x + t to vertices, frames, edge tangents and (rebuilt) patches.
CyclidicCas moved(const CyclidicCas& in, const Eigen::Matrix3d& R, const Vector3d& t) {
  CyclidicCas cas = in;
  for (auto& x : cas.mesh.vertices) x = R * x + t;
  for (auto& f : cas.frames) f = R * f;
  for (auto& e : cas.edges) {
    e.avw = R * e.avw;
    e.awv = R * e.awv;
  }
  cas.patches.clear();
  const auto& p = cas.mesh.vertices;
  for (const auto& face : cas.mesh.faces) {
    auto tangent = [&](int v, int w) {
      for (const auto& e : cas.edges) {
        if (e.v == v && e.w == w) return e.avw;
        if (e.v == w && e.w == v) return e.awv;
      }
      return Vector3d(Vector3d::Zero());
    };
    cas.patches.emplace_back(p[face[0]], p[face[1]], p[face[2]], p[face[3]], tangent(face[0], face[1]),
                             tangent(face[0], face[3]), tangent(face[1], face[2]));
  }
  return cas;
}

/// The square [-2, 2]^2 in z = 0 as 8 x 8 quads split into triangles, normal +z.
PolygonMesh planeMesh() {
  PolygonMesh m;
  const int n = 8;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(-2.0 + 4.0 * i / n, -2.0 + 4.0 * j / n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int k = j * (n + 1) + i;
      m.faces.push_back({k, k + 1, k + n + 2});
      m.faces.push_back({k, k + n + 2, k + n + 1});
    }
  return m;
}

/// Area of the circular segment cut off by a chord of length 2c from a circle whose chord-tangent
/// angle is phi (radius c / sin phi, central angle 2 phi).
double segmentArea(double c, double phi) {
  const double r = c / std::sin(phi);
  return 0.5 * r * r * (2 * phi - std::sin(2 * phi));
}
} // namespace

TEST(CasQuality, TurningAngleOfEveryArcIsTheConstructedOne) {
  for (double phiDeg : {0.0, 10.0, 37.0, 95.0}) {
    SCOPED_TRACE(phiDeg);
    const CasQuality q = measureCasQuality(pinwheel(1.0, 0.7, phiDeg * kDeg));
    ASSERT_EQ(q.turningDeg.size(), 4u);
    for (double t : q.turningDeg) EXPECT_NEAR(t, phiDeg, 1e-9);
    EXPECT_NEAR(q.maxTurningDeg, phiDeg, 1e-9);
    EXPECT_NEAR(q.medianTurningDeg, phiDeg, 1e-9);
    EXPECT_EQ(q.numLongArcs, phiDeg >= 90 ? 4 : 0);
    EXPECT_FALSE(q.hasReference);
  }
}

TEST(CasQuality, PatchAreaIsTheAreaBoundedByTheArcs) {
  // Rectangle 4ab, minus the two inward segments on the long sides, plus the two outward ones.
  const double a = 1.0, b = 0.7;
  for (double phiDeg : {0.0, 10.0, 25.0}) {
    SCOPED_TRACE(phiDeg);
    const double phi = phiDeg * kDeg;
    const CyclidicCas cas = pinwheel(a, b, phi);
    // Precondition (the patch's boundary is the four arcs): the side v = 0 passes through the
    // bottom arc's circle (it leaves v0 upward, so its centre is below the chord's midpoint, at
    // distance a / tan phi).
    if (phi > 0) {
      const Vector3d centre(0, -b - a / std::tan(phi), 0);
      EXPECT_NEAR((cas.patches[0].point(0.37, 0) - centre).norm(), a / std::sin(phi), 1e-9);
    }
    const double exact = 4 * a * b - (phi > 0 ? 2 * segmentArea(a, phi) - 2 * segmentArea(b, phi) : 0.0);
    const CasQuality q = measureCasQuality(cas);
    EXPECT_NEAR(q.patches[0].area, exact, 1e-6 * exact);
    EXPECT_NEAR(q.patchArea, exact, 1e-6 * exact);
    EXPECT_FALSE(q.patches[0].crossed);
    EXPECT_FALSE(q.patches[0].folded);
    EXPECT_GT(q.minJacobianRatio, 0.0);
  }
}

TEST(CasQuality, FlatSquareHasJacobianRatioOneAndItsReversalFolds) {
  // A square with straight arcs is the bilinear map of the square: f_u x f_v is constant, so
  // the ratio is exactly +1; reversing the face makes the patch normal -z against frames +z.
  const CasQuality fair = measureCasQuality(pinwheel(0.5, 0.5, 0.0));
  EXPECT_NEAR(fair.patches[0].minJacobianRatio, 1.0, 1e-12);
  EXPECT_FALSE(fair.patches[0].folded);
  EXPECT_EQ(fair.numFoldedPatches, 0);
  const CasQuality rev = measureCasQuality(pinwheel(0.5, 0.5, 0.0, true));
  EXPECT_NEAR(rev.patches[0].minJacobianRatio, -1.0, 1e-12);
  EXPECT_TRUE(rev.patches[0].folded);
  EXPECT_EQ(rev.numFoldedPatches, 1);
  EXPECT_EQ(rev.worstJacobianFace, 0);
  EXPECT_FALSE(rev.patches[0].crossed); // the square itself is convex
}

TEST(CasQuality, BowTieQuadIsCrossed) {
  // Four points of the unit circle taken out of their cyclic order: the quad crosses itself.
  auto onCircle = [](double deg) { return Vector3d(std::cos(deg * kDeg), std::sin(deg * kDeg), 0); };
  CyclidicCas cas;
  cas.mesh.vertices = {onCircle(0), onCircle(100), onCircle(50), onCircle(150)};
  cas.mesh.faces = {{0, 1, 2, 3}};
  const auto& p = cas.mesh.vertices;
  auto chord = [&](int v, int w) { return Vector3d((p[w] - p[v]).normalized()); };
  for (int v = 0; v < 4; ++v) cas.frames.push_back(Frame::Identity());
  for (auto [v, w] : {std::pair{0, 1}, {1, 2}, {2, 3}, {3, 0}}) cas.edges.push_back({v, w, chord(v, w), chord(w, v)});
  const Vector3d t01 = chord(0, 1), t03 = Vector3d::UnitZ().cross(t01), t12 = t01.cross(Vector3d::UnitZ());
  cas.patches.emplace_back(p[0], p[1], p[2], p[3], t01, t03, t12);
  const CasQuality q = measureCasQuality(cas);
  EXPECT_TRUE(q.patches[0].crossed);
  EXPECT_EQ(q.numCrossedQuads, 1);
  // The same points in cyclic order are not.
  cas.mesh.faces = {{0, 2, 1, 3}};
  const Vector3d s02 = chord(0, 2), s03 = Vector3d::UnitZ().cross(s02), s21 = s02.cross(Vector3d::UnitZ());
  cas.patches = {CyclidePatch(p[0], p[2], p[1], p[3], s02, s03, s21)};
  EXPECT_FALSE(measureCasQuality(cas).patches[0].crossed);
}

TEST(CasQuality, DistancesNormalsAndAreaAgainstAPlane) {
  const PolygonMesh plane = planeMesh();
  const auto reference = ReferenceSurface::fromMesh(plane, "plane");
  const double diagonal = std::sqrt(32.0); // of the 4 x 4 square
  ASSERT_NEAR(reference->diagonal(), diagonal, 1e-12);
  CasQualityOptions options;
  options.referenceArea = surfaceArea(plane);
  ASSERT_NEAR(options.referenceArea, 16.0, 1e-12);

  // The unit square lifted by h: every point h above the plane, normals along the plane's.
  const double h = 0.1;
  const CyclidicCas lifted = moved(pinwheel(0.5, 0.5, 0.0), Eigen::Matrix3d::Identity(), Vector3d(0, 0, h));
  const CasQuality q = measureCasQuality(lifted, reference.get(), options);
  EXPECT_TRUE(q.hasReference);
  EXPECT_FALSE(q.normalsFlipped);
  EXPECT_NEAR(q.referenceDiagonal, diagonal, 1e-12);
  for (double d : q.nodeDistance) EXPECT_NEAR(d, h / diagonal, 1e-12);
  EXPECT_NEAR(q.maxPatchDistance, h / diagonal, 1e-12);
  EXPECT_NEAR(q.maxNodeNormalDeviationDeg, 0.0, 1e-9);
  EXPECT_NEAR(q.maxPatchNormalDeviationDeg, 0.0, 1e-9);
  EXPECT_NEAR(q.areaRatio, 1.0 / 16.0, 1e-9);

  // Turned upside down (frames n = -z, face reversed): one global flip, no deviation.
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix();
  const CasQuality down =
      measureCasQuality(moved(pinwheel(0.5, 0.5, 0.0), flip, Vector3d(0, 0, h)), reference.get(), options);
  EXPECT_TRUE(down.normalsFlipped);
  EXPECT_NEAR(down.maxNormalDeviationDeg(), 0.0, 1e-9);
  EXPECT_EQ(down.numFoldedPatches, 0);

  // Two components, one up and one down: each is flipped on its own.
  CyclidicCas both = lifted;
  const CyclidicCas other = moved(pinwheel(0.5, 0.5, 0.0), flip, Vector3d(1.2, 0, h));
  const int offset = both.mesh.numVertices();
  for (const auto& x : other.mesh.vertices) both.mesh.vertices.push_back(x);
  for (auto face : other.mesh.faces) {
    for (int& v : face) v += offset;
    both.mesh.faces.push_back(face);
  }
  for (const auto& f : other.frames) both.frames.push_back(f);
  for (auto e : other.edges) {
    e.v += offset;
    e.w += offset;
    both.edges.push_back(e);
  }
  for (const auto& patch : other.patches) both.patches.push_back(patch);
  const CasQuality two = measureCasQuality(both, reference.get(), options);
  EXPECT_TRUE(two.normalsFlipped);
  EXPECT_NEAR(two.maxNormalDeviationDeg(), 0.0, 1e-9);
  EXPECT_NEAR(two.areaRatio, 2.0 / 16.0, 1e-9);

  // Tilted by beta about the x axis: normals beta off, points up to b sin(beta) away.
  const double beta = 7.0 * kDeg, b = 0.5;
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(beta, Vector3d::UnitX()).toRotationMatrix();
  const CasQuality t =
      measureCasQuality(moved(pinwheel(0.5, b, 0.0), tilt, Vector3d::Zero()), reference.get(), options);
  for (double dev : t.nodeNormalDeviationDeg) EXPECT_NEAR(dev, 7.0, 1e-9);
  EXPECT_NEAR(t.maxPatchNormalDeviationDeg, 7.0, 1e-9);
  EXPECT_NEAR(t.maxPatchDistance, b * std::sin(beta) / diagonal, 1e-12);
  EXPECT_NEAR(t.maxNodeDistance, b * std::sin(beta) / diagonal, 1e-12);
}

TEST(CasQuality, GateRefusesNamingTheElementsAndTheFlag) {
  // Long arcs (95 deg turning: central angle 190 deg).
  const CasQuality longArcs = measureCasQuality(pinwheel(1.0, 0.7, 95 * kDeg));
  CasQualityLimits limits;
  const auto v = casQualityViolations(longArcs, limits);
  ASSERT_FALSE(v.empty());
  EXPECT_NE(v[0].what.find("4 arc(s) of 180 degrees or more"), std::string::npos) << v[0].what;
  EXPECT_NE(v[0].what.find("(190 deg)"), std::string::npos) << v[0].what;
  EXPECT_EQ(v[0].relax, "--allow-long-arcs");
  try {
    enforceCasQuality(longArcs, limits, "the test CAS");
    FAIL() << "not refused";
  } catch (const ComputationError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find("the test CAS is not a fair CAS"), 0u) << m;
    EXPECT_NE(m.find("--allow-long-arcs"), std::string::npos) << m;
    EXPECT_NE(m.find("--accept"), std::string::npos) << m;
  }
  limits.allowLongArcs = true;
  limits.allowFolds = true;
  EXPECT_TRUE(casQualityViolations(longArcs, limits).empty());
  // No reference: the turning limit does not apply.
  EXPECT_TRUE(casQualityViolations(measureCasQuality(pinwheel(1.0, 0.7, 40 * kDeg)), CasQualityLimits{}).empty());

  // A folded patch names its face and --allow-folds; accept keeps it.
  const CasQuality folded = measureCasQuality(pinwheel(0.5, 0.5, 0.0, true));
  const auto f = casQualityViolations(folded, CasQualityLimits{});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NE(f[0].what.find("1 folded patch(es) (faces, min Jacobian ratio: 0 (-1))"), std::string::npos) << f[0].what;
  EXPECT_EQ(f[0].relax, "--allow-folds");
  CasQualityLimits accept;
  accept.accept = true;
  int warnings = 0;
  EXPECT_EQ(enforceCasQuality(folded, accept, "x", QualityHintStyle::CommandLine,
                              [&](LogLevel level, const std::string&) { warnings += level == LogLevel::Warning; })
                .size(),
            1u);
  EXPECT_EQ(warnings, 1);

  // With a reference: a 7 deg tilt breaks the 5 deg normal limit (design-file hint), 8 deg passes
  // (the points, 0.5 sin 7 deg = 0.011 of the diagonal away, are let through here).
  const PolygonMesh plane = planeMesh();
  const auto reference = ReferenceSurface::fromMesh(plane, "plane");
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(7 * kDeg, Vector3d::UnitX()).toRotationMatrix();
  const CasQuality t = measureCasQuality(moved(pinwheel(0.5, 0.5, 0.0), tilt, Vector3d::Zero()), reference.get());
  CasQualityLimits far;
  far.maxPatchDistance = 0.05;
  const auto n = casQualityViolations(t, far, QualityHintStyle::DesignJson);
  ASSERT_EQ(n.size(), 1u) << n[0].what;
  EXPECT_NE(n[0].what.find("normals deviate from the reference's by up to 7 degrees"), std::string::npos) << n[0].what;
  EXPECT_NE(n[0].relax.find("\"max_normal_deviation_deg\""), std::string::npos) << n[0].relax;
  CasQualityLimits relaxed = far;
  relaxed.maxNormalDeviationDeg = 8;
  EXPECT_TRUE(casQualityViolations(t, relaxed).empty());
}

TEST(CasQuality, GeneratedDomeIsFair) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  const CasQuality q = measureCasQuality(cas);
  EXPECT_EQ(q.numLongArcs, 0);
  EXPECT_EQ(q.numCrossedQuads, 0);
  EXPECT_EQ(q.numFoldedPatches, 0);
  EXPECT_TRUE(casQualityViolations(q, CasQualityLimits{}).empty());
}
