#include "mesh/polygon_mesh.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>

namespace dupin {
namespace {

/// m x n quads in the z = 0 plane, counter-clockwise seen from +z; vertex (i, j) is j * (m + 1) + i.
PolygonMesh quadGrid(int m, int n, double h = 1.0) {
  PolygonMesh mesh;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= m; ++i) mesh.vertices.emplace_back(h * i, h * j, 0.0);
  }
  auto v = [m](int i, int j) { return j * (m + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) mesh.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
  }
  return mesh;
}

/// The message of the InputError thrown by validateMesh, or a test failure if none is thrown.
std::string validationError(const PolygonMesh& mesh, const MeshRequirements& req = {}) {
  try {
    validateMesh(mesh, req, "in.obj");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "in.obj");
    return e.what();
  }
  ADD_FAILURE() << "validateMesh accepted the mesh";
  return {};
}

void expectContains(const std::string& text, std::initializer_list<const char*> parts) {
  for (const char* part : parts) EXPECT_NE(text.find(part), std::string::npos) << "\"" << part << "\" not in: " << text;
}

TEST(ValidateMesh, AcceptsQuadGrid) {
  MeshRequirements req;
  req.faceSize = 4;
  EXPECT_NO_THROW(validateMesh(quadGrid(5, 3), req, "grid.obj"));
}

TEST(ValidateMesh, RefusesMeshWithoutFaces) {
  PolygonMesh mesh = quadGrid(1, 1);
  mesh.faces.clear();
  expectContains(validationError(mesh), {"in.obj: ", "no faces"});
}

TEST(ValidateMesh, RefusesNonFiniteCoordinatesNamingTheVertex) {
  PolygonMesh mesh = quadGrid(2, 2);
  mesh.vertices[4].y() = std::numeric_limits<double>::quiet_NaN();
  expectContains(validationError(mesh), {"vertex 4 has NaN coordinates"});
  mesh.vertices[4].y() = 0.0;
  mesh.vertices[7].z() = -std::numeric_limits<double>::infinity();
  expectContains(validationError(mesh), {"vertex 7 has infinite coordinates"});
}

TEST(ValidateMesh, RefusesBadIndices) {
  PolygonMesh mesh = quadGrid(2, 1);
  mesh.faces[1][2] = 17;
  expectContains(validationError(mesh), {"face 1 refers to vertex 17", "out of range"});
  mesh.faces[1][2] = -1;
  expectContains(validationError(mesh), {"face 1 refers to vertex -1"});
  mesh = quadGrid(2, 1);
  mesh.faces[0][2] = mesh.faces[0][0];
  expectContains(validationError(mesh), {"face 0 uses vertex 0 twice"});
  mesh = quadGrid(2, 1);
  mesh.faces[1].resize(2);
  expectContains(validationError(mesh), {"face 1 has 2 vertices, at least 3 are required"});
}

TEST(ValidateMesh, RefusesWrongFaceSize) {
  PolygonMesh mesh = quadGrid(4, 4);
  mesh.faces[12].insert(mesh.faces[12].begin() + 1, 24); // a 5-gon (vertex 24 is the far corner)
  MeshRequirements req;
  req.faceSize = 4;
  req.manifold = false;
  expectContains(validationError(mesh, req), {"face 12 has 5 vertices, a quad mesh is required"});
  req.faceSize = 3;
  expectContains(validationError(quadGrid(1, 1), req), {"face 0 has 4 vertices, a triangle mesh is required"});
}

TEST(ValidateMesh, RefusesZeroLengthEdgeRelativeToMedian) {
  PolygonMesh mesh = quadGrid(4, 4, 0.1);
  mesh.vertices[1] = Eigen::Vector3d(1e-15, 0.0, 0.0); // vertex 0 is the origin
  expectContains(validationError(mesh), {"edge 0-1 has zero length (1e-15, median edge 0.1)"});
  // The threshold is relative: the same mesh scaled down a billion times is still fine.
  PolygonMesh tiny = quadGrid(4, 4, 1e-10);
  EXPECT_NO_THROW(validateMesh(tiny, {}, "tiny.obj"));
  MeshRequirements lax;
  lax.minRelativeEdgeLength = 0.0;
  EXPECT_NO_THROW(validateMesh(mesh, lax, "in.obj"));
}

TEST(ValidateMesh, RefusesCoincidentVerticesOfAnUnweldedSeam) {
  // Two grids side by side whose touching columns are separate copies of the same points.
  PolygonMesh mesh = quadGrid(2, 2);
  const int offset = mesh.numVertices();
  PolygonMesh right = quadGrid(2, 2);
  for (auto& p : right.vertices) p.x() += 2.0;
  for (const auto& p : right.vertices) mesh.vertices.push_back(p);
  for (auto face : right.faces) {
    for (int& v : face) v += offset;
    mesh.faces.push_back(face);
  }
  expectContains(validationError(mesh), {"vertices 2 and 9 are at the same position (duplicate vertex"});
  MeshRequirements req;
  req.allowCoincidentVertices = true;
  EXPECT_NO_THROW(validateMesh(mesh, req, "in.obj"));
}

