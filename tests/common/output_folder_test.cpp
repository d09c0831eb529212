// The output-folder rule (src/common/output_folder.h), checked on the file system itself.
#include "common/error.h"
#include "common/output_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unistd.h>

namespace dupin {
namespace {

namespace fs = std::filesystem;

class OutputFolderTest : public ::testing::Test {
protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("dupin_output_folder_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(root_, ignored);
  }
  static void put(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  static std::string get(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  /// Every file under `dir`, relative, the manifest included.
  static std::set<std::string> tree(const fs::path& dir) {
    std::set<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (!e.is_directory()) out.insert(fs::relative(e.path(), dir).generic_string());
    return out;
  }
  /// One run writing `files` (relative name -> content).
  static void run(const fs::path& dir, const std::map<std::string, std::string>& files, bool force = false,
                  const std::string& command = "test") {
    OutputFolder folder(dir.string(), command, force);
    for (const auto& [name, text] : files) put(fs::path(folder.staging()) / name, text);
    folder.commit();
  }
  fs::path root_;
};

TEST_F(OutputFolderTest, NothingIsVisibleBeforeCommitAndAFailedRunLeavesTheFolderAsItWas) {
  const fs::path out = root_ / "new" / "out";
  {
    OutputFolder folder(out.string(), "test", false);
    put(fs::path(folder.staging()) / "a.txt", "1");
    EXPECT_FALSE(fs::exists(out / "a.txt"));
    // no commit: the run failed
  }
  EXPECT_FALSE(fs::exists(root_ / "new")) << "folders created by a failed run are removed";

  run(out, {{"a.txt", "1"}, {"sub/b.txt", "2"}});
  EXPECT_EQ(tree(out), (std::set<std::string>{"a.txt", "sub/b.txt", OutputFolder::kManifestName}));
  {
    OutputFolder folder(out.string(), "test", false);
    put(fs::path(folder.staging()) / "a.txt", "changed");
  }
  EXPECT_EQ(get(out / "a.txt"), "1");
  EXPECT_EQ(tree(out), (std::set<std::string>{"a.txt", "sub/b.txt", OutputFolder::kManifestName}))
      << "no staging folder is left behind";
}

TEST_F(OutputFolderTest, AFolderWithOtherFilesIsRefusedUnlessForcedAndTheirFilesAreKept) {
  const fs::path out = root_ / "out";
  run(out, {{"cas.json", "old"}, {"layers/layer_1.vtu", "old"}});
  put(out / "layers" / "mine.txt", "the user's");
  try {
    OutputFolder folder(out.string(), "test", false);
    FAIL() << "a folder with a foreign file must be refused";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("layers/mine.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  run(out, {{"cas.json", "new"}}, /*force=*/true);
  EXPECT_EQ(get(out / "layers" / "mine.txt"), "the user's");
  EXPECT_EQ(get(out / "cas.json"), "new");
  EXPECT_FALSE(fs::exists(out / "layers" / "layer_1.vtu")) << "the stale output of the first run is removed";
  EXPECT_EQ(OutputFolder::manifestFiles(out.string()), (std::vector<std::string>{"cas.json"}));
}

TEST_F(OutputFolderTest, ARerunReplacesItsFilesAndRemovesTheStaleOnes) {
  const fs::path out = root_ / "out";
  run(out, {{"shell.vdb", "v1"}, {"tets.vtu", "t1"}, {"cells.vtu", "c1"}, {"layers/x.vtu", "x1"}});
  run(out, {{"cells.vtu", "c2"}});
  EXPECT_EQ(tree(out), (std::set<std::string>{"cells.vtu", OutputFolder::kManifestName}))
      << "the folder holds one run, and the emptied layers/ folder is gone";
  EXPECT_EQ(get(out / "cells.vtu"), "c2");
}

TEST_F(OutputFolderTest, AnotherCommandKeepsTheFilesOfTheFirstAndMayReplaceThem) {
  // `dupin cas -o out` then `dupin volume out/cas.json -o out`: the volume run keeps cas.json.
  const fs::path out = root_ / "out";
  run(out, {{"cas.json", "cas"}, {"cas.obj", "mesh"}}, false, "cas");
  run(out, {{"volume.json", "v1"}, {"cas.obj", "replaced"}}, false, "volume");
  EXPECT_EQ(get(out / "cas.json"), "cas");
  EXPECT_EQ(get(out / "cas.obj"), "replaced");
  run(out, {{"cas.json", "cas2"}}, false, "cas");
  // cas's own rerun drops nothing of volume's, and cas.obj now belongs to volume's run.
  EXPECT_EQ(tree(out), (std::set<std::string>{"cas.json", "cas.obj", "volume.json", OutputFolder::kManifestName}));
  run(out, {{"volume.json", "v2"}}, false, "volume");
  EXPECT_EQ(tree(out), (std::set<std::string>{"cas.json", "volume.json", OutputFolder::kManifestName}));
}

TEST_F(OutputFolderTest, AnUnlistedOrDamagedManifestFolderIsForeign) {
  const fs::path out = root_ / "out";
  put(out / "notes.txt", "mine");
  EXPECT_THROW(OutputFolder(out.string(), "test", false), OutputError);
  put(out / OutputFolder::kManifestName, "{not json");
  fs::remove(out / "notes.txt");
  EXPECT_THROW(OutputFolder(out.string(), "test", false), OutputError) << "a damaged manifest is not trusted";
  run(out, {{"a.txt", "1"}}, /*force=*/true);
  EXPECT_EQ(OutputFolder::manifestFiles(out.string()), (std::vector<std::string>{"a.txt"}));
  // A manifest naming paths outside the folder never makes dupin remove them.
  put(root_ / "outside.txt", "keep");
  put(out / OutputFolder::kManifestName,
      R"({"files": [{"path": "../outside.txt", "command": "test"}, {"path": "/etc/hostname", "command": "test"},
                    {"path": "a.txt", "command": "test"}]})");
  run(out, {{"b.txt", "2"}});
  EXPECT_EQ(get(root_ / "outside.txt"), "keep");
  EXPECT_FALSE(fs::exists(out / "a.txt"));
}

TEST_F(OutputFolderTest, AFileInPlaceOfTheFolderAndAnEmptyFolderAreHandled) {
  put(root_ / "file", "x");
  EXPECT_THROW(OutputFolder((root_ / "file").string(), "test", false), OutputError);
  fs::create_directories(root_ / "empty");
  run(root_ / "empty", {{"a.txt", "1"}});
  EXPECT_EQ(get(root_ / "empty" / "a.txt"), "1");
  run((root_ / "empty").string() + "/", {{"a.txt", "2"}}); // a trailing slash names the same folder
  EXPECT_EQ(get(root_ / "empty" / "a.txt"), "2");
}

TEST_F(OutputFolderTest, StagingFoldersOfDeadRunsAreRemoved) {
  const fs::path out = root_ / "out";
  run(out, {{"a.txt", "1"}});
  // A run killed half-way leaves its staging folder; pid 2^22+1 is above Linux's pid_max limit.
  put(out / ".dupin-staging-4194305-0" / "a.txt", "partial");
  run(out, {{"a.txt", "2"}});
  EXPECT_EQ(tree(out), (std::set<std::string>{"a.txt", OutputFolder::kManifestName}));
}

} // namespace
} // namespace dupin
