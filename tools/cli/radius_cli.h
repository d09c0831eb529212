#pragma once
// The radius-repetition options of `dupin fit --type quad` (paper §3; docs/radius-repetition.md):
// the option block, the initialization hook, the spread gate and the outputs.
#include "cas/radius_repetition.h"
#include "common/log.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace dupin {
struct GeneralCas;
}

namespace dupin::cli {

struct RadiusArgs {
  std::string mode; ///< empty, "along" or "across"
  RadiusRepetitionOptions options;
  bool given() const { return !mode.empty(); }
};

/// --repeat-radius, --radius-groups, --radius-weight, --transverse-angle-weight, --max-radius-spread.
void addRadiusOptions(CLI::App* sub, RadiusArgs& args);
/// Checks the combination (quad, lattice start) and fills args.options.mode; throws InputError.
void checkRadiusOptions(RadiusArgs& args, const std::string& type, bool initMesh, CLI::App* sub);
/// The level-set initialization: uv rotated so that the lattice's e1 follows the level sets.
std::vector<Eigen::Vector2d> initializeRadiusLevelSets(const RadiusArgs& args, const PolygonMesh& surface,
                                                       const std::vector<Eigen::Vector2d>& uv, const LogFn& log);
/// The gate: a group spread above --max-radius-spread is refused (ComputationError, exit 3) naming
/// the worst group, unless `accept` (then a warning).
void enforceRadiusSpread(const RadiusArgs& args, const GeneralCas& cas, const std::string& input, bool accept,
                         const LogFn& log);
/// figure23.json columns.
void addRadiusColumns(nlohmann::json& row, const RadiusArgs& args, const GeneralCas& cas);
/// One summary line for the terminal.
std::string radiusSummary(const RadiusArgs& args, const GeneralCas& cas);

} // namespace dupin::cli
