#pragma once
/// dupin fit --mean-curvature H|START:STOP:STEP [--boundary-only]: the general CAS fit with a
/// prescribed mean curvature, and the soap-film sequence of the paper's Figure 8
/// (docs/mean-curvature.md). The hooks of cmd_fit.cpp: the options, and the run.
#include "cas/general_cas.h"
#include "cli/cli_common.h"

#include <string>

namespace dupin {
class OutputFolder;
class ReferenceSurface;
} // namespace dupin

namespace dupin::cli {

struct MeanCurvatureArgs {
  std::string values;        ///< --mean-curvature: one number or START:STOP:STEP; empty: none
  bool boundaryOnly = false; ///< --boundary-only
  double goal = 0;           ///< --goal-h (1 / mesh units); 0: 1e-4 / diagonal
  double regularization = MeanCurvatureFitOptions{}.regularizationWeight; ///< --hex-regularization
  /// Whether the fit goes through runMeanCurvatureFit().
  bool active() const { return !values.empty() || boundaryOnly || goal > 0; }
};

/// Registers --mean-curvature, --boundary-only, --goal-h and --hex-regularization on `sub`.
void addMeanCurvatureOptions(CLI::App* sub, MeanCurvatureArgs& args);

/// What runMeanCurvatureFit() needs from `dupin fit`.
struct MeanCurvatureRun {
  std::string input; ///< the surface file
  CasType type = CasType::Hex;
  double angle = 90;
  bool accept = false, noPng = false;
  double initSeconds = 0; ///< time of the initialization
};

/// Runs the fit (one value) or the sequence (a range: DIR/H_<value>/ per value, each step started
/// from the previous result, DIR/sequence.json, DIR/sequence.png) into `folder` and commits it.
/// A step that misses its goals throws ComputationError (exit 3) after committing the earlier
/// steps (unless `accept`). Throws InputError for bad arguments.
int runMeanCurvatureFit(const MeanCurvatureArgs& args, const MeanCurvatureRun& run, const LatticeMesh& initial,
                        const ReferenceSurface& reference, GeneralCasOptions options, OutputFolder& folder,
                        const GlobalOptions& global, const LogFn& log);

} // namespace dupin::cli
