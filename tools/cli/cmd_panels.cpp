// dupin panels CAS.json|volume.json -o OUTDIR: planar glass panels of a cyclidic structure.
#include "cli/cli_common.h"

#include "cas/cas_json.h"
#include "cas/panel_files.h"
#include "cas/panels.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/output_folder.h"
#include "common/units.h"
#include "volume/volume_json.h"
#include "volume/volume_panels.h"

#include <chrono>
#include <cstdio>

namespace dupin::cli {

namespace {
struct PanelsArgs {
  std::string input, outdir, units;
  double maxPlanarity = 1e-9;
  bool allowCrossed = false;
  int samples = 16;
  double margin = 0.0, sheetWidth = 0.0;
  bool force = false;
};

struct StructurePanels {
  std::vector<Panel> panels;
  double diagonal = 0.0; ///< of the structure's vertices
  std::string structure; ///< "cas" or "volume"
};

/// The panels of the structure in `path`: a cas.json (one layer) or a volume.json (every vertex layer).
StructurePanels readPanels(const std::string& path, const PanelOptions& options) {
  const nlohmann::json doc = readJsonFile(path);
  if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string())
    throw InputError(path, "not a cas.json or volume.json written by dupin (no \"format\" key)");
  const std::string format = doc["format"].get<std::string>();
  if (format == "dupin.volume") {
    const VolumeStructure volume = volumeFromJson(doc, path);
    return {volumePanels(volume, options), boundingBoxDiagonal(volume.vertices), "volume"};
  }
  if (format == "dupin.cas") {
    if (doc.contains("kind") && doc["kind"] == "general")
      throw InputError(path, "a general CAS (dupin fit --type quad|hex|tri) has no planar panels (its faces are not "
                             "circular); panels need a cyclidic CAS (dupin cas, dupin fit --type cyclidic) or a "
                             "volume.json");
    const CyclidicCas cas = casFromJson(doc, path);
    return {casPanels(cas, options), boundingBoxDiagonal(cas.mesh.vertices), "cas"};
  }
  throw InputError(path, "format \"" + format + "\" is neither \"dupin.cas\" nor \"dupin.volume\"");
}
} // namespace

