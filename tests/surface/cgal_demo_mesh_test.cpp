// Real scanned meshes from Debian's libcgal-demo (usr/share/doc/libcgal-dev/data.tar.gz), fetched
// with `apt-get download` into a temporary folder at test time and removed afterwards (never
// committed). A failed download fails the test: it is not skipped.
#include "cas/circularize.h"
#include "cas/cyclidic_cas.h"
#include "cas/general_cas.h"
#include "cas/lattice.h"
#include "surface/curvature.h"
#include "surface/curvature_network.h"
#include "surface/parameterization.h"
#include "surface/reference_surface.h"

#include "mesh/mesh_topology.h"
#include "mesh/vertex_normals.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <unistd.h>

namespace dupin {
namespace {

namespace fs = std::filesystem;

/// Downloads libcgal-demo and extracts data/meshes/<name> into a fresh temporary folder.
class CgalDemoMesh {
public:
  explicit CgalDemoMesh(const std::string& name) {
    dir_ = fs::temp_directory_path() / ("dupin-cgal-demo-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string log = (dir_ / "fetch.log").string();
    const std::string command = "cd '" + dir_.string() + "' && apt-get download libcgal-demo >'" + log +
                                "' 2>&1 && dpkg-deb --fsys-tarfile libcgal-demo_*.deb | tar -xO "
                                "./usr/share/doc/libcgal-dev/data.tar.gz | tar -xz data/meshes/" +
                                name + " >>'" + log + "' 2>&1";
    status_ = std::system(command.c_str());
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    log_ = text.str();
    path_ = (dir_ / "data" / "meshes" / name).string();
  }
  ~CgalDemoMesh() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  bool ok() const { return status_ == 0 && fs::exists(path_); }
  const std::string& path() const { return path_; }
  const std::string& log() const { return log_; }

private:
  fs::path dir_;
  std::string path_, log_;
  int status_ = -1;
};

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

/// lion-head.off: an 8356-vertex scan used by CGAL's parameterization demos, a disk.
TEST(CgalDemoMesh, ScannedDiskClosestPointsAndCurvature) {
  const CgalDemoMesh download("lion-head.off");
  ASSERT_TRUE(download.ok()) << "could not fetch libcgal-demo (needed for this test):\n" << download.log();
  const PolygonMesh mesh = readMesh(download.path());
  ASSERT_GT(mesh.numVertices(), 1000);
  const MeshTopology topology(mesh, download.path());
  ASSERT_EQ(topology.eulerCharacteristic(), 1) << "expected a disk";
  ASSERT_EQ(topology.boundaryLoops().size(), 1u);

  auto start = std::chrono::steady_clock::now();
  const auto surface = ReferenceSurface::read(download.path());
  const double build = seconds(start);
  const double diagonal = surface->diagonal();
  ASSERT_TRUE(surface->hasBoundary());
  const std::vector<Eigen::Vector3d> normals = vertexNormals(mesh);

  // Every vertex is its own closest point; points pushed off along the vertex normal come back
  // to within the pushing distance, and never farther than the nearest vertex (brute force).
  test::Rng rng(17);
  start = std::chrono::steady_clock::now();
  double maxSelf = 0;
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const SurfacePoint q = surface->closestPoint(mesh.vertices[v]);
    maxSelf = std::max(maxSelf, (q.point - mesh.vertices[v]).norm());
    EXPECT_GT(q.normal.dot(normals[v]), 0.5) << "vertex " << v;
  }
  EXPECT_LT(maxSelf, 1e-12 * diagonal);
  for (int i = 0; i < 300; ++i) {
    const int v = rng.integer(0, mesh.numVertices() - 1);
    const Eigen::Vector3d x = mesh.vertices[v] + rng.uniform(-0.02, 0.02) * diagonal * normals[v];
    const SurfacePoint q = surface->closestPoint(x);
    ASSERT_TRUE(q.point.allFinite() && q.normal.allFinite());
    double toVertex = std::numeric_limits<double>::infinity();
    for (const auto& p : mesh.vertices) toVertex = std::min(toVertex, (x - p).norm());
    EXPECT_LE((x - q.point).norm(), toVertex + 1e-12 * diagonal);
    EXPECT_NEAR(q.normal.norm(), 1, 1e-12);
  }
  const double queries = seconds(start);

