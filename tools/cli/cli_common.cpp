#include "cli/cli_common.h"

#include "common/error.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace dupin::cli {

LogFn terminalLogger(const GlobalOptions& options) {
  return [options](LogLevel level, const std::string& message) {
    if (level == LogLevel::Debug && !options.verbose) return;
    if (level == LogLevel::Info && options.quiet) return;
    const char* prefix = level == LogLevel::Warning ? "dupin: warning: " : "dupin: ";
    std::cerr << prefix << message << '\n';
  };
}

void ensureDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) throw OutputError(dir, "cannot create output folder: " + ec.message());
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
