#pragma once
/// Shared plumbing of the dupin subcommands: registration, logging to the terminal, exit codes.
#include "common/log.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace dupin::cli {

/// Exit codes of the dupin program.
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1, ///< a bug or an unexpected failure
  kExitBadInput = 2, ///< bad input file, bad arguments, unwritable output
  kExitNotMet = 3,   ///< the computation could not meet a requirement (reported, nothing written)
};

/// Options common to every subcommand.
struct GlobalOptions {
  bool quiet = false;
  bool verbose = false;
  /// --threads: worker threads of the Ceres solves and the OpenVDB/TBB level sets; 0 = every
  /// hardware thread. main() resolves it to the count used (1 .. hardware threads).
  int threads = 0;
};

/// A subcommand registers its options on `sub` and returns the function to run after parsing.
using CommandRunner = std::function<int()>;

/// Logger printing to stderr ("dupin: warning: ..."), honouring --quiet/--verbose.
LogFn terminalLogger(const GlobalOptions& options);

/// Adds --force to a command that writes an output folder (src/common/output_folder.h).
void addForceOption(CLI::App* sub, bool& force);

/// Adds --units (the length unit of the coordinates, common/units.h) to a command.
void addUnitsOption(CLI::App* sub, std::string& units);

/// Adds --min-thickness-ratio (StackOptions::minThicknessRatio) to a command that builds layers.
void addMinThicknessRatioOption(CLI::App* sub, double& ratio);
/// --thickness-tolerance F (StackOptions::thicknessTolerance).
void addThicknessToleranceOption(CLI::App* sub, double& tolerance);

/// A number in short scientific form for tables ("%.3g").
std::string sci(double x);

/// Prints a line to stdout unless quiet.
void say(const GlobalOptions& options, const std::string& line);

CommandRunner registerGenerate(CLI::App& app, const GlobalOptions& global);
CommandRunner registerCas(CLI::App& app, const GlobalOptions& global);
CommandRunner registerInfo(CLI::App& app, const GlobalOptions& global);
CommandRunner registerDof(CLI::App& app, const GlobalOptions& global);
CommandRunner registerVolume(CLI::App& app, const GlobalOptions& global);
CommandRunner registerShell(CLI::App& app, const GlobalOptions& global);
CommandRunner registerRender(CLI::App& app, const GlobalOptions& global);
CommandRunner registerCircularize(CLI::App& app, const GlobalOptions& global);
CommandRunner registerNetwork(CLI::App& app, const GlobalOptions& global);
CommandRunner registerSurface(CLI::App& app, const GlobalOptions& global);
CommandRunner registerFit(CLI::App& app, const GlobalOptions& global);
CommandRunner registerPanels(CLI::App& app, const GlobalOptions& global);
CommandRunner registerSweep(CLI::App& app, const GlobalOptions& global);
CommandRunner registerStrips(CLI::App& app, const GlobalOptions& global);
CommandRunner registerExport(CLI::App& app, const GlobalOptions& global);

} // namespace dupin::cli
