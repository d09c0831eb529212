#include "mesh/mesh_topology.h"
#include "surface/analytic_surfaces.h"

#include "common/error.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>

namespace dupin {
namespace {

/// m x n quads in the z = 0 plane, counter-clockwise seen from +z; vertex (i, j) is j * (m + 1) + i.
PolygonMesh quadGrid(int m, int n) {
  PolygonMesh mesh;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= m; ++i) mesh.vertices.emplace_back(i, j, 0.0);
  }
  auto v = [m](int i, int j) { return j * (m + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) mesh.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
  }
  return mesh;
}

/// m quads around (periodic) times n along the axis z.
PolygonMesh quadCylinder(int m, int n) {
  PolygonMesh mesh;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i < m; ++i) {
      const double t = 2.0 * M_PI * i / m;
      mesh.vertices.emplace_back(std::cos(t), std::sin(t), j);
    }
  }
  auto v = [m](int i, int j) { return j * m + i % m; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) mesh.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
  }
  return mesh;
}

/// The surface of the cube [0, k]^3 with k x k quads per side, normals pointing outwards.
PolygonMesh quadCube(int k) {
  PolygonMesh mesh;
  std::map<std::array<int, 3>, int> index;
  auto vertex = [&](const std::array<int, 3>& p) {
    const auto [it, inserted] = index.try_emplace(p, mesh.numVertices());
    if (inserted) mesh.vertices.emplace_back(p[0], p[1], p[2]);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3; // (u, w, axis) is right-handed
    for (int side = 0; side < 2; ++side) {
      for (int a = 0; a < k; ++a) {
        for (int b = 0; b < k; ++b) {
          std::vector<int> face;
          for (auto [da, db] : std::array<std::pair<int, int>, 4>{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}) {
            std::array<int, 3> p;
            p[axis] = side * k;
            p[u] = a + da;
            p[w] = b + db;
            face.push_back(vertex(p));
          }
          if (side == 0) std::reverse(face.begin(), face.end());
          mesh.faces.push_back(face);
        }
      }
    }
  }
  return mesh;
}

/// k quads around vertex 0: quad i is (0, spoke i, rim i, spoke i+1), so vertex 0 is interior of valence k.
PolygonMesh quadFan(int k) {
  PolygonMesh mesh;
  mesh.vertices.emplace_back(0.0, 0.0, 0.0);
  for (int i = 0; i < k; ++i) {
    const double t = 2.0 * M_PI * i / k, tm = 2.0 * M_PI * (i + 0.5) / k;
    mesh.vertices.emplace_back(std::cos(t), std::sin(t), 0.0);
    mesh.vertices.emplace_back(1.5 * std::cos(tm), 1.5 * std::sin(tm), 0.0);
  }
  for (int i = 0; i < k; ++i) mesh.faces.push_back({0, 1 + 2 * i, 2 + 2 * i, 1 + 2 * ((i + 1) % k)});
  return mesh;
}

/// A copy of `b` appended to `a` (vertex indices shifted), as a separate component.
PolygonMesh disjointUnion(PolygonMesh a, const PolygonMesh& b, const Eigen::Vector3d& shift) {
  const int offset = a.numVertices();
  for (const Eigen::Vector3d& p : b.vertices) a.vertices.push_back(p + shift);
  for (std::vector<int> face : b.faces) {
    for (int& v : face) v += offset;
    a.faces.push_back(face);
  }
  return a;
}

std::string topologyError(const PolygonMesh& mesh) {
  try {
    MeshTopology topology(mesh, "bad.obj");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.obj");
    return e.what();
  }
  ADD_FAILURE() << "MeshTopology accepted the mesh";
  return {};
}

void expectContains(const std::string& text, std::initializer_list<const char*> parts) {
  for (const char* part : parts) EXPECT_NE(text.find(part), std::string::npos) << "\"" << part << "\" not in: " << text;
}

