// dupin circularize QUAD.obj [--reference SURFACE] -o circular.obj: make every face of a quad mesh
// circular (four concyclic vertices), close to the input or to a reference surface.
#include "cli/cli_common.h"

#include "cas/circularize.h"
#include "common/error.h"
#include "mesh/polygon_mesh.h"
#include "surface/reference_surface.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace dupin::cli {

namespace {
struct CircularizeArgs {
  std::string input;
  std::string output;
  std::string reference;
  double tolerance = CircularizeOptions{}.tolerance;
  int maxRounds = CircularizeOptions{}.maxRounds;
  double angleWeight = CircularizeOptions{}.angleWeight;
  bool keepPartial = false;
};

void printSummary(const GlobalOptions& g, const CircularizeResult& r, bool withReference) {
  if (g.quiet) return;
  std::ostringstream t;
  auto row = [&](const std::string& k, const std::string& v, const std::string& note = "") {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %-24s %-12s %s\n", k.c_str(), v.c_str(), note.c_str());
    t << buf;
  };
  t << "circularization (lengths relative to the bounding-box diagonal)\n";
  row("max face circularity", sci(r.maxCircularity), "face " + std::to_string(r.worstFace));
  row("faces not circular", std::to_string(r.failedFaces.size()), "of " + std::to_string(r.mesh.numFaces()));
  row("s_prox", withReference ? sci(r.sProx) : "n/a", withReference ? "max distance from the reference" : "");
  row("max vertex move", sci(r.maxMove));
  row("shortest edge", sci(r.shortestEdge), "of the median input edge");
  char angles[160];
  std::snprintf(angles, sizeof angles, "%.1f-%.1f deg", r.cornerAngles[0], r.cornerAngles[1]);
  char before[160];
  std::snprintf(before, sizeof before, "input %.1f-%.1f deg; largest change %.2f deg", r.inputCornerAngles[0],
                r.inputCornerAngles[1], r.maxCornerAngleChange);
  row("corner angles", angles, before);
  row("iterations / rounds", std::to_string(r.iterations) + " / " + std::to_string(r.rounds));
  row("time (s)", sci(r.seconds));
  std::cout << t.str();
}
} // namespace

CommandRunner registerCircularize(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<CircularizeArgs>();
  CLI::App* sub = app.add_subcommand("circularize", "Make every face of a quad mesh circular (a circular mesh)");
  sub->footer("Levenberg-Marquardt on one auxiliary circle per face (docs/benchmarks.md, issue 5). The result\n"
              "is written only if every face meets the tolerance; otherwise the faces that do not are\n"
              "listed (first 20), nothing is written (unless --keep-partial) and the exit status is 3.\n"
              "Example: dupin circularize noisy.obj --reference scan.stl -o circular.obj");
  sub->add_option("input", args->input, "Quad mesh (OBJ, OFF or PLY)")->required();
  sub->add_option("-o,--output", args->output, "Circular mesh to write (OBJ, OFF or PLY)")->required();
  sub->add_option("--reference", args->reference,
                  "Reference surface Φ (triangle mesh: OBJ, OFF, PLY or STL) to stay close to (f_prox)");
  sub->add_option("--tolerance", args->tolerance, "Largest accepted face circularity, relative to the diagonal")
      ->capture_default_str()
      ->check(CLI::Range(1e-16, 0.1));
  sub->add_option("--max-rounds", args->maxRounds, "Rounds of decreasing regularization")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sub->add_option("--angle-weight", args->angleWeight,
                  "Weight of keeping each corner angle near the input's (0: off; a principal net stays principal)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  sub->add_flag("--keep-partial", args->keepPartial, "Write the result even if some faces are not circular");
  return [args, &global]() {
    const LogFn log = terminalLogger(global);
    const PolygonMesh mesh = readMesh(args->input);
    say(global, "read " + args->input + ": " + std::to_string(mesh.numVertices()) + " vertices, " +
                    std::to_string(mesh.numFaces()) + " faces");
    std::unique_ptr<ReferenceSurface> reference;
    if (!args->reference.empty()) {
      reference = ReferenceSurface::read(args->reference);
      say(global, "reference " + args->reference + " (diagonal " + sci(reference->diagonal()) + ")");
    }
    CircularizeOptions options;
    options.tolerance = args->tolerance;
    options.maxRounds = args->maxRounds;
    options.angleWeight = args->angleWeight;
    options.threads = global.threads;
    CircularizeResult result;
    try {
      result = circularize(mesh, reference.get(), options, log);
    } catch (const InputError& e) {
      throw e.withFile(args->input); // circularize() names no file
    }
    printSummary(global, result, reference != nullptr);
    say(global, result.message);
    if (!result.converged) {
      std::string list;
      for (size_t i = 0; i < result.failedFaces.size() && i < 20; ++i)
        list += (i ? " " : "") + std::to_string(result.failedFaces[i]);
      if (result.failedFaces.size() > 20) list += " ... (" + std::to_string(result.failedFaces.size()) + " in all)";
      std::cerr << "dupin: failed: " << result.failedFaces.size() << " faces not circular within "
                << sci(args->tolerance) << ": " << list << '\n';
      if (!args->keepPartial) {
        std::cerr << "dupin: nothing written (use --keep-partial to write the partial result)\n";
        return static_cast<int>(kExitNotMet);
      }
    }
    writeMesh(args->output, result.mesh);
    say(global, "wrote " + args->output);
    return static_cast<int>(result.converged ? kExitOk : kExitNotMet);
  };
}

} // namespace dupin::cli
