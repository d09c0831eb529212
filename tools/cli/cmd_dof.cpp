// dupin dof MESH: degrees of freedom of next layers (paper §5) and of interpolating CAS (paper §6),
// from the rank of the constraint Jacobian.
#include "cli/cli_common.h"

#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"
#include "viz/spectrum_plot.h"
#include "volume/dof.h"
#include "volume/sparse_rank.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dupin::cli {

namespace {
struct DofArgs {
  std::string input;
  int layers = 1;
  double threshold = 1e-8;
  double spacing = 0.25;
  double generic = 0.0;
  unsigned seed = 1;
  double tolerance = 1e-9;
  bool genericBase = false;
  bool json = false;
  bool cas = false;
  std::string method = "auto";
  std::string plot; ///< PNG of the spectrum of the first experiment (and FILE_cas_*.png with --cas)
  int maxUnknowns = DofOptions{}.maxUnknowns;
};

/// One row of the report: the measured result and, where known, the expected count.
struct Row {
  DofResult result;
  std::optional<int> expected; ///< a count the measurement must reproduce (warned about otherwise)
  std::string note;            ///< the formula behind `expected`, or what is known without a number
};

bool isDisk(const MeshTopology& topo) {
  return topo.numComponents() == 1 && topo.eulerCharacteristic() == 1 && topo.boundaryLoops().size() == 1;
}

/// The --plot files: the layer experiment's, then (with --cas) the cyclidic and orthogonal CAS ones.
std::vector<std::string> plotPaths(const DofArgs& args) {
  if (args.plot.empty()) return {};
  std::vector<std::string> paths{args.plot};
  if (args.cas) {
    std::string stem = args.plot;
    if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".png") == 0) stem.resize(stem.size() - 4);
    paths.push_back(stem + "_cas_cyclidic.png");
    paths.push_back(stem + "_cas_orthogonal.png");
  }
  return paths;
}

/// Refuses an output file in a folder that does not exist or cannot be written, before any work.
void checkWritable(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(parent) || access(parent.c_str(), W_OK) != 0)
    throw OutputError(path, "its folder does not exist or is not writable");
}

/// Runs one experiment; one that is too large is skipped with one line (and recorded in `skipped`).
template <class Run>
std::optional<DofResult> attempt(Run run, const LogFn& log, std::vector<std::string>& skipped) {
  try {
    return run();
  } catch (const DofSizeError& e) {
    skipped.push_back(e.reason());
    logMessage(log, LogLevel::Warning, "experiment skipped: " + e.reason());
    return std::nullopt;
  }
}

