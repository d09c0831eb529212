// dupin sweep MANIFEST.json -o DIR: a study of many dupin shell / dupin dof runs as a Snakemake
// workflow (docs/sweep.md). dupin writes the workflow (Snakefile, config.json, one case.json per
// case, the scripts) and runs `snakemake`; scheduling, reruns and clusters are Snakemake's.
#include "cli/cli_common.h"

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "common/output_folder.h"

#include "sweep_files.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>

namespace dupin::cli {

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

/// Name of the file that marks a folder as a dupin sweep (and of which manifest).
constexpr const char* kSweepMarker = ".dupin-sweep.json";

struct SweepArgs {
  std::string manifest, outdir, profile;
  int cores = 0;
  bool noRun = false;
};

/// One parameter of the manifest: where it goes and its values.
struct Parameter {
  std::string name;
  json::json_pointer path;
  std::vector<json> values;
  json repeat; ///< with "repeat": the value n sets an array of n copies of this element
  bool hasRepeat = false;
};

/// The manifest, read and checked.
struct Manifest {
  std::string name, command; ///< command: "shell" or "dof"
  json spec;                 ///< the base design (shell) or {"mesh": ..., "options": ...} (dof)
  std::string specFolder;    ///< relative file names of the spec are taken from here
  std::vector<std::string> args;
  std::vector<Parameter> parameters;
  json collect = json::object(), plot = json::object();
};

[[noreturn]] void bad(const std::string& file, const std::string& field, const std::string& why) {
  throw InputError(file, "field '" + field + "': " + why);
}

std::string absoluteFrom(const std::string& folder, const std::string& name) {
  const fs::path p(name);
  return (p.is_absolute() ? p : fs::path(folder) / p).lexically_normal().string();
}

/// The values of `p` (index i): a "values" list or a "range" {from, to, step} (both ends included).
std::vector<json> parameterValues(const json& p, const std::string& file, const std::string& field) {
  if (p.contains("values") == p.contains("range")) bad(file, field, "give exactly one of 'values' and 'range'");
  if (p.contains("values")) {
    if (!p["values"].is_array() || p["values"].empty()) bad(file, field + ".values", "must be a non-empty list");
    return p["values"].get<std::vector<json>>();
  }
  const json& r = p["range"];
  for (const char* key : {"from", "to", "step"})
    if (!r.is_object() || !r.contains(key) || !r[key].is_number())
      bad(file, field + ".range", "must be {\"from\": A, \"to\": B, \"step\": S} with numbers");
  const double from = r["from"].get<double>(), to = r["to"].get<double>(), step = r["step"].get<double>();
  if (!(step > 0) || !std::isfinite(from) || !std::isfinite(to) || to < from)
    bad(file, field + ".range", "needs from <= to and step > 0");
  const double count = std::floor((to - from) / step + 1e-9) + 1;
  if (count > 10000) bad(file, field + ".range", "more than 10000 values");
  const bool integers = r["from"].is_number_integer() && r["to"].is_number_integer() && r["step"].is_number_integer();
  std::vector<json> values;
  for (int i = 0; i < static_cast<int>(count); ++i) {
    if (integers)
      values.emplace_back(r["from"].get<long long>() + i * r["step"].get<long long>());
    else
      values.emplace_back(from + i * step);
  }
  return values;
}

Manifest readManifest(const std::string& file) {
  const json doc = readJsonFile(file);
  if (!doc.is_object()) throw InputError(file, "a sweep manifest must be a JSON object");
  const std::string folder = fs::absolute(fs::path(file)).parent_path().string();
  for (const auto& [key, value] : doc.items()) {
    static const std::vector<std::string> known{"name", "command",    "design",  "mesh", "options",
                                                "args", "parameters", "collect", "plot", "description"};
    if (std::find(known.begin(), known.end(), key) == known.end()) bad(file, key, "unknown key");
  }
  Manifest m;
  if (doc.contains("name")) {
    if (!doc["name"].is_string()) bad(file, "name", "must be a string");
    m.name = doc["name"].get<std::string>();
  }
  if (!doc.contains("command") || !doc["command"].is_string() || (doc["command"] != "shell" && doc["command"] != "dof"))
    bad(file, "command", "must be \"shell\" or \"dof\"");
  m.command = doc["command"].get<std::string>();
  if (m.command == "shell") {
    if (!doc.contains("design")) bad(file, "design", "missing (a design file name or a design object)");
    if (doc.contains("mesh") || doc.contains("options")) bad(file, "mesh", "only for \"command\": \"dof\"");
    if (doc["design"].is_string()) {
      const std::string design = absoluteFrom(folder, doc["design"].get<std::string>());
      if (!fs::is_regular_file(design)) bad(file, "design", "no such file: " + design);
      m.spec = readJsonFile(design);
      m.specFolder = fs::path(design).parent_path().string();
    } else if (doc["design"].is_object()) {
      m.spec = doc["design"];
      m.specFolder = folder;
    } else {
      bad(file, "design", "must be a file name or a design object");
    }
    if (!m.spec.is_object()) bad(file, "design", "the design must be a JSON object");
  } else {
    if (doc.contains("design")) bad(file, "design", "only for \"command\": \"shell\"");
    if (!doc.contains("mesh") || !doc["mesh"].is_object() ||
        (doc["mesh"].contains("file") + doc["mesh"].contains("generate") != 1))
      bad(file, "mesh", "must be {\"file\": MESH} or {\"generate\": {\"kind\": KIND, ...}}");
    if (doc["mesh"].contains("generate") &&
        (!doc["mesh"]["generate"].is_object() || !doc["mesh"]["generate"].contains("kind")))
      bad(file, "mesh.generate", "must be an object with a 'kind' (the options of dupin generate)");
    m.spec = json{{"mesh", doc["mesh"]}, {"options", doc.value("options", json::object())}};
    if (!m.spec["options"].is_object()) bad(file, "options", "must be an object of dupin dof options");
    for (const char* reserved : {"json", "plot"})
      if (m.spec["options"].contains(reserved))
        bad(file, std::string("options.") + reserved, "not allowed (the sweep sets --json itself)");
    m.specFolder = folder;
  }
  if (doc.contains("args")) {
    if (!doc["args"].is_array()) bad(file, "args", "must be a list of strings");
    for (const auto& a : doc["args"]) {
      if (!a.is_string()) bad(file, "args", "must be a list of strings");
      m.args.push_back(a.get<std::string>());
      if (m.args.back() == "-o" || m.args.back() == "--output")
        bad(file, "args", "the sweep chooses the output folder of each case");
    }
  }
  if (!doc.contains("parameters") || !doc["parameters"].is_array() || doc["parameters"].empty())
    bad(file, "parameters", "must be a non-empty list of {\"name\", \"path\", \"values\" or \"range\"}");
  size_t cases = 1;
  for (size_t i = 0; i < doc["parameters"].size(); ++i) {
    const json& p = doc["parameters"][i];
    const std::string field = "parameters[" + std::to_string(i) + "]";
    if (!p.is_object()) bad(file, field, "must be an object");
    for (const auto& [key, value] : p.items())
      if (key != "name" && key != "path" && key != "values" && key != "range" && key != "repeat")
        bad(file, field + "." + key, "unknown key");
    Parameter par;
    if (!p.contains("name") || !p["name"].is_string() || p["name"].get<std::string>().empty())
      bad(file, field + ".name", "missing (a column name for results.csv)");
    par.name = p["name"].get<std::string>();
    for (const auto& other : m.parameters)
      if (other.name == par.name) bad(file, field + ".name", "'" + par.name + "' is used twice");
    if (!p.contains("path") || !p["path"].is_string()) bad(file, field + ".path", "missing (a JSON pointer)");
    try {
      par.path = json::json_pointer(p["path"].get<std::string>());
    } catch (const json::exception&) {
      bad(file, field + ".path", "not a JSON pointer (\"/layers/0/thickness\")");
    }
    if (par.path.empty()) bad(file, field + ".path", "must point inside the design");
    par.values = parameterValues(p, file, field);
    if (p.contains("repeat")) {
      par.hasRepeat = true;
      par.repeat = p["repeat"];
      for (const auto& v : par.values)
        if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 1000)
          bad(file, field + ".values", "with 'repeat' the values are counts (integers 1 .. 1000)");
    }
    cases *= par.values.size();
    if (cases > 100000) bad(file, "parameters", "more than 100000 cases");
    m.parameters.push_back(std::move(par));
  }
  if (doc.contains("collect")) {
    if (!doc["collect"].is_object()) bad(file, "collect", "must be {\"COLUMN\": \"FILE.json#/json/pointer\"}");
    for (const auto& [column, where] : doc["collect"].items())
      if (!where.is_string() || where.get<std::string>().find('#') == std::string::npos)
        bad(file, "collect." + column, "must be \"FILE.json#/json/pointer\" (e.g. \"volume.json#/metrics/num_cells\")");
    m.collect = doc["collect"];
  }
  if (doc.contains("plot")) {
    const json& p = doc["plot"];
    if (!p.is_object() || (p.contains("x") && !p["x"].is_string()) ||
        (p.contains("y") && !p["y"].is_string() && !p["y"].is_array()))
      bad(file, "plot", "must be {\"x\": PARAMETER, \"y\": [COLUMN, ...]}");
    if (p.contains("x")) {
      bool found = false;
      for (const auto& par : m.parameters) found = found || par.name == p["x"];
      if (!found) bad(file, "plot.x", "not a parameter name");
    }
    m.plot = p;
  }
  return m;
}

