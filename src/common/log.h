#pragma once
/// Logging and progress callbacks. Library code never prints: it calls these, and the CLI
/// decides where messages go. The default logger discards everything.
#include <functional>
#include <string>

namespace dupin {

enum class LogLevel { Debug, Info, Warning };

/// A sink for messages. Empty `std::function` means "discard".
using LogFn = std::function<void(LogLevel, const std::string&)>;

/// Sends `message` to `log` if it is set.
void logMessage(const LogFn& log, LogLevel level, const std::string& message);

} // namespace dupin
