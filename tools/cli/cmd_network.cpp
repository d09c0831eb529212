// dupin network SURFACE (--spacing h | --rows R --cols C) -o quad.obj: a quad mesh on a reference
// surface whose edges follow its principal curvature lines (the start of a cyclidic CAS).
// dupin surface KIND -o FILE: analytic reference surfaces as triangle meshes (examples, tests).
#include "cli/cli_common.h"

#include "common/error.h"
#include "mesh/polygon_mesh.h"
#include "surface/analytic_surfaces.h"
#include "surface/curvature_network.h"
#include "surface/reference_surface.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace dupin::cli {

namespace {

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

struct NetworkArgs {
  std::string input;
  std::string output;
  double spacing = 0;
  int rows = 0;
  int cols = 0;
  double smoothing = NetworkOptions{}.smoothingRings;
  double speedWeight = NetworkOptions{}.speedWeight;
  bool wholeCells = false;
};

void printSummary(const GlobalOptions& g, const NetworkResult& r) {
  if (g.quiet) return;
  std::ostringstream t;
  auto row = [&](const std::string& k, const std::string& v, const std::string& note = "") {
    char buf[320];
    std::snprintf(buf, sizeof buf, "  %-26s %-12s %s\n", k.c_str(), v.c_str(), note.c_str());
    t << buf;
  };
  t << "curvature-line network\n";
  row("vertices / quads", std::to_string(r.quads.numVertices()) + " / " + std::to_string(r.quads.numFaces()));
  row("grid", std::to_string(r.gridCols) + " x " + std::to_string(r.gridRows), "step " + sci(r.du) + " x " + sci(r.dv));
  row("edge angle to the field", sci(r.meanAngleError) + " deg", "mean; max " + sci(r.maxAngleError) + " deg");
  row("umbilic vertices", std::to_string(r.umbilicVertices),
      "in " + std::to_string(r.umbilicRegions.size()) + " region(s); directions interpolated there");
  for (size_t k = 0; k < r.umbilicRegions.size() && k < 5; ++k) {
    const UmbilicRegion& u = r.umbilicRegions[k];
    std::ostringstream at;
    at << "at (" << sci(u.centroid.x()) << ", " << sci(u.centroid.y()) << ", " << sci(u.centroid.z()) << "), radius "
       << sci(u.radius) << "; "
       << (u.coveredFraction >= 0.5 ? "under the network (followed through)"
                                    : "a hole or edge of the network: the (u, v) map folds there");
    row("  region " + std::to_string(k + 1), std::to_string(u.vertices) + " vertices", at.str());
  }
  row("vertices without estimate", std::to_string(r.unfittedVertices));
  row("covered", sci(100 * r.coveredAreaFraction) + " %",
      "of the surface's area lies under the quads (area of the surface under them / its area)");
  row("quad area", sci(100 * r.quadAreaFraction) + " %", "the quads' own area / the surface's area");
  int onBoundary = 0, onFold = 0;
  for (size_t v = 0; v < r.onSurfaceBoundary.size(); ++v) {
    onBoundary += r.onSurfaceBoundary[v];
    onFold += r.onFoldBoundary[v];
  }
  row("cells cut by the boundary", std::to_string(r.boundaryQuads),
      "kept, corners moved onto it; " + std::to_string(r.droppedBoundaryQuads) + " degenerate ones dropped");
  row("vertices on the boundary", std::to_string(onBoundary),
      "of the surface (and " + std::to_string(onFold) + " on the rim of folded regions)");
  row("uncovered: folds", sci(100 * r.uncoveredByFolds) + " %",
      "of the area: the (u, v) map folds there (umbilics, singular directions; no singular vertices built)");
  row("uncovered: rim", sci(100 * r.uncoveredInDomain) + " %",
      "of the area: unfolded but under no quad (dropped degenerate cells, chords at the boundary)");
  row("folded triangles", std::to_string(r.flippedTriangles), "of the (u, v) map; no grid points taken from them");
  row("combing seams", std::to_string(r.combingSeams), "edges where the direction field flips");
  row("dropped cells", std::to_string(r.droppedQuads), "whole cells, to keep the network manifold and connected");
  row("time (s)", sci(r.seconds));
  std::cout << t.str();
}

struct SurfaceArgs {
  std::string kind;
  std::string output;
  int resolution = 40;
  std::vector<double> axes;
  double angle = -1;
  double radius = 1;
  std::vector<double> zRange = {-0.8, 1.2};
};

} // namespace