/// Sets parameter `par` to `value` in `spec`; the parent of the path must exist.
void applyParameter(json& spec, const Parameter& par, const json& value, const std::string& file, size_t index) {
  const std::string field = "parameters[" + std::to_string(index) + "].path";
  const json::json_pointer parent = par.path.parent_pointer();
  if (!spec.contains(parent)) bad(file, field, "'" + parent.to_string() + "' is not in the design");
  json& target = spec[parent];
  const std::string last = par.path.back();
  if (target.is_array()) {
    const bool digits = !last.empty() && last.find_first_not_of("0123456789") == std::string::npos;
    if (!digits || std::stoul(last) >= target.size())
      bad(file, field,
          "'" + par.path.to_string() + "': no such element (the list has " + std::to_string(target.size()) + ")");
  } else if (!target.is_object()) {
    bad(file, field, "'" + parent.to_string() + "' is neither an object nor a list");
  }
  if (par.hasRepeat)
    spec[par.path] = json(std::vector<json>(value.get<size_t>(), par.repeat));
  else
    spec[par.path] = value;
}

/// Relative file names in a case's spec made absolute (the case runs in its own folder).
void absolutizeFiles(json& spec, const std::string& command, const std::string& folder) {
  auto fix = [&](json& v) {
    if (v.is_string()) v = absoluteFrom(folder, v.get<std::string>());
  };
  if (command == "dof") {
    if (spec["mesh"].contains("file")) fix(spec["mesh"]["file"]);
    return;
  }
  if (spec.contains("base") && spec["base"].is_object()) {
    if (spec["base"].contains("mesh")) fix(spec["base"]["mesh"]);
    if (spec["base"].contains("surface")) fix(spec["base"]["surface"]);
  }
  if (spec.contains("layers") && spec["layers"].is_array())
    for (auto& layer : spec["layers"])
      if (layer.is_object() && layer.contains("thickness_field")) fix(layer["thickness_field"]);
}

