// Fuzz target: the PLY reader, readPly() in src/mesh/mesh_io.cpp.
#include "mesh_harness.h"

int dupinFuzzOne(const std::uint8_t* data, std::size_t size) {
  return dupin::fuzz::fuzzMeshReader(dupin::readPly, dupin::writePly, "fuzz.ply", data, size);
}
