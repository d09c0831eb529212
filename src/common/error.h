#pragma once
/// dupin's error taxonomy: the one place that says what each failure throws and what the CLI makes
/// of it (tools/cli/main.cpp; exit codes in tools/cli/cli_common.h). Library code never exits or
/// prints; it throws one of these and the CLI prints one line.
///
/// | thrown                         | means                                                              | CLI   |
/// |--------------------------------|--------------------------------------------------------------------|-------|
/// | InputError(file, reason)       | the user's data or options are unusable: unreadable or malformed   | 2     |
/// |                                | file, a mesh breaking a requirement, a bad value in a design JSON; |       |
/// |                                | `file` names it ("<arguments>" for command-line options, "" when   |       |
/// |                                | the library does not know the file: the caller adds it, withFile)  |       |
/// | OutputError(file, reason)      | an output could not be written (folder, disk)                      | 2     |
/// | ComputationError(message)      | a result would break what the command promises (a wild CAS, a      | 3     |
/// |                                | folded cell, an unconverged fit): refused, the message names the   |       |
/// |                                | worst elements and the flag that relaxes the limit                 |       |
/// | std::invalid_argument          | a caller broke a documented precondition of a library function     | 1     |
/// |                                | (options struct out of range, mismatched sizes). The CLI checks    |       |
/// |                                | user options before calling (CLI11 checks, or InputError with      |       |
/// |                                | "<arguments>"), so reaching main with one is a bug of the CLI.     |       |
/// | std::logic_error, std::domain_error | an internal invariant failed (a bug), or a degenerate case a  | 1     |
/// |                                | geometric primitive cannot handle (miquelPoint, inversions)        |       |
///
/// Control flow never depends on the text of a message: results carry flags (e.g.
/// LayerSolveResult::slid) and the message is for people.
#include <stdexcept>
#include <string>

namespace dupin {

/// Input that dupin refuses: an unreadable or malformed file, a mesh that violates a requirement
/// (non-manifold, wrong face size, NaN, degenerate edge, non-circular face, ...).
/// `file()` names the offending file (may be empty for in-memory data), `reason()` says what is
/// wrong; `what()` is "FILE: REASON".
class InputError : public std::runtime_error {
public:
  InputError(std::string file, std::string reason);
  const std::string& file() const { return file_; }
  const std::string& reason() const { return reason_; }
  /// The same error attributed to another file (used when a reader is called on a stream).
  InputError withFile(const std::string& file) const { return InputError(file, reason_); }

private:
  std::string file_;
  std::string reason_;
};

/// Failure to write an output file (unwritable folder, disk full).
class OutputError : public std::runtime_error {
public:
  OutputError(std::string file, std::string reason);
  const std::string& file() const { return file_; }

private:
  std::string file_;
};

/// A computation that could not meet a hard requirement (e.g. circularity of a solved layer).
/// Non-convergence of optional goals is reported in results instead.
class ComputationError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace dupin
