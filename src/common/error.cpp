#include "common/error.h"

namespace dupin {

static std::string joinMessage(const std::string& file, const std::string& reason) {
  return file.empty() ? reason : file + ": " + reason;
}

InputError::InputError(std::string file, std::string reason)
    : std::runtime_error(joinMessage(file, reason)), file_(std::move(file)), reason_(std::move(reason)) {}

OutputError::OutputError(std::string file, std::string reason)
    : std::runtime_error(joinMessage(file, reason)), file_(std::move(file)) {}

} // namespace dupin
