// Fuzz target: the volume.json reader (parseJson() + volumeFromJson(), volume/volume_json.cpp).
#include "fuzz_harness.h"

#include "common/error.h"
#include "common/json_file.h"
#include "volume/volume_json.h"

#include <optional>
#include <string>
#include <string_view>

int dupinFuzzOne(const std::uint8_t* data, std::size_t size) {
  using namespace dupin;
  const std::string name = "fuzz/volume.json";
  std::optional<VolumeStructure> volume;
  try {
    volume = volumeFromJson(parseJson(std::string_view(reinterpret_cast<const char*>(data), size), name), name);
  } catch (const InputError& e) {
    DUPIN_FUZZ_REQUIRE(e.file() == name);
    return 0;
  }
  // An accepted structure is complete, and what dupin writes of it reads back to the same structure.
  const std::size_t layers = static_cast<std::size_t>(volume->numLayers) + 1;
  DUPIN_FUZZ_REQUIRE(volume->numLayers >= 1);
  DUPIN_FUZZ_REQUIRE(volume->vertices.size() == layers * volume->base.mesh.vertices.size());
  DUPIN_FUZZ_REQUIRE(volume->frames.size() == volume->vertices.size());
  const VolumeStructure again = volumeFromJson(volumeToJson(*volume), name); // an InputError here escapes
  DUPIN_FUZZ_REQUIRE(again.vertices == volume->vertices);
  DUPIN_FUZZ_REQUIRE(again.base.mesh.faces == volume->base.mesh.faces);
  DUPIN_FUZZ_REQUIRE(again.frames == volume->frames);
  return 0;
}
