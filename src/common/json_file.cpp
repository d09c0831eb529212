#include "common/json_file.h"

#include "common/error.h"

#include <fstream>

namespace dupin {

namespace {
template <class Input>
nlohmann::json parseOrThrow(Input&& input, const std::string& name) {
  try {
    return nlohmann::json::parse(std::forward<Input>(input));
  } catch (const nlohmann::json::exception& e) {
    // parse_error for bad syntax, out_of_range for a number beyond double (e.g. 1e999; found by fuzzing).
    throw InputError(name, std::string("invalid JSON: ") + e.what());
  }
}
} // namespace

nlohmann::json readJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  return parseOrThrow(in, path);
}

nlohmann::json parseJson(std::string_view text, const std::string& name) {
  return parseOrThrow(text, name);
}

} // namespace dupin