/// Writes `text` to `path` unless the file already holds exactly that (keeps its mtime, so that
/// Snakemake does not consider the case out of date).
void writeIfChanged(const std::string& path, const std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (in) {
    std::stringstream old;
    old << in.rdbuf();
    if (old.str() == text) return;
  }
  writeFileAtomically(path, [&](std::ostream& os) { os << text; });
}

/// DIR must be new, empty, or a previous sweep of the same manifest (same file or same content).
/// A sweep never deletes anything: other folders are refused.
void checkFolder(const std::string& dir, const std::string& manifestPath, const json& manifestDoc) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) throw OutputError(dir, "exists and is not a folder");
  const std::string marker = dir + "/" + kSweepMarker;
  if (fs::exists(marker)) {
    json previous;
    try {
      previous = readJsonFile(marker);
    } catch (const InputError&) {
      throw OutputError(dir, std::string("its ") + kSweepMarker + " is unreadable; use a new folder");
    }
    if (previous.value("manifest", std::string()) == manifestPath || previous.value("content", json()) == manifestDoc)
      return;
    throw OutputError(dir, "holds a sweep of another manifest (" + previous.value("manifest", std::string("?")) +
                               "); use a new folder (a sweep never deletes files)");
  }
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(dir)) found.push_back(entry.path().filename().string());
  if (found.empty()) return;
  std::sort(found.begin(), found.end());
  std::string list;
  for (size_t i = 0; i < found.size() && i < 3; ++i) list += (i ? ", " : "") + found[i];
  if (found.size() > 3) list += ", ...";
  throw OutputError(dir, "is not empty and not a dupin sweep (" + list +
                             "); give a new or empty folder (a sweep never deletes files)");
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The absolute path of the running dupin program.
std::string selfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw ComputationError("cannot resolve the path of the dupin program (/proc/self/exe)");
  return p.string();
}

