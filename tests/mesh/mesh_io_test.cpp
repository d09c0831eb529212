#include "mesh/polygon_mesh.h"

#include "common/error.h"
#include "support/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace dupin {
namespace {

namespace fs = std::filesystem;

using Reader = PolygonMesh (*)(std::istream&, const std::string&);
using Writer = void (*)(std::ostream&, const PolygonMesh&);

/// Coordinates that a naive writer would not round-trip, and faces of sizes 3 to 6.
PolygonMesh trickyMesh() {
  PolygonMesh mesh;
  mesh.vertices = {{0.1, 1.0 / 3.0, -0.0},
                   {M_PI, -2.0 / 3.0, 1e-300},
                   {std::numeric_limits<double>::denorm_min(), 1e300, -1.7976931348623157e308},
                   {123456789.123456789, -1e-7, 5e-324},
                   {2.0, 0.30000000000000004, 1.0 - 1e-16},
                   {-1.0, 7.0, 1e22},
                   {0.5, 0.25, -0.125}};
  mesh.faces = {{0, 1, 2}, {2, 1, 3, 4}, {4, 3, 5, 6, 0}, {0, 6, 5, 4, 3, 2}};
  return mesh;
}

/// True if both meshes have the same faces and bit-identical coordinates.
::testing::AssertionResult bitIdentical(const PolygonMesh& a, const PolygonMesh& b) {
  if (a.faces != b.faces) return ::testing::AssertionFailure() << "faces differ";
  if (a.vertices.size() != b.vertices.size()) return ::testing::AssertionFailure() << "vertex counts differ";
  for (size_t v = 0; v < a.vertices.size(); ++v) {
    if (std::memcmp(a.vertices[v].data(), b.vertices[v].data(), 3 * sizeof(double)) != 0) {
      return ::testing::AssertionFailure()
             << "vertex " << v << " differs: " << a.vertices[v].transpose() << " vs " << b.vertices[v].transpose();
    }
  }
  return ::testing::AssertionSuccess();
}

/// The message of the InputError that `read` throws, or a test failure if it throws none.
std::string inputError(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return {};
}

std::string readError(Reader reader, const std::string& text, const std::string& name) {
  return inputError([&] {
    std::istringstream in(text);
    reader(in, name);
  });
}

void expectContains(const std::string& text, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(text.find(part), std::string::npos) << "\"" << part << "\" not in: " << text;
  }
}

PolygonMesh readString(Reader reader, const std::string& text, const std::string& name = "mem") {
  std::istringstream in(text);
  return reader(in, name);
}

std::string writeString(Writer writer, const PolygonMesh& mesh) {
  std::ostringstream out;
  writer(out, mesh);
  return out.str();
}

/// Bytes of a binary PLY body in a chosen byte order.
class PlyBytes {
public:
  explicit PlyBytes(bool bigEndian) : bigEndian_(bigEndian) {}
  template <class T>
  PlyBytes& put(T value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    const std::uint16_t one = 1;
    const bool hostLittle = *reinterpret_cast<const unsigned char*>(&one) == 1;
    if (hostLittle == bigEndian_) std::reverse(bytes, bytes + sizeof(T));
    data_.append(reinterpret_cast<const char*>(bytes), sizeof(T));
    return *this;
  }
  const std::string& str() const { return data_; }

private:
  bool bigEndian_;
  std::string data_;
};

struct Format {
  const char* name;
  Reader read;
  Writer write;
};
const Format kFormats[] = {{"obj", readObj, writeObj}, {"off", readOff, writeOff}, {"ply", readPly, writePly}};

TEST(MeshIo, StreamRoundTripsAreBitExact) {
  const PolygonMesh mesh = trickyMesh();
  for (const Format& format : kFormats) {
    const std::string text = writeString(format.write, mesh);
    EXPECT_TRUE(bitIdentical(readString(format.read, text), mesh)) << format.name << ":\n" << text;
    // Writing what was read gives the same bytes again.
    EXPECT_EQ(writeString(format.write, readString(format.read, text)), text) << format.name;
  }
}

