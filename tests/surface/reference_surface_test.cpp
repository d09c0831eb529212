#include "surface/reference_surface.h"

#include "common/error.h"
#include "mesh/vertex_normals.h"
#include "support/random.h"
#include "surface/analytic_surfaces.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace dupin {
namespace {

namespace fs = std::filesystem;

double maxEdgeLength(const PolygonMesh& mesh) {
  double h = 0;
  for (const auto& f : mesh.faces)
    for (size_t i = 0; i < f.size(); ++i)
      h = std::max(h, (mesh.vertices[f[i]] - mesh.vertices[f[(i + 1) % f.size()]]).norm());
  return h;
}

double angleDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
}

/// The closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5):
/// an oracle independent of CGAL.
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Points offset along the exact normal, x = p + t n(p) with |t| well below the smallest radius of
/// curvature, have p as their closest point on Φ; on the mesh the foot moves by the
/// discretization error. Bound used: κ h² / 4 (distance between a triangle of edge <= h and the
/// surface, ≈ κ h² / 6 for near-equilateral triangles) + |t| κ h (the face normals tilt by up to
/// ≈ κ h / 2, which moves the foot of x by |t| tan of it), κ = max |k|, h = max edge length.
TEST(ReferenceSurface, ClosestPointOfNormalOffsetsIsTheBasePoint) {
  const EllipsoidCap cap(3, 2, 1.5, 1.3);
  const PolygonMesh mesh = cap.mesh(60);
  const auto surface = ReferenceSurface::fromMesh(mesh, "ellipsoid");
  const double h = maxEdgeLength(mesh), kappa = cap.maxCurvature();
  test::Rng rng(11);
  double maxError = 0, maxRatio = 0, maxAngle = 0, maxDistanceError = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p = cap.point(rng.uniform(0, 0.9), rng.uniform());
    const Eigen::Vector3d n = cap.normal(p);
    const double t = rng.uniform(-0.3, 0.3) / kappa;
    const SurfacePoint q = surface->closestPoint(p + t * n);
    const double error = (q.point - p).norm(), bound = kappa * h * h / 4 + std::abs(t) * kappa * h;
    EXPECT_LE(error, bound) << "t = " << t << " at " << p.transpose();
    maxError = std::max(maxError, error);
    maxRatio = std::max(maxRatio, error / bound);
    maxAngle = std::max(maxAngle, angleDegrees(q.normal, n));
    maxDistanceError = std::max(maxDistanceError, std::abs((p + t * n - q.point).norm() - std::abs(t)));
    ASSERT_GE(q.face, 0);
    ASSERT_LT(q.face, mesh.numFaces());
  }
  // Interpolated area-weighted vertex normals: the angle error is O((κ h)²) on smooth meshes.
  EXPECT_LT(maxAngle * M_PI / 180, (kappa * h) * (kappa * h));
  std::printf("[ measure  ] ellipsoid cap h = %.4f, kappa = %.3f: max |pi(p + t n) - p| = %.2e (%.0f%% of the "
              "bound), max | |x - pi(x)| - |t| | = %.2e, max normal angle %.3f deg (bound (kappa h)^2 = %.3f deg)\n",
              h, kappa, maxError, 100 * maxRatio, maxDistanceError, maxAngle, kappa * kappa * h * h * 180 / M_PI);
}

/// Brute force over a small mesh: the returned distance is the smallest to any triangle (an
/// independent point-triangle routine) and never larger than to any vertex.
TEST(ReferenceSurface, ClosestPointIsNeverFartherThanBruteForce) {
  const HyperbolicParaboloid saddle(0.8, 1.1, 1);
  const PolygonMesh mesh = saddle.mesh(3);
  const auto surface = ReferenceSurface::fromMesh(mesh);
  test::Rng rng(3);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d x = rng.point(2.0);
    const SurfacePoint q = surface->closestPoint(x);
    const double d = (x - q.point).norm();
    double toVertex = std::numeric_limits<double>::infinity(), toTriangle = toVertex;
    for (const auto& v : mesh.vertices) toVertex = std::min(toVertex, (x - v).norm());
    for (const auto& f : mesh.faces) {
      const auto& v = mesh.vertices;
      toTriangle = std::min(toTriangle, (x - closestOnTriangle(x, v[f[0]], v[f[1]], v[f[2]])).norm());
    }
    ASSERT_LE(d, toVertex + 1e-12);
    ASSERT_NEAR(d, toTriangle, 1e-12);
    const auto& f = mesh.faces[q.face];
    const Eigen::Vector3d onFace =
        closestOnTriangle(q.point, mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]);
    ASSERT_LT((onFace - q.point).norm(), 1e-12) << "the point is not on its face";
    ASSERT_NEAR(q.normal.norm(), 1, 1e-12);
  }
  EXPECT_EQ(surface->hasBoundary(), true);
  EXPECT_NEAR(surface->diagonal(), boundingBoxDiagonal(mesh.vertices), 1e-15);
}

