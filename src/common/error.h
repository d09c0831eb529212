#pragma once
/// Typed exceptions for bad input and I/O. Library code throws these; only the CLI turns them
/// into a message and exit code 2.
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
