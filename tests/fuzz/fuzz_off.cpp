// Fuzz target: the OFF reader, readOff() in src/mesh/mesh_io.cpp.
#include "mesh_harness.h"

int dupinFuzzOne(const std::uint8_t* data, std::size_t size) {
  return dupin::fuzz::fuzzMeshReader(dupin::readOff, dupin::writeOff, "fuzz.off", data, size);
}
