// dupin fit SURFACE --type quad|hex|tri [--angle DEG] (--size h | --count N) -o OUTDIR: a general
// circular arc structure on a reference surface (paper §2.1).
#include "cli/cas_quality_cli.h"
#include "cli/cli_common.h"
#include "cli/fit_mean_curvature.h"
#include "cli/radius_cli.h"

#include "cas/cas_json.h"
#include "cas/cas_quality.h"
#include "cas/cyclidic_fit.h"
#include "cas/general_cas.h"
#include "cas/lattice.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/output_folder.h"
#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"
#include "surface/parameterization.h"
#include "surface/reference_surface.h"
#include "viz/cas_vtk.h"
#include "viz/paraview_script.h"
#include "viz/render.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace dupin::cli {

namespace {

struct FitArgs {
  std::string input, outdir, type = "quad";
  double angle = 90;
  double size = 0;
  int count = 0;
  int maxRounds = GeneralCasOptions{}.maxRounds;
  double constraintWeight = GeneralCasOptions{}.constraintWeight;
  bool noPng = false;
  std::string solver = "auto";
  std::string init;
  bool dual = false;
  std::string parameterization = "auto";
  bool force = false;
  bool accept = false;
  GeneralCasGoals goals; ///< 0: the type's default
  // --type cyclidic
  double maxFrameDrift = CyclidicFitOptions{}.maxFrameDriftDeg;
  double circularTolerance = CyclidicFitOptions{}.circularTolerance;
  double smoothing = NetworkOptions{}.smoothingRings;
  CasQualityLimits limits; ///< the quality gate of the fitted CAS (cas_quality.h)
  double minCoverage = kMinCoverage;
  MeanCurvatureArgs meanCurvature; ///< --mean-curvature, --boundary-only (fit_mean_curvature.h)
  RadiusArgs radius;               ///< --repeat-radius and its options (radius_cli.h)
};

std::string column(double x) {
  return std::isfinite(x) ? sci(x) : "—";
}

/// dupin fit --type cyclidic: network -> optimization of vertices and frames -> exact finish.
int runCyclidicFit(const FitArgs& args, const GlobalOptions& global) {
  const auto start = std::chrono::steady_clock::now();
  if (!args.init.empty() || args.dual)
    throw InputError("<arguments>", "--init and --dual apply to --type quad, hex and tri only");
  if (!(args.size > 0) && args.count <= 0) throw InputError("<arguments>", "give --size or --count");
  if (!args.noPng && !displayAvailable())
    throw InputError("<arguments>", "the picture needs a display: run under xvfb-run -a, or pass --no-png");
  const LogFn log = terminalLogger(global);
  OutputFolder folder(args.outdir, "fit", args.force);
  const std::string& outdir = folder.staging();
  PolygonMesh surface = triangulateFaces(readSurfaceMesh(args.input));
  MeshRequirements requirements;
  requirements.faceSize = 3;
  validateMesh(surface, requirements, args.input);
  if (!orientFacesConsistently(surface)) throw InputError(args.input, "the surface is not orientable");
  const auto reference = ReferenceSurface::fromMesh(surface, args.input);
  say(global, "read " + args.input + ": " + std::to_string(surface.numVertices()) + " vertices, " +
                  std::to_string(surface.numFaces()) + " triangles");
  CyclidicFitOptions options;
  options.network.spacing = args.size;
  options.network.smoothingRings = args.smoothing;
  options.count = args.size > 0 ? 0 : args.count;
  options.maxRounds = args.maxRounds;
  options.maxFrameDriftDeg = args.maxFrameDrift;
  options.circularTolerance = args.circularTolerance;
  const CyclidicFit fit = fitCyclidicCas(surface, *reference, options, args.input, log);
  const CyclidicFitMetrics& m = fit.metrics;
  if (const std::string shortfall =
          coverageShortfall(m.networkCoverage, args.minCoverage, args.input, "--min-coverage");
      !shortfall.empty()) {
    if (!args.accept) throw ComputationError(shortfall + "; refused, nothing written (--accept keeps it anyway)");
    logMessage(log, LogLevel::Warning, shortfall + "; written anyway (--accept)");
  }
  if (!fit.exact()) {
    std::string message = "the exact finish of the cyclidic fit of " + args.input + " failed: ";
    for (size_t i = 0; i < fit.problems.size(); ++i) message += (i ? "; " : "") + fit.problems[i];
    if (!args.accept)
      throw ComputationError(message + "; nothing written (--accept keeps the result; --circular-tolerance and "
                                       "--max-frame-drift relax the limits; more --max-rounds bring the optimum "
                                       "closer to a circular mesh)");
    logMessage(log, LogLevel::Warning, message + "; written anyway (--accept)");
  }
  // The same quality gate as every cyclidic CAS, against the surface it was fitted to.
  CasQualityOptions qualityOptions;
  qualityOptions.referenceArea = surfaceArea(surface);
  const CasQuality quality = measureCasQuality(fit.cas, reference.get(), qualityOptions);
  CasQualityLimits limits = args.limits;
  limits.accept = args.accept;
  enforceCasQuality(quality, limits, "the cyclidic CAS fitted to " + args.input, QualityHintStyle::CommandLine, log);
  std::vector<std::string> written;
  writeCasJson(outdir + "/cas.json", fit.cas, args.input + " (cyclidic fit)", &quality, args.input);
  written.push_back(outdir + "/cas.json");
  writeMesh(outdir + "/cas.obj", fit.cas.mesh);
  written.push_back(outdir + "/cas.obj");
  writeMesh(outdir + "/network.obj", fit.network);
  written.push_back(outdir + "/network.obj");
  for (const auto& f : writeCasVtk(outdir + "/cas", fit.cas, &quality)) written.push_back(f);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json row = {{"type", "cyclidic"},
                        {"V", m.numVertices},
                        {"s_prox", m.maxVertexDistance},
                        {"s_patch", m.maxPatchDistance},
                        {"s_pl_deg", fit.cas.metrics.sPl},
                        {"s_cons", m.sCons},
                        {"s_symm", m.sSymm},
                        {"s_ang", m.sAng},
                        {"s_symm_optimized", m.optimizedSymmetry},
                        {"max_circularity", m.maxCircularity},
                        {"finish_move", m.finishMove},
                        {"frame_drift_deg", m.frameDriftDeg},
                        {"max_turning_deg", m.maxTurningDeg},
                        {"median_turning_deg", m.medianTurningDeg},
                        {"long_arcs", m.longArcs},
                        {"max_normal_deviation_deg", m.maxNormalDeviationDeg},
                        {"network_coverage", m.networkCoverage},
                        {"T_seconds", m.optimizationSeconds + m.finishSeconds},
                        {"T_initialization_seconds", m.networkSeconds},
                        {"T_total_seconds", total},
                        {"iterations", m.iterations},
                        {"rounds", m.rounds},
                        {"exact", fit.exact()}};
  writeFileAtomically(outdir + "/figure23.json", [&](std::ostream& out) { out << row.dump(2) << '\n'; });
  written.push_back(outdir + "/figure23.json");
  if (!args.noPng) {
    RenderOptions render;
    render.width = 1600;
    render.height = 1000;
    renderToPng(outdir + "/fit.png", fileScene(outdir + "/cas_patches.vtu"), render);
    written.push_back(outdir + "/fit.png");
  }
  written.push_back(writeParaViewScript(outdir + "/open_in_paraview.py", written));
  folder.commit();
  if (!global.quiet) {
    std::printf("\ncyclidic CAS on %s (lengths relative to the bounding-box diagonal)\n", args.input.c_str());
    std::printf("  %-6s %-9s %-9s %-9s %-9s %-9s %-9s %s\n", "|V|", "s_prox", "s_patch", "s_cons", "s_symm", "circ.",
                "T (s)", "iterations");
    std::printf("  %-6d %-9s %-9s %-9s %-9s %-9s %-9s %d in %d rounds\n", m.numVertices,
                sci(m.maxVertexDistance).c_str(), sci(m.maxPatchDistance).c_str(), sci(m.sCons).c_str(),
                sci(m.sSymm).c_str(), sci(m.maxCircularity).c_str(), sci(total).c_str(), m.iterations, m.rounds);
    std::printf("  arcs: turning (start tangent vs chord) max %s deg, median %s deg; %d arcs of 180 deg or more\n",
                sci(m.maxTurningDeg).c_str(), sci(m.medianTurningDeg).c_str(), m.longArcs);
    std::printf("  normals vs the surface's: max %s deg; network covers %s %% of the surface\n",
                sci(m.maxNormalDeviationDeg).c_str(), sci(100 * m.networkCoverage).c_str());
    std::printf("  exact finish: vertices moved %s, frames drifted %s deg from the optimum (optimized s_symm %s)\n",
                sci(m.finishMove).c_str(), sci(m.frameDriftDeg).c_str(), sci(m.optimizedSymmetry).c_str());
    for (const TableRow& r : casQualityRows(quality, limits))
      std::printf("  %-26s %-12s %s\n", r.key.c_str(), r.value.c_str(), r.note.c_str());
    std::printf("files:\n");
    for (const auto& f : written) std::printf("  %s\n", folder.finalOf(f).c_str());
  }
  return static_cast<int>(kExitOk);
}

} // namespace

