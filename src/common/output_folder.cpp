#include "common/output_folder.h"

#include "common/atomic_file.h"
#include "common/error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <unistd.h>

namespace dupin {

namespace fs = std::filesystem;

namespace {

constexpr const char* kStagingPrefix = ".dupin-staging-";

bool isStagingName(const std::string& name) {
  return name.rfind(kStagingPrefix, 0) == 0;
}

/// The process id in a staging folder's name, or 0.
long stagingPid(const std::string& name) {
  try {
    return std::stol(name.substr(std::string(kStagingPrefix).size()));
  } catch (const std::exception&) {
    return 0;
  }
}

/// Regular files (and symbolic links) under `root`, relative, sorted; staging folders skipped.
std::vector<std::string> filesUnder(const fs::path& root, bool skipStaging) {
  std::vector<std::string> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (skipStaging && it.depth() == 0 && isStagingName(name)) {
      it.disable_recursion_pending();
      continue;
    }
    const fs::file_status st = it->symlink_status(ec);
    if (ec) break;
    if (fs::is_directory(st)) continue;
    files.push_back(fs::relative(it->path(), root, ec).generic_string());
  }
  if (ec) throw OutputError(root.string(), "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

/// The manifest's entries: relative path -> the command that wrote it.
std::map<std::string, std::string> readManifest(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw OutputError(file.string(), "cannot read dupin's manifest");
  nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("files") || !doc["files"].is_array())
    throw OutputError(file.string(), "not a dupin manifest (expected {\"files\": [...]})");
  std::map<std::string, std::string> files;
  for (const auto& f : doc["files"]) {
    if (!f.is_object() || !f.contains("path") || !f["path"].is_string() || !f.contains("command") ||
        !f["command"].is_string())
      throw OutputError(file.string(), "not a dupin manifest (expected entries {\"path\": ..., \"command\": ...})");
    const fs::path p = fs::path(f["path"].get<std::string>()).lexically_normal();
    // Only plain relative paths inside the folder count; anything else is ignored, never removed.
    if (p.empty() || p.is_absolute() || *p.begin() == "..") continue;
    files[p.generic_string()] = f["command"].get<std::string>();
  }
  return files;
}

/// The folder as a normalized path without a trailing separator ("out/" -> "out").
fs::path rootOf(const std::string& dir) {
  fs::path r = fs::path(dir).lexically_normal();
  if (!r.has_filename() && r.has_parent_path()) r = r.parent_path();
  return r;
}

std::string listSome(const std::vector<std::string>& names, size_t most) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < most; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > most) s += ", ... (" + std::to_string(names.size()) + " files)";
  return s;
}

} // namespace

OutputFolder::OutputFolder(std::string dir, std::string command, bool force)
    : dir_(std::move(dir)), command_(std::move(command)) {
  std::error_code ec;
  const fs::path root = rootOf(dir_);
  if (fs::exists(fs::symlink_status(root, ec)) && !fs::is_directory(root, ec))
    throw OutputError(dir_, "exists and is not a folder");
  // Create the folder and its missing parents, remembering them so that a failed run removes them.
  std::vector<fs::path> missing;
  for (fs::path p = fs::absolute(root, ec).lexically_normal(); !p.empty() && p != p.parent_path();
       p = p.parent_path()) {
    if (!p.has_filename()) continue; // "out/" names the folder "out"
    if (fs::exists(p, ec)) break;
    missing.push_back(p);
  }
  fs::create_directories(root, ec);
  if (ec || !fs::is_directory(root)) throw OutputError(dir_, "cannot create output folder: " + ec.message());
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) createdFolders_.push_back(it->string());

  const fs::path manifest = root / kManifestName;
  if (fs::exists(manifest, ec)) {
    try {
      previous_ = readManifest(manifest);
    } catch (const OutputError& e) {
      if (!force)
        throw OutputError(dir_, std::string(e.what()) + "; remove it or pass --force (dupin then leaves every file "
                                                        "there as it is)");
    }
  }
  std::vector<std::string> foreign;
  for (const auto& f : filesUnder(root, true))
    if (f != kManifestName && !previous_.count(f)) foreign.push_back(f);
  if (!foreign.empty() && !force)
    throw OutputError(dir_, "holds files that dupin did not write (" + listSome(foreign, 4) +
                                "); dupin only replaces the files listed in its manifest " + kManifestName +
                                ": choose another folder, or pass --force to write beside them (they are kept)");

  // Staging folders left by runs that were killed are dupin's: remove them.
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    const std::string name = entry.path().filename().string();
    if (!isStagingName(name)) continue;
    const long pid = stagingPid(name);
    if (pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)) continue;
    std::error_code ignored;
    fs::remove_all(entry.path(), ignored);
  }
  static std::atomic<unsigned> counter{0};
  staging_ = (root / (kStagingPrefix + std::to_string(static_cast<long>(::getpid())) + "-" + std::to_string(counter++)))
                 .string();
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw OutputError(dir_, "cannot write into the output folder: " + ec.message());
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
  // remove() deletes a folder only if it is empty: whatever was there stays.
  for (auto it = createdFolders_.rbegin(); it != createdFolders_.rend(); ++it) fs::remove(*it, ignored);
}

