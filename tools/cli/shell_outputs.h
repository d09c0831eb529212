#pragma once
/// The export stage of `dupin shell`: VTK files, level sets, tetrahedra, picture.
#include "cli/cli_common.h"

#include "cas/cyclidic_cas.h"
#include "volume/design.h"
#include "volume/volume_structure.h"

#include <string>
#include <vector>

namespace dupin::cli {

struct ShellOutputReport {
  std::vector<std::string> files;
  std::vector<std::string> summary;                  ///< lines for the closing table
  std::vector<std::pair<std::string, double>> times; ///< per output
};

/// Throws InputError early (before any work) when an output cannot be made, e.g. no display for the PNG.
void checkShellOutputsPossible(const Design& design);

/// Writes the outputs the design asks for into `outdir` (each file atomically); `quality` goes
/// into the CAS VTK files (writeCasVtk).
ShellOutputReport writeShellOutputs(const std::string& outdir, const Design& design, const CyclidicCas& cas,
                                    const VolumeStructure& vol, const GlobalOptions& global, const LogFn& log,
                                    const CasQuality* quality = nullptr);

} // namespace dupin::cli