CommandRunner registerNetwork(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<NetworkArgs>();
  CLI::App* sub = app.add_subcommand(
      "network", "Quad mesh on a reference surface along its principal curvature lines (input of circularize)");
  sub->footer("Principal directions by jet fitting, a smoothed line field, two level-set functions u, v whose\n"
              "gradients follow the two principal directions, and the grid of their level sets (paper §3-4).\n"
              "The surface must be connected and disk-like (one boundary loop). Umbilic regions are listed:\n"
              "principal directions are undefined there and the network follows the surrounding lines.\n"
              "Example: dupin network scan.stl --spacing 0.5 -o quads.obj && \\\n"
              "         dupin circularize quads.obj --reference scan.stl -o circular.obj");
  sub->add_option("surface", args->input, "Reference surface: triangle mesh (OBJ, OFF, PLY or STL)")->required();
  sub->add_option("-o,--output", args->output, "Quad mesh to write (OBJ, OFF or PLY)")->required();
  auto* spacing =
      sub->add_option("--spacing", args->spacing, "Grid step (about the edge length), in the surface's units")
          ->check(CLI::PositiveNumber);
  auto* rows = sub->add_option("--rows", args->rows, "Grid cells along the second principal direction")
                   ->check(CLI::Range(1, 100000));
  auto* cols = sub->add_option("--cols", args->cols, "Grid cells along the first principal direction")
                   ->check(CLI::Range(1, 100000));
  spacing->excludes(rows)->excludes(cols);
  rows->needs(cols);
  cols->needs(rows);
  sub->add_option("--smoothing", args->smoothing, "Smoothing length of the direction field, in mean edge lengths")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  sub->add_option("--speed-weight", args->speedWeight,
                  "Weight of unit speed against alignment in the level-set fits (larger: more even spacing)")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1e6));
  sub->add_flag("--whole-cells", args->wholeCells,
                "Keep whole grid cells only (a staircase), not the cells cut by the boundary");
  return [args, &global]() {
    if (args->spacing <= 0 && (args->rows <= 0 || args->cols <= 0))
      throw InputError("<arguments>", "give --spacing, or --rows and --cols");
    const LogFn log = terminalLogger(global);
    const PolygonMesh mesh = readSurfaceMesh(args->input);
    say(global, "read " + args->input + ": " + std::to_string(mesh.numVertices()) + " vertices, " +
                    std::to_string(mesh.numFaces()) + " faces");
    NetworkOptions options;
    options.spacing = args->spacing;
    options.rows = args->rows;
    options.cols = args->cols;
    options.smoothingRings = args->smoothing;
    options.speedWeight = args->speedWeight;
    options.boundaryCells = !args->wholeCells;
    const NetworkResult result = curvatureNetwork(mesh, options, args->input, log);
    printSummary(global, result);
    writeMesh(args->output, result.quads);
    say(global, "wrote " + args->output);
    return static_cast<int>(kExitOk);
  };
}

CommandRunner registerSurface(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<SurfaceArgs>();
  CLI::App* sub = app.add_subcommand("surface", "Write an analytic reference surface as a triangle mesh");
  sub->footer("Kinds: ellipsoid-cap (axes A,B,C; cap angle around +z, default 60 deg), saddle (the hyperbolic\n"
              "paraboloid z = (x²/A² - y²/B²)/2 over the disk of --radius), catenoid (r = A cosh(z/A) over\n"
              "--z-range, swept by --angle, default 150 deg). Vertices lie exactly on the surface.\n"
              "Example: dupin surface saddle --axes 1.2,1.6 --radius 1 -o saddle.obj");
  sub->add_option("kind", args->kind, "ellipsoid-cap, saddle or catenoid")
      ->required()
      ->check(CLI::IsMember({"ellipsoid-cap", "saddle", "catenoid"}));
  sub->add_option("-o,--output", args->output, "Triangle mesh to write (OBJ, OFF or PLY)")->required();
  sub->add_option("--resolution", args->resolution, "Edges along the radial (or axial) direction")
      ->capture_default_str()
      ->check(CLI::Range(1, 2000));
  sub->add_option("--axes", args->axes,
                  "Semi-axes: A,B,C (ellipsoid-cap, default 3,1.5,2), A,B (saddle, default "
                  "1.2,1.6), A (catenoid, default 1)")
      ->delimiter(',');
  sub->add_option("--angle", args->angle, "Cap polar angle (ellipsoid-cap) or sweep (catenoid), degrees");
  sub->add_option("--radius", args->radius, "Disk radius of the saddle")->capture_default_str();
  sub->add_option("--z-range", args->zRange, "Axial range of the catenoid")->expected(2)->delimiter(',');
  return [args, &global]() {
    const char* const kArguments = "<arguments>";
    std::unique_ptr<AnalyticSurface> surface;
    const std::vector<double>& a = args->axes;
    auto needAxes = [&](size_t n, std::vector<double> defaults) {
      if (a.empty()) return defaults;
      if (a.size() != n)
        throw InputError(kArguments, "--axes needs " + std::to_string(n) + " values for " + args->kind);
      return a;
    };
    try {
      if (args->kind == "ellipsoid-cap") {
        const auto v = needAxes(3, {3, 1.5, 2});
        surface =
            std::make_unique<EllipsoidCap>(v[0], v[1], v[2], (args->angle < 0 ? 60 : args->angle) * kRadiansPerDegree);
      } else if (args->kind == "saddle") {
        const auto v = needAxes(2, {1.2, 1.6});
        surface = std::make_unique<HyperbolicParaboloid>(v[0], v[1], args->radius);
      } else {
        const auto v = needAxes(1, {1});
        if (!(args->zRange[0] < args->zRange[1])) throw InputError(kArguments, "--z-range must be increasing");
        surface = std::make_unique<SurfaceOfRevolution>(SurfaceOfRevolution::catenoid(
            v[0], args->zRange[0], args->zRange[1], (args->angle < 0 ? 150 : args->angle) * kRadiansPerDegree));
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(kArguments, e.what());
    }
    const PolygonMesh mesh = surface->mesh(args->resolution);
    writeMesh(args->output, mesh);
    say(global, "wrote " + args->output + ": " + std::to_string(mesh.numVertices()) + " vertices, " +
                    std::to_string(mesh.numFaces()) + " triangles");
    return static_cast<int>(kExitOk);
  };
}

} // namespace dupin::cli