TEST(ReferenceSurface, HintedClosestPointIsTheSameAsBruteForce) {
  // The hint (an earlier result, near or far) only prunes the search: the distance found is the
  // brute-force one, whatever the hint.
  const HyperbolicParaboloid saddle(0.8, 1.1, 1);
  const PolygonMesh mesh = saddle.mesh(4);
  const auto surface = ReferenceSurface::fromMesh(mesh);
  test::Rng rng(4);
  SurfacePoint previous = surface->closestPoint(rng.point(2.0));
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d x = i % 2 ? previous.point + 0.01 * rng.point() : rng.point(2.0);
    const SurfacePoint hinted = surface->closestPoint(x, previous);
    double toTriangle = std::numeric_limits<double>::infinity();
    for (const auto& f : mesh.faces) {
      const auto& v = mesh.vertices;
      toTriangle = std::min(toTriangle, (x - closestOnTriangle(x, v[f[0]], v[f[1]], v[f[2]])).norm());
    }
    ASSERT_NEAR((x - hinted.point).norm(), toTriangle, 1e-12);
    ASSERT_NEAR(hinted.normal.norm(), 1, 1e-12);
    previous = hinted;
  }
  // A hint without a face (analytic surfaces, or none yet) falls back to the plain query.
  const Eigen::Vector3d x(0.3, -0.2, 0.5);
  EXPECT_LT((surface->closestPoint(x, SurfacePoint()).point - surface->closestPoint(x).point).norm(), 1e-15);
}

/// The normal at a vertex is its vertex normal, at an edge midpoint the mean of the two: checks
/// that barycentric weights go to the right corners.
TEST(ReferenceSurface, NormalsInterpolateVertexNormals) {
  const EllipsoidCap cap(3, 2, 1.5, 1.0);
  const PolygonMesh mesh = cap.mesh(4);
  const auto surface = ReferenceSurface::fromMesh(mesh);
  const std::vector<Eigen::Vector3d> normals = vertexNormals(mesh);
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const SurfacePoint q = surface->closestPoint(mesh.vertices[v]);
    EXPECT_LT((q.point - mesh.vertices[v]).norm(), 1e-14);
    EXPECT_LT((q.normal - normals[v]).norm(), 1e-12) << "vertex " << v;
  }
  for (const auto& f : mesh.faces)
    for (int i = 0; i < 3; ++i) {
      const int u = f[i], w = f[(i + 1) % 3];
      const SurfacePoint q = surface->closestPoint(0.5 * (mesh.vertices[u] + mesh.vertices[w]));
      EXPECT_LT((q.normal - (normals[u] + normals[w]).normalized()).norm(), 1e-12);
    }
}

/// Disk of radius R with a regular N-gon boundary (half angle β = π / N): the closest boundary
/// point q of x and the circle projection c of x differ by at most the sagitta R (1 − cos β) plus
/// |ρ − R| sin β (ρ the distance of x from the axis); the tangent is exactly perpendicular to
/// the radius through q (bisector tangents interpolated along the chords) and counter-clockwise.
TEST(ReferenceSurface, BoundaryOfADiskIsTheCircle) {
  const double radius = 2;
  const int rings = 16, sides = 6 * rings;
  const auto surface = ReferenceSurface::fromMesh(planarDisk(radius, rings));
  ASSERT_TRUE(surface->hasBoundary());
  const double beta = M_PI / sides, sagitta = radius * (1 - std::cos(beta));
  test::Rng rng(5);
  double maxError = 0, maxDot = 0;
  for (int i = 0; i < 2000; ++i) {
    const double rho = rng.uniform(0.5, 1.5) * radius, angle = rng.uniform(0, 2 * M_PI);
    const Eigen::Vector3d x(rho * std::cos(angle), rho * std::sin(angle), rng.uniform(-1, 1));
    const BoundaryPoint b = surface->closestBoundaryPoint(x);
    const Eigen::Vector3d c(radius * std::cos(angle), radius * std::sin(angle), 0);
    const double error = (b.point - c).norm();
    EXPECT_LE(error, sagitta + std::abs(rho - radius) * std::sin(beta) + 1e-12);
    EXPECT_NEAR(b.point.z(), 0, 1e-15);
    const Eigen::Vector3d radial = b.point.normalized();
    EXPECT_NEAR(b.tangent.norm(), 1, 1e-12);
    EXPECT_NEAR(b.tangent.dot(radial), 0, 1e-12);
    EXPECT_GT(b.tangent.dot(Eigen::Vector3d::UnitZ().cross(radial)), 0.999); // counter-clockwise
    maxError = std::max(maxError, error);
    maxDot = std::max(maxDot, std::abs(b.tangent.dot(radial)));
  }
  std::printf("[ measure  ] disk R = %g, %d-gon: max |pi_d(x) - circle projection| = %.2e (sagitta %.2e), max "
              "|tangent . radius| = %.1e\n",
              radius, sides, maxError, sagitta, maxDot);
}

