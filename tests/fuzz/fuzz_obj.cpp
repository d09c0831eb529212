// Fuzz target: the OBJ reader, readObj() in src/mesh/mesh_io.cpp.
#include "mesh_harness.h"

int dupinFuzzOne(const std::uint8_t* data, std::size_t size) {
  return dupin::fuzz::fuzzMeshReader(dupin::readObj, dupin::writeObj, "fuzz.obj", data, size);
}
