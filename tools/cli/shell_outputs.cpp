#include "cli/shell_outputs.h"

#include "viz/cas_vtk.h"

#include <chrono>

namespace dupin::cli {

ShellOutputReport writeShellOutputs(const std::string& outdir, const Design& design, const CyclidicCas& cas,
                                    const VolumeStructure& vol, const GlobalOptions& global, const LogFn& log) {
  ShellOutputReport rep;
  auto timed = [&](const std::string& what, auto&& fn) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    rep.times.emplace_back(what, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  (void)global;
  (void)log;
  (void)vol;
  if (design.outputs.vtk) {
    timed("CAS vtk", [&] {
      for (const auto& f : writeCasVtk(outdir + "/cas", cas)) rep.files.push_back(f);
    });
  }
  return rep;
}

} // namespace dupin::cli
