// dupin shell DESIGN.json -o OUTDIR: the main job. Design -> cyclidic CAS -> 3D cyclidic structure
// -> exports, with a progress display and a closing summary.
#include "cli/cas_quality_cli.h"
#include "cli/cli_common.h"
#include "cli/shell_outputs.h"

#include "cas/cas_json.h"
#include "cas/circularize.h"
#include "cas/cyclidic_fit.h"
#include "common/error.h"
#include "common/output_folder.h"
#include "common/units.h"
#include "mesh/circular_nets.h"
#include "mesh/polygon_mesh.h"
#include "surface/curvature_network.h"
#include "surface/reference_surface.h"
#include "viz/cas_vtk.h"
#include "volume/design.h"
#include "volume/volume_json.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

namespace dupin::cli {

namespace {
struct ShellArgs {
  std::string design, outdir, units;
  double voxel = 0.0;
  int subdivide = -1;
  bool noVdb = false, noTets = false, noPng = false, noStep = false, force = false;
  bool isosurfaces = false;
  double minThicknessRatio = kPinchRatio;
  double thicknessTolerance = kThicknessTolerance;
};

/// Stage timer printing "[k/n] what ... s".
class Stages {
public:
  Stages(const GlobalOptions& g, int total) : g_(g), total_(total) {}
  void begin(const std::string& what) {
    what_ = what;
    ++index_;
    t0_ = std::chrono::steady_clock::now();
    if (!g_.quiet) {
      std::printf("[%d/%d] %s ...\n", index_, total_, what.c_str());
      std::fflush(stdout);
    }
  }
  void end(const std::string& note = "") {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    times_.emplace_back(what_, s);
    if (!g_.quiet && !note.empty()) std::printf("      %s\n", note.c_str());
  }
  const std::vector<std::pair<std::string, double>>& times() const { return times_; }

private:
  const GlobalOptions& g_;
  int total_, index_ = 0;
  std::string what_;
  std::chrono::steady_clock::time_point t0_;
  std::vector<std::pair<std::string, double>> times_;
};
} // namespace

CommandRunner registerShell(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ShellArgs>();
  CLI::App* sub = app.add_subcommand("shell", "The main job: a multilayer cyclidic shell from a design file");
  sub->footer("Pipeline: base circular mesh (a file, a generate recipe, or a reference surface -> cyclidic\n"
              "fit as dupin fit --type cyclidic) -> cyclidic CAS -> layers (3D cyclidic structure) -> outputs.\n"
              "The design file is documented in docs/design-json.md; examples: data/designs/default.json\n"
              "(make demo), data/designs/hypar.json (from a surface). Rendering needs a display: xvfb-run -a.\n"
              "paraview --script=OUTDIR/open_in_paraview.py opens the results in a ready view (README).");
  sub->add_option("design", args->design, "Design file (JSON)")->required()->check(CLI::ExistingFile);
  sub->add_option("-o,--output", args->outdir, "Output folder")->required();
  sub->add_option("--voxel", args->voxel, "Voxel size of the level sets (mesh units; overrides the design)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--subdivide", args->subdivide,
                  "Also write cells_linear.vtu: every cell as k^3 linear hexahedra (overrides the design; 0 = no)")
      ->check(CLI::Range(0, 16));
  CLI::Option* noVdb = sub->add_flag("--no-vdb", args->noVdb, "Skip the OpenVDB level sets");
  CLI::Option* iso = sub->add_flag("--isosurfaces", args->isosurfaces,
                                   "Also write isosurface_shell.vtp, isosurface_layer_K.vtp: the zero isosurface of "
                                   "each level set (ParaView 5.11 has no VDB reader)");
  iso->excludes(noVdb);
  sub->add_flag("--no-tets", args->noTets, "Skip the TetGen mesh");
  sub->add_flag("--no-png", args->noPng, "Skip the picture");
  sub->add_flag("--no-step", args->noStep, "Skip shell.step (outputs.step)");
  addForceOption(sub, args->force);
  addUnitsOption(sub, args->units);
  addMinThicknessRatioOption(sub, args->minThicknessRatio);
  addThicknessToleranceOption(sub, args->thicknessTolerance);
  return [args, &global]() {
    const auto start = std::chrono::steady_clock::now();
    const LogFn log = terminalLogger(global);
    Design design = readDesign(args->design);
    if (!args->units.empty()) design.units = args->units;
    const std::string& units = design.units;
    if (args->voxel > 0) design.outputs.voxel = args->voxel;
    if (args->subdivide >= 0) design.outputs.subdivide = args->subdivide;
    if (args->noVdb) design.outputs.vdb = false;
    if (args->isosurfaces) design.outputs.isosurfaces = true;
    if (args->noTets) design.outputs.tets = false;
    if (args->noPng) design.outputs.png = false;
    if (args->noStep) design.outputs.step = false;
    if (design.outputs.isosurfaces && !design.outputs.vdb) // only --isosurfaces can ask for them then
      throw InputError(design.file, "--isosurfaces needs the level sets, which the design turns off (\"vdb\": false)");
    checkShellOutputsPossible(design);
    OutputFolder folder(args->outdir, "shell", args->force);
    const std::string& outdir = folder.staging(); // files appear in args->outdir at commit()
    Stages stages(global, design.surface ? 5 : 4);
    std::vector<std::string> written;

    PolygonMesh mesh, network;
    std::string source;
    std::unique_ptr<ReferenceSurface> reference; // the CAS is judged against it (cas_quality.h)
    CasQualityOptions qualityOptions;
    std::optional<CyclidicFit> fitted;
    if (design.surface) {
      // Reference surface -> cyclidic fit (principal-curvature network, vertices and frames
      // optimized, exact finish): the CAS of the fit, not one interpolating the network.
      const Design::SurfaceBase& base = *design.surface;
      stages.begin("cyclidic fit to " + base.path);
      PolygonMesh surfaceMesh = triangulateFaces(readSurfaceMesh(base.path));
      if (!orientFacesConsistently(surfaceMesh)) throw InputError(base.path, "the surface is not orientable");
      reference = ReferenceSurface::fromMesh(surfaceMesh, base.path);
      qualityOptions.referenceArea = surfaceArea(surfaceMesh);
      CyclidicFitOptions fitOptions;
      fitOptions.network = base.network;
      fitOptions.circularTolerance = base.circularTolerance;
      fitted = fitCyclidicCas(surfaceMesh, *reference, fitOptions, base.path, log);
      const CyclidicFitMetrics& fm = fitted->metrics;
      if (const std::string shortfall = coverageShortfall(fm.networkCoverage, base.minCoverage, base.path,
                                                          "\"base\": {\"min_coverage\"} in the design");
          !shortfall.empty())
        throw ComputationError(shortfall + "; nothing written");
      if (!fitted->exact()) {
        std::string message = "the cyclidic fit of " + base.path + " did not finish exactly: ";
        for (size_t i = 0; i < fitted->problems.size(); ++i) message += (i ? "; " : "") + fitted->problems[i];
        throw ComputationError(message + "; nothing written (base.circularize_tolerance relaxes the circularity; "
                                         "dupin fit --type cyclidic --accept shows the result)");
      }
      network = fitted->network;
      mesh = fitted->cas.mesh;
      source = base.path + " (cyclidic fit)";
      stages.end(std::to_string(mesh.numVertices()) + " vertices; network covers " + sci(100 * fm.networkCoverage) +
                 " % of the surface; circularity " + sci(fm.maxCircularity) + ", s_symm " + sci(fm.sSymm) +
                 "; arcs turn max " + sci(fm.maxTurningDeg) + " deg, median " + sci(fm.medianTurningDeg) +
                 " deg; vertices " + sci(fm.maxVertexDistance) + ", patches " + sci(fm.maxPatchDistance) +
                 " of the diagonal from the surface; normals within " + sci(fm.maxNormalDeviationDeg) + " deg");
    } else {
      stages.begin("base mesh");
      if (design.meshPath) {
        mesh = readMesh(*design.meshPath);
        source = *design.meshPath;
      } else {
        mesh = generateCircularNet(*design.generate);
        source = design.file + " (generate " + toString(design.generate->kind) + ")";
      }
      stages.end(std::to_string(mesh.numVertices()) + " vertices, " + std::to_string(mesh.numFaces()) + " faces from " +
                 source);
    }

    stages.begin("cyclidic CAS");
    CasOptions casOptions;
    casOptions.tolerance = design.casTolerance;
    casOptions.allowTornEdges = true; // refused below, after the quality gate (whose message says more)
    const CyclidicCas cas = fitted ? fitted->cas : buildCyclidicCas(mesh, casOptions, source, log);
    const CasQuality quality = measureCasQuality(cas, reference.get(), qualityOptions);
    stages.end("max face circularity " + sci(cas.metrics.maxCircularity) + ", s_cons " + sci(cas.metrics.sCons) +
               ", s_symm " + sci(cas.metrics.sSymm) + ", holonomy " + sci(cas.metrics.holonomyFace) +
               "; arcs turn <= " + sci(quality.maxTurningDeg) + " deg (median " + sci(quality.medianTurningDeg) +
               "), " + std::to_string(quality.numLongArcs) + " of 180 deg or more, " +
               std::to_string(quality.numFoldedPatches) + " folded patches" +
               (quality.hasReference
                    ? ", normals within " + sci(quality.maxNormalDeviationDeg()) +
                          " deg of the surface's, patches within " + sci(quality.maxPatchDistance) + " of its diagonal"
                    : std::string()));
    // Never a silent success: a wild CAS is refused here, naming itself, not later as a thickness.
    enforceCasQuality(quality, design.casLimits, "the cyclidic CAS of " + source, QualityHintStyle::DesignJson, log);
    refuseTornEdges(cas, source); // the layers need patches that share their sides

    stages.begin("layers (3D cyclidic structure)");
    const std::vector<LayerWish> wishes =
        parseLayerWishes(design.layersJson, design.file, design.folder, mesh.numVertices());
    StackOptions stack;
    stack.tolerance = design.solveTolerance;
    stack.units = units;
    stack.minThicknessRatio = args->minThicknessRatio;
    stack.thicknessTolerance = args->thicknessTolerance;
    stack.casSource = source;
    stack.log = log;
    std::vector<LayerReport> reports;
    const VolumeStructure vol = buildLayeredStructure(cas, wishes, stack, &reports);
    stages.end(std::to_string(vol.metrics.numCells) + " cells in " + std::to_string(vol.numLayers) +
               " layers, max face circularity " + sci(vol.metrics.maxFaceCircularity) + ", cell orthogonality " +
               sci(vol.metrics.maxCellOrthogonalityError));

    stages.begin("outputs");
    nlohmann::json solveInfo = nlohmann::json::array();
    for (const auto& r : reports) solveInfo.push_back(r.toJson());
    if (design.surface) {
      writeMesh(outdir + "/network.obj", network);
      writeMesh(outdir + "/circular.obj", mesh); // the exact CAS's vertices
      written.push_back(outdir + "/network.obj");
      written.push_back(outdir + "/circular.obj");
    }
    if (design.outputs.cas) {
      writeCasJson(outdir + "/cas.json", cas, source, &quality, design.surface ? design.surface->path : "");
      written.push_back(outdir + "/cas.json");
    }
    writeVolumeJson(outdir + "/volume.json", vol, design.file, solveInfo);
    written.push_back(outdir + "/volume.json");
    ShellOutputReport extra = writeShellOutputs(outdir, design, cas, vol, global, log, &quality);
    for (const auto& f : extra.files) written.push_back(f);
    folder.commit();
    stages.end();

    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!global.quiet) {
      const VolumeMetrics& m = vol.metrics;
      std::printf("\nsummary%s\n", design.name.empty() ? "" : (": " + design.name).c_str());
      std::printf("  %-34s %d vertices, %d faces, %d edges\n", "CAS", cas.metrics.numVertices, cas.metrics.numFaces,
                  cas.metrics.numEdges);
      for (const TableRow& r : casQualityRows(quality, design.casLimits))
        std::printf("  %-34s %s  %s\n", ("CAS " + r.key).c_str(), r.value.c_str(), r.note.c_str());
      std::printf("  %-34s %d layers, %d cells, %d vertices\n", "3D structure", m.numLayers, m.numCells, m.numVertices);
      std::printf("  %-34s %s\n", "max face circularity (all faces)", sci(m.maxFaceCircularity).c_str());
      std::printf("  %-34s %s\n", "max holonomy", sci(m.maxHolonomy).c_str());
      std::printf("  %-34s %s\n", "max cell orthogonality error", sci(m.maxCellOrthogonalityError).c_str());
      std::printf("  %-34s min Jacobian / mean %s, thinnest inside / corners %s, vertical arcs turn <= %s deg\n",
                  "inside the cells", sci(m.minJacobianRatio).c_str(), sci(m.minThicknessRatio).c_str(),
                  sci(m.maxVerticalTurningDeg).c_str());
      std::printf("  %-34s %s (min cell %s)\n", "volume", formatVolume(m.totalVolume, units).c_str(),
                  formatVolume(m.minCellVolume, units).c_str());
      std::printf("  %-34s %s\n", "size (bounding-box diagonal)", formatLength(m.diagonal, units).c_str());
      for (const auto& r : reports)
        std::printf("  layer %-28d %s: thickness %s .. %s, error max %s rms %s\n", r.layer, r.wish.c_str(),
                    formatLength(m.layerThicknessMin[r.layer - 1], units).c_str(),
                    formatLength(m.layerThicknessMax[r.layer - 1], units).c_str(),
                    formatLength(r.maxThicknessError, units).c_str(), formatLength(r.rmsThicknessError, units).c_str());
      for (const auto& line : extra.summary) std::printf("  %s\n", line.c_str());
      std::printf("  times:");
      for (const auto& [what, s] : stages.times()) std::printf(" %s %.2f s;", what.c_str(), s);
      for (const auto& [what, s] : extra.times) std::printf(" %s %.2f s;", what.c_str(), s);
      std::printf(" total %.2f s\n", total);
      std::printf("files:\n");
      for (const auto& f : written) std::printf("  %s\n", folder.finalOf(f).c_str());
      if (design.outputs.vtk)
        std::printf("Open in ParaView: paraview --script=%s\n", folder.finalPath("open_in_paraview.py").c_str());
    }
    return kExitOk;
  };
}

} // namespace dupin::cli
