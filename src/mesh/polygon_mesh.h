#pragma once
/// Polygon meshes (quad, hexagonal, triangular or mixed faces) and their file formats.
#include <Eigen/Core>

#include <iosfwd>
#include <string>
#include <vector>

namespace dupin {

/// A polygon mesh: vertex positions and faces as vertex-index lists (counter-clockwise when seen
/// from the side the normal points to). Units are the file's units; dupin never rescales.
struct PolygonMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<int>> faces;

  int numVertices() const { return static_cast<int>(vertices.size()); }
  int numFaces() const { return static_cast<int>(faces.size()); }
};

/// Requirements checked by validateMesh(). Defaults are what every dupin command needs.
struct MeshRequirements {
  int faceSize = 0;                   ///< required number of vertices per face; 0 = any (>= 3)
  bool manifold = true;               ///< every edge in at most two faces, vertex neighbourhoods are disks/half-disks
  bool allowIsolatedVertices = false; ///< vertices used by no face
  /// Edges shorter than this fraction of the median edge length are "zero-length" and refused.
  double minRelativeEdgeLength = 1e-9;
  /// Faces whose vector area is below this fraction of their longest edge squared are degenerate
  /// (collinear vertices, or folded so that the area cancels) and refused.
  double minRelativeFaceArea = 1e-9;
  bool allowCoincidentVertices = false; ///< two vertices at exactly the same position (an unwelded seam)
  bool allowDuplicateFaces = false;     ///< two faces with the same set of vertices
};

/// Throws InputError(file, reason) naming the first violated requirement: no faces, NaN/Inf
/// coordinates (with the vertex index), out-of-range or repeated indices in a face, faces of the
/// wrong size, zero-length edges, coincident vertices, zero-area faces, duplicate faces,
/// non-manifold edges or vertices, isolated vertices.
void validateMesh(const PolygonMesh& mesh, const MeshRequirements& req, const std::string& file);

/// Reads OBJ, OFF or PLY (ASCII or binary little/big endian), chosen by the file extension
/// (case-insensitive). Throws InputError naming the file and the problem (unreadable, unknown
/// extension, malformed line with its number, truncated data, absurd header counts, NaN/Inf,
/// indices out of range). Only structural checks are made here; call validateMesh() for the rest.
PolygonMesh readMesh(const std::string& path);

/// Writes OBJ, OFF or PLY (ASCII) by extension, with 17 significant digits so that a round trip
/// is exact. Written to a temporary name and renamed; throws OutputError.
void writeMesh(const std::string& path, const PolygonMesh& mesh);

/// Stream variants; `name` is used in error messages.
PolygonMesh readObj(std::istream& in, const std::string& name);
PolygonMesh readOff(std::istream& in, const std::string& name);
PolygonMesh readPly(std::istream& in, const std::string& name);
void writeObj(std::ostream& out, const PolygonMesh& mesh);
void writeOff(std::ostream& out, const PolygonMesh& mesh);
void writePly(std::ostream& out, const PolygonMesh& mesh);

/// Flips faces so that every interior edge is used once in each direction. Returns false (mesh
/// unchanged) if a component is not orientable. Orientation of each component follows its first face
/// (a flipped face keeps its first vertex). Components are connected through edges; edges shared by
/// more than two faces impose no constraint (validateMesh() refuses them). Throws InputError (empty
/// file name) for faces with fewer than 3 vertices or out-of-range indices.
bool orientFacesConsistently(PolygonMesh& mesh);

/// Bounding-box diagonal length (0 for an empty mesh).
double boundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points);

namespace detail {

/// Face sides grouped by undirected edge, in linear time (bucket sort on the smaller vertex), for
/// validateMesh(), orientFacesConsistently() and MeshTopology. Side s = faceStart[f] + i runs
/// faces[f][i] -> faces[f][(i + 1) % size]. Groups are ordered by (smaller vertex, larger vertex),
/// sides inside a group by side id. Precondition: every index is in [0, numVertices).
struct FaceSideGroups {
  std::vector<int> faceStart; ///< size numFaces + 1
  std::vector<int> sideFace, sideFrom, sideTo;
  std::vector<int> sides;      ///< side ids, the sides of one edge consecutive
  std::vector<int> groupStart; ///< group g is sides[groupStart[g] .. groupStart[g + 1]); size numGroups + 1

  int numGroups() const { return static_cast<int>(groupStart.size()) - 1; }
  int groupSize(int g) const { return groupStart[g + 1] - groupStart[g]; }
  /// "u-v" with u < v, for messages.
  std::string edgeName(int g) const;
};
FaceSideGroups groupFaceSidesByEdge(const PolygonMesh& mesh);

/// The first structural problem of the face lists (a face with fewer than 3 vertices, an index out
/// of range, with `refuseRepeated` a vertex used twice by one face), or an empty string.
std::string checkFaceIndices(const PolygonMesh& mesh, bool refuseRepeated);

} // namespace detail

} // namespace dupin