/// The half-edge invariants every MeshTopology must satisfy, checked against its mesh.
void expectConsistent(const MeshTopology& t, const PolygonMesh& mesh) {
  ASSERT_EQ(t.numVertices(), mesh.numVertices());
  ASSERT_EQ(t.numFaces(), mesh.numFaces());
  std::set<std::pair<int, int>> edges;
  for (const auto& face : mesh.faces) {
    for (size_t i = 0; i < face.size(); ++i) edges.insert(std::minmax(face[i], face[(i + 1) % face.size()]));
  }
  EXPECT_EQ(t.numEdges(), static_cast<int>(edges.size()));
  EXPECT_EQ(t.numHalfedges(), 2 * t.numEdges());
  for (int h = 0; h < t.numHalfedges(); ++h) {
    EXPECT_EQ(t.twin(t.twin(h)), h);
    EXPECT_EQ(t.edge(h), h / 2);
    EXPECT_EQ(t.next(t.prev(h)), h);
    EXPECT_EQ(t.prev(t.next(h)), h);
    EXPECT_EQ(t.origin(t.next(h)), t.target(h));
    EXPECT_EQ(t.face(t.next(h)), t.face(h));
    EXPECT_NE(t.origin(h), t.target(h));
    EXPECT_TRUE(t.face(h) >= 0 || t.face(t.twin(h)) >= 0) << "edge without faces";
    EXPECT_EQ(t.findHalfedge(t.origin(h), t.target(h)), h);
  }
  for (int f = 0; f < t.numFaces(); ++f) {
    const std::vector<int>& face = mesh.faces[f];
    int h = t.faceHalfedge(f);
    for (size_t i = 0; i < face.size(); ++i, h = t.next(h)) {
      EXPECT_EQ(t.face(h), f);
      EXPECT_EQ(t.origin(h), face[i]) << "face " << f << " corner " << i;
    }
    EXPECT_EQ(h, t.faceHalfedge(f)) << "face loop of face " << f << " does not close";
  }
  std::vector<int> inFans(t.numHalfedges(), 0);
  for (int v = 0; v < t.numVertices(); ++v) {
    const std::vector<int>& fan = t.fan(v);
    for (size_t i = 0; i < fan.size(); ++i) {
      ++inFans[fan[i]];
      EXPECT_EQ(t.origin(fan[i]), v);
      if (i + 1 < fan.size()) {
        // Consecutive fan halfedges: ccw(h) follows h, and they share the face of h.
        EXPECT_EQ(t.ccw(fan[i]), fan[i + 1]);
        EXPECT_EQ(t.face(t.twin(fan[i + 1])), t.face(fan[i]));
      }
    }
    if (fan.empty()) {
      EXPECT_FALSE(t.isBoundaryVertex(v));
    } else if (t.isBoundaryVertex(v)) {
      EXPECT_GE(t.face(fan.front()), 0);
      EXPECT_LT(t.face(t.twin(fan.front())), 0);
      EXPECT_LT(t.face(fan.back()), 0);
    } else {
      EXPECT_EQ(t.ccw(fan.back()), fan.front()); // an interior fan closes
      for (int h : fan) EXPECT_GE(t.face(h), 0);
    }
  }
  for (int h = 0; h < t.numHalfedges(); ++h) EXPECT_EQ(inFans[h], 1) << "halfedge " << h;
}

/// Checks that every edge is in exactly one flow line and that each line is a connected chain.
void expectFlowLinesPartitionEdges(const MeshTopology& t, const std::vector<FlowLine>& lines) {
  std::vector<int> count(t.numEdges(), 0);
  for (const FlowLine& line : lines) {
    ASSERT_FALSE(line.halfedges.empty());
    ASSERT_EQ(line.vertices.size(), line.halfedges.size() + (line.closed ? 0 : 1));
    for (size_t i = 0; i < line.halfedges.size(); ++i) {
      const int h = line.halfedges[i];
      ++count[t.edge(h)];
      EXPECT_EQ(t.origin(h), line.vertices[i]);
      EXPECT_EQ(t.target(h), line.vertices[(i + 1) % line.vertices.size()]);
    }
  }
  for (int e = 0; e < t.numEdges(); ++e) EXPECT_EQ(count[e], 1) << "edge " << e;
}

TEST(MeshTopology, GridCounts) {
  for (auto [m, n] : std::array<std::pair<int, int>, 4>{{{1, 1}, {4, 3}, {1, 6}, {7, 7}}}) {
    const PolygonMesh mesh = quadGrid(m, n);
    const MeshTopology t(mesh, "grid.obj");
    expectConsistent(t, mesh);
    EXPECT_EQ(t.numVertices(), (m + 1) * (n + 1));
    EXPECT_EQ(t.numEdges(), m * (n + 1) + n * (m + 1));
    EXPECT_EQ(t.numFaces(), m * n);
    EXPECT_EQ(t.eulerCharacteristic(), 1);
    EXPECT_EQ(t.numComponents(), 1);
    EXPECT_TRUE(t.singularQuadVertices().empty());
    const auto loops = t.boundaryLoops();
    ASSERT_EQ(loops.size(), 1u);
    EXPECT_EQ(static_cast<int>(loops[0].size()), 2 * (m + n));
  }
}

