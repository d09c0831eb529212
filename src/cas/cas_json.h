#pragma once
/// The cas.json file: a cyclidic CAS with its frames, arcs, exact patches and metrics.
/// Schema and conventions: docs/cas-json.md.
#include "cas/cyclidic_cas.h"

#include <nlohmann/json.hpp>

#include <string>

namespace dupin {

/// Current version of the cas.json format ("format": "dupin.cas").
constexpr int kCasJsonVersion = 1;

struct CasQuality;

/// The JSON document of a structure. `source` names the input file (informational). The metrics
/// include the quality measures: `quality` if given (e.g. measured against the reference surface
/// named `reference`), else measureCasQuality(cas) without a reference.
nlohmann::json casToJson(const CyclidicCas& cas, const std::string& source = "", const CasQuality* quality = nullptr,
                         const std::string& reference = "");

/// Writes cas.json atomically (temporary name, then rename). Throws OutputError.
void writeCasJson(const std::string& path, const CyclidicCas& cas, const std::string& source = "",
                  const CasQuality* quality = nullptr, const std::string& reference = "");

/// Reads a cas.json written by dupin and rebuilds the structure from its vertices, faces and
/// frames (patches and metrics recomputed; edge tangents checked against the frames). Throws
/// InputError naming the file and the bad key (missing, wrong type, wrong length, NaN, index out
/// of range, frames not orthonormal, a_vw not a frame axis).
CyclidicCas readCasJson(const std::string& path);
CyclidicCas casFromJson(const nlohmann::json& doc, const std::string& name);

} // namespace dupin