TEST(ValidateMesh, RefusesZeroAreaFaces) {
  PolygonMesh collinear;
  collinear.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  collinear.faces = {{0, 1, 2, 3}};
  expectContains(validationError(collinear), {"face 0 has zero area", "collinear"});
  // A planar bow tie: the two halves cancel.
  PolygonMesh bowtie;
  bowtie.vertices = {{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}};
  bowtie.faces = {{0, 1, 2, 3}};
  expectContains(validationError(bowtie), {"face 0 has zero area"});
  // Relative to the face: a thin but honest sliver far from the origin passes.
  PolygonMesh sliver;
  sliver.vertices = {{1e6, 0, 0}, {1e6 + 1, 0, 0}, {1e6 + 1, 1e-6, 0}, {1e6, 1e-6, 0}};
  sliver.faces = {{0, 1, 2, 3}};
  EXPECT_NO_THROW(validateMesh(sliver, {}, "in.obj"));
  MeshRequirements lax;
  lax.minRelativeFaceArea = 0.0;
  EXPECT_NO_THROW(validateMesh(collinear, lax, "in.obj"));
}

TEST(ValidateMesh, RefusesDuplicateFacesWhateverTheirOrientation) {
  // Two faces on the same four vertices, glued along all edges: manifold, but no surface.
  PolygonMesh pillow = quadGrid(1, 1);
  pillow.faces.push_back({0, 2, 3, 1});
  expectContains(validationError(pillow), {"faces 0 and 1 have the same vertices (duplicate face)"});
  PolygonMesh twice = quadGrid(3, 1);
  twice.faces.push_back({2, 6, 5, 1}); // face 1 again, rotated
  expectContains(validationError(twice), {"faces 1 and 3 have the same vertices"});
}

TEST(ValidateMesh, RefusesEdgeSharedByThreeFaces) {
  PolygonMesh mesh = quadGrid(1, 1); // edge 0-1 is the bottom side of the single quad
  mesh.vertices.emplace_back(0.0, -1.0, 1.0);
  mesh.vertices.emplace_back(1.0, -1.0, 1.0);
  mesh.vertices.emplace_back(0.0, -1.0, -1.0);
  mesh.vertices.emplace_back(1.0, -1.0, -1.0);
  mesh.faces.push_back({1, 0, 4, 5});
  mesh.faces.push_back({0, 1, 7, 6});
  expectContains(validationError(mesh), {"edge 0-1 is shared by 3 faces (non-manifold)"});
  MeshRequirements req;
  req.manifold = false;
  EXPECT_NO_THROW(validateMesh(mesh, req, "in.obj"));
}

TEST(ValidateMesh, RefusesBowtieVertex) {
  // Two quads touching only at vertex 2.
  PolygonMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}};
  mesh.faces = {{0, 1, 2, 3}, {2, 4, 5, 6}};
  expectContains(validationError(mesh), {"vertex 2 is non-manifold (its faces form 2 separate fans)"});
}

TEST(ValidateMesh, IsolatedVerticesOnlyWhenAllowed) {
  PolygonMesh mesh = quadGrid(2, 1);
  mesh.vertices.insert(mesh.vertices.begin() + 5, Eigen::Vector3d(9, 9, 9));
  for (auto& face : mesh.faces) {
    for (int& v : face) v += v >= 5 ? 1 : 0;
  }
  expectContains(validationError(mesh), {"vertex 5 is not used by any face"});
  MeshRequirements req;
  req.allowIsolatedVertices = true;
  EXPECT_NO_THROW(validateMesh(mesh, req, "in.obj"));
}

TEST(OrientFacesConsistently, FixesFlippedFaces) {
  const PolygonMesh reference = quadGrid(3, 3);
  PolygonMesh mesh = reference;
  std::reverse(mesh.faces[4].begin(), mesh.faces[4].end());
  std::reverse(mesh.faces[8].begin(), mesh.faces[8].end());
  EXPECT_THROW(MeshTopology(mesh, "flipped.obj"), InputError);
  ASSERT_TRUE(orientFacesConsistently(mesh));
  EXPECT_NO_THROW(MeshTopology(mesh, "fixed.obj"));
  EXPECT_EQ(mesh.faces[0], reference.faces[0]); // the first face decides
  for (int f = 0; f < mesh.numFaces(); ++f) {
    // Same cyclic order as the reference, and a flipped face keeps its first vertex.
    std::vector<int> face = mesh.faces[f];
    const auto first = std::find(face.begin(), face.end(), reference.faces[f][0]);
    ASSERT_NE(first, face.end());
    std::rotate(face.begin(), first, face.end());
    EXPECT_EQ(face, reference.faces[f]) << "face " << f;
  }
  std::vector<int> flippedBack = reference.faces[4];
  std::reverse(flippedBack.begin(), flippedBack.end());
  EXPECT_EQ(mesh.faces[4].front(), flippedBack.front());
}

