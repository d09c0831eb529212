// Fuzz target: the design-file reader (parseJson() + designFromJson(), volume/design.cpp), then
// what `dupin shell` does next with an accepted design: generate the base if it is a recipe, parse
// the layer wishes and evaluate their thickness targets.
#include "fuzz_harness.h"

#include "common/error.h"
#include "common/json_file.h"
#include "mesh/circular_nets.h"
#include "volume/design.h"

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace {

/// Generated bases are capped so that one input stays fast (the limit of the generator itself is
/// far larger and checked by CircularNetSpec::validate()).
constexpr long long kMaxGeneratedVertices = 2000;

/// A layer that names a thickness field would make the harness read arbitrary files.
bool namesThicknessField(const nlohmann::json& layers) {
  for (const nlohmann::json& layer : layers)
    if (layer.is_object() && layer.contains("thickness_field")) return true;
  return false;
}

void checkDesign(const dupin::Design& design, const std::string& name) {
  using namespace dupin;
  DUPIN_FUZZ_REQUIRE(design.file == name);
  DUPIN_FUZZ_REQUIRE(design.meshPath.has_value() + design.generate.has_value() + design.surface.has_value() == 1);
  DUPIN_FUZZ_REQUIRE(design.layersJson.is_array() && !design.layersJson.empty());
  DUPIN_FUZZ_REQUIRE(design.casTolerance > 0 && design.casTolerance < 1);

  if (design.surface) {
    const NetworkOptions& network = design.surface->network;
    DUPIN_FUZZ_REQUIRE(network.spacing > 0 || (network.rows >= 1 && network.cols >= 1));
  }
  // Vertices the thickness targets are evaluated over: the generated base, or a few fixed points.
  std::vector<Eigen::Vector3d> below = {{0, 0, 0}, {1, 0, 0.5}, {0, 2, 1}, {-3, 1, 2}};
  if (design.generate) {
    const CircularNetSpec& spec = *design.generate;
    const long long vertices = (spec.m + 1LL) * (spec.closed ? spec.n : spec.n + 1LL);
    if (vertices <= kMaxGeneratedVertices) {
      // The reader validated the recipe: generating must not throw.
      const PolygonMesh mesh = generateCircularNet(spec);
      DUPIN_FUZZ_REQUIRE(mesh.numVertices() == vertices);
      for (const Eigen::Vector3d& p : mesh.vertices) DUPIN_FUZZ_REQUIRE(p.allFinite());
      below = mesh.vertices;
    }
  }
  if (namesThicknessField(design.layersJson)) return;
  try {
    const std::vector<LayerWish> wishes =
        parseLayerWishes(design.layersJson, name, design.folder, static_cast<int>(below.size()));
    DUPIN_FUZZ_REQUIRE(wishes.size() == design.layersJson.size());
    double zmin = INFINITY;
    for (const Eigen::Vector3d& p : below) zmin = std::min(zmin, p.z());
    for (std::size_t k = 0; k < wishes.size(); ++k) {
      const ThicknessTarget target = thicknessTargets(wishes[k], below, zmin, static_cast<int>(k));
      for (double t : target.target) DUPIN_FUZZ_REQUIRE(std::isfinite(t) && t > 0);
    }
  } catch (const InputError& e) {
    DUPIN_FUZZ_REQUIRE(e.file() == name);
  }
}

} // namespace

int dupinFuzzOne(const std::uint8_t* data, std::size_t size) {
  using namespace dupin;
  const std::string name = "fuzz/design.json";
  nlohmann::json doc;
  try {
    doc = parseJson(std::string_view(reinterpret_cast<const char*>(data), size), name);
  } catch (const InputError& e) {
    DUPIN_FUZZ_REQUIRE(e.file() == name);
    return 0;
  }
  // `dupin shell` requires a base, `dupin volume --design` does not.
  for (const bool requireBase : {true, false}) {
    try {
      checkDesign(designFromJson(doc, name, requireBase), name);
    } catch (const InputError& e) {
      DUPIN_FUZZ_REQUIRE(e.file() == name);
    }
  }
  return 0;
}