std::vector<Row> runExperiments(const PolygonMesh& mesh, const DofArgs& args, const DofOptions& options,
                                const LogFn& log, std::vector<std::string>& skipped) {
  PolygonMesh oriented = mesh;
  orientFacesConsistently(oriented);
  const MeshTopology topo(oriented, args.input);
  const std::optional<GridShape> grid = gridShape(mesh);
  const std::string mn = grid ? ", m=" + std::to_string(grid->m) + " n=" + std::to_string(grid->n) : "";
  const int layers = args.layers;
  auto times = [&](const std::string& formula) {
    return layers > 1 ? std::to_string(layers) + "(" + formula + ")" : formula;
  };
  std::vector<Row> rows;

  const std::optional<DofResult> layerResult =
      attempt([&] { return layerDof(mesh, layers, options, args.input); }, log, skipped);
  Row layer{layerResult.value_or(DofResult{}), std::nullopt, ""};
  if (!layerResult) {
  } else if (grid) {
    layer.expected = layers * (3 + grid->m + grid->n);
    layer.note = times("3+m+n") + mn;
  } else {
    // Each cell has exactly 3 Miquel redundancies if nothing else degenerates.
    const int miquel = layers * (3 * topo.numVertices() - 2 * topo.numEdges() + topo.numFaces());
    layer.note = std::to_string(miquel) + " = " + times("3V-2E+F") + " if generic";
    const auto loops = topo.boundaryLoops();
    if (topo.numComponents() == 1 && topo.eulerCharacteristic() == 0 && loops.size() == 2 &&
        topo.singularQuadVertices().empty() && topo.numVertices() % loops[0].size() == 0) {
      const int n = static_cast<int>(loops[0].size()), m = topo.numVertices() / n - 1;
      layer.note += "; " + std::to_string(layers * (n + m + 1)) + " = " + times("n+m+1") +
                    " over a ring of revolution (n=" + std::to_string(n) + " m=" + std::to_string(m) + ")";
    }
  }
  if (layerResult) rows.push_back(layer);
  if (!args.cas) return rows;

  if (auto result = attempt([&] { return cyclidicCasDof(mesh, options, args.input); }, log, skipped)) {
    Row cyclidic{*result, std::nullopt, ""};
    if (isDisk(topo)) {
      cyclidic.expected = 3;
      cyclidic.note = "one frame, propagated";
    }
    rows.push_back(cyclidic);
  }
  if (!topo.singularQuadVertices().empty()) {
    logMessage(log, LogLevel::Info,
               "orthogonal CAS experiment skipped: " + std::to_string(topo.singularQuadVertices().size()) +
                   " singular vertices (an orthogonal quad CAS needs valence 4 inside, 2 or 3 on the boundary)");
  } else if (auto result = attempt([&] { return orthogonalCasDof(mesh, options, args.input); }, log, skipped)) {
    Row orthogonal{*result, std::nullopt, ""};
    if (grid && options.genericStep == 0.0) {
      orthogonal.expected = 3 + grid->m + grid->n;
      orthogonal.note = "3+m+n at a cyclidic CAS; the paper says 4";
    } else if (grid && grid->m == grid->n) {
      orthogonal.expected = 3 + grid->m;
      orthogonal.note = "3+m: one family of edges symmetric; the paper says 4";
    } else if (grid) {
      orthogonal.note = std::to_string(3 + grid->m) + " or " + std::to_string(3 + grid->n) +
                        " (3+m or 3+n: one family of edges symmetric); the paper says 4";
    }
    rows.push_back(orthogonal);
  }
  return rows;
}

nlohmann::json toJson(const Row& row) {
  nlohmann::json j;
  j["experiment"] = row.result.what;
  j["dof"] = row.result.dof;
  j["rank"] = row.result.rank;
  j["unknowns"] = row.result.unknowns;
  j["equations"] = row.result.equations;
  j["threshold"] = row.result.threshold;
  j["gap"] = row.result.gap;
  j["largest_gap_rank"] = row.result.largestGapRank;
  j["residual"] = row.result.residual;
  j["expected"] = row.expected ? nlohmann::json(*row.expected) : nlohmann::json(nullptr);
  j["note"] = row.note;
  j["method"] = row.result.method;
  j["sigma_max"] = row.result.sigmaMax;
  // singular_values[i] is sigma_{first_singular_index + i + 1}
  j["first_singular_index"] = row.result.first;
  j["singular_values"] = row.result.singularValues;
  j["iterations"] = row.result.iterations;
  j["converged"] = row.result.converged;
  j["seconds"] = row.result.seconds;
  // null: no walk asked for; 0: the walk to a generic point did not move (measured at the start)
  j["walk_steps"] = row.result.walkSteps < 0 ? nlohmann::json(nullptr) : nlohmann::json(row.result.walkSteps);
  return j;
}