  // Boundary vertices are their own closest boundary points; the tangent runs along the loop.
  const std::vector<int> loop = topology.boundaryLoops()[0];
  int forward = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3d& p = mesh.vertices[loop[i]];
    const BoundaryPoint b = surface->closestBoundaryPoint(p + Eigen::Vector3d(1e-9, 0, 0) * diagonal);
    EXPECT_LT((b.point - p).norm(), 1e-8 * diagonal);
    EXPECT_NEAR(b.tangent.norm(), 1, 1e-12);
    const Eigen::Vector3d next = mesh.vertices[loop[(i + 1) % loop.size()]] - p;
    const Eigen::Vector3d previous = p - mesh.vertices[loop[(i + loop.size() - 1) % loop.size()]];
    forward += b.tangent.dot(next + previous) > 0;
  }
  // MeshTopology's loops follow the boundary halfedges (face -1 on the left), i.e. against
  // the direction with the surface on the left: all tangents point one way along the loop.
  EXPECT_TRUE(forward == 0 || forward == static_cast<int>(loop.size())) << forward << " of " << loop.size();

  start = std::chrono::steady_clock::now();
  const auto curvatures = principalCurvatures(mesh);
  const double fitting = seconds(start);
  int fitted = 0, umbilic = 0;
  double kMax = 0;
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const PrincipalCurvatures& c = curvatures[v];
    fitted += c.fitted;
    umbilic += c.umbilic;
    ASSERT_TRUE(std::isfinite(c.k1) && std::isfinite(c.k2));
    ASSERT_GE(c.k1, c.k2);
    EXPECT_NEAR((c.d1.cross(c.d2) - c.normal).norm(), 0, 1e-9);
    EXPECT_GT(c.normal.dot(normals[v]), 0) << "vertex " << v;
    kMax = std::max({kMax, std::abs(c.k1), std::abs(c.k2)});
  }
  EXPECT_EQ(fitted, mesh.numVertices());
  std::printf("[ measure  ] lion-head.off: %d vertices, %d faces, diagonal %.3f; tree %.3f s, %d + 300 closest "
              "points %.3f s, curvature %.3f s; max |k| · diagonal = %.0f, %d umbilic\n",
              mesh.numVertices(), mesh.numFaces(), diagonal, build, mesh.numVertices(), queries, fitting,
              kMax * diagonal, umbilic);

  // Issue 5 on a real scan: curvature-line network -> circularization near the scan -> cyclidic
  // CAS, without error. A face has many umbilics and singular directions: the network covers the
  // largest region where the (u, v) map does not fold, and the direction field is smoothed over
  // 20 edge lengths (scan noise).
  NetworkOptions networkOptions;
  networkOptions.rows = networkOptions.cols = 20;
  networkOptions.smoothingRings = 20;
  start = std::chrono::steady_clock::now();
  const NetworkResult network = curvatureNetwork(mesh, networkOptions, download.path());
  const double networkSeconds = seconds(start);
  validateMesh(network.quads, MeshRequirements{4}, "network");
  EXPECT_EQ(MeshTopology(network.quads).numComponents(), 1);
  EXPECT_GT(network.quads.numFaces(), 50);
  EXPECT_GT(network.domainAreaFraction, 0.2);
  start = std::chrono::steady_clock::now();
  const CircularizeResult circular = circularize(network.quads, surface.get(), CircularizeOptions());
  const double circularizeSeconds = seconds(start);
  EXPECT_TRUE(circular.converged) << circular.message;
  EXPECT_LE(circular.maxCircularity, 1e-10);
  EXPECT_LT(circular.sProx, 0.1);
  // The raw network of a scan gives a CAS whose patches partly run along the other arcs of their
  // sides (issue 14: dupin cas refuses it as torn); what is checked here is the chain up to it.
  CasOptions casOptions;
  casOptions.allowTornEdges = true;
  const CyclidicCas cas = buildCyclidicCas(circular.mesh, casOptions, "lion");
  EXPECT_LT(cas.metrics.sCons, 1e-8);
  std::printf("[ measure  ] lion-head.off network: %d quads over %.0f%% of the area (%d umbilic vertices, %d folded "
              "triangles), edges vs field mean %.2f°; %.3f s; circularized to %.2g with s_prox %.3g in %.3f s; "
              "CAS s_cons %.2g\n",
              network.quads.numFaces(), 100 * network.domainAreaFraction, network.umbilicVertices,
              network.flippedTriangles, network.meanAngleError, networkSeconds, circular.maxCircularity, circular.sProx,
              circularizeSeconds, cas.metrics.sCons);
}