TEST(MeshIo, RandomBitPatternsRoundTripExactly) {
  test::Rng rng(424242);
  std::mt19937_64 bits(99);
  for (int trial = 0; trial < 10; ++trial) {
    PolygonMesh mesh;
    const int nv = rng.integer(3, 60);
    for (int v = 0; v < nv; ++v) {
      Eigen::Vector3d p;
      for (int c = 0; c < 3; ++c) {
        do {
          const std::uint64_t pattern = bits();
          std::memcpy(&p[c], &pattern, sizeof(double));
        } while (!std::isfinite(p[c]));
        if (rng.integer(0, 3) == 0) p[c] = rng.uniform(-10.0, 10.0); // ordinary values too
      }
      mesh.vertices.push_back(p);
    }
    for (int f = rng.integer(1, 30); f > 0; --f) {
      std::vector<int> face(rng.integer(3, 300)); // also faces too large for a uchar count
      for (int& v : face) v = rng.integer(0, nv - 1);
      mesh.faces.push_back(face);
    }
    for (const Format& format : kFormats) {
      EXPECT_TRUE(bitIdentical(readString(format.read, writeString(format.write, mesh)), mesh))
          << format.name << " trial " << trial;
    }
  }
}

TEST(MeshIo, FileRoundTripPicksFormatByExtension) {
  const PolygonMesh mesh = trickyMesh();
  const fs::path folder = fs::path(::testing::TempDir()) / "dupin_mesh_io_roundtrip";
  fs::remove_all(folder);
  fs::create_directories(folder);
  for (const char* name : {"m.obj", "m.OFF", "m.Ply"}) {
    const std::string path = (folder / name).string();
    writeMesh(path, mesh);
    EXPECT_TRUE(bitIdentical(readMesh(path), mesh)) << name;
  }
  std::ifstream ply(folder / "m.Ply");
  std::string firstLine;
  std::getline(ply, firstLine);
  EXPECT_EQ(firstLine, "ply");
  std::ifstream off(folder / "m.OFF");
  std::getline(off, firstLine);
  EXPECT_EQ(firstLine, "OFF");
  // Nothing but the three targets: the temporaries were renamed into place.
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 3);
  fs::remove_all(folder);
}

TEST(MeshIo, WriteMeshRefusesUnknownExtensionAndMissingFolder) {
  const fs::path folder = fs::path(::testing::TempDir());
  const std::string stl = (folder / "dupin_mesh_io.stl").string();
  EXPECT_THROW(writeMesh(stl, trickyMesh()), OutputError);
  EXPECT_FALSE(fs::exists(stl));
  EXPECT_THROW(writeMesh((folder / "no_such_dupin_folder" / "m.obj").string(), trickyMesh()), OutputError);
}

TEST(ReadObj, FaceTokenVariantsAndNegativeIndices) {
  const PolygonMesh mesh = readString(readObj, "# a comment\n"
                                               "mtllib x.mtl\n"
                                               "o thing\n"
                                               "v 0 0 0\n"
                                               "v 1 0 0 # trailing comment\n"
                                               "v 1 1 0 1.0\n" // optional w
                                               "vt 0 0\n"
                                               "vn 0 0 1\n"
                                               "v 0 1 0\n"
                                               "\n"
                                               "g group\r\n"
                                               "usemtl m\n"
                                               "s off\n"
                                               "f 1/1/1 2/1/1 3/1/1 4/1/1\r\n"
                                               "f 1//1 2//1 3//1\n"
                                               "f 1/1 3/1 4/1\n"
                                               "v 2 0 0\n"
                                               "v 2 1 0\n"
                                               "f -4 -2 -1 -3\n" // of 6 vertices: 3, 5, 6, 4 (1-based)
                                               "l 1 2\n"
                                               "f 1 2 5 6 3\n");
  ASSERT_EQ(mesh.numVertices(), 6);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3d(1, 1, 0));
  const std::vector<std::vector<int>> faces = {{0, 1, 2, 3}, {0, 1, 2}, {0, 2, 3}, {2, 4, 5, 3}, {0, 1, 4, 5, 2}};
  EXPECT_EQ(mesh.faces, faces);
}

