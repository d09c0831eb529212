#pragma once
/// Reading JSON documents from files with errors that name the file.
#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace dupin {

/// Parses the JSON file at `path`. Throws InputError(path, "cannot open file") or
/// InputError(path, "invalid JSON: ...") for bad syntax and numbers out of the range of double.
nlohmann::json readJsonFile(const std::string& path);

/// Parses JSON text held in memory; `name` is used in error messages. Throws
/// InputError(name, "invalid JSON: ...") as readJsonFile() does.
nlohmann::json parseJson(std::string_view text, const std::string& name);

} // namespace dupin
