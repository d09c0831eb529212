// The ParaView script writer: which written files it opens, its refusals, its Python header. The
// script itself is run by ParaView's pvbatch in tests/cli/test_viz.py (ctest pvpython_script).
#include "viz/paraview_script.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

using namespace dupin;
namespace fs = std::filesystem;

namespace {

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path freshFolder(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("dupin_pvscript_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

} // namespace

TEST(ParaViewScriptFiles, TakesDupinsFilesOfTheFolderOnly) {
  const std::vector<std::string> written = {
      "out/cas.json",      "out/cas_patches.vtu", "out/cas_arcs.vtu", "out/cas_nodes.vtu",
      "out/cells.vtu",     "out/layers.vtm",      "out/layers",       "other/cells_linear.vtu",
      "out/x_patches.vtu", "out/x_arcs.vtu", // no x_nodes.vtu: not a CAS triple
      "out//tets.vtu",     "out/shell.vdb",       "out/shell.png",    "out/./iso_shell.vtp"};
  for (const std::string folder : {"out", "out/", "./out"}) {
    const ParaViewScriptFiles f = ParaViewScriptFiles::fromWritten(folder, written);
    EXPECT_EQ(f.cells, "cells.vtu") << folder;
    EXPECT_EQ(f.cellsLinear, "") << folder; // it is in another folder
    EXPECT_EQ(f.layers, "layers.vtm");
    EXPECT_EQ(f.tets, "tets.vtu");
    EXPECT_EQ(f.vdb, "shell.vdb");
    ASSERT_EQ(f.cas.size(), 1u);
    EXPECT_EQ(f.cas[0], (std::vector<std::string>{"cas_patches.vtu", "cas_arcs.vtu", "cas_nodes.vtu"}));
    EXPECT_EQ(f.isosurfaces, (std::vector<std::string>{"iso_shell.vtp"}));
    EXPECT_TRUE(f.any());
  }
  EXPECT_FALSE(ParaViewScriptFiles::fromWritten("out", {"out/cas.json", "out/layers.vtm"}).any());
}

TEST(ParaViewScript, RefusesNothingToOpenAndNamesThatAreNotPlainFileNames) {
  const fs::path dir = freshFolder("refusals");
  const fs::path script = dir / "open_in_paraview.py";
  EXPECT_THROW(writeParaViewScript(script.string(), std::vector<std::string>{(dir / "cas.json").string()}),
               std::invalid_argument);
  for (const std::string bad : {"a\"b.vtu", "a'b.vtu", "a\\b.vtu", "sub/cells.vtu", "a\nb.vtu", ".."}) {
    ParaViewScriptFiles f;
    f.cells = bad;
    EXPECT_THROW(writeParaViewScript(script.string(), f), std::invalid_argument) << bad;
  }
  EXPECT_FALSE(fs::exists(script)); // refused before anything is written
  EXPECT_TRUE(fs::is_empty(dir));   // and no temporary file either
  fs::remove_all(dir);
}

TEST(ParaViewScript, HeaderNamesTheRunsFilesAndSaysWhenThereAreNoLinearCells) {
  const fs::path dir = freshFolder("header");
  const fs::path script = dir / "open_in_paraview.py";
  ParaViewScriptFiles f;
  f.cells = "cells.vtu";
  f.layers = "layers.vtm";
  EXPECT_EQ(writeParaViewScript(script.string(), f, 3), script.string());
  std::string text = readText(script);
  EXPECT_NE(text.find("\nCELLS = \"cells.vtu\""), std::string::npos);
  EXPECT_NE(text.find("\nCELLS_LINEAR = None  # not written by this run"), std::string::npos);
  EXPECT_NE(text.find("\nLAYERS = \"layers.vtm\""), std::string::npos);
  EXPECT_NE(text.find("\nTETS = None"), std::string::npos);
  EXPECT_NE(text.find("\nCAS = []"), std::string::npos);
  EXPECT_NE(text.find("\nSUBDIVISION = 3"), std::string::npos);
  EXPECT_NE(text.find("\nmain()\n"), std::string::npos); // the body follows

  f.cellsLinear = "cells_linear.vtu";
  writeParaViewScript(script.string(), f); // over the old one
  text = readText(script);
  EXPECT_NE(text.find("\nCELLS_LINEAR = \"cells_linear.vtu\"  # linear hexahedra"), std::string::npos);
  EXPECT_NE(text.find("\nSUBDIVISION = 2"), std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1); // no temporary left
  fs::remove_all(dir);
}