TEST(ReadObj, ForwardReferencesAreResolvedAtTheEnd) {
  const PolygonMesh mesh = readString(readObj, "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(mesh.faces, (std::vector<std::vector<int>>{{0, 1, 2}}));
}

TEST(ReadObj, RefusesBadInputNamingFileAndProblem) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"", {"file is empty"}},
      {"# nothing\n\n", {"no vertices"}},
      {"f 1 2 3\n", {"no vertices"}},
      {"v 1 2\n", {"line 1", "vertex 0 needs 3 coordinates"}},
      {"v 0 0 0\nv 1 2 x\n", {"line 2", "malformed number \"x\""}},
      {"v 0 0 0\nv 1 2 3.4.5\n", {"line 2", "malformed number"}},
      {"v 0 0 0\nv 1 nan 0\n", {"line 2", "vertex 1 has a NaN coordinate"}},
      {"v 0 0 0\nv inf 0 0\n", {"line 2", "vertex 1 has an infinite coordinate"}},
      {"v 1e999 0 0\n", {"line 1", "vertex 0 has an infinite coordinate"}},
      {tri + "f 1 2 4\n", {"line 4", "face 0: vertex index 4 is out of range (the file has 3 vertices)"}},
      {tri + "f 1 2 3\nf 1 2\n", {"line 5", "face 1 has 2 vertices, at least 3 are required"}},
      {tri + "f 0 1 2\n", {"line 4", "vertex index 0 is invalid"}},
      {tri + "f -4 -1 -2\n", {"line 4", "relative vertex index -4 is out of range"}},
      {tri + "f 1/x 2 3\n", {"line 4", "malformed face vertex \"1/x\""}},
      {tri + "f 1.5 2 3\n", {"malformed face vertex"}},
      {tri + "f 1 2 99999999999999999999\n", {"malformed face vertex"}},
  };
  for (const auto& [text, parts] : cases) {
    std::vector<std::string> expected = parts;
    expected.push_back("bad.obj: ");
    expectContains(readError(readObj, text, "bad.obj"), expected);
  }
}

TEST(ReadOff, CommentsColoursAndVariants) {
  const PolygonMesh mesh = readString(readOff, "# comment\n"
                                               "OFF # header\n"
                                               "\n"
                                               "4 2 5\n"
                                               "0 0 0\n"
                                               "1 0 0 # a comment\n"
                                               "1 1 0\n"
                                               "# between\n"
                                               "0 1 0\n"
                                               "3 0 1 2 255 0 0\n" // colour after the indices
                                               "3 0 2 3\n");
  EXPECT_EQ(mesh.faces, (std::vector<std::vector<int>>{{0, 1, 2}, {0, 2, 3}}));
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3d(1, 1, 0));
  const PolygonMesh coloured =
      readString(readOff, "COFF 3 1 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n0 1 0 1 0 0 1\n3 2 1 0\n");
  EXPECT_EQ(coloured.faces, (std::vector<std::vector<int>>{{2, 1, 0}}));
  EXPECT_EQ(coloured.vertices[1], Eigen::Vector3d(1, 0, 0));
  const PolygonMesh normals = readString(readOff, "NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n");
  EXPECT_EQ(normals.numVertices(), 3);
}