TEST(MeshTopology, BoundaryLoopRunsClockwiseAroundCounterClockwiseFaces) {
  const PolygonMesh mesh = quadGrid(5, 2);
  const MeshTopology t(mesh);
  const std::vector<int> loop = t.boundaryLoops().at(0);
  double twiceArea = 0.0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3d& a = mesh.vertices[loop[i]];
    const Eigen::Vector3d& b = mesh.vertices[loop[(i + 1) % loop.size()]];
    twiceArea += a.x() * b.y() - a.y() * b.x();
    EXPECT_TRUE(t.isBoundaryVertex(loop[i]));
    EXPECT_GE(t.findHalfedge(loop[i], loop[(i + 1) % loop.size()]), 0);
  }
  EXPECT_DOUBLE_EQ(twiceArea, -2.0 * 5 * 2); // the whole rectangle, clockwise
}

TEST(MeshTopology, FansAreCounterClockwiseGeometrically) {
  PolygonMesh mesh = quadGrid(6, 5);
  test::Rng rng(7);
  for (Eigen::Vector3d& p : mesh.vertices) p += Eigen::Vector3d(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 0.0);
  const MeshTopology t(mesh);
  expectConsistent(t, mesh);
  for (int v = 0; v < t.numVertices(); ++v) {
    const std::vector<int>& fan = t.fan(v);
    const size_t pairs = t.isBoundaryVertex(v) ? fan.size() - 1 : fan.size();
    double sweep = 0.0;
    for (size_t i = 0; i < pairs; ++i) {
      const Eigen::Vector3d a = mesh.vertices[t.target(fan[i])] - mesh.vertices[v];
      const Eigen::Vector3d b = mesh.vertices[t.target(fan[(i + 1) % fan.size()])] - mesh.vertices[v];
      const double cross = a.x() * b.y() - a.y() * b.x();
      EXPECT_GT(cross, 0.0) << "vertex " << v << " fan position " << i;
      sweep += std::atan2(cross, a.x() * b.x() + a.y() * b.y());
    }
    if (!t.isBoundaryVertex(v)) {
      EXPECT_NEAR(sweep, 2.0 * M_PI, 1e-9);
    }
  }
}

TEST(MeshTopology, GridFlowLines) {
  const int m = 4, n = 3;
  const PolygonMesh mesh = quadGrid(m, n);
  const MeshTopology t(mesh);
  const std::vector<FlowLine> lines = t.flowLines();
  EXPECT_EQ(static_cast<int>(lines.size()), (m + 1) + (n + 1));
  expectFlowLinesPartitionEdges(t, lines);
  int horizontal = 0, vertical = 0;
  for (const FlowLine& line : lines) {
    EXPECT_FALSE(line.closed);
    const Eigen::Vector3d d = mesh.vertices[line.vertices.back()] - mesh.vertices[line.vertices.front()];
    if (std::abs(d.y()) < 1e-12) {
      ++horizontal;
      EXPECT_EQ(static_cast<int>(line.halfedges.size()), m);
    } else {
      ++vertical;
      EXPECT_NEAR(d.x(), 0.0, 1e-12);
      EXPECT_EQ(static_cast<int>(line.halfedges.size()), n);
    }
    EXPECT_TRUE(t.isBoundaryVertex(line.vertices.front()));
    EXPECT_TRUE(t.isBoundaryVertex(line.vertices.back()));
  }
  EXPECT_EQ(horizontal, n + 1);
  EXPECT_EQ(vertical, m + 1);
}