/// A tube has two boundary circles; each is traversed with the surface on its left seen from the
/// outward normal: counter-clockwise (seen from +z) at the bottom, clockwise at the top.
TEST(ReferenceSurface, BoundaryLoopsAreConsistentlyOriented) {
  const auto tube = SurfaceOfRevolution::cylinder(1, 2, 2 * M_PI);
  const auto surface = ReferenceSurface::fromMesh(tube.mesh(12));
  test::Rng rng(9);
  for (int i = 0; i < 500; ++i) {
    const double angle = rng.uniform(0, 2 * M_PI), z = rng.uniform(-0.5, 2.5);
    const BoundaryPoint b = surface->closestBoundaryPoint({1.3 * std::cos(angle), 1.3 * std::sin(angle), z});
    const Eigen::Vector3d counterClockwise(-std::sin(angle), std::cos(angle), 0);
    EXPECT_NEAR(b.point.z(), z < 1 ? 0 : 2, 1e-12);
    EXPECT_GT(b.tangent.dot(counterClockwise) * (z < 1 ? 1 : -1), 0.99);
  }
}

TEST(ReferenceSurface, ClosedSurfaceHasNoBoundary) {
  const EllipsoidCap ellipsoid(1, 2, 3, M_PI);
  const auto surface = ReferenceSurface::fromMesh(ellipsoid.mesh(4));
  EXPECT_FALSE(surface->hasBoundary());
  EXPECT_THROW(surface->closestBoundaryPoint(Eigen::Vector3d::Zero()), std::logic_error);
  // (1, 0, 0) is a mesh vertex (an icosahedron edge midpoint) and the closest point of (1.5, 0, 0).
  const SurfacePoint q = surface->closestPoint({1.5, 0, 0});
  EXPECT_LT((q.point - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_GT(q.normal.x(), 0.99);
}

/// Concurrent const queries (the trees are built in the constructor) give the serial results.
TEST(ReferenceSurface, ConcurrentQueriesAgreeWithSerialOnes) {
  const EllipsoidCap cap(3, 2, 1.5, 1.3);
  const auto surface = ReferenceSurface::fromMesh(cap.mesh(30));
  test::Rng rng(21);
  std::vector<Eigen::Vector3d> x(4000);
  for (auto& p : x) p = rng.point(4.0);
  std::vector<SurfacePoint> serial(x.size()), parallel(x.size());
  std::vector<BoundaryPoint> serialBoundary(x.size()), parallelBoundary(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    serial[i] = surface->closestPoint(x[i]);
    serialBoundary[i] = surface->closestBoundaryPoint(x[i]);
  }
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (size_t i = t; i < x.size(); i += 4) {
        parallel[i] = surface->closestPoint(x[i]);
        parallelBoundary[i] = surface->closestBoundaryPoint(x[i]);
      }
    });
  for (auto& thread : threads) thread.join();
  for (size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(parallel[i].point, serial[i].point);
    ASSERT_EQ(parallel[i].normal, serial[i].normal);
    ASSERT_EQ(parallel[i].face, serial[i].face);
    ASSERT_EQ(parallelBoundary[i].point, serialBoundary[i].point);
    ASSERT_EQ(parallelBoundary[i].tangent, serialBoundary[i].tangent);
  }
}