TEST(ReadOff, RefusesBadInputNamingFileAndProblem) {
  const std::string head = "OFF\n3 1 0\n0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"", {"file is empty"}},
      {"# only comments\n", {"no vertices"}},
      {"PLY\n", {"line 1", "not an OFF file"}},
      {"4OFF\n3 1 0\n", {"unsupported OFF variant \"4OFF\""}},
      {"OFF BINARY\n", {"binary OFF is not supported"}},
      {"OFF\n", {"truncated", "counts"}},
      {"OFF\n3\n", {"line 2", "counts"}},
      {"OFF\n3 x 0\n", {"line 2", "malformed integer \"x\""}},
      {"OFF\n-3 1 0\n", {"negative"}},
      {"OFF\n0 0 0\n", {"no vertices"}},
      {"OFF\n1000000000 1 0\n0 0 0\n", {"absurd header counts", "1000000000 vertices"}},
      {"OFF\n99999999999999 1 0\n", {"absurd header counts"}},
      {"OFF\n4 0 0\n0.5 0.5 0.5\n0.25 0.25 0.25\n", {"truncated file: expected 4 vertices, found 2"}},
      {"OFF\n3 2 0\n0.0 0.0 0.0\n1.0 0.0 0.0\n0.0 1.0 0.0\n3 0 1 2\n", {"truncated file: expected 2 faces, found 1"}},
      {head + "3 0 1 3\n", {"line 6", "face 0: vertex index 3 is out of range"}},
      {head + "3 0 -1 2\n", {"line 6", "vertex index -1 is out of range"}},
      {head + "2 0 1   \n", {"line 6", "face 0 has 2 vertices, at least 3 are required"}},
      {head + "4 0 1 2\n", {"line 6", "face 0 declares 4 vertices but lists 3"}},
      {head + "3 0 1 z\n", {"line 6", "malformed integer \"z\""}},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 nan\n3 0 1 2\n", {"line 5", "vertex 2 has a NaN coordinate"}},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0.0 1.0\n3 0 1 2\n", {"line 5", "vertex 2 needs 3 coordinates"}},
  };
  for (const auto& [text, parts] : cases) {
    std::vector<std::string> expected = parts;
    expected.push_back("bad.off: ");
    expectContains(readError(readOff, text, "bad.off"), expected);
  }
}

TEST(ReadPly, AsciiWithExtraPropertiesAndElements) {
  const PolygonMesh mesh = readString(readPly, "ply\r\n"
                                               "format ascii 1.0\r\n"
                                               "comment made by hand\r\n"
                                               "obj_info nothing\r\n"
                                               "element vertex 4\r\n"
                                               "property uchar red\r\n"
                                               "property float x\r\n"
                                               "property float y\r\n"
                                               "property list uchar float junk\r\n"
                                               "property double z\r\n"
                                               "element face 2\r\n"
                                               "property int flags\r\n"
                                               "property list uchar int vertex_indices\r\n"
                                               "property float quality\r\n"
                                               "element edge 1\r\n"
                                               "property int vertex1\r\n"
                                               "property int vertex2\r\n"
                                               "end_header\r\n"
                                               "255 0 0 2 9 9 0\r\n"
                                               "1 1 0 0 0\r\n"
                                               "2 1 1 1 7.5 0.5\r\n"
                                               "3 0 1 0 0.25\r\n"
                                               "7 3 0 1 2 0.5\r\n"
                                               "7 3\n0 2\n3 0.5\n" // tokens may wrap lines
                                               "0 1\n");
  ASSERT_EQ(mesh.numVertices(), 4);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3d(1, 1, 0.5));
  EXPECT_EQ(mesh.vertices[3], Eigen::Vector3d(0, 1, 0.25));
  EXPECT_EQ(mesh.faces, (std::vector<std::vector<int>>{{0, 1, 2}, {0, 2, 3}}));
}

