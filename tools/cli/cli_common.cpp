#include "cli/cli_common.h"

#include "common/error.h"
#include "common/format.h"
#include "common/units.h"

#include <cstdio>
#include <iostream>
#include <vector>

namespace dupin::cli {

LogFn terminalLogger(const GlobalOptions& options) {
  return [options](LogLevel level, const std::string& message) {
    if (level == LogLevel::Debug && !options.verbose) return;
    if (level == LogLevel::Info && options.quiet) return;
    const char* prefix = level == LogLevel::Warning ? "dupin: warning: " : "dupin: ";
    std::cerr << prefix << message << '\n';
  };
}

void addForceOption(CLI::App* sub, bool& force) {
  sub->add_flag("--force", force,
                "Write into an output folder that holds files dupin did not write (they are kept; dupin replaces "
                "only files of the same name and the files listed in its manifest .dupin-manifest.json)");
}

void addUnitsOption(CLI::App* sub, std::string& units) {
  sub->add_option("--units", units,
                  "Length unit of the coordinates, for printed lengths and the thickness checks (overrides the "
                  "design's \"units\")")
      ->check(CLI::IsMember(lengthUnits()));
}

void addMinThicknessRatioOption(CLI::App* sub, double& ratio) {
  sub->add_option("--min-thickness-ratio", ratio,
                  "Refuse a layer whose cells are thinner inside than this fraction of their corner thickness "
                  "(pinched cells); folded cells are always refused")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
}

void addThicknessToleranceOption(CLI::App* sub, double& tolerance) {
  sub->add_option("--thickness-tolerance", tolerance,
                  "Refuse a layer that misses its thickness wish by more than this fraction, at a vertex or "
                  "anywhere inside a cell (against the wish at the cell's corners)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
}

std::string sci(double x) {
  return formatShort(x);
}

void say(const GlobalOptions& options, const std::string& line) {
  if (!options.quiet) std::cout << line << '\n';
}

} // namespace dupin::cli