TEST(MeshTopology, CylinderHasClosedFlowLinesAndTwoBoundaries) {
  const int m = 6, n = 4;
  const PolygonMesh mesh = quadCylinder(m, n);
  const MeshTopology t(mesh, "cylinder.obj");
  expectConsistent(t, mesh);
  EXPECT_EQ(t.eulerCharacteristic(), 0);
  const auto loops = t.boundaryLoops();
  ASSERT_EQ(loops.size(), 2u);
  for (const auto& loop : loops) EXPECT_EQ(static_cast<int>(loop.size()), m);
  EXPECT_TRUE(t.singularQuadVertices().empty());
  const std::vector<FlowLine> lines = t.flowLines();
  expectFlowLinesPartitionEdges(t, lines);
  int closed = 0, open = 0;
  for (const FlowLine& line : lines) {
    if (line.closed) {
      ++closed;
      EXPECT_EQ(static_cast<int>(line.vertices.size()), m);
      for (int v : line.vertices) EXPECT_EQ(mesh.vertices[v].z(), mesh.vertices[line.vertices[0]].z());
    } else {
      ++open;
      EXPECT_EQ(static_cast<int>(line.halfedges.size()), n);
    }
  }
  EXPECT_EQ(closed, n + 1);
  EXPECT_EQ(open, m);
}

TEST(MeshTopology, ClosedCube) {
  for (int k : {1, 2, 3}) {
    const PolygonMesh mesh = quadCube(k);
    const MeshTopology t(mesh, "cube.obj");
    expectConsistent(t, mesh);
    EXPECT_EQ(t.numVertices(), 6 * k * k + 2);
    EXPECT_EQ(t.eulerCharacteristic(), 2);
    EXPECT_TRUE(t.boundaryLoops().empty());
    const std::vector<int> singular = t.singularQuadVertices();
    ASSERT_EQ(singular.size(), 8u);
    for (int v : singular) {
      EXPECT_EQ(t.valence(v), 3);
      for (int c = 0; c < 3; ++c) {
        EXPECT_TRUE(mesh.vertices[v][c] == 0.0 || mesh.vertices[v][c] == k)
            << "vertex " << v << " is not a cube corner";
      }
    }
    // Cube edges end at the corners; every other line is a closed belt around the cube.
    const std::vector<FlowLine> lines = t.flowLines();
    expectFlowLinesPartitionEdges(t, lines);
    const auto closed = std::count_if(lines.begin(), lines.end(), [](const FlowLine& l) { return l.closed; });
    EXPECT_EQ(closed, 3 * (k - 1));
    EXPECT_EQ(static_cast<long>(lines.size()) - closed, 12);
    for (const FlowLine& line : lines) {
      EXPECT_EQ(static_cast<int>(line.halfedges.size()), line.closed ? 4 * k : k);
    }
  }
}

TEST(MeshTopology, IrregularInteriorVertexIsSingular) {
  for (int k : {3, 4, 5, 6}) {
    const PolygonMesh mesh = quadFan(k);
    const MeshTopology t(mesh);
    expectConsistent(t, mesh);
    EXPECT_FALSE(t.isBoundaryVertex(0));
    EXPECT_EQ(t.valence(0), k);
    EXPECT_EQ(t.singularQuadVertices(), k == 4 ? std::vector<int>{} : std::vector<int>{0}) << "valence " << k;
    // Spokes end at the irregular centre; at a regular one they go straight across.
    const std::vector<FlowLine> lines = t.flowLines();
    expectFlowLinesPartitionEdges(t, lines);
    EXPECT_EQ(static_cast<int>(lines.size()), k == 4 ? 2 + 4 : k + k);
  }
}

TEST(MeshTopology, SingularVertexInsideGrid) {
  // Splitting the middle quad of a 3 x 3 grid into two quads and a pentagon around a new centre, with
  // new midpoints on three of its sides, makes four interior vertices of valence 3.
  PolygonMesh mesh = quadGrid(3, 3);
  const int c = mesh.numVertices();
  mesh.vertices.emplace_back(1.5, 1.5, 0.0);
  const int m0 = c + 1, m1 = c + 2, m2 = c + 3; // midpoints of three sides of face 4
  mesh.vertices.emplace_back(1.5, 1.0, 0.0);    // m0: bottom side 5-6
  mesh.vertices.emplace_back(2.0, 1.5, 0.0);    // m1: right side 6-10
  mesh.vertices.emplace_back(1.0, 1.5, 0.0);    // m2: left side 9-5
  // Neighbour faces get the midpoints so that the mesh stays conforming (they become pentagons).
  mesh.faces[4] = {5, m0, c, m2};
  mesh.faces.push_back({m0, 6, m1, c});
  mesh.faces.push_back({m2, c, m1, 10, 9});
  mesh.faces[1] = {1, 2, 6, m0, 5};
  mesh.faces[5] = {6, 7, 11, 10, m1};
  mesh.faces[3] = {4, 5, m2, 9, 8};
  const MeshTopology t(mesh);
  expectConsistent(t, mesh);
  EXPECT_EQ(t.valence(c), 3);
  EXPECT_EQ(t.singularQuadVertices(), (std::vector<int>{c, m0, m1, m2}));
  EXPECT_EQ(t.eulerCharacteristic(), 1);
}

