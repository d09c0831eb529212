// dupin dof MESH: degrees of freedom of next layers (paper §5) and of interpolating CAS (paper §6),
// from the rank of the constraint Jacobian.
#include "cli/cli_common.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"
#include "volume/dof.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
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
  bool json = false;
  bool cas = false;
};

/// One row of the report: the measured result and, where known, the expected count.
struct Row {
  DofResult result;
  std::optional<int> expected;
  std::string formula; ///< e.g. "3+m+n"
};

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", x);
  return buf;
}

std::vector<Row> runExperiments(const PolygonMesh& mesh, const DofArgs& args, const DofOptions& options) {
  const std::optional<GridShape> grid = detectGrid(mesh);
  std::vector<Row> rows;
  Row layer{layerDof(mesh, args.layers, options, args.input), std::nullopt, ""};
  const std::string times = args.layers > 1 ? std::to_string(args.layers) : "";
  if (grid) {
    layer.expected = args.layers * (3 + grid->m + grid->n);
    layer.formula = times + (args.layers > 1 ? "(3+m+n)" : "3+m+n") + ", m=" + std::to_string(grid->m) +
                    " n=" + std::to_string(grid->n);
  }
  rows.push_back(layer);
  if (args.cas) {
    // Paper §6: 3 for a cyclidic CAS (one frame, propagated) on a connected, simply connected
    // mesh; 4 for an orthogonal quad CAS on a grid.
    Row cyclidic{cyclidicCasDof(mesh, options, args.input), std::nullopt, ""};
    if (grid) {
      cyclidic.expected = 3;
      cyclidic.formula = "paper 6";
    }
    rows.push_back(cyclidic);
    const MeshTopology topo = [&] {
      PolygonMesh oriented = mesh;
      orientFacesConsistently(oriented);
      return MeshTopology(oriented, args.input);
    }();
    if (topo.singularQuadVertices().empty()) {
      Row orthogonal{orthogonalCasDof(mesh, options, args.input), std::nullopt, ""};
      if (grid) {
        orthogonal.expected = 4;
        orthogonal.formula = "paper 6";
      }
      rows.push_back(orthogonal);
    }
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
  j["singular_values"] = row.result.singularValues;
  return j;
}

void printTable(const std::vector<Row>& rows) {
  std::printf("%-44s %8s %9s %6s %5s %9s %9s  %s\n", "experiment", "unknowns", "equations", "rank", "dof", "threshold",
              "gap", "expected");
  for (const Row& row : rows) {
    const DofResult& r = row.result;
    const std::string expected =
        row.expected ? std::to_string(*row.expected) + " (" + row.formula + ")" : std::string("-");
    std::printf("%-44s %8d %9d %6d %5d %9s %9s  %s\n", r.what.c_str(), r.unknowns, r.equations, r.rank, r.dof,
                sci(r.threshold).c_str(), sci(r.gap).c_str(), expected.c_str());
  }
  for (const Row& row : rows) {
    const DofResult& r = row.result;
    const auto& s = r.singularValues;
    auto at = [&](int k) { return k >= 1 && k <= static_cast<int>(s.size()) ? sci(s[k - 1]) : std::string("0"); };
    std::printf("  %s: sigma_max %s, sigma_%d %s | sigma_%d %s, residual at the point %s\n", r.what.c_str(),
                at(1).c_str(), r.rank, at(r.rank).c_str(), r.rank + 1, at(r.rank + 1).c_str(), sci(r.residual).c_str());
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
  sub->footer("The layers start as constant-distance offsets (exact 3D circular nets); the count is the\n"
              "dimension of the kernel of the circularity constraints' Jacobian there (dense SVD, at most\n"
              "2000 unknowns). Expected on an m x n grid: 3+m+n per layer (paper 5); with --cas also 3\n"
              "(cyclidic CAS) and 4 (orthogonal quad CAS) for interpolating the vertices (paper 6).\n"
              "Example: dupin generate cyclide -m 8 -n 8 -o c.obj && dupin dof c.obj --cas");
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
                  "Measure at a generic point: perturb the layers by this fraction of the mean edge length, "
                  "then project them back onto the constraint set (0 = at the offsets)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--seed", args->seed, "Random seed for --generic")->capture_default_str();
  sub->add_flag("--cas", args->cas, "Also count the interpolating cyclidic and orthogonal quad CAS (paper 6)");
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
    const std::vector<Row> rows = runExperiments(mesh, *args, options);
    warnIfDoubtful(log, rows);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (args->json) {
      nlohmann::json out = toJson(rows[0]);
      out.erase("experiment");
      if (args->cas) {
        out["experiments"] = nlohmann::json::array();
        for (const Row& row : rows) out["experiments"].push_back(toJson(row));
      }
      std::cout << out.dump() << '\n';
      return kExitOk;
    }
    if (!global.quiet) {
      std::printf("%s: %d vertices, %d faces\n", args->input.c_str(), mesh.numVertices(), mesh.numFaces());
      printTable(rows);
      std::printf("done in %s s\n", sci(secs).c_str());
    }
    return kExitOk;
  };
}

} // namespace dupin::cli