/// Runs `command` through the shell, copying its merged output to `logPath` and its progress
/// lines to stdout. Returns the exit status.
int runLogged(const std::string& command, const std::string& logPath, const GlobalOptions& global) {
  std::ofstream log(logPath);
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw ComputationError("cannot start snakemake");
  std::array<char, 4096> buffer{};
  std::string line;
  while (fgets(buffer.data(), buffer.size(), pipe)) {
    line += buffer.data();
    if (line.empty() || line.back() != '\n') continue;
    log << line;
    log.flush();
    const bool progress = line.find(" steps (") != std::string::npos || line.find("Nothing to be done") == 0 ||
                          line.find("Error") != std::string::npos || line.find("error:") != std::string::npos;
    if (!global.quiet && (progress || global.verbose)) std::fputs(("  snakemake: " + line).c_str(), stdout);
    std::fflush(stdout);
    line.clear();
  }
  if (!line.empty()) log << line;
  const int status = pclose(pipe);
  if (status == -1) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}
} // namespace

CommandRunner registerSweep(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* sub = app.add_subcommand("sweep", "A study of many dupin shell / dupin dof runs as a Snakemake workflow "
                                              "(parameters x values), collected into results.csv");
  sub->footer("The manifest (docs/sweep.md) names a base design (\"command\": \"shell\") or a mesh and dof options\n"
              "(\"command\": \"dof\"), and parameters: JSON pointers into it with a list or range of values. Every\n"
              "combination is a case. dupin writes into DIR a Snakemake workflow (Snakefile, config.json,\n"
              "cases/ID/case.json, scripts/) and runs `snakemake --cores N` there: one job per case (it writes the\n"
              "case's design, runs dupin, records exit code, message, wall time and the figures of volume.json /\n"
              "cas.json / dof --json in cases/ID/result.json), then results.csv (one row per case) and summary.png.\n"
              "A failed case is a row with its exit code and message; rerunning skips finished cases. The same\n"
              "workflow runs on a cluster: cd DIR && snakemake --profile PROFILE (tools/sweep/profiles/slurm).\n"
              "DIR must be new, empty or a previous sweep of the same manifest: a sweep never deletes files.\n"
              "Exit codes: 0 the study ran (failed cases are listed), 2 a bad manifest or folder, 3 snakemake failed.\n"
              "Example: dupin sweep data/sweeps/thickness_layers_mesh.json -o out/sweep");
  sub->add_option("manifest", args->manifest, "Sweep manifest (JSON, docs/sweep.md)")->required();
  sub->add_option("-o,--output", args->outdir,
                  "Folder of the workflow and its results (new, empty or a previous "
                  "sweep of this manifest)")
      ->required();
  sub->add_option("--cores", args->cores, "Cores snakemake may use (0 = all of the machine's)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  sub->add_option("--profile", args->profile,
                  "A Snakemake profile folder (e.g. tools/sweep/profiles/slurm) passed "
                  "to snakemake --profile");
  sub->add_flag("--no-run", args->noRun, "Write the workflow and print the snakemake command, do not run it");
  return [args, &global]() {
    const Manifest m = readManifest(args->manifest);
    const std::string manifestPath = fs::absolute(args->manifest).lexically_normal().string();
    const json manifestDoc = readJsonFile(args->manifest);
    // All cases: the Cartesian product of the values, the first parameter varying slowest.
    std::vector<json> cases;
    std::vector<size_t> index(m.parameters.size(), 0);
    const std::string dupinPath = selfPath();
    for (;;) {
      json spec = m.spec;
      json values = json::object();
      for (size_t i = 0; i < m.parameters.size(); ++i) {
        applyParameter(spec, m.parameters[i], m.parameters[i].values[index[i]], args->manifest, i);
        values[m.parameters[i].name] = m.parameters[i].values[index[i]];
      }
      absolutizeFiles(spec, m.command, m.specFolder);
      char id[32];
      std::snprintf(id, sizeof id, "c%04zu", cases.size());
      cases.push_back(json{{"id", id},
                           {"command", m.command},
                           {"dupin", dupinPath},
                           {"args", m.args},
                           {"parameters", values},
                           {"collect", m.collect},
                           {"spec", spec}});
      size_t k = m.parameters.size();
      while (k > 0 && ++index[k - 1] == m.parameters[k - 1].values.size()) index[--k] = 0;
      if (k == 0) break;
    }

    const std::string& dir = args->outdir;
    checkFolder(dir, manifestPath, manifestDoc);
    if (fs::exists(dir + "/" + OutputFolder::kManifestName))
      throw OutputError(dir, "is the output folder of another dupin command; give a new or empty folder");
    std::error_code ec;
    fs::create_directories(dir + "/cases", ec);
    fs::create_directories(dir + "/scripts", ec);
    if (ec || !fs::is_directory(dir + "/cases")) throw OutputError(dir, "cannot create the folder");
    writeIfChanged(dir + "/" + kSweepMarker,
                   json{{"format", "dupin.sweep"}, {"manifest", manifestPath}, {"content", manifestDoc}}.dump(1) +
                       "\n");
    json config{{"name", m.name}, {"command", m.command}, {"dupin", dupinPath}, {"plot", m.plot}};
    config["case_ids"] = json::array();
    config["parameter_names"] = json::array();
    for (const auto& p : m.parameters) config["parameter_names"].push_back(p.name);
    config["default_plot_y"] = m.command == "shell" ? json{"total_volume", "max_thickness_error", "seconds"}
                                                    : json{"layers_dof", "layers_expected", "seconds"};
    for (const auto& c : cases) {
      const std::string id = c["id"].get<std::string>();
      config["case_ids"].push_back(id);
      fs::create_directories(dir + "/cases/" + id, ec);
      writeIfChanged(dir + "/cases/" + id + "/case.json", c.dump(1) + "\n");
    }
    writeIfChanged(dir + "/config.json", config.dump(1) + "\n");
    writeIfChanged(dir + "/Snakefile", sweep_files::k_Snakefile);
    writeIfChanged(dir + "/scripts/run_case.py", sweep_files::k_run_case_py);
    writeIfChanged(dir + "/scripts/collect.py", sweep_files::k_collect_py);

    const int cores =
        args->cores > 0 ? args->cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::string command = "snakemake --snakefile Snakefile --cores " + std::to_string(cores) + " --rerun-incomplete";
    if (!args->profile.empty()) command += " --profile " + shellQuote(fs::absolute(args->profile).string());
    say(global,
        std::to_string(cases.size()) + " cases (" + m.command + ") in " + dir + "; workflow: " + dir + "/Snakefile");
    if (args->noRun) {
      say(global, "to run it: cd " + shellQuote(dir) + " && " + command);
      return kExitOk;
    }
    const int status = runLogged("cd " + shellQuote(dir) + " && " + command, dir + "/snakemake.log", global);
    if (status != 0)
      throw ComputationError("snakemake exited with " + std::to_string(status) + " (see " + dir + "/snakemake.log)");
    // The summary: failed cases from their records.
    int failed = 0;
    for (const auto& c : cases) {
      const std::string id = c["id"].get<std::string>();
      const json r = readJsonFile(dir + "/cases/" + id + "/result.json");
      if (r.value("exit_code", 0) != 0) {
        if (failed++ == 0) say(global, "failed cases:");
        say(global, "  " + id + " " + c["parameters"].dump() + ": exit " + std::to_string(r.value("exit_code", 0)) +
                        ": " + r.value("message", std::string()));
      }
    }
    say(global, std::to_string(cases.size()) + " cases: " + std::to_string(cases.size() - failed) + " ok, " +
                    std::to_string(failed) + " failed; results in " + dir + "/results.csv and " + dir + "/summary.png");
    return kExitOk;
  };
}

} // namespace dupin::cli
