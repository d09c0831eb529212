// dupin fit --mean-curvature H|START:STOP:STEP [--boundary-only]: prescribed mean curvature and the
// soap-film sequence (paper §2.3, Figure 8; docs/mean-curvature.md).
#include "cli/fit_mean_curvature.h"

#include "cas/mean_curvature.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/output_folder.h"
#include "surface/reference_surface.h"
#include "viz/cas_vtk.h"
#include "viz/image_strip.h"
#include "viz/render.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <unistd.h>

namespace dupin::cli {

namespace {

/// The fewest decimals (at most 6) that write every value exactly enough for a folder name.
int decimalsFor(const std::vector<double>& values) {
  int decimals = 1;
  for (double h : values)
    while (decimals < 6 && std::abs(std::round(h * std::pow(10.0, decimals)) - h * std::pow(10.0, decimals)) > 1e-6)
      ++decimals;
  return decimals;
}

std::string fixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

std::string column(double x) {
  return std::isfinite(x) ? sci(x) : "—";
}

nlohmann::json numberOrNull(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

/// One row of figure23.json / sequence.json.
nlohmann::json rowOf(const GeneralCas& cas, double initSeconds) {
  const GeneralCasMetrics& m = cas.metrics;
  return {{"type", toString(cas.type)},
          {"V", m.numVertices},
          {"H", numberOrNull(cas.targetMeanCurvature)},
          {"max_mean_curvature_deviation", numberOrNull(m.sH)},
          {"worst_node", m.worstHNode},
          {"goal_mean_curvature_deviation", numberOrNull(cas.goals.meanCurvature)},
          {"mean_curvature_nodes", m.meanCurvatureNodes},
          {"s_prox", m.sProx},
          {"s_prox_boundary", numberOrNull(m.sProxBoundary)},
          {"s_pl_deg", m.sPlDeg},
          {"s_cons", m.sCons},
          {"s_ang", m.sAng},
          {"s_delta_v", m.sDeltaV},
          {"s_delta_e", numberOrNull(m.sDeltaE)},
          {"T_seconds", m.seconds},
          {"T_initialization_seconds", initSeconds},
          {"iterations", m.iterations},
          {"rounds", m.rounds},
          {"converged", cas.converged()}};
}

/// The usual fit outputs of one CAS in `dir` (cas.json, cas_arcs.vtu, cas_nodes.vtu,
/// figure23.json, fit.png); returns the files written.
std::vector<std::string> writeStep(const std::string& dir, const GeneralCas& cas, const MeanCurvatureRun& run) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> written;
  writeGeneralCasJson(dir + "/cas.json", cas, run.input);
  written.push_back(dir + "/cas.json");
  for (const auto& f : writeGeneralCasVtk(dir + "/cas", cas)) written.push_back(f);
  const nlohmann::json row = rowOf(cas, run.initSeconds);
  writeFileAtomically(dir + "/figure23.json", [&](std::ostream& out) { out << row.dump(2) << '\n'; });
  written.push_back(dir + "/figure23.json");
  if (!run.noPng) {
    RenderOptions render;
    render.width = 1600;
    render.height = 1000;
    renderToPng(dir + "/fit.png", fileScene(dir + "/cas_arcs.vtu"), render);
    written.push_back(dir + "/fit.png");
  }
  return written;
}

void printRowHeader() {
  std::printf("  %-8s %-6s %-13s %-6s %-9s %-9s %-9s %-9s %-9s %-7s %s\n", "H", "|V|", "max|H_v-H|", "node", "goal",
              "s_prox_bd", "s_pl(deg)", "s_cons", "s_ang", "rounds", "T (s)");
}

void printRow(const GeneralCas& cas, const std::string& label) {
  const GeneralCasMetrics& m = cas.metrics;
  std::printf("  %-8s %-6d %-13s %-6d %-9s %-9s %-9s %-9s %-9s %-7d %s\n", label.c_str(), m.numVertices,
              column(m.sH).c_str(), m.worstHNode, column(cas.goals.meanCurvature).c_str(),
              column(m.sProxBoundary).c_str(), column(m.sPlDeg).c_str(), column(m.sCons).c_str(),
              column(m.sAng).c_str(), m.rounds, sci(m.seconds).c_str());
}

} // namespace

void addMeanCurvatureOptions(CLI::App* sub, MeanCurvatureArgs& args) {
  sub->add_option("--mean-curvature", args.values,
                  "Prescribed mean curvature H (1/length; H n is the mean curvature vector, n along the surface's "
                  "normal): adds sum (H_v - H)^2 over the interior nodes (hex; quad with --angle 90) and, for hex, "
                  "the paper's regularization f_Delta,hex. A range START:STOP:STEP runs the soap-film sequence: one "
                  "fit per value, each started from the previous one, into OUTDIR/H_<value>/, with "
                  "OUTDIR/sequence.json and the picture strip OUTDIR/sequence.png");
  sub->add_flag("--boundary-only", args.boundaryOnly,
                "Proximity to the surface's boundary curve only: the boundary vertices stay on it, the interior is "
                "free (a soap film spanning the boundary)");
  sub->add_option("--goal-h", args.goal,
                  "Goal of max |H_v - H| (1/length); default 1e-4 / the surface's bounding-box diagonal")
      ->check(CLI::PositiveNumber);
  sub->add_option("--hex-regularization", args.regularization,
                  "Weight of the paper's extra regularization f_Delta,hex = sum |2(u - v) - (v - w)|^2 with "
                  "--mean-curvature on a hex CAS (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e8));
}

int runMeanCurvatureFit(const MeanCurvatureArgs& args, const MeanCurvatureRun& run, const LatticeMesh& initial,
                        const ReferenceSurface& reference, GeneralCasOptions options, OutputFolder& folder,
                        const GlobalOptions& global, const LogFn& log) {
  std::vector<double> values;
  if (!args.values.empty()) {
    try {
      values = parseMeanCurvatureRange(args.values);
    } catch (const std::invalid_argument& e) {
      throw InputError("<arguments>", std::string("--mean-curvature: ") + e.what());
    }
    if (run.type == CasType::Tri)
      throw InputError("<arguments>", "--mean-curvature applies to --type hex and quad (with --angle 90) only");
    if (run.type == CasType::Quad && std::abs(run.angle - 90) > 1e-9)
      throw InputError("<arguments>", "--mean-curvature on a quad CAS needs --angle 90 (Definition 4: the mean "
                                      "curvature of a right-angled CAS)");
  }
  if (values.empty() && args.goal > 0) throw InputError("<arguments>", "--goal-h needs --mean-curvature");
  if (args.boundaryOnly && !reference.hasBoundary())
    throw InputError(run.input, "--boundary-only: the surface has no boundary");
  options.meanCurvature.boundaryOnly = args.boundaryOnly;
  // The mean-curvature terms need more Levenberg–Marquardt steps per round than the plain fit
  // (2): with 2 the rounds stall short of the goals; 10 reach them (docs/mean-curvature.md).
  options.iterationsPerRound = std::max(options.iterationsPerRound, 10);
  options.meanCurvature.goal = args.goal;
  options.meanCurvature.regularizationWeight = args.regularization;
  const std::string& staging = folder.staging();
  const LatticeMesh& first = initial;
  const bool sequence = values.size() > 1;

  if (!sequence) { // one fit into OUTDIR, as dupin fit does
    if (!values.empty()) {
      options.meanCurvature.enabled = true;
      options.meanCurvature.target = values[0];
    }
    const GeneralCas cas = fitGeneralCas(first, run.type, run.angle, reference, options, log);
    if (const std::vector<std::string> missed = cas.missedGoals(); !missed.empty()) {
      std::string message = "the fit of " + run.input + " did not meet its goals (" +
                            std::to_string(cas.metrics.rounds) + " rounds" +
                            (cas.metrics.stalled ? ", no more progress" : "") + "): ";
      for (size_t i = 0; i < missed.size(); ++i) message += (i ? "; " : "") + missed[i];
      if (!run.accept)
        throw ComputationError(message + "; nothing written (--accept keeps the result; --goal-h, --goal-pl, "
                                         "--goal-cons, --goal-ang set the goals; --max-rounds gives more rounds)");
      logMessage(log, LogLevel::Warning, message + "; written anyway (--accept)");
    }
    const std::vector<std::string> written = writeStep(staging, cas, run);
    folder.commit();
    if (!global.quiet) {
      std::printf("\n%s CAS on %s%s (lengths relative to the bounding-box diagonal)\n", toString(run.type),
                  run.input.c_str(), args.boundaryOnly ? ", proximity to its boundary only" : "");
      printRowHeader();
      printRow(cas, values.empty() ? "—" : sci(values[0]));
      std::printf("files:\n");
      for (const auto& f : written) std::printf("  %s\n", folder.finalOf(f).c_str());
    }
    return static_cast<int>(kExitOk);
  }

  // The sequence: each step from the previous result (vertices and edge vectors).
  const int decimals = decimalsFor(values);
  LatticeMesh start = first;
  GeneralCas previous;
  nlohmann::json steps = nlohmann::json::array();
  std::vector<std::string> folders, panels;
  std::vector<GeneralCas> results;
  const std::filesystem::path panelDir =
      std::filesystem::temp_directory_path() / ("dupin-strip-" + std::to_string(::getpid()));
  struct PanelCleanup {
    std::filesystem::path dir;
    ~PanelCleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  } cleanup{panelDir};
  auto writeSequenceJson = [&](const nlohmann::json* failed) {
    nlohmann::json doc = {
        {"format", "dupin.fit-sequence"},     {"version", 1},     {"source", run.input}, {"type", toString(run.type)},
        {"boundary_only", args.boundaryOnly}, {"values", values}, {"steps", steps}};
    if (failed) doc["failed"] = *failed;
    writeFileAtomically(staging + "/sequence.json", [&](std::ostream& out) { out << doc.dump(2) << '\n'; });
  };
  if (!global.quiet) {
    std::printf("\nsoap-film sequence on %s: %zu values of H from %s to %s%s\n", run.input.c_str(), values.size(),
                sci(values.front()).c_str(), sci(values.back()).c_str(),
                args.boundaryOnly ? ", proximity to the boundary only" : "");
    printRowHeader();
    std::fflush(stdout);
  }
  for (size_t i = 0; i < values.size(); ++i) {
    const std::string name = "H_" + fixed(values[i], decimals);
    options.meanCurvature.enabled = true;
    options.meanCurvature.target = values[i];
    options.meanCurvature.warmStart = i > 0 ? &previous : nullptr;
    logMessage(log, LogLevel::Info,
               "fit: sequence step " + std::to_string(i + 1) + " of " + std::to_string(values.size()) +
                   ", H = " + fixed(values[i], decimals));
    GeneralCas cas = fitGeneralCas(start, run.type, run.angle, reference, options, log);
    if (!global.quiet) {
      printRow(cas, fixed(values[i], decimals));
      std::fflush(stdout);
    }
    nlohmann::json row = rowOf(cas, i == 0 ? run.initSeconds : 0.0);
    row["folder"] = name;
    if (const std::vector<std::string> missed = cas.missedGoals(); !missed.empty()) {
      std::string message = "step " + std::to_string(i + 1) + " (H = " + fixed(values[i], decimals) +
                            ") of the sequence on " + run.input + " did not meet its goals: ";
      for (size_t k = 0; k < missed.size(); ++k) message += (k ? "; " : "") + missed[k];
      if (!run.accept) {
        std::string done;
        for (const auto& f : folders) done += (done.empty() ? "" : ", ") + folder.finalPath(f);
        nlohmann::json failed = row;
        failed["message"] = message;
        writeSequenceJson(&failed);
        folder.commit();
        throw ComputationError(
            message + "; " +
            (folders.empty()
                 ? std::string("no step written")
                 : "the earlier steps are written: " + done + " (and " + folder.finalPath("sequence.json") + ")") +
            "; --goal-h relaxes the mean-curvature goal (--goal-pl, --goal-cons, --goal-ang the others), "
            "--max-rounds gives more rounds, a smaller STEP smaller moves, --accept keeps every step");
      }
      logMessage(log, LogLevel::Warning, message + "; written anyway (--accept)");
    }
    writeStep(staging + "/" + name, cas, run);
    steps.push_back(row);
    folders.push_back(name);
    if (!run.noPng) {
      std::filesystem::create_directories(panelDir);
      const std::string panel = (panelDir / (name + ".png")).string();
      RenderOptions render;
      render.width = 640;
      render.height = 560;
      render.showScalarBar = false;
      renderToPng(panel,
                  retitled(fileScene(staging + "/" + name + "/cas_arcs.vtu"), "H = " + fixed(values[i], decimals),
                           {"max |H_v - H| " + column(cas.metrics.sH)}),
                  render);
      panels.push_back(panel);
    }
    start.mesh = cas.mesh;
    previous = std::move(cas);
  }
  writeSequenceJson(nullptr);
  if (!run.noPng) writeImageStrip(staging + "/sequence.png", panels);
  folder.commit();
  if (!global.quiet) {
    std::printf("files:\n");
    for (const auto& f : folders)
      std::printf("  %s/ (cas.json, cas_arcs.vtu, cas_nodes.vtu, figure23.json%s)\n", folder.finalPath(f).c_str(),
                  run.noPng ? "" : ", fit.png");
    std::printf("  %s\n", folder.finalPath("sequence.json").c_str());
    if (!run.noPng) std::printf("  %s\n", folder.finalPath("sequence.png").c_str());
  }
  return static_cast<int>(kExitOk);
}

} // namespace dupin::cli