/// A binary PLY: float x y z, a skipped uchar and double per vertex; a face list and a skipped int.
std::string binaryPly(bool bigEndian, const char* countType, const char* indexType, const char* listName) {
  std::string header = std::string("ply\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\n"
                       "element vertex 4\n"
                       "property float x\nproperty uchar flag\nproperty float y\nproperty double weight\n"
                       "property float z\n"
                       "element face 2\n"
                       "property int tag\n"
                       "property list " +
                       countType + " " + indexType + " " + listName +
                       "\n"
                       "element material 1\nproperty list uchar uchar name\n"
                       "end_header\n";
  PlyBytes bytes(bigEndian);
  const float xyz[4][3] = {{0.f, 0.f, 0.f}, {1.5f, 0.f, -2.f}, {1.f, 1.f, 0.1f}, {0.f, 1.f, 3e-38f}};
  for (const auto& p : xyz) {
    bytes.put<float>(p[0]).put<std::uint8_t>(200).put<float>(p[1]).put<double>(-1.0).put<float>(p[2]);
  }
  const bool intCount = std::string(countType) == "int";
  const bool uintIndex = std::string(indexType) == "uint";
  const std::vector<std::vector<int>> faces = {{0, 1, 2, 3}, {3, 2, 1}};
  for (const auto& face : faces) {
    bytes.put<std::int32_t>(-7);
    if (intCount) {
      bytes.put<std::int32_t>(static_cast<std::int32_t>(face.size()));
    } else {
      bytes.put<std::uint8_t>(static_cast<std::uint8_t>(face.size()));
    }
    for (int v : face) {
      if (uintIndex) {
        bytes.put<std::uint32_t>(static_cast<std::uint32_t>(v));
      } else {
        bytes.put<std::int32_t>(v);
      }
    }
  }
  bytes.put<std::uint8_t>(3).put<std::uint8_t>('a').put<std::uint8_t>('b').put<std::uint8_t>('c');
  return header + bytes.str();
}

TEST(ReadPly, BinaryBothByteOrders) {
  for (bool bigEndian : {false, true}) {
    for (auto [countType, indexType, listName] :
         {std::tuple{"uchar", "int", "vertex_indices"}, std::tuple{"int", "uint", "vertex_index"}}) {
      const PolygonMesh mesh = readString(readPly, binaryPly(bigEndian, countType, indexType, listName));
      ASSERT_EQ(mesh.numVertices(), 4);
      EXPECT_EQ(mesh.vertices[1], Eigen::Vector3d(1.5, 0.0, -2.0));
      EXPECT_EQ(mesh.vertices[2], Eigen::Vector3d(1.0, 1.0, static_cast<double>(0.1f))); // float precision kept
      EXPECT_EQ(mesh.vertices[3].z(), static_cast<double>(3e-38f));
      EXPECT_EQ(mesh.faces, (std::vector<std::vector<int>>{{0, 1, 2, 3}, {3, 2, 1}}))
          << (bigEndian ? "big" : "little") << " endian, " << countType << " " << indexType;
    }
  }
}

TEST(ReadPly, BinaryDoubleCoordinatesAreExact) {
  const PolygonMesh tricky = trickyMesh();
  for (bool bigEndian : {false, true}) {
    std::string text = std::string("ply\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\nelement vertex " + std::to_string(tricky.numVertices()) +
                       "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                       std::to_string(tricky.numFaces()) + "\nproperty list uchar int vertex_indices\nend_header\n";
    PlyBytes bytes(bigEndian);
    for (const Eigen::Vector3d& p : tricky.vertices) bytes.put(p.x()).put(p.y()).put(p.z());
    for (const auto& face : tricky.faces) {
      bytes.put<std::uint8_t>(static_cast<std::uint8_t>(face.size()));
      for (int v : face) bytes.put<std::int32_t>(v);
    }
    EXPECT_TRUE(bitIdentical(readString(readPly, text + bytes.str()), tricky));
  }
}

TEST(ReadPly, RefusesBadInputNamingFileAndProblem) {
  const std::string ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string vertices = "0.5 0.5 0.5\n1.5 0.5 0.5\n0.5 1.5 0.5\n";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"", {"file is empty"}},
      {"plx\n", {"not a PLY file"}},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", {"no end_header"}},
      {"ply\nformat foo 1.0\nend_header\n", {"line 2", "unknown PLY format \"foo\""}},
      {"ply\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n",
       {"no format line"}},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", {"line 3", "property line before any element"}},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float33 x\nend_header\n",
       {"line 4", "unknown property type \"float33\""}},
      {"ply\nformat ascii 1.0\nelement vertex 1\nbanana\nend_header\n", {"line 4", "unknown PLY header keyword"}},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nend_header\n0 0\n0 0\n0 0\n",
       {"vertex element lacks x, y or z"}},
      {"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
       {"no vertices"}},
      {"ply\nformat ascii 1.0\nelement vertex -1\nend_header\n", {"line 3", "negative element count"}},
      {"ply\nformat ascii 1.0\nelement vertex 3000000000\nproperty float x\nend_header\n",
       {"line 3", "absurd header count"}},
      {"ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\nproperty float z\n"
       "end_header\n0 0 0\n",
       {"absurd header counts", "vertex 2000000000"}},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "end_header\n0.5 0.5 0.5\n1.5 0.5 0.5\n",
       {"line 9", "truncated data: the file ends in vertex 2 of 3"}},
      {ascii + "0.5 abc 0.5\n1.5 0.5 0.5\n0.5 1.5 0.5\n3 0 1 2\n", {"line 10", "malformed number \"abc\""}},
      {ascii + "0.5 nan 0.5\n1.5 0.5 0.5\n0.5 1.5 0.5\n3 0 1 2\n", {"line 10", "vertex 0 has a NaN coordinate"}},
      {ascii + vertices + "3 0 1 5\n", {"line 13", "face 0: vertex index 5 is out of range (the file has 3 vertices)"}},
      {ascii + vertices + "2 0 1    \n", {"line 13", "face 0 has 2 vertices, at least 3 are required"}},
      {ascii + vertices + "3 0 1 2.5\n", {"line 13", "malformed integer \"2.5\""}},
      {ascii + vertices + "200 0 1 2\n", {"truncated data: the file ends in face 0 of 1"}},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar float vertex_indices\nend_header\n" +
           vertices + "3 0 1 2\n",
       {"must be a list of integers"}},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty int flags\nend_header\n" +
           vertices + "3\n",
       {"face element has no vertex_indices"}},
  };
  for (const auto& [text, parts] : cases) {
    std::vector<std::string> expected = parts;
    expected.push_back("bad.ply: ");
    expectContains(readError(readPly, text, "bad.ply"), expected);
  }
}