std::string OutputFolder::finalPath(const std::string& relative) const {
  return (rootOf(dir_) / relative).string();
}

std::string OutputFolder::finalOf(const std::string& stagedPath) const {
  const fs::path rel = fs::path(stagedPath).lexically_relative(staging_);
  if (rel.empty() || *rel.begin() == "..") return stagedPath;
  return finalPath(rel.generic_string());
}

std::vector<std::string> OutputFolder::manifestFiles(const std::string& dir) {
  const fs::path manifest = fs::path(dir) / kManifestName;
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return {};
  std::vector<std::string> files;
  for (const auto& [path, command] : readManifest(manifest)) files.push_back(path);
  return files;
}

std::vector<std::string> OutputFolder::commit() {
  const fs::path root = rootOf(dir_);
  const std::vector<std::string> fresh = filesUnder(staging_, false);
  std::map<std::string, std::string> listed = previous_;
  auto writeManifest = [&](const std::map<std::string, std::string>& files) {
    nlohmann::json entries = nlohmann::json::array();
    for (const auto& [path, command] : files) entries.push_back({{"path", path}, {"command", command}});
    nlohmann::json doc = {{"format", "dupin output manifest"},
                          {"version", 1},
                          {"note", "files written by dupin; only these are replaced or removed by later runs"},
                          {"files", entries}};
    writeFileAtomically((root / kManifestName).string(), [&](std::ostream& out) { out << doc.dump(2) << '\n'; });
  };
  // A folder in the place of a new file would stop the moves half-way: refuse before the first.
  for (const auto& rel : fresh) {
    std::error_code ec;
    if (fs::is_directory(fs::symlink_status(root / rel, ec)))
      throw OutputError((root / rel).string(), "is a folder; dupin cannot replace it by a file");
  }
  std::vector<std::string> finals;
  try {
    for (const auto& rel : fresh) {
      const fs::path target = root / rel;
      std::error_code ec;
      fs::create_directories(target.parent_path(), ec);
      if (fs::is_directory(fs::symlink_status(target, ec)))
        throw OutputError(target.string(), "is a folder; dupin cannot replace it by a file");
      commitTemporary((fs::path(staging_) / rel).string(), target.string());
      listed[rel] = command_;
      finals.push_back(target.string());
    }
  } catch (...) {
    try {
      if (!finals.empty()) writeManifest(listed); // what is in place now is dupin's
    } catch (...) {
    }
    throw;
  }
  // Files of the previous run of this command that this run did not write would mix two runs:
  // remove them, and the folders that held only them. Other commands' files stay (e.g. the
  // cas.json that `dupin volume` reads from the same folder).
  const std::set<std::string> now(fresh.begin(), fresh.end());
  for (const auto& [rel, command] : previous_) {
    if (now.count(rel)) continue;
    if (command != command_) continue;
    listed.erase(rel);
    std::error_code ec;
    fs::path p = root / rel;
    if (fs::is_directory(fs::symlink_status(p, ec))) continue;
    fs::remove(p, ec);
    for (p = p.parent_path(); p != root && p.has_relative_path(); p = p.parent_path())
      if (!fs::is_empty(p, ec) || ec || !fs::remove(p, ec)) break;
  }
  writeManifest(listed);
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
  committed_ = true;
  return finals;
}

} // namespace dupin