/// m × n unit quads in the plane z = 0, counter-clockwise from +z.
PolygonMesh quadGrid(int m, int n) {
  PolygonMesh mesh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= m; ++i) mesh.vertices.emplace_back(i, j, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i)
      mesh.faces.push_back({j * (m + 1) + i, j * (m + 1) + i + 1, (j + 1) * (m + 1) + i + 1, (j + 1) * (m + 1) + i});
  return mesh;
}

TEST(ReferenceSurface, PolygonsAreTriangulatedAndOrientationRepaired) {
  PolygonMesh mesh = quadGrid(4, 3);
  mesh.faces[0] = {0, 1, 2, 7, 6, 5}; // a hexagon (two quads merged)
  mesh.faces.erase(mesh.faces.begin() + 1);
  std::reverse(mesh.faces[3].begin(), mesh.faces[3].end()); // one face flipped
  mesh.faces.insert(mesh.faces.begin() + 2, {8, 9, 9});     // a degenerate face, still numbered
  std::vector<int> source;
  const PolygonMesh triangles = triangulateFaces(mesh, &source);
  EXPECT_EQ(triangles.numFaces(), 4 + 1 + 2 * (mesh.numFaces() - 2));
  const auto surface = ReferenceSurface::fromMesh(mesh, "quads.obj");
  test::Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d x(rng.uniform(0, 4), rng.uniform(0, 3), rng.uniform(-2, 2));
    const SurfacePoint q = surface->closestPoint(x);
    EXPECT_LT((q.point - Eigen::Vector3d(x.x(), x.y(), 0)).norm(), 1e-12);
    EXPECT_LT((q.normal - Eigen::Vector3d::UnitZ()).norm(), 1e-12) << "orientation follows the first face";
    ASSERT_GE(q.face, 0);
    ASSERT_LT(q.face, triangles.numFaces());
    // The reported triangle contains the point, and its source face is the face around it.
    const auto& t = triangles.faces[q.face];
    const auto& v = triangles.vertices;
    EXPECT_LT((closestOnTriangle(q.point, v[t[0]], v[t[1]], v[t[2]]) - q.point).norm(), 1e-12);
    EXPECT_GE(source[q.face], 0);
  }
  // The boundary is the rectangle, traversed counter-clockwise.
  const BoundaryPoint b = surface->closestBoundaryPoint({2.5, -1, 0});
  EXPECT_LT((b.point - Eigen::Vector3d(2.5, 0, 0)).norm(), 1e-12);
  EXPECT_LT((b.tangent - Eigen::Vector3d::UnitX()).norm(), 1e-12);
}

