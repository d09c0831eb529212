// The libFuzzer entry point of every fuzz target; the harness is in fuzz_<target>.cpp.
#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return dupinFuzzOne(data, size);
}
