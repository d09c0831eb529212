#pragma once
/// The files of `dupin panels` (docs/panels.md): panels.obj (the flat faces at the exact vertex
/// positions), panels.json (every panel's measures and its place on the sheet) and panels.svg (the
/// cutting sheet). Every file is written to a temporary name and renamed; errors throw OutputError.
#include "cas/panels.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace dupin {

/// Current version of panels.json ("format": "dupin.panels").
constexpr int kPanelsJsonVersion = 1;

/// What panels.json records besides the panels.
struct PanelsFileInfo {
  std::string source;        ///< the cas.json or volume.json the panels came from
  std::string structure;     ///< "cas" or "volume"
  std::string units;         ///< length unit of the coordinates, "" if unknown
  double maxPlanarity = 0.0; ///< the accepted limit (relative)
  PanelOptions options;
};

/// The JSON document (schema: docs/panels.md). Panel i of `panels` is polygon i of panels.obj and
/// placement i of `sheet`.
nlohmann::json panelsToJson(const std::vector<Panel>& panels, const PanelSummary& summary, const PanelSheet& sheet,
                            const PanelsFileInfo& info);
void writePanelsJson(const std::string& path, const std::vector<Panel>& panels, const PanelSummary& summary,
                     const PanelSheet& sheet, const PanelsFileInfo& info);

/// Wavefront OBJ: the vertices the panels use (17 significant digits, exact), one polygon per panel in
/// the order of `panels` with its corners in face order, a group per vertex layer ("g layer_K").
void writePanelsObj(const std::string& path, const std::vector<Panel>& panels);

/// SVG cutting sheet in mesh units (viewBox); with `units` (m, cm, mm, km, ft, in) its width and
/// height are physical, so that it prints at 1:1. Per panel a group id="panel-L<layer>-F<face>" with
/// its outline (polygon), its label panelLabel() at the outline's centroid, and a title listing its
/// edge lengths and diagonals; a heading per vertex layer.
void writePanelsSvg(const std::string& path, const std::vector<Panel>& panels, const PanelSheet& sheet,
                    const std::string& units = "");

} // namespace dupin
