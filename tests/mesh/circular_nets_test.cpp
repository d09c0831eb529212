#include "mesh/circular_nets.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dupin {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
/// Circularity tolerance relative to the bounding-box diagonal.
constexpr double kCircularTolerance = 1e-12;

// ---- Independent oracles (no library code) ----

/// Distance of d from the circle through a, b, c.
double distanceFromCircle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                          const Eigen::Vector3d& d) {
  const Eigen::Vector3d u = b - a, v = c - a, w = u.cross(v);
  const Eigen::Vector3d centre =
      a + (u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u)) / (2 * w.squaredNorm());
  const double radius = (a - centre).norm();
  const Eigen::Vector3d normal = w.normalized();
  const Eigen::Vector3d offset = d - centre;
  const double height = offset.dot(normal);
  return std::hypot(height, (offset - height * normal).norm() - radius);
}

/// Circularity of a quad: max over its vertices of the distance from the circle through the other three.
double circularity(const std::vector<Eigen::Vector3d>& p) {
  double worst = 0.0;
  for (int k = 0; k < 4; ++k)
    worst = std::max(worst, distanceFromCircle(p[(k + 1) % 4], p[(k + 2) % 4], p[(k + 3) % 4], p[k]));
  return worst;
}

double diagonal(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

std::vector<Eigen::Vector3d> facePoints(const PolygonMesh& mesh, const std::vector<int>& face) {
  std::vector<Eigen::Vector3d> p;
  for (int v : face) p.push_back(mesh.vertices[v]);
  return p;
}

/// Max circularity over all faces, relative to the bounding-box diagonal.
double maxRelativeCircularity(const PolygonMesh& mesh) {
  double worst = 0.0;
  for (const auto& face : mesh.faces) worst = std::max(worst, circularity(facePoints(mesh, face)));
  return worst / diagonal(mesh.vertices);
}

/// Newell normal of a polygon (length = twice the vector area); counter-clockwise faces point along it.
Eigen::Vector3d newellNormal(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < p.size(); ++k) n += p[k].cross(p[(k + 1) % p.size()]);
  return n;
}

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& x : p) c += x;
  return c / static_cast<double>(p.size());
}

struct EdgeCounts {
  bool consistent = true; ///< no directed edge is used twice
  int interior = 0;       ///< edges used in both directions
  int boundary = 0;       ///< edges used in one direction only
};

EdgeCounts countEdges(const PolygonMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& face : mesh.faces)
    for (size_t k = 0; k < face.size(); ++k) ++directed[{face[k], face[(k + 1) % face.size()]}];
  EdgeCounts counts;
  for (const auto& [edge, count] : directed) {
    if (count != 1) counts.consistent = false;
    if (directed.count({edge.second, edge.first}))
      ++counts.interior; // counted once from each side
    else
      ++counts.boundary;
  }
  counts.interior /= 2;
  return counts;
}

bool indicesValid(const PolygonMesh& mesh) {
  for (const auto& face : mesh.faces) {
    if (face.size() != 4) return false;
    for (int v : face)
      if (v < 0 || v >= mesh.numVertices()) return false;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        if (face[a] == face[b]) return false;
  }
  return true;
}

double minVertexDistance(const std::vector<Eigen::Vector3d>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t a = 0; a < p.size(); ++a)
    for (size_t b = a + 1; b < p.size(); ++b) best = std::min(best, (p[a] - p[b]).norm());
  return best;
}

/// Outward direction at x of the undistorted (non-inverted) surface of each kind.
Eigen::Vector3d outward(const CircularNetSpec& spec, const Eigen::Vector3d& x) {
  switch (spec.kind) {
  case CircularNetKind::Dome: {
    const double a = spec.dome.radius, c = spec.dome.height;
    return {x.x() / (a * a), x.y() / (a * a), x.z() / (c * c)};
  }
  case CircularNetKind::Sphere:
    return x;
  case CircularNetKind::Hyperboloid: {
    const auto& h = spec.hyperboloid;
    return {x.x(), x.y(), -(x.z() - h.waistHeight) * std::pow(h.waistRadius / h.shape, 2)};
  }
  case CircularNetKind::Torus:
  case CircularNetKind::Cyclide: {
    const Eigen::Vector3d radial(x.x(), x.y(), 0.0);
    return x - spec.torus.majorRadius * radial.normalized();
  }
  }
  return Eigen::Vector3d::Zero();
}