TEST(CgalDemoMesh, TerrainFitThatFoldsIsNotConverged) {
  // three_peaks.off: a 1907-vertex terrain with three steep peaks (issue 12: LSCM folds, ARAP tangles).
  const CgalDemoMesh download("three_peaks.off");
  ASSERT_TRUE(download.ok()) << "could not fetch libcgal-demo (needed for this test):\n" << download.log();
  const PolygonMesh mesh = readMesh(download.path());
  const auto reference = ReferenceSurface::fromMesh(mesh, download.path());
  // LSCM folds: triangles whose (u, v) image turns the other way than most, counted here.
  ParameterizationQuality lscm;
  const auto uv = parameterizeDisk(mesh, download.path(), ParameterizationMethod::Lscm, 1.0, &lscm);
  int clockwise = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector2d a = uv[f[1]] - uv[f[0]], b = uv[f[2]] - uv[f[0]];
    clockwise += a.x() * b.y() - a.y() * b.x() <= 0;
  }
  std::printf("[ measure  ] three_peaks.off: LSCM flips %d of %d triangles (dupin: %d, one-to-one %d)\n", clockwise,
              mesh.numFaces(), lscm.flippedTriangles, lscm.oneToOne);
  EXPECT_GT(clockwise, 0);
  EXPECT_EQ(lscm.flippedTriangles, clockwise);
  EXPECT_FALSE(lscm.oneToOne);
  // ARAP does not fold here, but the quad CAS fitted over it ends in a tangle.
  ParameterizationQuality arap;
  const auto uvArap = parameterizeDisk(mesh, download.path(), ParameterizationMethod::Arap, 1.0, &arap);
  EXPECT_TRUE(arap.oneToOne);
  LatticeOptions lattice;
  lattice.count = 500;
  const LatticeMesh initial = latticeOnSurface(mesh, uvArap, lattice, download.path());
  const GeneralCas cas = fitGeneralCas(initial, CasType::Quad, 90, *reference, GeneralCasOptions());
  // This test's own check: CAS faces whose normal (Newell) points against the normal of the
  // nearest reference triangle (brute force over centroids).
  int against = 0;
  for (const auto& face : cas.mesh.faces) {
    Eigen::Vector3d normal = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < face.size(); ++i) {
      normal += cas.mesh.vertices[face[i]].cross(cas.mesh.vertices[face[(i + 1) % face.size()]]);
      centroid += cas.mesh.vertices[face[i]] / static_cast<double>(face.size());
    }
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d nearest = Eigen::Vector3d::UnitZ();
    for (const auto& t : mesh.faces) {
      const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
      const double d = ((a + b + c) / 3 - centroid).squaredNorm();
      if (d < best) {
        best = d;
        nearest = (b - a).cross(c - a);
      }
    }
    against += normal.dot(nearest) < 0;
  }
  std::printf("[ measure  ] three_peaks.off, ARAP, quad CAS: s_pl %.3g deg, s_cons %.3g, %d faces against the "
              "surface normal (dupin: %zu folded faces)\n",
              cas.metrics.sPlDeg, cas.metrics.sCons, against, cas.foldedFaces.size());
  EXPECT_GT(against, 0);
  EXPECT_FALSE(cas.foldedFaces.empty());
  EXPECT_FALSE(cas.converged());
  EXPECT_GT(cas.metrics.sCons, defaultGoals(CasType::Quad).cons);
}

} // namespace
} // namespace dupin