void printTable(const std::vector<Row>& rows) {
  std::printf("%-44s %8s %9s %6s %5s %9s %9s %-9s %7s  %s\n", "experiment", "unknowns", "equations", "rank", "dof",
              "threshold", "gap", "method", "time/s", "expected");
  for (const Row& row : rows) {
    const DofResult& r = row.result;
    const std::string expected = row.expected       ? std::to_string(*row.expected) + " (" + row.note + ")"
                                 : row.note.empty() ? std::string("-")
                                                    : row.note;
    std::printf("%-44s %8d %9d %6d %5d %9s %9s %-9s %7.2f  %s\n", r.what.c_str(), r.unknowns, r.equations, r.rank,
                r.dof, sci(r.threshold).c_str(), sci(r.gap).c_str(), r.method == "sparse" ? "sparse" : "dense",
                r.seconds, expected.c_str());
  }
  for (const Row& row : rows) {
    const DofResult& r = row.result;
    auto at = [&](int k) {
      const double s = r.sigma(k);
      return std::isnan(s) ? std::string("?") : sci(s);
    };
    std::string around;
    for (int k = std::max(1, r.rank - 2); k <= std::min(r.unknowns, r.rank + 3); ++k)
      around += (k == r.rank + 1 ? " | " : " ") + std::string("sigma_") + std::to_string(k) + " " + at(k);
    std::printf("  %s: sigma_max %s,%s, residual at the point %s\n", r.what.c_str(), at(1).c_str(), around.c_str(),
                sci(r.residual).c_str());
  }
}

void warnIfDoubtful(const LogFn& log, const std::vector<Row>& rows) {
  for (const Row& row : rows) {
    const DofResult& r = row.result;
    if (r.largestGapRank != r.rank)
      logMessage(log, LogLevel::Warning,
                 r.what + ": the largest singular-value gap is at rank " + std::to_string(r.largestGapRank) +
                     ", not at the threshold's rank " + std::to_string(r.rank) + "; try another --threshold");
    if (r.residual > 1e-9)
      logMessage(log, LogLevel::Warning,
                 r.what + ": the evaluation point is off the constraint set by " + sci(r.residual) +
                     "; the count is not reliable");
    if (r.walkSteps == 0)
      logMessage(log, LogLevel::Warning,
                 r.what + ": the walk to a generic point did not move (no step projected back onto the constraint "
                          "set, down to 1/1000 of the step): this is the count at the start point; try a smaller "
                          "--generic or another --seed");
    if (!r.converged)
      logMessage(log, LogLevel::Warning,
                 r.what + ": the sparse iteration stopped before the singular values near the gap converged");
    if (row.expected && *row.expected != r.dof)
      logMessage(log, LogLevel::Warning,
                 r.what + ": measured " + std::to_string(r.dof) + ", expected " + std::to_string(*row.expected));
  }
}
} // namespace