/// Residual of the implicit equation of the (non-inverted) surface at x, in metres (roughly).
double surfaceResidual(const CircularNetSpec& spec, const Eigen::Vector3d& x) {
  const double rho = std::hypot(x.x(), x.y());
  switch (spec.kind) {
  case CircularNetKind::Dome:
    return spec.dome.radius * (std::pow(rho / spec.dome.radius, 2) + std::pow(x.z() / spec.dome.height, 2) - 1.0);
  case CircularNetKind::Sphere:
    return x.norm() - spec.sphere.radius;
  case CircularNetKind::Hyperboloid: {
    const auto& h = spec.hyperboloid;
    return rho - h.waistRadius * std::sqrt(1.0 + std::pow((x.z() - h.waistHeight) / h.shape, 2));
  }
  case CircularNetKind::Torus:
  case CircularNetKind::Cyclide:
    return std::hypot(rho - spec.torus.majorRadius, x.z()) - spec.torus.minorRadius;
  }
  return 1.0;
}

const std::vector<CircularNetKind> kAllKinds = {CircularNetKind::Dome, CircularNetKind::Hyperboloid,
                                                CircularNetKind::Torus, CircularNetKind::Cyclide,
                                                CircularNetKind::Sphere};

CircularNetSpec specOf(CircularNetKind kind, int m = 7, int n = 11) {
  CircularNetSpec spec;
  spec.kind = kind;
  spec.m = m;
  spec.n = n;
  return spec;
}

/// An inversion well away from every default patch.
SphereInversion testInversion() {
  return {Eigen::Vector3d(-17.0, 23.0, 41.0), 35.0};
}

/// The variants every property is checked on: each kind, open and closed, with and without inversion.
std::vector<std::pair<std::string, CircularNetSpec>> allVariants() {
  std::vector<std::pair<std::string, CircularNetSpec>> variants;
  for (CircularNetKind kind : kAllKinds)
    for (bool closed : {false, true})
      for (bool inverted : {false, true}) {
        CircularNetSpec spec = specOf(kind);
        spec.closed = closed;
        if (inverted) spec.inversion = testInversion();
        variants.emplace_back(toString(kind) + (closed ? " closed" : " open") + (inverted ? " inverted" : ""), spec);
      }
  return variants;
}

// ---- 2D nets ----

TEST(CircularNets, EveryFaceIsCircular) {
  for (const auto& [name, spec] : allVariants()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    EXPECT_LE(maxRelativeCircularity(mesh), kCircularTolerance) << name;
  }
}

TEST(CircularNets, OracleDetectsNonCircularFaces) {
  // The test's own circularity measure is not vacuous: moving one vertex by 1e-9 of the diagonal
  // along the surface normal makes its faces fail.
  PolygonMesh mesh = generateCircularNet(specOf(CircularNetKind::Cyclide));
  const double d = diagonal(mesh.vertices);
  const auto p = facePoints(mesh, mesh.faces[20]);
  mesh.vertices[mesh.faces[20][0]] += 1e-9 * d * newellNormal(p).normalized();
  EXPECT_GT(maxRelativeCircularity(mesh), 1e2 * kCircularTolerance);
}

TEST(CircularNets, GridCountsAndIndices) {
  for (const auto& [name, spec] : allVariants()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    const int cols = spec.closed ? spec.n : spec.n + 1;
    EXPECT_EQ(mesh.numVertices(), (spec.m + 1) * cols) << name;
    EXPECT_EQ(mesh.numFaces(), spec.m * spec.n) << name;
    EXPECT_TRUE(indicesValid(mesh)) << name;
    for (const auto& p : mesh.vertices) EXPECT_TRUE(p.allFinite()) << name;
  }
}

