#pragma once
/// The interface of every fuzz target (docs/fuzzing.md). Each fuzz_<target>.cpp defines
/// dupinFuzzOne(); it is linked into the libFuzzer binary (libfuzzer_main.cpp, DUPIN_FUZZ=ON with
/// Clang) and into a plain replay program (replay_main.cpp) that ctest runs over the seed corpus
/// and the regression inputs of tests/fuzz/regressions/<target>/.
///
/// Contract checked by the harnesses: bad input ends in dupin::InputError naming the file; anything
/// else (a crash, another exception escaping, a sanitizer report, a leak, a huge allocation, a
/// property of an accepted input that does not hold) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

/// Feeds one input to the reader under test. Returns 0 (libFuzzer's convention).
int dupinFuzzOne(const std::uint8_t* data, std::size_t size);

namespace dupin::fuzz {

/// Reports a violated property of an accepted input and aborts, so that libFuzzer keeps the input.
[[noreturn]] inline void propertyFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: fuzz property failed: %s\n", file, line, condition);
  std::abort();
}

} // namespace dupin::fuzz

/// Checks a property that every accepted input must have; a violation is a finding.
#define DUPIN_FUZZ_REQUIRE(condition)                                                                                  \
  ((condition) ? static_cast<void>(0) : ::dupin::fuzz::propertyFailed(#condition, __FILE__, __LINE__))
