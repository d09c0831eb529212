// dupin cas IN.obj -o OUTDIR: the exact cyclidic CAS through a circular quad mesh.
#include "cli/cli_common.h"

#include "cli/cas_quality_cli.h"

#include "cas/cas_json.h"
#include "cas/mean_curvature.h"
#include "common/error.h"
#include "common/output_folder.h"
#include "mesh/polygon_mesh.h"
#include "surface/reference_surface.h"
#include "viz/cas_vtk.h"
#include "viz/paraview_script.h"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

namespace dupin::cli {

namespace {
struct CasArgs {
  std::string input;
  std::string outdir;
  double tolerance = 1e-9;
  std::vector<double> offsets;
  bool noVtk = false;
  bool force = false;
  bool allowTornEdges = false;
  std::string reference;
  CasQualityLimits limits;
};

void printMetrics(const GlobalOptions& g, const CasMetrics& m, const HolonomyReport& h, const CasQuality& q,
                  const CasQualityLimits& limits, const MeanCurvatureSummary& H) {
  if (g.quiet) return;
  std::ostringstream t;
  auto row = [&](const std::string& k, const std::string& v, const std::string& note = "") {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %-26s %-12s %s\n", k.c_str(), v.c_str(), note.c_str());
    t << buf;
  };
  t << "cyclidic CAS (lengths relative to the bounding-box diagonal " << sci(m.diagonal) << ")\n";
  row("vertices / edges / faces",
      std::to_string(m.numVertices) + " / " + std::to_string(m.numEdges) + " / " + std::to_string(m.numFaces));
  row("singular vertices", std::to_string(m.numSingularVertices));
  row("max face circularity", sci(m.maxCircularity), "face " + std::to_string(m.worstCircularFace));
  row("s_pl (deg)", sci(m.sPl), "tangent plane per node");
  row("s_cons", sci(m.sCons), "arc end tangents consistent");
  row("s_symm", sci(m.sSymm), "symmetric edges");
  row("s_ang (90 deg)", sci(m.sAng), "edges meet at right angles");
  row("holonomy: faces", sci(h.maxFace), "frames around each face");
  row("holonomy: loops", sci(h.maxCycle), std::to_string(h.numNonTreeEdges) + " independent cycles");
  row("holonomy: singular", sci(h.maxSingular),
      std::to_string(h.singular.size()) + " vertices, " + std::to_string(h.labelSeamEdges) + " seam edges");
  row("normal deviation (deg)", sci(m.maxNormalDeviationDeg), "mean " + sci(m.meanNormalDeviationDeg));
  row("patches: purity", sci(m.maxPatchPurity), std::to_string(m.numUmbilicPatches) + " umbilic (sphere/plane)");
  row("patches: orthogonality", sci(m.maxPatchOrthogonalityError),
      "max |cos(f_u, f_v)|" + (m.numUmbilicRootsNotFound
                                   ? "; " + std::to_string(m.numUmbilicRootsNotFound) + " umbilic scales not found"
                                   : std::string()));
  if (H.defined > 0)
    row("mean curvature H", sci(H.min) + " .. " + sci(H.max),
        "mean " + sci(H.mean) + " over " + std::to_string(H.defined) + " nodes" +
            (H.undefined ? " (" + std::to_string(H.undefined) + " undefined)" : std::string()));
  row("torn edges", std::to_string(m.numTornEdges),
      m.numTornEdges ? "patches meet in two curves (side mismatch " + sci(m.maxPatchSideMismatch) + ")" : "");
  for (const TableRow& r : casQualityRows(q, limits)) row(r.key, r.value, r.note);
  std::cout << t.str();
}

std::string offsetTag(size_t i) {
  return "offset" + std::to_string(i + 1);
}
} // namespace

CommandRunner registerCas(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<CasArgs>();
  CLI::App* sub = app.add_subcommand("cas", "Build the exact cyclidic CAS through a circular quad mesh");
  sub->footer("Writes OUTDIR/cas.json (docs/cas-json.md), OUTDIR/cas.obj and, unless --no-vtk,\n"
              "OUTDIR/cas_patches.vtu, cas_arcs.vtu, cas_nodes.vtu for ParaView and open_in_paraview.py\n"
              "(paraview --script=OUTDIR/open_in_paraview.py opens them in a ready view).\n"
              "Quality gate (docs/cas-json.md, \"Quality\"): a CAS with an arc of 180 degrees or more or a\n"
              "crossed or folded patch is refused (exit 3, nothing written), and with --reference also one\n"
              "whose arcs turn by more than 15 degrees, whose normals deviate by more than 5 degrees or whose\n"
              "patches stray more than 1% of the diagonal from the surface; the message names the worst\n"
              "edges/faces and the option that relaxes the limit.\n"
              "Example: dupin generate dome -o dome.obj && dupin cas dome.obj -o out/");
  sub->add_option("input", args->input, "Circular quad mesh (OBJ, OFF or PLY)")->required();
  sub->add_option("-o,--output", args->outdir, "Output folder (created if missing)")->required();
  sub->add_option("--tolerance", args->tolerance,
                  "Largest accepted face circularity, relative to the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--offsets", args->offsets,
                  "Also write constant-distance offsets v + d n_v (mesh units), e.g. --offsets 0.1,0.2")
      ->delimiter(',');
  sub->add_flag("--no-vtk", args->noVtk, "Do not write the .vtu files");
  sub->add_flag("--allow-torn-edges", args->allowTornEdges,
                "Write the CAS even where patches on either side of an edge meet in different curves (around "
                "interior vertices of valence 3 or 5); the torn edges are listed in cas.json");
  sub->add_option("--reference", args->reference,
                  "Reference surface (triangle mesh: OBJ, OFF, PLY or STL) the CAS should follow: measures and "
                  "gates its normals, patch distances and arc turning against it");
  addCasQualityOptions(sub, args->limits, true, true);
  addForceOption(sub, args->force);
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    const LogFn log = terminalLogger(global);
    OutputFolder folder(args->outdir, "cas", args->force); // fail early, before the work
    const std::string& outdir = folder.staging();
    const PolygonMesh mesh = readMesh(args->input);
    say(global, "read " + args->input + ": " + std::to_string(mesh.numVertices()) + " vertices, " +
                    std::to_string(mesh.numFaces()) + " faces");
    CasOptions options;
    options.tolerance = args->tolerance;
    options.allowTornEdges = true; // judged below, after the quality gate (whose message says more)
    std::unique_ptr<ReferenceSurface> reference;
    CasQualityOptions qualityOptions;
    if (!args->reference.empty()) {
      const PolygonMesh surfaceMesh = readSurfaceMesh(args->reference);
      reference = ReferenceSurface::fromMesh(surfaceMesh, args->reference);
      qualityOptions.referenceArea = surfaceArea(surfaceMesh);
      options.reference = reference.get(); // the 3 free parameters: closest to the reference
    }
    const CyclidicCas cas = buildCyclidicCas(mesh, options, args->input, log);
    const CasQuality quality = measureCasQuality(cas, reference.get(), qualityOptions);
    printMetrics(global, cas.metrics, cas.holonomy, quality, args->limits, summarizeMeanCurvature(meanCurvature(cas)));
    enforceCasQuality(quality, args->limits, "the cyclidic CAS of " + args->input, QualityHintStyle::CommandLine, log);
    if (cas.metrics.numTornEdges > 0) {
      if (!args->allowTornEdges && !args->limits.accept) refuseTornEdges(cas, args->input);
      logMessage(log, LogLevel::Warning,
                 describeTornEdges(cas) + "; written anyway (" +
                     (args->allowTornEdges ? "--allow-torn-edges" : "--accept") + "), listed in cas.json");
    }
    std::vector<std::string> written;
    auto writeOne = [&](const CyclidicCas& c, const CasQuality& q, const std::string& stem) {
      writeCasJson(outdir + "/" + stem + ".json", c, args->input, &q, args->reference);
      written.push_back(outdir + "/" + stem + ".json");
      PolygonMesh out = c.mesh;
      writeMesh(outdir + "/" + stem + ".obj", out);
      written.push_back(outdir + "/" + stem + ".obj");
      if (!args->noVtk)
        for (const auto& f : writeCasVtk(outdir + "/" + stem, c, &q)) written.push_back(f);
    };
    writeOne(cas, quality, "cas");
    for (size_t i = 0; i < args->offsets.size(); ++i) {
      const CyclidicCas off = offsetCas(cas, args->offsets[i]);
      // An offset is no longer on the reference: only the intrinsic limits (arcs, folds) apply.
      const CasQuality offQuality = measureCasQuality(off);
      say(global, "offset " + std::to_string(args->offsets[i]) + ": max face circularity " +
                      sci(off.metrics.maxCircularity) + ", s_symm " + sci(off.metrics.sSymm) +
                      ", arcs turn <= " + sci(offQuality.maxTurningDeg) + " deg, " +
                      std::to_string(offQuality.numFoldedPatches) + " folded patches");
      enforceCasQuality(offQuality, args->limits, "the offset " + sci(args->offsets[i]) + " of the CAS",
                        QualityHintStyle::CommandLine, log);
      writeOne(off, offQuality, "cas_" + offsetTag(i));
    }
    if (!args->noVtk) written.push_back(writeParaViewScript(outdir + "/open_in_paraview.py", written));
    folder.commit();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& f : written) say(global, "wrote " + folder.finalOf(f));
    say(global,
        "done in " + sci(secs) + " s." +
            (args->noVtk ? "" : " Open in ParaView: paraview --script=" + folder.finalPath("open_in_paraview.py")));
    return kExitOk;
  };
}

} // namespace dupin::cli