TEST(CircularNets, FacesAreConsistentlyOriented) {
  for (const auto& [name, spec] : allVariants()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    const EdgeCounts edges = countEdges(mesh);
    EXPECT_TRUE(edges.consistent) << name;
    // An m × n grid: (m+1) n + m (n+1) edges, of which 2 (m + n) on the boundary; a closed ring
    // has (m+1) n + m n edges, 2 n on the boundary.
    const int m = spec.m, n = spec.n;
    if (spec.closed) {
      EXPECT_EQ(edges.boundary, 2 * n) << name;
      EXPECT_EQ(edges.interior + edges.boundary, (m + 1) * n + m * n) << name;
    } else {
      EXPECT_EQ(edges.boundary, 2 * (m + n)) << name;
      EXPECT_EQ(edges.interior + edges.boundary, (m + 1) * n + m * (n + 1)) << name;
    }
  }
}

TEST(CircularNets, FacesAreCounterClockwiseSeenFromOutside) {
  for (CircularNetKind kind :
       {CircularNetKind::Dome, CircularNetKind::Hyperboloid, CircularNetKind::Torus, CircularNetKind::Sphere}) {
    const CircularNetSpec spec = specOf(kind);
    const PolygonMesh mesh = generateCircularNet(spec);
    for (const auto& face : mesh.faces) {
      const auto p = facePoints(mesh, face);
      EXPECT_GT(newellNormal(p).normalized().dot(outward(spec, centroid(p)).normalized()), 0.9) << toString(kind);
    }
  }
}

TEST(CircularNets, InversionKeepsTheImageOfTheOutwardNormal) {
  // Faces of the inverted net are counter-clockwise around the image of the original outward
  // normal: the normal reflected by the differential of the inversion.
  for (CircularNetKind kind : kAllKinds) {
    const CircularNetSpec plain = specOf(kind);
    CircularNetSpec inverted = plain;
    inverted.inversion = testInversion();
    const PolygonMesh before = generateCircularNet(plain), after = generateCircularNet(inverted);
    ASSERT_EQ(before.numFaces(), after.numFaces());
    const SphereInversion inversion = *inverted.inversion;
    for (int f = 0; f < before.numFaces(); ++f) {
      const auto p = facePoints(before, before.faces[f]);
      const Eigen::Vector3d x = centroid(p);
      const Eigen::Vector3d d = (x - inversion.centre).normalized();
      const Eigen::Vector3d n = newellNormal(p).normalized();
      const Eigen::Vector3d imageNormal = n - 2.0 * d.dot(n) * d;
      EXPECT_GT(newellNormal(facePoints(after, after.faces[f])).normalized().dot(imageNormal), 0.9) << toString(kind);
    }
  }
}

TEST(CircularNets, VerticesLieOnTheSurface) {
  for (CircularNetKind kind :
       {CircularNetKind::Dome, CircularNetKind::Hyperboloid, CircularNetKind::Torus, CircularNetKind::Sphere}) {
    CircularNetSpec spec = specOf(kind);
    spec.dome.height = 7.0; // an elliptic, not spherical, dome
    for (const auto& p : generateCircularNet(spec).vertices)
      EXPECT_LE(std::abs(surfaceResidual(spec, p)), 1e-12 * 30) << toString(kind);
  }
}

TEST(CircularNets, CyclideIsTheMobiusImageOfTheTorus) {
  CircularNetSpec torus = specOf(CircularNetKind::Torus);
  const CircularNetSpec cyclide = specOf(CircularNetKind::Cyclide);
  const PolygonMesh t = generateCircularNet(torus), c = generateCircularNet(cyclide);
  ASSERT_EQ(t.numVertices(), c.numVertices());
  const SphereInversion& mobius = cyclide.cyclide.mobius;
  for (int v = 0; v < t.numVertices(); ++v) {
    const Eigen::Vector3d x = t.vertices[v], y = c.vertices[v];
    const Eigen::Vector3d expected =
        mobius.centre + std::pow(mobius.radius / (x - mobius.centre).norm(), 2) * (x - mobius.centre);
    EXPECT_LE((y - expected).norm(), 1e-12 * 30);
  }
  // The default patch stands on z = 0 (the inversion centre is in that plane) and is not symmetric:
  // the tube circles at the two ends of the vault have clearly different radii.
  double zMin = 1e9;
  for (const auto& p : c.vertices) zMin = std::min(zMin, p.z());
  EXPECT_NEAR(zMin, 0.0, 1e-12);
  const int cols = cyclide.n + 1;
  auto rowSpan = [&](int j) { return (c.vertices[j] - c.vertices[cyclide.m * cols + j]).norm(); };
  EXPECT_GT(std::abs(rowSpan(0) - rowSpan(cyclide.n)), 1.0);
}

