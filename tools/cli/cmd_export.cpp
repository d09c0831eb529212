// dupin export FILE.json --step OUT.step: exact CAD export of a cyclidic CAS or 3D structure.
#include "cli/cli_common.h"

#include "cas/cas_json.h"
#include "cas/strips.h"
#include "common/error.h"
#include "common/json_file.h"
#include "viz/step_export.h"
#include "volume/volume_json.h"

#include <chrono>
#include <cstdio>
#include <sstream>

namespace dupin::cli {

namespace {
struct ExportArgs {
  std::string input, step, what, units;
  std::string family = "u,v";
  bool noCheck = false;
};

/// --what: a comma-separated list of patches, cells, arcs, strips (empty: everything the input has,
/// strips excepted). `strips` (optional) is set when strips are asked for.
StepContents parseWhat(const std::string& what, bool isVolume, const std::string& input, bool* strips = nullptr) {
  StepContents c;
  if (strips) *strips = false;
  if (what.empty()) {
    c.cells = isVolume;
    return c;
  }
  c.patches = c.cells = c.arcs = false;
  std::stringstream in(what);
  std::string word;
  while (std::getline(in, word, ',')) {
    if (word == "patches")
      c.patches = true;
    else if (word == "cells")
      c.cells = true;
    else if (word == "arcs")
      c.arcs = true;
    else if (word == "strips" && !isVolume && strips)
      *strips = true;
    else if (word == "strips")
      throw InputError(input, "strips are exported from a cas.json (the developable strips of dupin strips); "
                              "a volume.json's layers have none");
    else if (word == "supports")
      throw InputError("--what", "\"supports\" cannot be exported yet (this dupin has no support model); use "
                                 "patches, cells, arcs, strips");
    else
      throw InputError("--what",
                       "unknown element \"" + word + "\" (use a comma-separated list of patches, cells, arcs)");
  }
  if (c.cells && !isVolume)
    throw InputError(input,
                     "a cas.json has no cells (--what cells needs a volume.json from dupin volume or dupin shell)");
  if (!c.patches && !c.cells && !c.arcs && !(strips && *strips)) throw InputError("--what", "nothing to export");
  return c;
}
/// The developable strips of the families in `families` ("u", "v" or "u,v"), one group per family
/// ("strips u", parts "strips u strip S edge E face F"), refused like dupin strips when a measure
/// misses its default tolerance.
void addStrips(StepModel& model, const CyclidicCas& cas, const std::string& families, const std::string& input,
               const LogFn& log) {
  std::stringstream in(families);
  std::string word;
  bool any = false;
  while (std::getline(in, word, ',')) {
    if (word != "u" && word != "v") throw InputError("--family", "\"" + word + "\" is not u or v (use u, v or u,v)");
    StripOptions options;
    options.family = word == "u" ? StripFamily::U : StripFamily::V;
    const StripModel strips = buildStripModel(cas, options, input, log);
    refuseBadStrips(strips, StripTolerances{}, input);
    NamedGroup<NamedPatch> group{"strips " + word, {}};
    for (const NamedBezierPatch& p : stripPatches(strips)) {
      RationalBiquadratic patch;
      patch.h = p.homogeneous;
      // strip<S>_edge<E>_face<F> -> "strips u strip S edge E face F"
      int strip = -1, edge = -1, face = -1;
      std::string name = p.name;
      if (std::sscanf(p.name.c_str(), "strip%d_edge%d_face%d", &strip, &edge, &face) == 3)
        name = "strip " + std::to_string(strip) + " edge " + std::to_string(edge) + " face " + std::to_string(face);
      group.items.push_back({"strips " + word + " " + name, patch});
    }
    model.patchGroups.push_back(std::move(group));
    any = true;
  }
  if (!any) throw InputError("--family", "no family given (use u, v or u,v)");
}
} // namespace

CommandRunner registerExport(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand("export", "Exact CAD export (STEP) of a cyclidic CAS or 3D structure");
  sub->footer("Writes the exact geometry as STEP (AP214, through OpenCASCADE), for FreeCAD, Rhino, CATIA ...:\n"
              "  patches  every cyclide patch as a rational B-spline surface of degree 2 x 2 (one Bezier span,\n"
              "           positive weights: a patch whose weights change sign is split into pieces, docs/step.md);\n"
              "           from a volume.json the faces of every vertex layer (layer 0 = the CAS)\n"
              "  cells    every cell as a closed solid bounded by its six patches (volume.json only)\n"
              "  arcs     every arc as a trimmed circle (a line when straight); from a volume.json also the\n"
              "           vertical arcs of every cell layer\n"
              "  strips   (cas.json) the developable strip model of dupin strips: its clipped tangent cones, one\n"
              "           group per family of --family (\"strips u\", parts \"strips u strip 3 edge 41 face 17\")\n"
              "Each layer is a named assembly (\"layer 1 cells\"), each element a named part (\"layer 1 face 17\",\n"
              "\"layer 0 edge 5\", \"layer 2 vertex 3\"; faces, edges, vertices numbered as in the JSON, from 0).\n"
              "Default --what: cells, patches and arcs for a volume.json; patches and arcs for a cas.json.\n"
              "Coordinates are written unscaled, tagged with --units (default m).\n"
              "Examples:\n"
              "  dupin shell data/designs/default.json -o out && dupin export out/volume.json --step out/cells.step "
              "--what cells\n"
              "  dupin export out/cas.json --step cas.step --what patches,arcs\n"
              "  dupin export out/cas.json --step strips.step --what strips --family u");
  sub->add_option("input", args->input, "cas.json (dupin cas) or volume.json (dupin volume, dupin shell)")->required();
  sub->add_option("--step", args->step, "Output STEP file")->required();
  sub->add_option("--what", args->what,
                  "Comma-separated: patches, cells, arcs, strips (cas.json: the developable strips "
                  "of dupin strips, for the families of --family)");
  sub->add_option("--family", args->family, "With --what strips: u, v or u,v")->capture_default_str();
  sub->add_flag("--no-check", args->noCheck, "Skip the BRepCheck_Analyzer validity check of every solid");
  addUnitsOption(sub, args->units);
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    const LogFn log = terminalLogger(global);
    const nlohmann::json doc = readJsonFile(args->input);
    if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string())
      throw InputError(args->input, "not a cas.json or volume.json written by dupin (no \"format\" key)");
    const std::string format = doc["format"].get<std::string>();
    StepModel model;
    std::string structure;
    if (format == "dupin.volume") {
      const StepContents contents = parseWhat(args->what, true, args->input);
      const VolumeStructure volume = volumeFromJson(doc, args->input);
      try {
        model = stepModelFromVolume(volume, contents);
      } catch (const InputError& e) {
        throw e.withFile(args->input);
      }
      structure = "volume.json";
    } else if (format == "dupin.cas") {
      if (doc.contains("kind") && doc["kind"] == "general")
        throw InputError(args->input, "a general CAS (dupin fit --type quad|hex|tri) has no cyclide patches to export; "
                                      "export needs a cyclidic CAS (dupin cas, dupin fit --type cyclidic) or a "
                                      "volume.json");
      bool strips = false;
      const StepContents contents = parseWhat(args->what, false, args->input, &strips);
      const CyclidicCas cas = casFromJson(doc, args->input);
      model = stepModelFromCas(cas, contents);
      if (strips) addStrips(model, cas, args->family, args->input, log);
      structure = "cas.json";
    } else {
      throw InputError(args->input, "format \"" + format + "\" is neither \"dupin.cas\" nor \"dupin.volume\"");
    }
    StepExportOptions options;
    options.checkSolids = !args->noCheck;
    options.units = args->units;
    options.threads = global.threads;
    const StepExportSummary s = writeStep(args->step, model, options, log);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!global.quiet) {
      std::printf("STEP export of a %s\n", structure.c_str());
      if (s.numPatches > 0)
        std::printf("  %-10s %d as %d B-spline faces (%d split for positive weights, %d negated)\n", "patches",
                    s.numPatches, s.numPatchFaces, s.numSplitPatches, s.numNegatedPatches);
      if (s.numCells > 0)
        std::printf("  %-10s %d closed solids, %d faces%s\n", "cells", s.numCells, s.numCellFaces,
                    options.checkSolids ? ", all valid (BRepCheck_Analyzer)" : "");
      if (s.numArcs > 0) std::printf("  %-10s %d (%d straight)\n", "arcs", s.numArcs, s.numStraightArcs);
      if (s.numPatchFaces + s.numCellFaces > 0)
        std::printf("  %-10s %s\n", "min weight", (sci(s.minWeightRatio) + " of the largest in its surface").c_str());
    }
    say(global, "wrote " + args->step);
    say(global, "done in " + sci(secs) + " s");
    return kExitOk;
  };
}

} // namespace dupin::cli
