// Fuzz target: the cas.json reader (parseJson() + casFromJson(), src/cas/cas_json.cpp).
#include "fuzz_harness.h"

#include "cas/cas_json.h"
#include "common/error.h"
#include "common/json_file.h"

#include <optional>
#include <string>
#include <string_view>

int dupinFuzzOne(const std::uint8_t* data, std::size_t size) {
  using namespace dupin;
  const std::string name = "fuzz/cas.json";
  std::optional<CyclidicCas> cas;
  try {
    cas = casFromJson(parseJson(std::string_view(reinterpret_cast<const char*>(data), size), name), name);
  } catch (const InputError& e) {
    DUPIN_FUZZ_REQUIRE(e.file() == name);
    return 0;
  }
  // An accepted structure is complete, and what dupin writes of it reads back to the same structure.
  DUPIN_FUZZ_REQUIRE(cas->frames.size() == cas->mesh.vertices.size());
  DUPIN_FUZZ_REQUIRE(cas->edges.size() == static_cast<std::size_t>(cas->metrics.numEdges));
  const CyclidicCas again = casFromJson(casToJson(*cas), name); // an InputError here escapes: a finding
  DUPIN_FUZZ_REQUIRE(again.mesh.vertices == cas->mesh.vertices);
  DUPIN_FUZZ_REQUIRE(again.mesh.faces == cas->mesh.faces);
  DUPIN_FUZZ_REQUIRE(again.frames == cas->frames);
  DUPIN_FUZZ_REQUIRE(again.labels == cas->labels);
  return 0;
}
