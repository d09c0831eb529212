// dupin volume CAS.json --layers L (--thickness ... | --thickness-field FILE | --design FILE) -o OUTDIR
#include "cli/cli_common.h"

#include "cli/cas_quality_cli.h"

#include "cas/cas_json.h"
#include "common/error.h"
#include "common/expression.h"
#include "common/output_folder.h"
#include "common/units.h"
#include "mesh/mesh_topology.h"
#include "volume/design.h"
#include "volume/layer_solver.h"
#include "volume/volume_json.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

namespace dupin::cli {

namespace {
struct VolumeArgs {
  std::string input, outdir, fieldFile, designFile, units;
  int layers = 0;
  std::vector<double> thickness;
  double tolerance = 1e-10;
  bool force = false;
  double minThicknessRatio = kPinchRatio;
  double thicknessTolerance = kThicknessTolerance;
  CasQualityLimits limits;
};

/// Per-vertex numbers from a text file: N values (every layer) or N lines of L values.
} // namespace

CommandRunner registerVolume(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<VolumeArgs>();
  CLI::App* sub =
      app.add_subcommand("volume", "Extend a cyclidic CAS to a 3D cyclidic structure (layers of cyclidic cells)");
  sub->footer("Thickness (mesh units, measured as the chord |q_v - p_v| of each vertical arc):\n"
              "  --thickness 0.3            every layer 0.3 (exact constant-distance offsets)\n"
              "  --thickness 0.3,0.2,0.4    one value per layer\n"
              "  --thickness-field F.txt    per-vertex targets: N numbers, or N lines of L numbers\n"
              "  --design D.json            {\"layers\": [{\"thickness\": 0.3}, {\"thickness\": \"0.2 + 0.01*h\"},\n"
              "                              {\"min\": 0.2, \"max\": 0.4}, {\"thickness_field\": \"f.txt\"}]}\n"
              "  expressions may use x, y, z (vertex of the layer below), r = sqrt(x^2+y^2), h = z - min z,\n"
              "  k = layer - 1 (0 in layer 1; layers are numbered 1..L)\n"
              "Variable layers are solved so that every face stays circular (a constraint, checked to --tolerance);\n"
              "the thickness error is reported. Writes OUTDIR/volume.json (docs/volume-json.md).\n"
              "A CAS with arcs of 180 degrees or more or crossed/folded patches is refused first (exit 3, naming\n"
              "the CAS's edges and faces; --allow-long-arcs, --allow-folds relax it): no layer fixes it.");
  sub->add_option("input", args->input, "cas.json written by 'dupin cas'")->required();
  sub->add_option("-o,--output", args->outdir, "Output folder")->required();
  sub->add_option("--layers", args->layers, "Number of cell layers")->check(CLI::Range(1, 1000));
  auto* th = sub->add_option("--thickness", args->thickness, "Thickness per layer (one value, or one per layer)")
                 ->delimiter(',');
  auto* tf = sub->add_option("--thickness-field", args->fieldFile, "Per-vertex thickness targets (text file)");
  auto* de = sub->add_option("--design", args->designFile, "Design file with per-layer thickness descriptions");
  th->excludes(tf)->excludes(de);
  tf->excludes(de);
  sub->add_option("--tolerance", args->tolerance, "Required face circularity, relative to the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(1e-16, 1e-3));
  addForceOption(sub, args->force);
  addUnitsOption(sub, args->units);
  addMinThicknessRatioOption(sub, args->minThicknessRatio);
  addThicknessToleranceOption(sub, args->thicknessTolerance);
  addCasQualityOptions(sub, args->limits, false, false);
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    const LogFn log = terminalLogger(global);
    OutputFolder folder(args->outdir, "volume", args->force);
    const CyclidicCas cas = readCasJson(args->input);
    // The CAS is the base of every cell: a wild one is named as the cause, whatever the thickness.
    enforceCasQuality(measureCasQuality(cas), args->limits, "the cyclidic CAS of " + args->input,
                      QualityHintStyle::CommandLine, log, false);
    if (cas.metrics.numTornEdges > 0)
      throw ComputationError(args->input + ": " + std::to_string(cas.metrics.numTornEdges) +
                             " edges of this CAS are torn (worst: edge " + std::to_string(cas.metrics.worstTornEdge) +
                             ", written with --allow-torn-edges): the cells on either side would not meet; layers "
                             "need a CAS whose patches share their sides");
    const int n = cas.mesh.numVertices();
    std::vector<LayerWish> wishes;
    std::string units = args->units;
    if (!args->designFile.empty()) {
      const Design design = readDesign(args->designFile, false);
      if (units.empty()) units = design.units;
      wishes = parseLayerWishes(design.layersJson, args->designFile, design.folder, n);
      if (args->layers && args->layers != static_cast<int>(wishes.size()))
        throw InputError(args->designFile, "describes " + std::to_string(wishes.size()) + " layers but --layers is " +
                                               std::to_string(args->layers));
    } else if (!args->fieldFile.empty()) {
      const int L = args->layers ? args->layers : 1;
      for (auto& f : readThicknessField(args->fieldFile, n, L)) {
        LayerWish w;
        w.kind = LayerWish::Kind::Field;
        w.field = std::move(f);
        w.source = args->fieldFile;
        wishes.push_back(std::move(w));
      }
    } else if (!args->thickness.empty()) {
      const int L = args->layers ? args->layers : static_cast<int>(args->thickness.size());
      if (args->thickness.size() != 1 && static_cast<int>(args->thickness.size()) != L)
        throw InputError("--thickness", "needs one value or one per layer (" + std::to_string(L) + ")");
      for (int k = 0; k < L; ++k) {
        LayerWish w;
        w.source = "--thickness";
        w.value = args->thickness.size() == 1 ? args->thickness[0] : args->thickness[k];
        if (!(w.value > 0)) throw InputError("--thickness", "values must be positive");
        wishes.push_back(w);
      }
    } else {
      throw InputError("<arguments>", "give the thickness: --thickness, --thickness-field or --design");
    }
    StackOptions stack;
    stack.tolerance = args->tolerance;
    stack.units = units;
    stack.minThicknessRatio = args->minThicknessRatio;
    stack.thicknessTolerance = args->thicknessTolerance;
    stack.casSource = args->input;
    stack.log = log;
    std::vector<LayerReport> reports;
    VolumeStructure vol = buildLayeredStructure(cas, wishes, stack, &reports);
    nlohmann::json solveInfo = nlohmann::json::array();
    for (const auto& r : reports) solveInfo.push_back(r.toJson());
    const VolumeMetrics& m = vol.metrics;
    if (!global.quiet) {
      std::printf("3D cyclidic structure: %d layers, %d cells, %d vertices (diagonal %s)\n", m.numLayers, m.numCells,
                  m.numVertices, formatLength(m.diagonal, units).c_str());
      std::printf("  %-30s %s\n", "max face circularity", sci(m.maxFaceCircularity).c_str());
      std::printf("  %-30s %s\n", "max holonomy (all faces)", sci(m.maxHolonomy).c_str());
      std::printf("  %-30s %s\n", "max cell orthogonality error", sci(m.maxCellOrthogonalityError).c_str());
      std::printf("  %-30s %s\n", "max iso-curve circularity", sci(m.maxIsoCurveCircularity).c_str());
      std::printf("  %-30s min Jacobian / mean %s, thinnest inside / corners %s, vertical arcs turn <= %s deg\n",
                  "inside the cells", sci(m.minJacobianRatio).c_str(), sci(m.minThicknessRatio).c_str(),
                  sci(m.maxVerticalTurningDeg).c_str());
      std::printf("  %-30s %s (min cell %s)\n", "total volume", formatVolume(m.totalVolume, units).c_str(),
                  formatVolume(m.minCellVolume, units).c_str());
      std::printf("  %-30s max %s, rms %s\n", "thickness error", formatLength(m.maxThicknessError, units).c_str(),
                  formatLength(m.rmsThicknessError, units).c_str());
      for (int k = 0; k < m.numLayers; ++k)
        std::printf("  layer %-24d thickness %s .. %s\n", k + 1, formatLength(m.layerThicknessMin[k], units).c_str(),
                    formatLength(m.layerThicknessMax[k], units).c_str());
    }
    const std::string out = folder.finalPath("volume.json");
    writeVolumeJson(folder.staging() + "/volume.json", vol, args->input, solveInfo);
    folder.commit();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    say(global, "wrote " + out + " (" + sci(secs) + " s)");
    return kExitOk;
  };
}

} // namespace dupin::cli