TEST(ReadPly, RefusesBadBinaryData) {
  const std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\n"
                             "property list uchar int vertex_indices\nend_header\n";
  auto body = [](float nanAt1, std::uint8_t count, std::vector<std::int32_t> indices) {
    PlyBytes bytes(false);
    bytes.put(0.f).put(0.f).put(0.f).put(1.f).put(nanAt1).put(0.f).put(0.f).put(1.f).put(0.f).put(count);
    for (std::int32_t i : indices) bytes.put(i);
    return bytes.str();
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {header + body(0.f, 4, {0, 1, 2}), {"truncated data: the file ends in face 0 of 1", "byte"}},
      {header + body(0.f, 3, {0, 1, 7}), {"face 0: vertex index 7 is out of range (the file has 3 vertices)"}},
      {header + body(0.f, 3, {0, -1, 2}), {"vertex index -1 is out of range"}},
      {header + body(0.f, 2, {0, 1, 2}), {"face 0 has 2 vertices, at least 3 are required"}},
      {header + body(nan, 3, {0, 1, 2}), {"vertex 1 has a NaN coordinate"}},
      {header + body(0.f, 3, {0, 1, 2}).substr(0, 20), {"absurd header counts", "remaining 20 bytes"}},
  };
  for (const auto& [text, parts] : cases) {
    std::vector<std::string> expected = parts;
    expected.push_back("bad.ply: ");
    expectContains(readError(readPly, text, "bad.ply"), expected);
  }
  // A uint index beyond the int range is out of range, not wrapped around.
  const std::string uintHeader = "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n"
                                 "property float y\nproperty float z\nelement face 1\n"
                                 "property list uchar uint vertex_indices\nend_header\n";
  PlyBytes bytes(true);
  for (int i = 0; i < 9; ++i) bytes.put(0.f);
  bytes.put<std::uint8_t>(3).put<std::uint32_t>(0).put<std::uint32_t>(1).put<std::uint32_t>(4294967295u);
  expectContains(readError(readPly, uintHeader + bytes.str(), "big.ply"), {"big.ply: ", "4294967295 is out of range"});
}

