// dupin strips CAS.json --family u|v -o OUTDIR: the developable strip model of a cyclidic CAS.
#include "cli/cli_common.h"

#include "cas/cas_json.h"
#include "cas/strip_files.h"
#include "cas/strips.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/output_folder.h"
#include "viz/strips_vtk.h"

#include <chrono>
#include <cstdio>

namespace dupin::cli {

namespace {
struct StripsArgs {
  std::string input, outdir, family = "u";
  StripTolerances tolerances;
  int samples = 16, seamSamples = 128;
  bool force = false;
};

CyclidicCas readCyclidicCas(const std::string& path) {
  const nlohmann::json doc = readJsonFile(path);
  if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string())
    throw InputError(path, "not a cas.json written by dupin (no \"format\" key)");
  if (doc["format"] != "dupin.cas")
    throw InputError(path, "format \"" + doc["format"].get<std::string>() +
                               "\" is not \"dupin.cas\"; strips need a cyclidic CAS (dupin cas, dupin fit --type "
                               "cyclidic)");
  if (doc.contains("kind") && doc["kind"] == "general")
    throw InputError(path, "a general CAS (dupin fit --type quad|hex|tri) has no cyclide patches to carry tangent "
                           "cones; strips need a cyclidic CAS (dupin cas, dupin fit --type cyclidic)");
  return casFromJson(doc, path);
}

std::string edgeLabel(const StripModel& model, int i) {
  if (i < 0) return "-";
  const StripEdge& e = model.edges[i];
  return "strip " + std::to_string(e.strip) + ", edge " + std::to_string(e.edge);
}
} // namespace

CommandRunner registerStrips(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<StripsArgs>();
  CLI::App* sub = app.add_subcommand("strips", "Developable strip model of a cyclidic CAS: tangent cones along one "
                                               "family of edges (paper §4, Prop. 8)");
  sub->footer(
      "Along every edge of the chosen family the right circular cone (or cylinder, or plane) tangent to the\n"
      "cyclide patches along that edge. Consecutive cones of a flow line share their ruling and tangent plane\n"
      "at the node, so each flow line carries one smooth developable strip; neighbouring strips meet in\n"
      "planar conics (one per face: the middle row of its rational Bézier net). Writes into OUTDIR:\n"
      "  strips.vtu       the cones clipped to the strips, exact rational Bézier quadrilaterals (one per\n"
      "                   edge and adjacent face); cell data strip, edge, face, side, cone_type\n"
      "  strips.json      per edge the cone (apex, axis, half-angle), cylinder (axis, radius) or plane; per\n"
      "                   face the seam conic (plane, type, implicit coefficients, control points, samples)\n"
      "  strips_flat.svg  every strip developed isometrically into the plane, labelled S<strip>\n"
      "Family u: the edges parallel to the first edge of face 0 (its faces[0][0] -> faces[0][1]); v: the others.\n"
      "Every measure is held to its limit (exit 3 naming the worst strip / edge, nothing written): tangency of\n"
      "the cones to the patches, G1 at the nodes, planarity and conicity of the seams, lengths of the\n"
      "developments (docs/strips.md).\n"
      "Examples:\n"
      "  dupin generate torus --rows 6 --cols 6 -o torus.obj && dupin cas torus.obj -o out\n"
      "  dupin strips out/cas.json --family u -o out/strips_u\n"
      "  dupin strips out/cas.json --family v -o out/strips_v --max-length-error 1e-8");
  sub->add_option("input", args->input, "cas.json of a cyclidic CAS (dupin cas, dupin fit --type cyclidic)")
      ->required();
  sub->add_option("--family", args->family, "Which family of edges carries the strips: u or v")
      ->capture_default_str()
      ->check(CLI::IsMember({"u", "v"}));
  sub->add_option("-o,--output", args->outdir, "Output folder (created if missing)")->required();
  sub->add_option("--max-tangency-error", args->tolerances.tangency,
                  "Largest accepted sin(angle) between patch and cone normals along an edge (and distance of the "
                  "clipped cone from its cone, relative to the diagonal)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--max-g1-error", args->tolerances.g1,
                  "Largest accepted sin(angle) between consecutive cones' normals along the ruling at their node")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--max-seam-residual", args->tolerances.seam,
                  "Largest accepted distance of a seam from its fitted plane and conic, relative to the diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--max-length-error", args->tolerances.length,
                  "Largest accepted relative change of a length (flow-line arc, ruling, seam) by the development")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--samples", args->samples, "Samples per edge for the tangency measure")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  sub->add_option("--seam-samples", args->seamSamples,
                  "Points per seam in strips_flat.svg and its length measure, minus one (a multiple of 4; the "
                  "lengths are extrapolated from 1/1, 1/2 and 1/4 of them)")
      ->capture_default_str()
      ->check(CLI::Range(4, 4096))
      ->check([](const std::string& s) { return std::stoi(s) % 4 == 0 ? std::string() : "not a multiple of 4"; });
  addForceOption(sub, args->force);
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    OutputFolder folder(args->outdir, "strips", args->force); // fail early, before the work
    const CyclidicCas cas = readCyclidicCas(args->input);
    StripOptions options;
    options.family = stripFamilyFromString(args->family);
    options.samples = args->samples;
    options.seamSamples = args->seamSamples;
    const StripModel model = buildStripModel(cas, options, args->input, terminalLogger(global));
    const StripMetrics& m = model.metrics;
    if (!global.quiet) {
      int closed = 0;
      for (const Strip& s : model.strips) closed += s.closed ? 1 : 0;
      std::printf("%zu strips (family %s, %d closed), %zu edges, %zu clipped cone pieces, %zu seams\n",
                  model.strips.size(), args->family.c_str(), closed, model.edges.size(), model.pieces.size(),
                  model.seams.size());
      std::printf("  %-26s %d cones, %d cylinders, %d planes\n", "tangent developables", m.numCones, m.numCylinders,
                  m.numPlanes);
      std::printf("  %-26s %-12s %s\n", "max tangency error", sci(m.maxTangencyError).c_str(),
                  ("sin angle, patch vs cone normals (" + edgeLabel(model, m.worstTangencyEdge) + ")").c_str());
      std::printf("  %-26s %-12s %s\n", "max cone residual", sci(m.maxConeResidual).c_str(),
                  ("of the diagonal (" + edgeLabel(model, m.worstConeResidualEdge) + ")").c_str());
      std::printf("  %-26s %-12s %s\n", "max G1 error", sci(m.maxG1Error).c_str(),
                  ("sin angle at the nodes (" + edgeLabel(model, m.worstG1Edge) + ")").c_str());
      std::printf("  %-26s %-12s %s\n", "max seam residual", sci(m.maxSeamResidual).c_str(),
                  ("plane and conic fit, of the diagonal (face " + std::to_string(m.worstSeamFace) + ")").c_str());
      std::printf("  %-26s %-12s %s\n", "max development error", sci(m.maxLengthError).c_str(),
                  ("relative length change (strip " + std::to_string(m.worstLengthStrip) + ")").c_str());
    }
    refuseBadStrips(model, args->tolerances, args->input);
    const std::string& dir = folder.staging();
    writeStripsVtk(dir + "/strips.vtu", model);
    writeStripsJson(dir + "/strips.json", model, args->input);
    writeStripsSvg(dir + "/strips_flat.svg", model);
    const std::vector<std::string> written = folder.commit();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& f : written) say(global, "wrote " + f);
    say(global, "done in " + sci(secs) + " s");
    return kExitOk;
  };
}

} // namespace dupin::cli