TEST(MeshTopology, TwoComponentsAndIsolatedVertex) {
  PolygonMesh mesh = disjointUnion(quadGrid(2, 2), quadCylinder(4, 1), Eigen::Vector3d(10, 0, 0));
  const int firstCount = 9;
  mesh.vertices.emplace_back(-5, -5, -5); // isolated
  const int isolated = mesh.numVertices() - 1;
  const MeshTopology t(mesh, "two.obj");
  expectConsistent(t, mesh);
  EXPECT_EQ(t.numComponents(), 3);
  const std::vector<int> component = t.componentOfVertex();
  for (int v = 0; v < isolated; ++v) EXPECT_EQ(component[v], v < firstCount ? 0 : 1);
  EXPECT_EQ(component[isolated], 2);
  EXPECT_TRUE(t.fan(isolated).empty());
  EXPECT_FALSE(t.isBoundaryVertex(isolated));
  EXPECT_EQ(t.eulerCharacteristic(), 1 + 0 + 1);
  EXPECT_EQ(t.boundaryLoops().size(), 3u);
  EXPECT_EQ(t.findHalfedge(0, firstCount), -1);
  EXPECT_EQ(t.findHalfedge(0, 4), -1); // diagonal of a quad
  EXPECT_EQ(t.findHalfedge(-1, 0), -1);
}

TEST(MeshTopology, MixedFacesAndHexagons) {
  // A hexagon surrounded by a ring of triangles and quads: not a quad mesh, still a valid topology.
  PolygonMesh mesh;
  for (int i = 0; i < 6; ++i) mesh.vertices.emplace_back(std::cos(i * M_PI / 3), std::sin(i * M_PI / 3), 0);
  for (int i = 0; i < 6; ++i) mesh.vertices.emplace_back(2 * std::cos(i * M_PI / 3), 2 * std::sin(i * M_PI / 3), 0);
  mesh.faces.push_back({0, 1, 2, 3, 4, 5});
  for (int i = 0; i < 6; ++i) {
    const int j = (i + 1) % 6;
    if (i % 2 == 0) {
      mesh.faces.push_back({i, 6 + i, 6 + j, j});
    } else {
      mesh.faces.push_back({i, 6 + i, j});
      mesh.faces.push_back({j, 6 + i, 6 + j});
    }
  }
  const MeshTopology t(mesh);
  expectConsistent(t, mesh);
  EXPECT_EQ(t.eulerCharacteristic(), 1);
  EXPECT_EQ(t.boundaryLoops().size(), 1u);
}

TEST(MeshTopology, RefusesNonManifoldEdge) {
  PolygonMesh mesh = quadGrid(2, 1);
  mesh.vertices.emplace_back(1.0, 0.0, 1.0);
  mesh.vertices.emplace_back(1.0, 1.0, 1.0);
  mesh.faces.push_back({1, 4, 7, 6}); // a fin on edge 1-4
  expectContains(topologyError(mesh), {"bad.obj: ", "edge 1-4 is shared by 3 faces (non-manifold)"});
}

TEST(MeshTopology, RefusesInconsistentOrientation) {
  PolygonMesh mesh = quadGrid(3, 2);
  std::reverse(mesh.faces[4].begin(), mesh.faces[4].end());
  expectContains(topologyError(mesh), {"same direction", "consistent orientation"});
}

TEST(MeshTopology, RefusesNonManifoldVertices) {
  PolygonMesh bowtie;
  bowtie.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 1, 0}, {2, 2, 0}, {1, 2, 0}};
  bowtie.faces = {{0, 1, 2, 3}, {2, 4, 5, 6}};
  expectContains(topologyError(bowtie), {"vertex 2 is non-manifold (its faces form 2 separate fans)"});

  // Two closed tetrahedra sharing vertex 0: two closed fans there, no boundary at all.
  PolygonMesh pinched;
  pinched.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  pinched.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 5, 4}, {0, 4, 6}, {0, 6, 5}, {4, 5, 6}};
  expectContains(topologyError(pinched), {"vertex 0 is non-manifold (its faces form 2 separate fans)"});
}