TEST(CircularNets, ParameterLinesAreCircles) {
  // Rows and columns of the grid are parallels and meridians, or Möbius images of them: circles.
  for (const auto& [name, spec] : allVariants()) {
    const PolygonMesh mesh = generateCircularNet(spec);
    const int cols = spec.closed ? spec.n : spec.n + 1;
    const double tol = 1e-11 * diagonal(mesh.vertices);
    auto at = [&](int i, int j) { return mesh.vertices[i * cols + j]; };
    for (int i = 0; i <= spec.m; ++i)
      for (int j = 3; j < cols; ++j) EXPECT_LE(distanceFromCircle(at(i, 0), at(i, 1), at(i, 2), at(i, j)), tol) << name;
    if (spec.kind == CircularNetKind::Hyperboloid) continue; // meridians are hyperbolas (the default dome is spherical)
    for (int j = 0; j < cols; ++j)
      for (int i = 3; i <= spec.m; ++i)
        EXPECT_LE(distanceFromCircle(at(0, j), at(1, j), at(2, j), at(i, j)), tol) << name;
  }
}

TEST(CircularNets, ClosedHyperboloidRingHasNoSeam) {
  CircularNetSpec spec = specOf(CircularNetKind::Hyperboloid, 10, 24);
  spec.closed = true;
  const PolygonMesh mesh = generateCircularNet(spec);
  EXPECT_EQ(mesh.numVertices(), 11 * 24);
  EXPECT_GT(minVertexDistance(mesh.vertices), 1e-3 * diagonal(mesh.vertices));
  const EdgeCounts edges = countEdges(mesh);
  EXPECT_TRUE(edges.consistent);
  EXPECT_EQ(edges.boundary, 2 * 24); // only the bottom and top rings
  // An annulus: V − E + F = 0.
  EXPECT_EQ(mesh.numVertices() - (edges.interior + edges.boundary) + mesh.numFaces(), 0);
  EXPECT_LE(maxRelativeCircularity(mesh), kCircularTolerance);
}

TEST(CircularNets, SingleFaceNets) {
  for (CircularNetKind kind : kAllKinds) {
    CircularNetSpec spec = specOf(kind, 1, 1);
    // Not 180°: a torus face spanning half a turn and the tube from 0° to 180° is four collinear points.
    spec.azimuth = {10 * kDeg, 100 * kDeg};
    const PolygonMesh mesh = generateCircularNet(spec);
    EXPECT_EQ(mesh.numFaces(), 1);
    EXPECT_EQ(mesh.numVertices(), 4);
    EXPECT_LE(maxRelativeCircularity(mesh), kCircularTolerance);
  }
}

TEST(CircularNets, KindNamesRoundTrip) {
  for (CircularNetKind kind : kAllKinds) EXPECT_EQ(circularNetKindFromString(toString(kind)), kind);
  EXPECT_THROW(circularNetKindFromString("cube"), std::invalid_argument);
}

TEST(CircularNets, DefaultsAreValid) {
  for (CircularNetKind kind : kAllKinds) EXPECT_EQ(specOf(kind).validate(), "") << toString(kind);
  EXPECT_EQ(SphericalBlockSpec().validate(), "");
}

/// Expects validate() to complain with a message containing `fragment`, and generateCircularNet() to throw.
void expectInvalid(const CircularNetSpec& spec, const std::string& fragment) {
  const std::string message = spec.validate();
  EXPECT_NE(message.find(fragment), std::string::npos) << "message: '" << message << "', expected '" << fragment << "'";
  EXPECT_THROW(generateCircularNet(spec), std::invalid_argument) << fragment;
}

