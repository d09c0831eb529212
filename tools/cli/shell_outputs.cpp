#include "cli/shell_outputs.h"

#include "common/error.h"
#include "viz/cas_vtk.h"
#include "viz/isosurface_vtk.h"
#include "viz/paraview_script.h"
#include "viz/render.h"
#include "viz/step_export.h"
#include "viz/tets_vtk.h"
#include "viz/volume_vtk.h"
#include "volume/level_set.h"
#include "volume/tet_mesh.h"

#include <chrono>

namespace dupin::cli {

void checkShellOutputsPossible(const Design& design) {
  if (design.outputs.png && !displayAvailable())
    throw InputError(design.file,
                     "outputs.png needs a display: run under 'xvfb-run -a dupin shell ...' or pass --no-png");
}

ShellOutputReport writeShellOutputs(const std::string& outdir, const Design& design, const CyclidicCas& cas,
                                    const VolumeStructure& vol, const GlobalOptions& global, const LogFn& log,
                                    const CasQuality* quality) {
  ShellOutputReport rep;
  auto timed = [&](const std::string& what, auto&& fn) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!global.quiet) std::printf("      %s ...\n", what.c_str());
    std::fflush(stdout);
    fn();
    rep.times.emplace_back(what, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  if (design.outputs.vtk) {
    timed("VTK", [&] {
      for (const auto& f : writeCasVtk(outdir + "/cas", cas, quality)) rep.files.push_back(f);
      rep.files.push_back(writeCellsVtu(outdir + "/cells.vtu", vol));
      if (design.outputs.subdivide > 0)
        rep.files.push_back(writeLinearCellsVtu(outdir + "/cells_linear.vtu", vol, design.outputs.subdivide));
      for (const auto& f : writeLayersVtm(outdir + "/layers.vtm", vol)) rep.files.push_back(f);
    });
  }
  if (design.outputs.vdb) {
    timed("level sets", [&] {
      LevelSetOptions o;
      o.voxelSize = design.outputs.voxel > 0 ? design.outputs.voxel : vol.metrics.diagonal / 400.0;
      o.threads = global.threads;
      o.isosurfaces = design.outputs.isosurfaces;
      const LevelSetSummary s = writeShellLevelSets(outdir + "/shell.vdb", vol, o, log);
      rep.files.push_back(outdir + "/shell.vdb");
      for (const auto& f : writeIsosurfacesVtp(outdir, s)) rep.files.push_back(f);
      rep.summary.push_back("level sets: " + std::to_string(s.grids) + " grids, voxel " + sci(o.voxelSize) + ", " +
                            std::to_string(s.activeVoxels) + " active voxels, chord error " + sci(s.chordError));
    });
  }
  if (design.outputs.tets) {
    timed("tetrahedra", [&] {
      TetMeshOptions o;
      o.switches = design.outputs.tetSwitches;
      o.maxVolume = design.outputs.tetMaxVolume;
      const TetMesh mesh = tetrahedralizeShell(vol, o, log);
      writeTetsVtu(outdir + "/tets.vtu", mesh);
      rep.files.push_back(outdir + "/tets.vtu");
      rep.summary.push_back("tetrahedra: " + std::to_string(mesh.numTets()) + " tets, volume " + sci(tetVolume(mesh)) +
                            " (cells " + sci(vol.metrics.totalVolume) + "), " + std::to_string(invertedTets(mesh)) +
                            " inverted");
    });
  }
  if (design.outputs.png) {
    timed("picture", [&] {
      RenderOptions o;
      o.width = design.outputs.pngWidth;
      o.height = design.outputs.pngHeight;
      renderToPng(outdir + "/shell.png", volumeScene(vol, design.name.empty() ? design.file : design.name), o);
      rep.files.push_back(outdir + "/shell.png");
    });
  }
  if (design.outputs.step) {
    timed("STEP", [&] {
      StepContents what;
      what.patches = what.cells = what.arcs = false;
      for (const std::string& w : design.outputs.stepWhat) {
        what.patches |= w == "patches";
        what.cells |= w == "cells";
        what.arcs |= w == "arcs";
      }
      StepExportOptions o;
      o.units = design.units;
      o.threads = global.threads;
      const StepExportSummary s = writeStep(outdir + "/shell.step", stepModelFromVolume(vol, what), o, log);
      rep.files.push_back(outdir + "/shell.step");
      rep.summary.push_back("STEP: " + std::to_string(s.numCells) + " solids, " + std::to_string(s.numPatches) +
                            " patches, " + std::to_string(s.numArcs) + " arcs (" + std::to_string(s.numSplitPatches) +
                            " patches split for positive weights)");
    });
  }
  if (design.outputs.vtk) rep.files.push_back(writeParaViewScript(outdir + "/open_in_paraview.py", rep.files));
  return rep;
}

} // namespace dupin::cli