TEST(MeshTopology, RefusesBrokenFaces) {
  PolygonMesh mesh = quadGrid(2, 2);
  mesh.faces[3][1] = 42;
  expectContains(topologyError(mesh), {"face 3", "out of range"});
  mesh = quadGrid(2, 2);
  mesh.faces[2] = {0, 1};
  expectContains(topologyError(mesh), {"face 2 has 2 vertices"});
  mesh = quadGrid(2, 2);
  mesh.faces[1] = {1, 2, 5, 2};
  expectContains(topologyError(mesh), {"face 1 uses vertex 2 twice"});
}

TEST(MeshTopology, LargeGridCountsAreRight) {
  // Speed is measured in tools/bench, not here; this checks the counts on a large grid.
  const int n = 300;
  const PolygonMesh mesh = quadGrid(n, n);
  const MeshTopology t(mesh, "big.obj");
  EXPECT_EQ(t.numFaces(), n * n);
  EXPECT_EQ(t.numEdges(), 2 * n * (n + 1));
  EXPECT_EQ(t.eulerCharacteristic(), 1);
  EXPECT_EQ(t.valence(n + 2), 4);
  EXPECT_EQ(t.singularQuadVertices().size(), 0u);
}

} // namespace
} // namespace dupin

namespace dupin {
namespace {

Eigen::Vector3d faceNormal(const PolygonMesh& mesh, const std::vector<int>& face) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < face.size(); ++i)
    n += mesh.vertices[face[i]].cross(mesh.vertices[face[(i + 1) % face.size()]]);
  return n;
}

TEST(DualMesh, DualOfATriangulatedDiskIsHexagonalWithValenceThree) {
  const PolygonMesh disk = planarDisk(1.0, 5);
  const MeshTopology primal(disk);
  int interior = 0;
  for (int v = 0; v < primal.numVertices(); ++v) interior += !primal.isBoundaryVertex(v);
  const PolygonMesh dual = dualMesh(disk);
  // One face per interior vertex, with as many sides as that vertex has edges, oriented like the
  // primal faces (normal +z); every dual vertex is a primal triangle's centroid.
  ASSERT_EQ(dual.numFaces(), interior);
  int faceIndex = 0;
  for (int v = 0; v < primal.numVertices(); ++v) {
    if (primal.isBoundaryVertex(v)) continue;
    const auto& face = dual.faces[faceIndex++];
    EXPECT_EQ(static_cast<int>(face.size()), primal.valence(v));
    EXPECT_GT(faceNormal(dual, face).z(), 0);
    // The dual face surrounds its primal vertex: every centroid is within one edge of it.
    for (int d : face) EXPECT_LT((dual.vertices[d] - disk.vertices[v]).norm(), 0.2 + 1e-12);
  }
  const MeshTopology topo(dual);
  int valenceThree = 0, inside = 0;
  for (int v = 0; v < topo.numVertices(); ++v) {
    if (topo.isBoundaryVertex(v)) continue;
    ++inside;
    valenceThree += topo.valence(v) == 3;
  }
  EXPECT_GT(inside, 0);
  EXPECT_EQ(valenceThree, inside);
  EXPECT_EQ(topo.numComponents(), 1);
  EXPECT_EQ(topo.eulerCharacteristic(), 1);
}

TEST(DualMesh, DualOfAQuadGridIsTheGridOfFaceCentres) {
  const PolygonMesh grid = quadGrid(4, 3);
  const PolygonMesh dual = dualMesh(grid);
  EXPECT_EQ(dual.numFaces(), 3 * 2);
  EXPECT_EQ(dual.numVertices(), 4 * 3);
  for (const auto& face : dual.faces) {
    ASSERT_EQ(face.size(), 4u);
    EXPECT_GT(faceNormal(dual, face).z(), 0);
  }
  for (const auto& p : dual.vertices) {
    EXPECT_NEAR(p.x() - std::floor(p.x()), 0.5, 1e-12);
    EXPECT_NEAR(p.y() - std::floor(p.y()), 0.5, 1e-12);
  }
}

TEST(DualMesh, RefusesAMeshWithoutInteriorVertices) {
  PolygonMesh triangle;
  triangle.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  triangle.faces = {{0, 1, 2}};
  EXPECT_THROW(dualMesh(triangle, "one.obj"), InputError);
  EXPECT_THROW(dualMesh(quadGrid(1, 5), "strip.obj"), InputError);
}

} // namespace
} // namespace dupin
