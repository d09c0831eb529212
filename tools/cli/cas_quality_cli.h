#pragma once
/// The quality gate of a cyclidic CAS on the command line (src/cas/cas_quality.h): the options
/// that relax its limits and the rows of the summary tables. Used by `cas`, `fit --type cyclidic`,
/// `shell` and `volume`.
#include "cas/cas_quality.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace dupin::cli {

/// Adds --allow-long-arcs and --allow-folds and, if `withReference`, --max-turning,
/// --max-normal-deviation, --max-patch-distance; and, if `withAccept`, --accept (keep a CAS that
/// breaks any limit, with warnings). The defaults are CasQualityLimits'.
void addCasQualityOptions(CLI::App* sub, CasQualityLimits& limits, bool withReference, bool withAccept);

/// One row of a summary table: key, value, note.
struct TableRow {
  std::string key, value, note;
};

/// The quality rows of the summary table of a CAS (arcs, patches, and the reference measures if
/// the quality has them), judged against `limits` ("ok" or "OVER ..." in the note).
std::vector<TableRow> casQualityRows(const CasQuality& quality, const CasQualityLimits& limits);

} // namespace dupin::cli
