// Triangle meshes as reference surfaces: CGAL AABB trees of triangles (π) and of boundary
// segments (π∂). One of the two CGAL translation units of dupin_core (the other is
// curvature.cpp); compiled with -frounding-math (src/surface/CMakeLists.txt). Only
// Simple_cartesian<double> constructions are used: no exact predicates are needed for closest
// points, and the barycentric coordinates are computed here in our own vertex order.
#include "surface/reference_surface.h"

#include "common/error.h"
#include "common/format.h"
#include "mesh/vertex_normals.h"

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace dupin {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Segment = Kernel::Segment_3;
using TrianglePrimitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using TriangleTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, TrianglePrimitive>>;
using SegmentPrimitive = CGAL::AABB_segment_primitive<Kernel, std::vector<Segment>::const_iterator>;
using SegmentTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, SegmentPrimitive>>;

/// Triangles with |cross product| below this fraction of diagonal² have no usable plane and are
/// left out of the tree (their edges are covered by their neighbours or are isolated slivers).
constexpr double kDegenerateArea = 1e-20;

Point toPoint(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}
Eigen::Vector3d toEigen(const Point& p) {
  return {p.x(), p.y(), p.z()};
}

/// Barycentric coordinates of q (a point of the triangle's plane) w.r.t. (a, b, c), clamped to the
/// triangle.
Eigen::Vector3d barycentric(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c) {
  const Eigen::Vector3d e0 = b - a, e1 = c - a, r = q - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = r.dot(e0), d21 = r.dot(e1);
  const double denominator = d00 * d11 - d01 * d01;
  const double v = (d11 * d20 - d01 * d21) / denominator, w = (d00 * d21 - d01 * d20) / denominator;
  Eigen::Vector3d l(1 - v - w, v, w);
  l = l.cwiseMax(0.0);
  const double sum = l.sum();
  return sum > 0 ? Eigen::Vector3d(l / sum) : Eigen::Vector3d(1, 0, 0);
}

/// A boundary edge, directed with the surface on its left, with the unit tangents of the
/// boundary curve at its ends (the bisector of the adjacent segments where the loop is simple).
struct BoundarySegment {
  int from = -1, to = -1;
  Eigen::Vector3d tangentFrom, tangentTo;
};

class TriangleMeshSurface final : public ReferenceSurface {
public:
  TriangleMeshSurface(const PolygonMesh& mesh, const std::string& file);
  TriangleMeshSurface(const TriangleMeshSurface&) = delete; // the trees point into the vectors
  TriangleMeshSurface& operator=(const TriangleMeshSurface&) = delete;

  SurfacePoint closestPoint(const Eigen::Vector3d& x) const override;
  SurfacePoint closestPoint(const Eigen::Vector3d& x, const SurfacePoint& hint) const override;
  bool hasBoundary() const override { return !segments_.empty(); }
  BoundaryPoint closestBoundaryPoint(const Eigen::Vector3d& x) const override;
  double diagonal() const override { return diagonal_; }

private:
  void buildBoundary(const PolygonMesh& triangles);

  std::vector<Eigen::Vector3d> vertices_, vertexNormals_, faceNormals_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<Triangle> treeTriangles_;
  std::vector<int> treeTriangleIndex_; ///< triangle index of each tree triangle
  std::vector<int> treePosition_;      ///< tree triangle of each triangle, -1 for those without area
  SurfacePoint surfacePoint(const Point& point, int f) const;
  TriangleTree triangleTree_;
  std::vector<BoundarySegment> segments_;
  std::vector<Segment> treeSegments_;
  SegmentTree segmentTree_;
  double diagonal_ = 0;
};

TriangleMeshSurface::TriangleMeshSurface(const PolygonMesh& mesh, const std::string& file) {
  if (mesh.faces.empty()) throw InputError(file, "the mesh has no faces");
  if (const std::string problem = detail::checkFaceIndices(mesh, false); !problem.empty())
    throw InputError(file, problem);
  for (int v = 0; v < mesh.numVertices(); ++v)
    if (!mesh.vertices[v].allFinite())
      throw InputError(file, "vertex " + std::to_string(v) + " has a non-finite coordinate");

  // `all` keeps the triangle numbering of triangulateFaces() (SurfacePoint::face); `clean` drops
  // triangles with a repeated vertex (no area, and they would confuse the edge incidences) and is
  // used for orientation, normals and the boundary.
  PolygonMesh all = triangulateFaces(mesh), clean;
  clean.vertices = all.vertices;
  std::vector<int> cleanToAll;
  for (int f = 0; f < all.numFaces(); ++f) {
    const auto& t = all.faces[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    clean.faces.push_back(t);
    cleanToAll.push_back(f);
  }
  if (clean.faces.empty()) throw InputError(file, "every face is degenerate (repeated vertices)");
  orientFacesConsistently(clean); // leaves non-orientable meshes unchanged
  for (int f = 0; f < clean.numFaces(); ++f) all.faces[cleanToAll[f]] = clean.faces[f];

  std::vector<Eigen::Vector3d> used;
  std::vector<char> isUsed(clean.vertices.size(), 0);
  for (const auto& t : clean.faces)
    for (int v : t)
      if (!isUsed[v]) {
        isUsed[v] = 1;
        used.push_back(clean.vertices[v]);
      }
  diagonal_ = boundingBoxDiagonal(used);
  if (!(diagonal_ > 0) || !std::isfinite(diagonal_))
    throw InputError(file, "degenerate mesh: all vertices coincide or the extent overflows");

  vertices_ = all.vertices;
  vertexNormals_ = vertexNormals(clean);
  triangles_.reserve(all.faces.size());
  faceNormals_.reserve(all.faces.size());
  treePosition_.assign(all.faces.size(), -1);
  for (int f = 0; f < all.numFaces(); ++f) {
    const auto& t = all.faces[f];
    triangles_.push_back({t[0], t[1], t[2]});
    const Eigen::Vector3d& a = vertices_[t[0]];
    const Eigen::Vector3d cross = (vertices_[t[1]] - a).cross(vertices_[t[2]] - a);
    const double area2 = cross.norm();
    faceNormals_.push_back(area2 > 0 ? Eigen::Vector3d(cross / area2) : Eigen::Vector3d::Zero());
    if (area2 > kDegenerateArea * diagonal_ * diagonal_) {
      treeTriangles_.emplace_back(toPoint(a), toPoint(vertices_[t[1]]), toPoint(vertices_[t[2]]));
      treeTriangleIndex_.push_back(f);
      treePosition_[f] = static_cast<int>(treeTriangleIndex_.size()) - 1;
    }
  }
  if (treeTriangles_.empty()) throw InputError(file, "every triangle is degenerate (zero area)");
  triangleTree_.insert(treeTriangles_.begin(), treeTriangles_.end());
  triangleTree_.build();
  // Built now, not lazily at the first query, so that concurrent const queries are safe.
  triangleTree_.accelerate_distance_queries();
  buildBoundary(clean);
}

void TriangleMeshSurface::buildBoundary(const PolygonMesh& triangles) {
  // Edges used by exactly one face side; that side runs with the face on its left.
  const detail::FaceSideGroups groups = detail::groupFaceSidesByEdge(triangles);
  const double minLength = 1e-14 * diagonal_;
  for (int g = 0; g < groups.numGroups(); ++g) {
    if (groups.groupSize(g) != 1) continue;
    const int side = groups.sides[groups.groupStart[g]];
    BoundarySegment s;
    s.from = groups.sideFrom[side];
    s.to = groups.sideTo[side];
    const Eigen::Vector3d d = vertices_[s.to] - vertices_[s.from];
    if (d.norm() <= minLength) continue;
    s.tangentFrom = s.tangentTo = d.normalized();
    segments_.push_back(s);
  }
  if (segments_.empty()) return;

  // Where a boundary vertex has one incoming and one outgoing segment, both use the bisector.
  std::vector<int> incoming(vertices_.size(), -1), outgoing(vertices_.size(), -1);
  std::vector<int> inCount(vertices_.size(), 0), outCount(vertices_.size(), 0);
  for (int i = 0; i < static_cast<int>(segments_.size()); ++i) {
    incoming[segments_[i].to] = i;
    ++inCount[segments_[i].to];
    outgoing[segments_[i].from] = i;
    ++outCount[segments_[i].from];
  }
  std::vector<BoundarySegment> smoothed = segments_;
  for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
    if (inCount[v] != 1 || outCount[v] != 1) continue;
    const Eigen::Vector3d sum = segments_[incoming[v]].tangentTo + segments_[outgoing[v]].tangentFrom;
    if (sum.norm() < 1e-6) continue; // a cusp: keep the segment directions
    smoothed[incoming[v]].tangentTo = smoothed[outgoing[v]].tangentFrom = sum.normalized();
  }
  segments_ = std::move(smoothed);

  treeSegments_.reserve(segments_.size());
  for (const auto& s : segments_) treeSegments_.emplace_back(toPoint(vertices_[s.from]), toPoint(vertices_[s.to]));
  segmentTree_.insert(treeSegments_.begin(), treeSegments_.end());
  segmentTree_.build();
  segmentTree_.accelerate_distance_queries();
}

void requireFinite(const Eigen::Vector3d& x, const char* what) {
  if (!x.allFinite()) throw std::invalid_argument(std::string(what) + ": the query point is not finite");
}

SurfacePoint TriangleMeshSurface::surfacePoint(const Point& point, int f) const {
  const auto& t = triangles_[f];
  SurfacePoint result;
  result.point = toEigen(point);
  result.face = f;
  const Eigen::Vector3d l = barycentric(result.point, vertices_[t[0]], vertices_[t[1]], vertices_[t[2]]);
  const Eigen::Vector3d n = l[0] * vertexNormals_[t[0]] + l[1] * vertexNormals_[t[1]] + l[2] * vertexNormals_[t[2]];
  // Vertex normals can cancel (a fold, or a vertex shared by opposite sheets): fall back to the face.
  result.normal = n.norm() > 1e-6 ? Eigen::Vector3d(n.normalized()) : faceNormals_[f];
  return result;
}

SurfacePoint TriangleMeshSurface::closestPoint(const Eigen::Vector3d& x) const {
  requireFinite(x, "closestPoint");
  const auto [point, primitive] = triangleTree_.closest_point_and_primitive(toPoint(x));
  return surfacePoint(point, treeTriangleIndex_[primitive - treeTriangles_.begin()]);
}

SurfacePoint TriangleMeshSurface::closestPoint(const Eigen::Vector3d& x, const SurfacePoint& hint) const {
  if (hint.face < 0 || hint.face >= static_cast<int>(treePosition_.size()) || treePosition_[hint.face] < 0 ||
      !hint.point.allFinite())
    return closestPoint(x);
  requireFinite(x, "closestPoint");
  const auto start = std::make_pair(toPoint(hint.point), treeTriangles_.begin() + treePosition_[hint.face]);
  const auto [point, primitive] = triangleTree_.closest_point_and_primitive(toPoint(x), start);
  return surfacePoint(point, treeTriangleIndex_[primitive - treeTriangles_.begin()]);
}

BoundaryPoint TriangleMeshSurface::closestBoundaryPoint(const Eigen::Vector3d& x) const {
  if (!hasBoundary()) throw std::logic_error("closestBoundaryPoint: the reference surface has no boundary");
  requireFinite(x, "closestBoundaryPoint");
  const auto [point, primitive] = segmentTree_.closest_point_and_primitive(toPoint(x));
  const BoundarySegment& s = segments_[primitive - treeSegments_.begin()];
  BoundaryPoint result;
  result.point = toEigen(point);
  const Eigen::Vector3d a = vertices_[s.from], d = vertices_[s.to] - a;
  const double lambda = std::clamp((result.point - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  const Eigen::Vector3d t = (1 - lambda) * s.tangentFrom + lambda * s.tangentTo;
  result.tangent = t.norm() > 1e-6 ? Eigen::Vector3d(t.normalized()) : Eigen::Vector3d(d.normalized());
  return result;
}

// --- STL ---

/// Builds the mesh of an STL triangle soup, merging corners with identical coordinates and
/// dropping triangles that collapse to a segment or point.
class StlBuilder {
public:
  explicit StlBuilder(const std::string& name) : name_(name) {}
  void add(const std::array<Eigen::Vector3d, 3>& corners, const std::string& where) {
    std::vector<int> face;
    for (const auto& p : corners) {
      if (!p.allFinite()) throw InputError(name_, where + ": non-finite coordinate");
      const auto [it, inserted] = index_.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, mesh_.numVertices());
      if (inserted) mesh_.vertices.push_back(p);
      face.push_back(it->second);
    }
    if (face[0] != face[1] && face[1] != face[2] && face[0] != face[2]) mesh_.faces.push_back(std::move(face));
  }
  PolygonMesh take() { return std::move(mesh_); }

private:
  const std::string& name_;
  PolygonMesh mesh_;
  std::map<std::array<double, 3>, int> index_;
};

PolygonMesh readBinaryStl(const std::string& data, std::uint32_t count, const std::string& name) {
  StlBuilder builder(name);
  auto readFloat = [&](size_t offset) {
    const auto* b = reinterpret_cast<const unsigned char*>(data.data() + offset);
    const std::uint32_t bits = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
                               std::uint32_t(b[3]) << 24; // little endian
    float x;
    std::memcpy(&x, &bits, sizeof x);
    return static_cast<double>(x);
  };
  for (std::uint32_t i = 0; i < count; ++i) {
    const size_t base = 84 + 50 * static_cast<size_t>(i) + 12; // after the facet normal
    std::array<Eigen::Vector3d, 3> corners;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) corners[c][k] = readFloat(base + 12 * c + 4 * k);
    builder.add(corners, "facet " + std::to_string(i));
  }
  return builder.take();
}

PolygonMesh readAsciiStl(const std::string& data, const std::string& name) {
  StlBuilder builder(name);
  std::istringstream lines(data);
  std::string line;
  int lineNumber = 0, corners = 0;
  bool inFacet = false;
  std::array<Eigen::Vector3d, 3> triangle;
  auto fail = [&](const std::string& reason) {
    throw InputError(name, "line " + std::to_string(lineNumber) + ": " + reason);
  };
  while (std::getline(lines, line)) {
    ++lineNumber;
    std::istringstream words(line);
    std::string keyword;
    if (!(words >> keyword)) continue;
    keyword = lowerCase(keyword);
    if (keyword == "solid" || keyword == "endsolid" || keyword == "outer" || keyword == "endloop") {
      if ((keyword == "outer" || keyword == "endloop") && !inFacet) fail("'" + keyword + "' outside a facet");
    } else if (keyword == "facet") {
      if (inFacet) fail("'facet' before 'endfacet'");
      inFacet = true;
      corners = 0;
    } else if (keyword == "vertex") {
      if (!inFacet) fail("'vertex' outside a facet");
      if (corners == 3) fail("a facet with more than 3 vertices");
      for (int k = 0; k < 3; ++k) {
        std::string token;
        if (!(words >> token)) fail("a vertex needs 3 coordinates");
        const char* first = token.data() + (token[0] == '+' ? 1 : 0);
        const char* last = token.data() + token.size();
        double& x = triangle[corners][k];
        const auto [end, ec] = std::from_chars(first, last, x);
        if (end != last || (ec != std::errc() && ec != std::errc::result_out_of_range))
          fail("malformed number '" + token.substr(0, 40) + "'");
        if (ec == std::errc::result_out_of_range) x = std::strtod(first, nullptr); // ±inf (refused) or subnormal
      }
      ++corners;
    } else if (keyword == "endfacet") {
      if (!inFacet) fail("'endfacet' outside a facet");
      if (corners != 3) fail("a facet with " + std::to_string(corners) + " vertices, 3 are required");
      builder.add(triangle, "line " + std::to_string(lineNumber));
      inFacet = false;
    } else {
      fail("unexpected '" + keyword.substr(0, 40) + "'");
    }
  }
  if (inFacet) throw InputError(name, "truncated: the last facet has no 'endfacet'");
  return builder.take();
}

} // namespace

