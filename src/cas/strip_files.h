#pragma once
/// The files of `dupin strips` (docs/strips.md): strips.json (cones per edge, seam conics, pieces,
/// developments' measures) and strips_flat.svg (every strip developed into the plane). Written to a
/// temporary name and renamed; errors throw OutputError. strips.vtu: viz/strips_vtk.h.
#include "cas/strips.h"

#include <nlohmann/json.hpp>

#include <string>

namespace dupin {

/// Current version of strips.json ("format": "dupin.strips").
constexpr int kStripsJsonVersion = 1;

/// The JSON document (schema: docs/strips.md). `source` names the cas.json.
nlohmann::json stripsToJson(const StripModel& model, const std::string& source);
void writeStripsJson(const std::string& path, const StripModel& model, const std::string& source);

/// SVG of the developed strips (mesh units, y down), one below the other, each a group
/// id="strip-S" with: the flow-line arcs (`path class="flow"`, exact SVG arcs), the rulings at the
/// nodes (`line class="ruling"`), the seams (`polyline class="seam"`, the developed images of
/// uniform-parameter samples of the seam conic), a filled outline for display and a label "S<id>".
/// Coordinates with 17 significant digits (lengths checked to 1e-9).
void writeStripsSvg(const std::string& path, const StripModel& model);

} // namespace dupin
