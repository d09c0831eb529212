#include "cli/cli_common.h"

#include "common/error.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

namespace dupin::cli {

LogFn terminalLogger(const GlobalOptions& options) {
  return [options](LogLevel level, const std::string& message) {
    if (level == LogLevel::Debug && !options.verbose) return;
    if (level == LogLevel::Info && options.quiet) return;
    const char* prefix = level == LogLevel::Warning ? "dupin: warning: " : "dupin: ";
    std::cerr << prefix << message << '\n';
  };
}

namespace {
/// Folders created by ensureDirectory() in this run, outermost first.
std::vector<std::filesystem::path>& createdDirectories() {
  static std::vector<std::filesystem::path> dirs;
  return dirs;
}
} // namespace

void ensureDirectory(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> missing; // innermost first
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  if (!p.has_filename()) p = p.parent_path(); // "out/" names the folder "out"
  for (; !ec && !p.empty() && !fs::exists(p, ec) && p != p.parent_path(); p = p.parent_path()) missing.push_back(p);
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw OutputError(dir, "cannot create output folder: " + ec.message());
  createdDirectories().insert(createdDirectories().end(), missing.rbegin(), missing.rend());
}

void removeCreatedDirectories() {
  std::error_code ec;
  auto& dirs = createdDirectories();
  // remove() deletes a folder only if it is empty: whatever a command wrote stays.
  for (auto it = dirs.rbegin(); it != dirs.rend(); ++it) std::filesystem::remove(*it, ec);
  dirs.clear();
}

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

void say(const GlobalOptions& options, const std::string& line) {
  if (!options.quiet) std::cout << line << '\n';
}

} // namespace dupin::cli