PolygonMesh triangulateFaces(const PolygonMesh& mesh, std::vector<int>* sourceFace) {
  if (const std::string problem = detail::checkFaceIndices(mesh, false); !problem.empty())
    throw InputError("", problem);
  PolygonMesh out;
  out.vertices = mesh.vertices;
  if (sourceFace) sourceFace->clear();
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const auto& face = mesh.faces[f];
    for (size_t i = 1; i + 1 < face.size(); ++i) {
      out.faces.push_back({face[0], face[i], face[i + 1]});
      if (sourceFace) sourceFace->push_back(f);
    }
  }
  return out;
}

PolygonMesh readStl(std::istream& in, const std::string& name) {
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(name, "read error");
  if (data.size() >= 84) {
    const auto* b = reinterpret_cast<const unsigned char*>(data.data() + 80);
    const std::uint32_t count =
        std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
    if (84 + 50 * static_cast<std::uint64_t>(count) == data.size()) return readBinaryStl(data, count, name);
  }
  // Some binary files start with "solid" too, but binary data nearly always has zero bytes.
  const size_t start = data.find_first_not_of(" \t\r\n");
  if (start != std::string::npos && lowerCase(std::string_view(data).substr(start, 5)) == "solid" &&
      data.find('\0') == std::string::npos)
    return readAsciiStl(data, name);
  if (data.size() < 84) throw InputError(name, "not an STL file: too short for binary STL and no 'solid' keyword");
  throw InputError(name, "binary STL of " + std::to_string(data.size()) +
                             " bytes does not match its facet count (truncated or not STL)");
}

std::unique_ptr<ReferenceSurface> ReferenceSurface::fromMesh(const PolygonMesh& mesh, const std::string& file) {
  return std::make_unique<TriangleMeshSurface>(mesh, file);
}

PolygonMesh readSurfaceMesh(const std::string& path) {
  if (lowerCase(std::filesystem::path(path).extension().string()) != ".stl") return readMesh(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file");
  return readStl(in, path);
}

std::unique_ptr<ReferenceSurface> ReferenceSurface::read(const std::string& path) {
  return fromMesh(readSurfaceMesh(path), path);
}

} // namespace dupin