CommandRunner registerFit(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* sub = app.add_subcommand("fit", "A general circular arc structure (quad, hex or triangular) on a surface");
  sub->footer("A planar lattice with the wanted angles (quad: alpha and 180 - alpha; hex: 120; tri: 60) is laid\n"
              "over a conformal (LSCM) parameterization of the surface, clipped to its boundary, and optimized\n"
              "with the paper's target functional (1): f_prox, f_pl, f_cons, f_delta, f_ang (Ceres LM).\n"
              "Or start from your own mesh (--init), e.g. the dual of a triangle mesh for a hex CAS (--dual).\n"
              "Writes OUTDIR/cas.json (kind \"general\"), cas_arcs.vtu, cas_nodes.vtu, figure23.json, fit.png.\n"
              "A fit that misses a goal (s_pl, s_cons, s_ang; defaults per type: quad 1e-5 deg, 1e-6, 7e-5;\n"
              "hex 7e-6 deg, 2e-7, 1e-4; tri 2e-3 deg, 2e-4, 1e-3) or ends with folded faces (a tangle) is\n"
              "refused: exit 3, the missed goals named, nothing written (--accept keeps it).\n"
              "--type cyclidic: the principal-curvature network, then vertices and one frame per node optimized\n"
              "(symmetric edges, f_prox, normals, f_delta, short-turning arcs), then the exact finish (faces\n"
              "circular to --circular-tolerance, frames propagated from the optimum); writes cas.json as dupin cas,\n"
              "cas_patches/arcs/nodes.vtu, network.obj, figure23.json, fit.png; a failed finish exits 3.\n"
              "Examples: dupin fit roof.stl --type hex --count 2300 -o out/hex\n"
              "          dupin fit roof.stl --type cyclidic --count 2000 -o out/cyclidic\n"
              "          dupin fit roof.stl --type hex --init roof_coarse.obj --dual -o out/hex");
  sub->add_option("surface", args->input, "Reference surface: disk-like triangle mesh (OBJ, OFF, PLY or STL)")
      ->required();
  sub->add_option("-o,--output", args->outdir, "Output folder")->required();
  sub->add_option("--type", args->type,
                  "quad, hex or tri (general CAS), or cyclidic (Dupin-cyclide patches through a circular mesh, fitted "
                  "from the principal-curvature network)")
      ->capture_default_str()
      ->check(CLI::IsMember({"quad", "hex", "tri", "cyclidic"}));
  sub->add_option("--angle", args->angle, "Quad CAS: angle between the two edge families, degrees")
      ->capture_default_str()
      ->check(CLI::Range(5.0, 175.0));
  auto* size = sub->add_option("--size", args->size, "Edge length (surface units)")->check(CLI::PositiveNumber);
  auto* count =
      sub->add_option("--count", args->count, "Approximate number of vertices")->check(CLI::Range(4, 10000000));
  size->excludes(count);
  auto* init = sub->add_option("--init", args->init,
                               "Start from this mesh (OBJ/OFF/PLY) near the surface instead of a lattice; vertices of "
                               "another valence than the type's get the angles 360/k")
                   ->check(CLI::ExistingFile);
  init->excludes(size)->excludes(count);
  sub->add_flag("--dual", args->dual,
                "With --init: start from the dual of that mesh (a triangle mesh gives a hex mesh)")
      ->needs(init);
  auto* parameterization =
      sub->add_option("--parameterization", args->parameterization,
                      "How the lattice is carried to the surface: lscm (conformal), arap (as rigid as possible: edge "
                      "lengths kept on nearly developable surfaces), or auto (arap when the total absolute Gaussian "
                      "curvature is below 0.1)")
          ->capture_default_str()
          ->check(CLI::IsMember({"auto", "lscm", "arap"}));
  parameterization->excludes(init);
  sub->add_option("--max-rounds", args->maxRounds, "Rounds of growing constraint weights (x10 each)")
      ->capture_default_str()
      ->check(CLI::Range(1, 30));
  sub->add_option("--constraint-weight", args->constraintWeight,
                  "Weight of the constraint terms (f_pl, f_cons, f_ang) in the first round; the paper's schedule "
                  "starts at 1 (f_prox and f_Delta have weight 100)")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1e12));
  sub->add_option("--solver", args->solver,
                  "Linear solver of the LM steps: cholesky (sparse normal Cholesky), cg (conjugate gradients), or "
                  "auto (cholesky up to 20000 unknowns)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "cholesky", "cg"}));
  sub->add_option("--goal-pl", args->goals.plDeg,
                  "Goal of s_pl (degrees: arcs at a node off their common tangent plane); default per type")
      ->check(CLI::PositiveNumber);
  sub->add_option("--goal-cons", args->goals.cons,
                  "Goal of s_cons (|rho_vw(a_vw) - a_wv|: end tangents of an arc off one circle); default per type")
      ->check(CLI::PositiveNumber);
  sub->add_option("--goal-ang", args->goals.ang,
                  "Goal of s_ang (|<a_uv, a_uw> - cos phi|: angles between arcs off the prescribed); default per type")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--accept", args->accept,
                "Write the result even if it misses a goal or is tangled (a warning instead of exit 3)");
  sub->add_option("--max-frame-drift", args->maxFrameDrift,
                  "Cyclidic: largest accepted rotation (deg) between the exact CAS's frames and the optimized ones")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--circular-tolerance", args->circularTolerance,
                  "Cyclidic: face circularity of the exact finish, relative to the diagonal")
      ->capture_default_str()
      ->check(CLI::Range(1e-16, 1e-3));
  sub->add_option("--smoothing", args->smoothing,
                  "Cyclidic: smoothing length of the curvature directions of the network, in mean edge lengths")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  addCasQualityOptions(sub, args->limits, true, false);
  sub->add_option("--min-coverage", args->minCoverage,
                  "Cyclidic: refuse a fit whose network covers less than this fraction of the surface's area")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  addMeanCurvatureOptions(sub, args->meanCurvature);
  addRadiusOptions(sub, args->radius);
  sub->add_flag("--no-png", args->noPng, "Skip the picture");
  addForceOption(sub, args->force);
  return [args, &global, sub]() {
    checkRadiusOptions(args->radius, args->type, !args->init.empty(), sub);
    if (args->type == "cyclidic") {
      for (const char* name :
           {"--angle", "--parameterization", "--solver", "--constraint-weight", "--goal-pl", "--goal-cons",
            "--goal-ang", "--mean-curvature", "--boundary-only", "--goal-h", "--hex-regularization"})
        if (sub->count(name) > 0)
          throw InputError("<arguments>", std::string(name) + " applies to --type quad, hex and tri only");
      return runCyclidicFit(*args, global);
    }
    for (const char* name :
         {"--max-frame-drift", "--circular-tolerance", "--smoothing", "--allow-long-arcs", "--allow-folds",
          "--max-turning", "--max-normal-deviation", "--max-patch-distance", "--min-coverage"})
      if (sub->count(name) > 0) throw InputError("<arguments>", std::string(name) + " applies to --type cyclidic only");
    const auto start = std::chrono::steady_clock::now();
    if (!(args->size > 0) && args->count <= 0 && args->init.empty())
      throw InputError("<arguments>", "give --size, --count or --init");
    if (!args->noPng && !displayAvailable())
      throw InputError("<arguments>", "the picture needs a display: run under xvfb-run -a, or pass --no-png");
    const LogFn log = terminalLogger(global);
    OutputFolder folder(args->outdir, "fit", args->force); // refuse an unusable folder before the work
    const std::string& outdir = folder.staging();
    auto elapsed = [&](const std::string& what) {
      logMessage(log, LogLevel::Debug,
                 "fit: " + what + " after " +
                     sci(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) + " s");
    };
    const CasType type = args->type == "hex" ? CasType::Hex : args->type == "tri" ? CasType::Tri : CasType::Quad;

    PolygonMesh surface = triangulateFaces(readSurfaceMesh(args->input));
    MeshRequirements requirements;
    requirements.faceSize = 3;
    validateMesh(surface, requirements, args->input);
    if (!orientFacesConsistently(surface)) throw InputError(args->input, "the surface is not orientable");
    elapsed("surface read and checked");
    const auto reference = ReferenceSurface::fromMesh(surface, args->input);
    elapsed("closest-point tree built");
    say(global, "read " + args->input + ": " + std::to_string(surface.numVertices()) + " vertices, " +
                    std::to_string(surface.numFaces()) + " triangles");
    LatticeMesh initial;
    std::string other, parameterizationNote; // the other parameterization method; why to try it
    if (args->init.empty()) {
      ParameterizationMethod method =
          args->parameterization == "arap" ? ParameterizationMethod::Arap : ParameterizationMethod::Lscm;
      if (args->parameterization == "auto") {
        const double curvature = totalAbsoluteCurvature(surface);
        if (curvature < 0.1) method = ParameterizationMethod::Arap;
        logMessage(log, LogLevel::Info,
                   "fit: total absolute Gaussian curvature " + sci(curvature) + ": " + toString(method) +
                       " parameterization");
      }
      ParameterizationQuality quality;
      const auto uv = initializeRadiusLevelSets(args->radius, surface,
                                                parameterizeDisk(surface, args->input, method, 1.0, &quality), log);
      elapsed(std::string(toString(method)) + " parameterization");
      other = method == ParameterizationMethod::Lscm ? "arap" : "lscm";
      const bool folded = quality.flippedTriangles > 0 || !quality.oneToOne;
      if (folded) {
        parameterizationNote = std::string("the ") + toString(method) + " parameterization folds over (" +
                               std::to_string(quality.flippedTriangles) + " of " + std::to_string(surface.numFaces()) +
                               " triangles flipped" + (quality.oneToOne ? "" : ", not one-to-one") +
                               "): try --parameterization " + other;
        if (quality.flippedTriangles > 0.01 * surface.numFaces())
          throw ComputationError(args->input + ": " + parameterizationNote);
        logMessage(log, LogLevel::Warning, "fit: " + parameterizationNote);
      }
      LatticeOptions lattice;
      lattice.type = type;
      lattice.angleDeg = args->angle;
      lattice.size = args->size;
      lattice.count = args->count;
      initial = latticeOnSurface(surface, uv, lattice, args->input);
      say(global,
          std::string("initial ") + toString(type) + " lattice: " + std::to_string(initial.mesh.numVertices()) +
              " vertices, " + std::to_string(initial.mesh.numFaces()) + " faces, edge " + sci(initial.size) +
              (initial.droppedFaces ? ", " + std::to_string(initial.droppedFaces) + " faces dropped at the boundary"
                                    : std::string()));
    } else {
      PolygonMesh given = readMesh(args->init);
      if (args->dual) {
        validateMesh(given, MeshRequirements(), args->init);
        if (!orientFacesConsistently(given)) throw InputError(args->init, "the mesh is not orientable");
        given = dualMesh(given, args->init);
      }
      initial = meshOnSurface(given, type, *reference, args->init);
      int onBoundary = 0;
      for (char b : initial.onBoundary) onBoundary += b != 0;
      say(global, std::string("initial mesh ") + (args->dual ? "(dual of " + args->init + ")" : args->init) + ": " +
                      std::to_string(initial.mesh.numVertices()) + " vertices, " +
                      std::to_string(initial.mesh.numFaces()) + " faces, median edge " + sci(initial.size) + ", " +
                      std::to_string(onBoundary) + " vertices on the boundary of the surface");
    }
    const double initSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    GeneralCasOptions options;
    options.maxRounds = args->maxRounds;
    options.constraintWeight = args->constraintWeight;
    options.threads = global.threads;
    options.solver = args->solver == "cholesky" ? GeneralCasOptions::Solver::Cholesky
                     : args->solver == "cg"     ? GeneralCasOptions::Solver::ConjugateGradients
                                                : GeneralCasOptions::Solver::Auto;
    options.goals = args->goals;
    options.radius = args->radius.options;
    if (args->meanCurvature.active())
      return runMeanCurvatureFit(args->meanCurvature,
                                 {args->input, type, args->angle, args->accept, args->noPng, initSeconds}, initial,
                                 *reference, options, folder, global, log);
    const GeneralCas cas = fitGeneralCas(initial, type, args->angle, *reference, options, log);
    const GeneralCasMetrics& m = cas.metrics;
    elapsed("optimization");
    // Never a silent success: missed goals or a tangle are refused unless --accept.
    if (const std::vector<std::string> missed = cas.missedGoals(); !missed.empty()) {
      std::string message = "the fit of " + args->input + " did not meet its goals (" + std::to_string(m.rounds) +
                            " rounds" + (m.stalled ? ", no more progress" : "") + "): ";
      for (size_t i = 0; i < missed.size(); ++i) message += (i ? "; " : "") + missed[i];
      if (!parameterizationNote.empty())
        message += "; " + parameterizationNote;
      else if (!other.empty() && m.foldedFaces > 0)
        message += "; try --parameterization " + other;
      if (!m.stalled && m.foldedFaces == 0) message += "; more rounds may reach them (--max-rounds)";
      if (!args->accept)
        throw ComputationError(message + "; nothing written (--accept keeps the result; --goal-pl, --goal-cons, "
                                         "--goal-ang set the goals)");
      logMessage(log, LogLevel::Warning, message + "; written anyway (--accept)");
    }
    enforceRadiusSpread(args->radius, cas, args->input, args->accept, log);

    std::vector<std::string> written;
    writeGeneralCasJson(outdir + "/cas.json", cas, args->input);
    written.push_back(outdir + "/cas.json");
    if (args->radius.given()) {
      writeRadiusSchedule(outdir + "/radii.csv", cas.radius, cas);
      written.push_back(outdir + "/radii.csv");
    }
    for (const auto& f : writeGeneralCasVtk(outdir + "/cas", cas)) written.push_back(f);
    nlohmann::json row = {{"type", toString(type)},
                          {"V", m.numVertices},
                          {"s_prox", m.sProx},
                          {"s_pl_deg", m.sPlDeg},
                          {"s_cons", m.sCons},
                          {"s_ang", m.sAng},
                          {"s_delta_v", m.sDeltaV},
                          {"s_delta_e", std::isfinite(m.sDeltaE) ? nlohmann::json(m.sDeltaE) : nlohmann::json(nullptr)},
                          {"T_seconds", m.seconds},
                          {"T_initialization_seconds", initSeconds},
                          {"iterations", m.iterations},
                          {"rounds", m.rounds}};
    addRadiusColumns(row, args->radius, cas);
    elapsed("cas.json and VTK files written");
    writeFileAtomically(outdir + "/figure23.json", [&](std::ostream& out) { out << row.dump(2) << '\n'; });
    written.push_back(outdir + "/figure23.json");
    if (!args->noPng) {
      RenderOptions render;
      render.width = 1600;
      render.height = 1000;
      renderToPng(outdir + "/fit.png", fileScene(outdir + "/cas_arcs.vtu"), render);
      written.push_back(outdir + "/fit.png");
    }
    folder.commit();
    if (!global.quiet) {
      std::printf("\n%s CAS on %s (Figure 23 columns; lengths relative to the bounding-box diagonal)\n", toString(type),
                  args->input.c_str());
      std::printf("  %-6s %-9s %-9s %-9s %-9s %-9s %-9s %-9s %s\n", "|V|", "s_prox", "s_pl(deg)", "s_cons", "s_ang",
                  "s_D,v", "s_D,e", "T (s)", "iterations");
      std::printf("  %-6d %-9s %-9s %-9s %-9s %-9s %-9s %-9s %d in %d rounds\n", m.numVertices, column(m.sProx).c_str(),
                  column(m.sPlDeg).c_str(), column(m.sCons).c_str(), column(m.sAng).c_str(), column(m.sDeltaV).c_str(),
                  column(m.sDeltaE).c_str(), sci(m.seconds + initSeconds).c_str(), m.iterations, m.rounds);
      std::printf("  goals %s: s_pl %s deg, s_cons %s, s_ang %s, no folded face\n",
                  cas.converged() ? "met" : "MISSED (kept: --accept)", sci(cas.goals.plDeg).c_str(),
                  sci(cas.goals.cons).c_str(), sci(cas.goals.ang).c_str());
      if (args->radius.given()) std::printf("  %s\n", radiusSummary(args->radius, cas).c_str());
      std::printf("files:\n");
      for (const auto& f : written) std::printf("  %s\n", folder.finalOf(f).c_str());
    }
    return static_cast<int>(kExitOk);
  };
}

} // namespace dupin::cli