/// The InputError message of `make`, or "" (and a failure) if none is thrown.
template <class F>
std::string inputError(F make) {
  try {
    make();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(ReferenceSurface, RefusesBadInput) {
  EXPECT_NE(inputError([] { ReferenceSurface::fromMesh(PolygonMesh(), "empty.obj"); }).find("empty.obj: "),
            std::string::npos);
  PolygonMesh nan = planarDisk(1, 2);
  nan.vertices[3].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(inputError([&] { ReferenceSurface::fromMesh(nan, "nan.off"); }).find("vertex 3"), std::string::npos);
  PolygonMesh infinite = planarDisk(1, 2);
  infinite.vertices[0].x() = std::numeric_limits<double>::infinity();
  inputError([&] { ReferenceSurface::fromMesh(infinite); });
  PolygonMesh outOfRange = planarDisk(1, 1);
  outOfRange.faces[2][1] = 99;
  inputError([&] { ReferenceSurface::fromMesh(outOfRange); });
  PolygonMesh twoVertices = planarDisk(1, 1);
  twoVertices.faces[0] = {0, 1};
  inputError([&] { ReferenceSurface::fromMesh(twoVertices); });
  PolygonMesh collinear;
  collinear.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  collinear.faces = {{0, 1, 2}, {1, 3, 2}};
  EXPECT_NE(inputError([&] { ReferenceSurface::fromMesh(collinear); }).find("degenerate"), std::string::npos);
  PolygonMesh point;
  point.vertices = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  point.faces = {{0, 1, 2}};
  inputError([&] { ReferenceSurface::fromMesh(point); });
  PolygonMesh repeated;
  repeated.vertices = {{0, 0, 0}, {1, 0, 0}};
  repeated.faces = {{0, 1, 1}};
  inputError([&] { ReferenceSurface::fromMesh(repeated); });

  const auto surface = ReferenceSurface::fromMesh(planarDisk(1, 2));
  EXPECT_THROW(surface->closestPoint(Eigen::Vector3d(std::nan(""), 0, 0)), std::invalid_argument);
  EXPECT_THROW(surface->closestBoundaryPoint(Eigen::Vector3d(0, std::nan(""), 0)), std::invalid_argument);
  EXPECT_NE(inputError([] { ReferenceSurface::read("/nonexistent/x.stl"); }).find("/nonexistent/x.stl"),
            std::string::npos);
  EXPECT_NE(inputError([] { ReferenceSurface::read("/nonexistent/x.off"); }).find("/nonexistent/x.off"),
            std::string::npos);
}

/// A folder under the system temporary directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("dupin-surface-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(test::Rng(std::random_device{}()).integer(0, 1 << 30)));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

void writeAsciiStl(const fs::path& path, const PolygonMesh& mesh) {
  std::ofstream out(path);
  out.precision(9);
  out << "solid disk\n";
  for (const auto& f : mesh.faces) {
    out << "  facet normal 0 0 1\n    outer loop\n";
    for (int v : f)
      out << "      vertex " << mesh.vertices[v].x() << " " << mesh.vertices[v].y() << " " << mesh.vertices[v].z()
          << "\n";
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid disk\n";
}

void writeBinaryStl(const fs::path& path, const PolygonMesh& mesh, size_t dropBytes = 0) {
  std::string data(80, ' ');
  std::memcpy(data.data(), "solid but binary", 16); // some exporters do this
  auto put32 = [&](std::uint32_t x) {
    for (int i = 0; i < 4; ++i) data.push_back(static_cast<char>((x >> (8 * i)) & 0xff));
  };
  auto putFloat = [&](double x) {
    const float f = static_cast<float>(x);
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    put32(bits);
  };
  put32(static_cast<std::uint32_t>(mesh.numFaces()));
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) putFloat(k == 2 ? 1 : 0);
    for (int v : f)
      for (int k = 0; k < 3; ++k) putFloat(mesh.vertices[v][k]);
    data.append(2, '\0');
  }
  data.resize(data.size() - dropBytes);
  std::ofstream(path, std::ios::binary) << data;
}

TEST(ReferenceSurface, ReadsAsciiAndBinaryStl) {
  TempDir dir;
  const double radius = 1.5;
  const PolygonMesh disk = planarDisk(radius, 4);
  writeAsciiStl(dir.path / "disk.stl", disk);
  writeBinaryStl(dir.path / "disk_binary.STL", disk);
  for (const char* name : {"disk.stl", "disk_binary.STL"}) {
    std::ifstream in(dir.path / name, std::ios::binary);
    const PolygonMesh read = readStl(in, name);
    EXPECT_EQ(read.numVertices(), disk.numVertices()) << name << ": shared corners are merged";
    EXPECT_EQ(read.numFaces(), disk.numFaces());
    for (int f = 0; f < read.numFaces(); ++f)
      for (int i = 0; i < 3; ++i)
        EXPECT_LT((read.vertices[read.faces[f][i]] - disk.vertices[disk.faces[f][i]]).norm(), 1e-6);
    const auto surface = ReferenceSurface::read((dir.path / name).string());
    ASSERT_TRUE(surface->hasBoundary()) << name;
    // One boundary loop (the 24-gon), not the edges of every triangle.
    const BoundaryPoint b = surface->closestBoundaryPoint({0.1, 0.05, 0});
    EXPECT_NEAR(b.point.norm(), radius, 0.02) << name;
    EXPECT_NEAR(surface->closestPoint({0.3, 0.2, 1}).normal.z(), 1, 1e-6);
  }

  writeBinaryStl(dir.path / "truncated.stl", disk, 7);
  EXPECT_NE(inputError([&] { ReferenceSurface::read((dir.path / "truncated.stl").string()); }).find("truncated.stl"),
            std::string::npos);
  auto asciiError = [](const std::string& text) {
    std::istringstream in(text);
    return inputError([&] { readStl(in, "bad.stl"); });
  };
  EXPECT_NE(asciiError("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n")
                .find("line 7"),
            std::string::npos);
  EXPECT_NE(asciiError("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 zero\n").find("line 4"), std::string::npos);
  EXPECT_NE(asciiError("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                       "endfacet\n")
                .find("non-finite"),
            std::string::npos);
  EXPECT_NE(asciiError("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n").find("truncated"), std::string::npos);
  EXPECT_NE(asciiError("not an stl").find("bad.stl"), std::string::npos);
}

} // namespace
} // namespace dupin