TEST(CircularNets, RejectsBadParameters) {
  CircularNetSpec s = specOf(CircularNetKind::Dome);
  s.m = 0;
  expectInvalid(s, "rows (m) must be at least 1");
  s = specOf(CircularNetKind::Dome);
  s.n = -2;
  expectInvalid(s, "columns (n) must be at least 1");
  s = specOf(CircularNetKind::Dome);
  s.m = 100000;
  s.n = 100000;
  expectInvalid(s, "more than the limit");
  s = specOf(CircularNetKind::Dome);
  s.azimuth = {0.0, 2.0 * kPi};
  expectInvalid(s, "shorter than a full turn");
  s.azimuth = {1.0, 1.0};
  expectInvalid(s, "need begin < end");
  s = specOf(CircularNetKind::Hyperboloid, 4, 2);
  s.closed = true;
  expectInvalid(s, "at least 3 faces around");
  s = specOf(CircularNetKind::Dome);
  s.dome.polar = {0.0, 90 * kDeg};
  expectInvalid(s, "0 < begin < end < 180 deg");
  s = specOf(CircularNetKind::Dome);
  s.dome.radius = std::nan("");
  expectInvalid(s, "dome: radius must be positive");
  s = specOf(CircularNetKind::Sphere);
  s.sphere.polar = {10 * kDeg, 180 * kDeg};
  expectInvalid(s, "sphere: polar angle range");
  s = specOf(CircularNetKind::Hyperboloid);
  s.hyperboloid.height = {30.0, 0.0};
  expectInvalid(s, "hyperboloid: height range");
  s = specOf(CircularNetKind::Hyperboloid);
  s.hyperboloid.shape = 0.0;
  expectInvalid(s, "shape");
  s = specOf(CircularNetKind::Torus);
  s.torus.minorRadius = 12.0;
  expectInvalid(s, "0 < minor radius < major radius");
  s = specOf(CircularNetKind::Torus);
  s.torus.tube = {-kPi, kPi};
  expectInvalid(s, "tube angle range");
  s = specOf(CircularNetKind::Cyclide);
  s.cyclide.mobius.radius = -1.0;
  expectInvalid(s, "cyclide: inversion: radius");
  s = specOf(CircularNetKind::Sphere);
  s.inversion = SphereInversion{Eigen::Vector3d(1.0, 2.0, 3.0), 0.0};
  expectInvalid(s, "inversion: radius");
}

TEST(CircularNets, RejectsAnInversionCentreOnThePatch) {
  // A point of each patch strictly between vertices (off the grid parameters).
  const double u = 37.3 * kDeg;
  auto onRevolution = [u](double rho, double z) { return Eigen::Vector3d(rho * std::cos(u), rho * std::sin(u), z); };
  CircularNetSpec s = specOf(CircularNetKind::Dome);
  s.inversion = SphereInversion{onRevolution(10.0 * std::sin(51.1 * kDeg), 10.0 * std::cos(51.1 * kDeg)), 5.0};
  expectInvalid(s, "lies on the surface");
  s = specOf(CircularNetKind::Hyperboloid);
  const double z = 13.7, w = (z - 20.0) / 15.0;
  s.inversion = SphereInversion{onRevolution(6.0 * std::sqrt(1.0 + w * w), z), 5.0};
  expectInvalid(s, "lies on the surface");
  s = specOf(CircularNetKind::Torus);
  const double v = 123.4 * kDeg;
  s.inversion = SphereInversion{onRevolution(10.0 + 4.0 * std::cos(v), 4.0 * std::sin(v)), 5.0};
  expectInvalid(s, "lies on the surface");
  s = specOf(CircularNetKind::Sphere);
  s.inversion = SphereInversion{onRevolution(10.0 * std::sin(100 * kDeg), 10.0 * std::cos(100 * kDeg)), 5.0};
  expectInvalid(s, "lies on the surface");
  // The cyclide: a point of the torus patch mapped by the cyclide's inversion, and the torus
  // patch point itself as the cyclide inversion centre.
  s = specOf(CircularNetKind::Cyclide);
  const Eigen::Vector3d torusPoint = onRevolution(10.0 + 4.0 * std::cos(v), 4.0 * std::sin(v));
  s.inversion = SphereInversion{s.cyclide.mobius.apply(torusPoint), 5.0};
  expectInvalid(s, "lies on the surface");
  s = specOf(CircularNetKind::Cyclide);
  s.cyclide.mobius.centre = torusPoint;
  expectInvalid(s, "lies on the torus patch");
  // A vertex of the net.
  s = specOf(CircularNetKind::Dome);
  s.inversion = SphereInversion{generateCircularNet(s).vertices[5], 5.0};
  expectInvalid(s, "lies on the surface");

  // On the full surface of revolution but outside the patch's azimuth range: allowed.
  s = specOf(CircularNetKind::Torus);
  s.inversion = SphereInversion{Eigen::Vector3d(0.0, -14.0, 0.0), 5.0};
  EXPECT_EQ(s.validate(), "");
  EXPECT_LE(maxRelativeCircularity(generateCircularNet(s)), kCircularTolerance);
  // ... but not once the ring is closed.
  s.closed = true;
  expectInvalid(s, "lies on the surface");
  // The cyclide inversion centre as the user's inversion centre corresponds to infinity: allowed.
  s = specOf(CircularNetKind::Cyclide);
  s.inversion = SphereInversion{s.cyclide.mobius.centre, 20.0};
  EXPECT_EQ(s.validate(), "");
  EXPECT_LE(maxRelativeCircularity(generateCircularNet(s)), kCircularTolerance);
}

