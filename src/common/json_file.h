#pragma once
/// Reading JSON documents from files with errors that name the file.
#include <nlohmann/json.hpp>

#include <string>

namespace dupin {

/// Parses the JSON file at `path`. Throws InputError(path, "cannot open file") or
/// InputError(path, "invalid JSON: ...").
nlohmann::json readJsonFile(const std::string& path);

} // namespace dupin
