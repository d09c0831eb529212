#pragma once
/// Output folders shared safely between runs (docs/output-folders.md).
///
/// The rule, the same for every command with `-o OUTDIR`:
/// - dupin lists the files it wrote in `OUTDIR/.dupin-manifest.json` (paths relative to OUTDIR).
///   Only files listed there are dupin's: it replaces or removes those and never touches others.
/// - A folder that holds files dupin did not write (not in its manifest) is refused unless the
///   caller forces it (`--force`); forced, those files are left as they are (one that has the name
///   of a new output is replaced by it).
/// - A run writes into a staging folder inside OUTDIR; nothing visible changes until commit(),
///   which moves the new files into place (each move atomic), removes the files that the previous
///   run of the same command wrote and this run did not (so the folder never mixes two runs of a
///   command; the files of other commands, e.g. the cas.json that `volume` reads, stay), and
///   writes the new manifest. A run that fails before commit() leaves OUTDIR as it was.
#include <map>
#include <string>
#include <vector>

namespace dupin {

class OutputFolder {
public:
  /// Name of the manifest inside the folder.
  static constexpr const char* kManifestName = ".dupin-manifest.json";

  /// Opens `dir` for a run of `command` (e.g. "shell"): creates it if missing, checks the rule
  /// above and creates the staging folder. Throws OutputError naming the folder (and the first
  /// foreign files) if it cannot be used.
  OutputFolder(std::string dir, std::string command, bool force);
  /// Removes the staging folder (and the folders this run created, if still empty) unless
  /// commit() ran.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  /// The folder the files end up in, as given.
  const std::string& dir() const { return dir_; }
  /// The folder to write into before commit().
  const std::string& staging() const { return staging_; }
  /// Where the file `relative` (e.g. "cas.json", "layers/layer_1.vtu") ends up after commit().
  std::string finalPath(const std::string& relative) const;
  /// The final path of a file written under staging() (a path that starts with staging()).
  std::string finalOf(const std::string& stagedPath) const;

  /// Moves every file written under staging() into dir(), removes the files of the previous
  /// manifest that were not rewritten, writes the manifest. Returns the final paths of the new
  /// files (sorted). Throws OutputError if a move fails (files moved so far stay; the manifest
  /// then lists the old and the moved files, so nothing becomes foreign).
  std::vector<std::string> commit();

  /// The files listed in the manifest of `dir` (relative paths; empty if there is none).
  static std::vector<std::string> manifestFiles(const std::string& dir);

private:
  std::string dir_, command_, staging_;
  std::map<std::string, std::string> previous_; ///< the previous manifest: file -> command that wrote it
  std::vector<std::string> createdFolders_;     ///< folders this run created, outermost first
  bool committed_ = false;
};

} // namespace dupin