TEST(ReadMesh, RefusesUnreadableFilesAndUnknownExtensions) {
  const fs::path folder = fs::path(::testing::TempDir()) / "dupin_mesh_io_errors";
  fs::remove_all(folder);
  fs::create_directories(folder / "folder.obj");
  const std::string missing = (folder / "missing.obj").string();
  expectContains(inputError([&] { readMesh(missing); }), {missing + ": ", "cannot open file"});
  expectContains(inputError([&] { readMesh((folder / "folder.obj").string()); }), {"folder.obj: ", "directory"});
  const std::string stl = (folder / "mesh.stl").string();
  std::ofstream(stl) << "solid x\n";
  expectContains(inputError([&] { readMesh(stl); }), {stl + ": ", "unknown mesh file extension \".stl\""});
  expectContains(inputError([&] { readMesh((folder / "mesh").string()); }), {"unknown mesh file extension"});
  const std::string empty = (folder / "empty.PLY").string();
  std::ofstream(empty).flush();
  expectContains(inputError([&] { readMesh(empty); }), {empty + ": ", "file is empty"});
  const std::string bad = (folder / "bad.off").string();
  std::ofstream(bad) << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n";
  expectContains(inputError([&] { readMesh(bad); }), {bad + ": line 6: ", "out of range"});
  fs::remove_all(folder);
}

/// Readers either refuse a file with an InputError or return a structurally sound mesh.
void expectSoundOrRefused(Reader reader, const std::string& text, const std::string& what) {
  PolygonMesh mesh;
  try {
    mesh = readString(reader, text, "fuzz");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("fuzz: ", 0), 0u) << e.what();
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": unexpected exception " << e.what();
    return;
  }
  ASSERT_GT(mesh.numVertices(), 0) << what;
  for (const Eigen::Vector3d& p : mesh.vertices) ASSERT_TRUE(p.allFinite()) << what;
  for (const auto& face : mesh.faces) {
    ASSERT_GE(face.size(), 3u) << what;
    for (int v : face) ASSERT_TRUE(v >= 0 && v < mesh.numVertices()) << what;
  }
}

TEST(MeshIo, MutatedFilesNeverCrashTheReaders) {
  const PolygonMesh mesh = trickyMesh();
  std::vector<std::pair<Reader, std::string>> seeds;
  for (const Format& format : kFormats) seeds.emplace_back(format.read, writeString(format.write, mesh));
  seeds.emplace_back(readPly, binaryPly(false, "uchar", "int", "vertex_indices"));
  seeds.emplace_back(readPly, binaryPly(true, "int", "uint", "vertex_index"));
  test::Rng rng(31337);
  const std::string alphabet = "0123456789 -+.e\n#/abcnfvOFplyx\r\t";
  for (size_t s = 0; s < seeds.size(); ++s) {
    const auto& [reader, original] = seeds[s];
    for (int trial = 0; trial < 400; ++trial) {
      std::string text = original;
      const int kind = rng.integer(0, 3);
      if (kind == 0) {
        text.resize(rng.integer(0, static_cast<int>(text.size())));
      } else {
        for (int k = rng.integer(1, 6); k > 0 && !text.empty(); --k) {
          const size_t at = rng.integer(0, static_cast<int>(text.size()) - 1);
          if (kind == 1) {
            text[at] = static_cast<char>(rng.integer(0, 255));
          } else if (kind == 2) {
            text.insert(at, 1, alphabet[rng.integer(0, static_cast<int>(alphabet.size()) - 1)]);
          } else {
            text.insert(at, std::string(rng.integer(1, 12), '9'));
          }
        }
      }
      expectSoundOrRefused(reader, text, "seed " + std::to_string(s) + " trial " + std::to_string(trial));
    }
  }
}

} // namespace
} // namespace dupin