TEST(CircularNets, ElongatedAndFineNetsStayCircular) {
  CircularNetSpec s = specOf(CircularNetKind::Torus, 60, 90);
  s.torus.tube = {-170 * kDeg, 175 * kDeg};
  s.closed = true;
  s.inversion = SphereInversion{Eigen::Vector3d(3.0, 2.0, 1.0), 12.0}; // inside the hole of the torus
  EXPECT_LE(maxRelativeCircularity(generateCircularNet(s)), kCircularTolerance);
  CircularNetSpec d = specOf(CircularNetKind::Dome, 40, 200);
  d.dome.height = 25.0;
  d.dome.polar = {1 * kDeg, 150 * kDeg};
  EXPECT_LE(maxRelativeCircularity(generateCircularNet(d)), kCircularTolerance);
}

// ---- 3D nets ----

/// The six faces of a VTK_HEXAHEDRON, as corner positions in the cell's vertex list.
const int kHexFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

double maxRelativeCellFaceCircularity(const HexNet& net) {
  double worst = 0.0;
  for (int k = 0; k < net.cellsK(); ++k)
    for (int j = 0; j < net.cellsJ(); ++j)
      for (int i = 0; i < net.cellsI(); ++i) {
        const auto cell = net.cell(i, j, k);
        for (const auto& face : kHexFaces) {
          std::vector<Eigen::Vector3d> p;
          for (int c : face) p.push_back(net.vertices[cell[c]]);
          worst = std::max(worst, circularity(p));
        }
      }
  return worst / diagonal(net.vertices);
}

std::vector<std::pair<std::string, SphericalBlockSpec>> blockVariants() {
  std::vector<std::pair<std::string, SphericalBlockSpec>> variants;
  for (bool closed : {false, true})
    for (bool inverted : {false, true}) {
      SphericalBlockSpec spec;
      spec.cellsI = 5;
      spec.cellsJ = 7;
      spec.cellsK = 3;
      spec.closed = closed;
      if (inverted) spec.inversion = SphereInversion{Eigen::Vector3d(4.0, -30.0, 2.0), 25.0};
      variants.emplace_back(std::string(closed ? "closed" : "open") + (inverted ? " inverted" : ""), spec);
    }
  return variants;
}

TEST(SphericalBlock, EveryFaceOfEveryCellIsCircular) {
  for (const auto& [name, spec] : blockVariants()) {
    const HexNet net = generateSphericalBlock(spec);
    EXPECT_EQ(net.numCells(), spec.cellsI * spec.cellsJ * spec.cellsK) << name;
    EXPECT_LE(maxRelativeCellFaceCircularity(net), kCircularTolerance) << name;
  }
}