CommandRunner registerPanels(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<PanelsArgs>();
  CLI::App* sub = app.add_subcommand("panels", "Planar glass panels of a cyclidic CAS or 3D structure, with a "
                                               "cutting sheet");
  sub->footer(
      "The four vertices of every face of a cyclidic CAS are concyclic, hence coplanar: each cyclide patch\n"
      "can be glazed with the flat quad through its corners. From a volume.json: one panel per face and\n"
      "vertex layer (layer 0 = the CAS, layer k = the top of cell layer k). Writes into OUTDIR:\n"
      "  panels.obj   one planar polygon per panel at the exact vertex positions (a group per layer)\n"
      "  panels.json  per panel: layer, face, vertices, plane normal, planarity, edge lengths, diagonals,\n"
      "               area, circumradius, gap and sag to the patch, flat outline; summary maxima\n"
      "  panels.svg   cutting sheet: every panel rotated into its plane (lengths kept), packed in rows\n"
      "               without overlaps, labelled L<layer> F<face>, seen from the normals' side\n"
      "gap = the largest distance from a point of the cyclide patch to its panel (sampled on an\n"
      "(n+1) x (n+1) grid of the patch, --samples n, then refined); sag = the largest height of the\n"
      "patch over the panel's plane (docs/panels.md).\n"
      "A panel whose corners are further than --max-planarity of the bounding-box diagonal from their\n"
      "best-fit plane (a general CAS, an edited file) or whose outline crosses itself is refused: exit 3,\n"
      "naming the worst panels, nothing written. With --units the SVG's width and height are physical\n"
      "(it prints at 1:1).\n"
      "Example: dupin generate dome -o dome.obj && dupin cas dome.obj -o out && dupin panels out/cas.json -o out");
  sub->add_option("input", args->input, "cas.json (dupin cas) or volume.json (dupin volume, dupin shell)")->required();
  sub->add_option("-o,--output", args->outdir, "Output folder (created if missing)")->required();
  sub->add_option("--max-planarity", args->maxPlanarity,
                  "Largest accepted distance of a panel corner from the panel's plane, relative to the "
                  "bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_flag("--allow-crossed", args->allowCrossed,
                "Write panels whose outline crosses itself (corners not in convex position) instead of refusing");
  sub->add_option("--samples", args->samples, "Patch samples per side for the gap (an (n+1) x (n+1) grid)")
      ->capture_default_str()
      ->check(CLI::Range(1, 512));
  sub->add_option("--margin", args->margin,
                  "Space between panels on the sheet, mesh units (default: 4% of the "
                  "median longest panel edge)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--sheet-width", args->sheetWidth, "Width of the cutting sheet, mesh units (default: about square)")
      ->check(CLI::PositiveNumber);
  addUnitsOption(sub, args->units);
  addForceOption(sub, args->force);
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    OutputFolder folder(args->outdir, "panels", args->force); // fail early, before the work
    PanelOptions options;
    options.samplesPerSide = args->samples;
    const StructurePanels read = readPanels(args->input, options);
    const std::vector<Panel>& panels = read.panels;
    const PanelSummary summary = summarizePanels(panels, read.diagonal);
    if (!global.quiet) {
      std::printf("%d panels in %d layer%s (from a %s.json; bounding-box diagonal %s)\n", summary.numPanels,
                  summary.numLayers, summary.numLayers == 1 ? "" : "s", read.structure.c_str(),
                  formatLength(summary.diagonal, args->units).c_str());
      auto ref = [&](int i) { return i < 0 ? std::string("-") : panelLabel(panels[i]); };
      std::printf("  %-26s %-12s %s\n", "max planarity", sci(summary.maxPlanarity).c_str(),
                  ("of the diagonal (" + ref(summary.worstPlanarityPanel) + ", limit " + sci(args->maxPlanarity) + ")")
                      .c_str());
      std::printf("  %-26s %-12s %s\n", "max gap to the patch", formatLength(summary.maxGap, args->units).c_str(),
                  (sci(summary.diagonal > 0 ? summary.maxGap / summary.diagonal : 0.0) + " of the diagonal (" +
                   ref(summary.worstGapPanel) + "); max sag " + formatLength(summary.maxSag, args->units))
                      .c_str());
      std::printf("  %-26s %s .. %s\n", "edge lengths", formatLength(summary.minEdge, args->units).c_str(),
                  formatLength(summary.maxEdge, args->units).c_str());
      const std::string squared = args->units.empty() ? " (square model units)" : " " + args->units + "^2";
      std::printf("  %-26s %s .. %s, total %s%s\n", "areas", sci(summary.minArea).c_str(), sci(summary.maxArea).c_str(),
                  sci(summary.totalArea).c_str(), squared.c_str());
      std::printf("  %-26s %s\n", "max circumradius", formatLength(summary.maxCircumradius, args->units).c_str());
    }
    refuseBadPanels(panels, args->maxPlanarity, args->allowCrossed, args->input);
    if (summary.numCrossed > 0)
      logMessage(terminalLogger(global), LogLevel::Warning,
                 std::to_string(summary.numCrossed) + " panels cross themselves; written anyway (--allow-crossed)");
    PanelSheetOptions sheetOptions;
    sheetOptions.margin = args->margin;
    sheetOptions.width = args->sheetWidth;
    const PanelSheet sheet = layoutPanelSheet(panels, sheetOptions);
    PanelsFileInfo info;
    info.source = args->input;
    info.structure = read.structure;
    info.units = args->units;
    info.maxPlanarity = args->maxPlanarity;
    info.options = options;
    const std::string& dir = folder.staging();
    writePanelsObj(dir + "/panels.obj", panels);
    writePanelsJson(dir + "/panels.json", panels, summary, sheet, info);
    writePanelsSvg(dir + "/panels.svg", panels, sheet, args->units);
    const std::vector<std::string> written = folder.commit();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& f : written) say(global, "wrote " + f);
    say(global, "done in " + sci(secs) + " s");
    return kExitOk;
  };
}

} // namespace dupin::cli