TEST(OrientFacesConsistently, FollowsTheFirstFaceOfEachComponent) {
  PolygonMesh mesh = quadGrid(2, 1);
  PolygonMesh second = quadGrid(2, 1);
  const int offset = mesh.numVertices();
  for (auto& face : second.faces) {
    std::reverse(face.begin(), face.end());
    for (int& v : face) v += offset;
    mesh.faces.push_back(face);
  }
  mesh.vertices.insert(mesh.vertices.end(), second.vertices.begin(), second.vertices.end());
  const PolygonMesh before = mesh;
  ASSERT_TRUE(orientFacesConsistently(mesh));
  EXPECT_EQ(mesh.faces, before.faces); // both components were consistent on their own
}

TEST(OrientFacesConsistently, RandomFlipsAreUndone) {
  test::Rng rng(20240611);
  for (int trial = 0; trial < 20; ++trial) {
    const PolygonMesh reference = quadGrid(rng.integer(1, 8), rng.integer(1, 8));
    PolygonMesh mesh = reference;
    for (int f = 1; f < mesh.numFaces(); ++f) {
      if (rng.integer(0, 1)) std::reverse(mesh.faces[f].begin() + 1, mesh.faces[f].end());
    }
    ASSERT_TRUE(orientFacesConsistently(mesh));
    EXPECT_EQ(mesh.faces, reference.faces) << "trial " << trial;
  }
}

TEST(OrientFacesConsistently, RefusesMoebiusStripAndLeavesItUnchanged) {
  // A strip of 5 quads whose ends are glued with a half twist.
  const int n = 5;
  PolygonMesh mesh;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    for (int side = 0; side < 2; ++side) {
      const double w = side == 0 ? -0.3 : 0.3;
      const double r = 1.0 + w * std::cos(t / 2);
      mesh.vertices.emplace_back(r * std::cos(t), r * std::sin(t), w * std::sin(t / 2));
    }
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    const bool last = i == n - 1;
    const int c = last ? 0 : 2 * i + 2, d = last ? 1 : 2 * i + 3;
    // The twist: the last quad connects side 0 to side 1 of the first rung.
    mesh.faces.push_back(last ? std::vector<int>{a, d, c, b} : std::vector<int>{a, c, d, b});
  }
  const PolygonMesh before = mesh;
  EXPECT_FALSE(orientFacesConsistently(mesh));
  EXPECT_EQ(mesh.faces, before.faces);
}

TEST(OrientFacesConsistently, RefusesOutOfRangeIndices) {
  PolygonMesh mesh = quadGrid(1, 1);
  mesh.faces[0][3] = 99;
  EXPECT_THROW(orientFacesConsistently(mesh), InputError);
}

TEST(BoundingBoxDiagonal, EmptyAndBox) {
  EXPECT_EQ(boundingBoxDiagonal({}), 0.0);
  EXPECT_EQ(boundingBoxDiagonal({Eigen::Vector3d(1, 2, 3)}), 0.0);
  const std::vector<Eigen::Vector3d> points = {{1, 0, 0}, {-1, 2, 0.5}, {0, -2, 2.5}, {0.2, 0.3, 0.4}};
  EXPECT_DOUBLE_EQ(boundingBoxDiagonal(points), std::sqrt(4.0 + 16.0 + 6.25));
}

TEST(FaceSideGroups, EveryEdgeIsOneGroupSortedByVertices) {
  const PolygonMesh mesh = quadGrid(4, 3);
  const detail::FaceSideGroups groups = detail::groupFaceSidesByEdge(mesh);
  EXPECT_EQ(groups.numGroups(), 4 * 4 + 3 * 5);
  std::pair<int, int> previous{-1, -1};
  for (int g = 0; g < groups.numGroups(); ++g) {
    const int s = groups.sides[groups.groupStart[g]];
    const std::pair<int, int> key{std::min(groups.sideFrom[s], groups.sideTo[s]),
                                  std::max(groups.sideFrom[s], groups.sideTo[s])};
    EXPECT_LT(previous, key);
    previous = key;
    for (int j = groups.groupStart[g]; j < groups.groupStart[g + 1]; ++j) {
      const int t = groups.sides[j];
      EXPECT_EQ(std::minmax(groups.sideFrom[t], groups.sideTo[t]), std::minmax(key.first, key.second));
    }
  }
}

} // namespace
} // namespace dupin
