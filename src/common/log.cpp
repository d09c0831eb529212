#include "common/log.h"

namespace dupin {

void logMessage(const LogFn& log, LogLevel level, const std::string& message) {
  if (log) log(level, message);
}

} // namespace dupin