TEST(SphericalBlock, CellsArePositivelyOriented) {
  for (const auto& [name, spec] : blockVariants()) {
    const HexNet net = generateSphericalBlock(spec);
    EXPECT_EQ(net.reversed, spec.inversion.has_value()) << name;
    for (int k = 0; k < net.cellsK(); ++k)
      for (int j = 0; j < net.cellsJ(); ++j)
        for (int i = 0; i < net.cellsI(); ++i) {
          const auto c = net.cell(i, j, k);
          const auto& x = net.vertices;
          Eigen::Matrix3d edges;
          edges << x[c[1]] - x[c[0]], x[c[3]] - x[c[0]], x[c[4]] - x[c[0]];
          EXPECT_GT(edges.determinant(), 0.0) << name << " cell " << i << "," << j << "," << k;
        }
  }
}

TEST(SphericalBlock, LayoutAndCoordinates) {
  SphericalBlockSpec spec;
  const HexNet net = generateSphericalBlock(spec);
  EXPECT_EQ(net.ni, spec.cellsI + 1);
  EXPECT_EQ(net.nj, spec.cellsJ + 1);
  EXPECT_EQ(net.nk, spec.cellsK + 1);
  EXPECT_EQ(static_cast<int>(net.vertices.size()), net.ni * net.nj * net.nk);
  // Vertex (i, j, k) is (r_k, θ_i, φ_j).
  for (int k = 0; k < net.nk; ++k)
    for (int j = 0; j < net.nj; ++j)
      for (int i = 0; i < net.ni; ++i) {
        const Eigen::Vector3d x = net.vertices[net.index(i, j, k)];
        const double r = spec.radius.begin + (spec.radius.end - spec.radius.begin) * k / spec.cellsK;
        const double theta = spec.polar.begin + (spec.polar.end - spec.polar.begin) * i / spec.cellsI;
        const double phi = spec.azimuth.begin + (spec.azimuth.end - spec.azimuth.begin) * j / spec.cellsJ;
        const Eigen::Vector3d expected =
            r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
        EXPECT_LE((x - expected).norm(), 1e-13);
      }
}

TEST(SphericalBlock, ClosedRingWrapsWithoutDuplicates) {
  SphericalBlockSpec spec;
  spec.closed = true;
  spec.cellsJ = 12;
  const HexNet net = generateSphericalBlock(spec);
  EXPECT_EQ(net.nj, 12);
  EXPECT_EQ(net.cellsJ(), 12);
  EXPECT_EQ(net.index(2, 12, 1), net.index(2, 0, 1));
  EXPECT_GT(minVertexDistance(net.vertices), 1e-3 * diagonal(net.vertices));
}

TEST(SphericalBlock, RejectsBadParameters) {
  SphericalBlockSpec s;
  s.cellsK = 0;
  EXPECT_NE(s.validate().find("cells along the radius must be at least 1"), std::string::npos);
  s = SphericalBlockSpec();
  s.radius = {0.0, 5.0};
  EXPECT_NE(s.validate().find("radius range"), std::string::npos);
  s = SphericalBlockSpec();
  s.polar = {20 * kDeg, 190 * kDeg};
  EXPECT_NE(s.validate().find("polar angle range"), std::string::npos);
  s = SphericalBlockSpec();
  s.azimuth = {0.0, 400 * kDeg};
  EXPECT_NE(s.validate().find("full turn"), std::string::npos);
  s = SphericalBlockSpec();
  const Eigen::Vector3d inside = 10.5 * Eigen::Vector3d(std::sin(50 * kDeg) * std::cos(40 * kDeg),
                                                        std::sin(50 * kDeg) * std::sin(40 * kDeg), std::cos(50 * kDeg));
  s.inversion = SphereInversion{inside, 3.0};
  EXPECT_NE(s.validate().find("lies in the block"), std::string::npos);
  EXPECT_THROW(generateSphericalBlock(s), std::invalid_argument);
  s.inversion = SphereInversion{Eigen::Vector3d::Zero(), 3.0}; // the origin: outside the shell
  EXPECT_EQ(s.validate(), "");
  EXPECT_LE(maxRelativeCellFaceCircularity(generateSphericalBlock(s)), kCircularTolerance);
}

} // namespace
} // namespace dupin