CommandRunner registerDof(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<DofArgs>();
  CLI::App* sub = app.add_subcommand("dof", "Degrees of freedom of next layers (and of interpolating CAS) of a "
                                            "circular quad mesh, from the rank of the constraint Jacobian");
  sub->footer(
      "The layers start as constant-distance offsets (exact 3D circular nets); the count is the dimension\n"
      "of the kernel of the circularity constraints' Jacobian there (dense SVD up to 1500 unknowns, then the\n"
      "sparse path: shifted sparse Cholesky of J^T J, block inverse iteration, singular values from J; docs/dof.md).\n"
      "Experiments above --max-unknowns are skipped with one line.\n"
      "Expected on an m x n grid: 3+m+n per layer (paper sec. 5). With --cas also the interpolating CAS\n"
      "(paper sec. 6): 3 for cyclidic CAS; for orthogonal quad CAS the paper says 4, measured are 3+m+n at\n"
      "a cyclidic CAS and 3+m or 3+n at generic points (--generic).\n"
      "Example: dupin generate cyclide --rows 8 --cols 8 -o c.obj && dupin dof c.obj --cas");
  sub->add_option("mesh", args->input, "Circular quad mesh (OBJ, OFF or PLY)")->required();
  sub->add_option("--layers", args->layers, "Number of stacked layers over the mesh")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  sub->add_option("--threshold", args->threshold, "Rank threshold relative to the largest singular value")
      ->capture_default_str()
      ->check(CLI::Range(1e-15, 0.5));
  sub->add_option("--spacing", args->spacing, "Layer distance as a fraction of the mean edge length")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 10.0));
  sub->add_option("--generic", args->generic,
                  "Measure at a generic point of the constraint set: three random steps of this size along it "
                  "(fraction of the mean edge length; radians for the CAS experiments), each projected back "
                  "(0 = at the offsets and at the cyclidic CAS)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_flag("--generic-base", args->genericBase,
                "First move the whole net (base and layers) to a generic nearby 3D circular net, then measure over "
                "the moved base");
  sub->add_option("--seed", args->seed, "Random seed for --generic and --generic-base")->capture_default_str();
  sub->add_option("--tolerance", args->tolerance,
                  "Largest accepted face circularity, relative to the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_flag("--cas", args->cas, "Also count the interpolating cyclidic and orthogonal quad CAS (paper sec. 6)");
  sub->add_option("--method", args->method,
                  "Singular values by a dense SVD (all, the reference), the sparse path (the smallest), or auto "
                  "(dense up to 1500 unknowns)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "dense", "sparse"}));
  sub->add_option("--max-unknowns", args->maxUnknowns, "Skip experiments with more unknowns than this")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  sub->add_option("--plot", args->plot,
                  "Write a PNG of the singular-value spectrum with the threshold and the gap marked (the layer "
                  "experiment; with --cas also PLOT_cas_cyclidic.png and PLOT_cas_orthogonal.png)");
  sub->add_flag("--json", args->json, "Print one JSON object (dof, rank, unknowns, singular_values, ...)");
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    const LogFn log = terminalLogger(global);
    const PolygonMesh mesh = readMesh(args->input);
    DofOptions options;
    options.threshold = args->threshold;
    options.layerSpacing = args->spacing;
    options.genericStep = args->generic;
    options.seed = args->seed;
    options.genericBase = args->genericBase;
    options.circularityTolerance = args->tolerance;
    options.maxUnknowns = args->maxUnknowns;
    options.method = args->method == "dense"    ? DofMethod::Dense
                     : args->method == "sparse" ? DofMethod::Sparse
                                                : DofMethod::Auto;
    const std::vector<std::string> plots = plotPaths(*args);
    for (const std::string& path : plots) checkWritable(path);
    std::vector<std::string> skipped;
    const std::vector<Row> rows = runExperiments(mesh, *args, options, log, skipped);
    warnIfDoubtful(log, rows);
    for (const Row& row : rows) {
      const int i = row.result.what.rfind("layers", 0) == 0                 ? 0
                    : row.result.what.find("cyclidic") != std::string::npos ? 1
                                                                            : 2;
      if (i < static_cast<int>(plots.size())) writeSpectrumPlot(plots[i], row.result);
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (args->json) {
      // The layer experiment's fields at the top level (as before), if it ran.
      nlohmann::json out = nlohmann::json::object();
      if (!rows.empty() && rows[0].result.what.rfind("layers", 0) == 0) out = toJson(rows[0]);
      out.erase("experiment");
      if (args->cas) {
        out["experiments"] = nlohmann::json::array();
        for (const Row& row : rows) out["experiments"].push_back(toJson(row));
      }
      out["skipped"] = skipped;
      out["seconds_total"] = secs;
      out["peak_memory_mib"] = peakMemoryMiB();
      std::cout << out.dump() << '\n';
      return kExitOk;
    }
    if (!global.quiet) {
      std::printf("%s: %d vertices, %d faces\n", args->input.c_str(), mesh.numVertices(), mesh.numFaces());
      printTable(rows);
      std::printf("done in %s s, peak memory %.0f MiB\n", sci(secs).c_str(), peakMemoryMiB());
    }
    return kExitOk;
  };
}

} // namespace dupin::cli
