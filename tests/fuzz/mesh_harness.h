#pragma once
/// The mesh-reader harness shared by the OBJ, OFF and PLY fuzz targets: read, then check what the
/// reader promises of an accepted file and what `dupin cas` does next with it.
#include "fuzz_harness.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"

#include <sstream>
#include <string>

namespace dupin::fuzz {

using MeshReader = PolygonMesh (*)(std::istream&, const std::string&);
using MeshWriter = void (*)(std::ostream&, const PolygonMesh&);

/// Reads `data` with `read`; an accepted mesh must have finite vertices and faces of at least 3
/// in-range indices, must survive an exact round trip through `write`, and validateMesh() and
/// MeshTopology must either accept it or throw InputError.
inline int fuzzMeshReader(MeshReader read, MeshWriter write, const std::string& name, const std::uint8_t* data,
                          std::size_t size) {
  PolygonMesh mesh;
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    mesh = read(in, name);
  } catch (const InputError& e) {
    DUPIN_FUZZ_REQUIRE(e.file() == name);
    return 0;
  }
  DUPIN_FUZZ_REQUIRE(!mesh.vertices.empty());
  for (const Eigen::Vector3d& p : mesh.vertices) DUPIN_FUZZ_REQUIRE(p.allFinite());
  for (const std::vector<int>& face : mesh.faces) {
    DUPIN_FUZZ_REQUIRE(face.size() >= 3);
    for (int v : face) DUPIN_FUZZ_REQUIRE(v >= 0 && v < mesh.numVertices());
  }

  // The writers print 17 significant digits: reading the output back gives the same mesh exactly.
  std::ostringstream out;
  write(out, mesh);
  std::istringstream back(out.str());
  const PolygonMesh again = read(back, name); // an InputError here escapes: a finding
  DUPIN_FUZZ_REQUIRE(again.vertices == mesh.vertices);
  DUPIN_FUZZ_REQUIRE(again.faces == mesh.faces);

  try {
    validateMesh(mesh, MeshRequirements{}, name);
    const MeshTopology topology(mesh, name);
    DUPIN_FUZZ_REQUIRE(topology.numEdges() > 0);
    PolygonMesh oriented = mesh;
    orientFacesConsistently(oriented);
    DUPIN_FUZZ_REQUIRE(oriented.faces.size() == mesh.faces.size());
  } catch (const InputError& e) {
    DUPIN_FUZZ_REQUIRE(e.file() == name);
  }
  return 0;
}

} // namespace dupin::fuzz
