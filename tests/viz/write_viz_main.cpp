// write_viz VOLUME.json OUTDIR: writes OUTDIR/cells.vtu, cells_linear.vtu (k = 2) and layers.vtm
// for tests/cli/test_viz.py (until `dupin shell` writes them). Exit 0 on success, 2 on bad input.
#include "common/error.h"
#include "viz/volume_vtk.h"
#include "volume/volume_json.h"

#include <chrono>
#include <filesystem>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: write_viz VOLUME.json OUTDIR\n";
    return 2;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    dupin::VolumeStructure volume = dupin::readVolumeJson(argv[1]);
    dupin::computeVolumeMetrics(volume);
    const std::string out = argv[2];
    std::filesystem::create_directories(out);
    std::cout << "wrote " << dupin::writeCellsVtu(out + "/cells.vtu", volume) << '\n';
    std::cout << "wrote " << dupin::writeLinearCellsVtu(out + "/cells_linear.vtu", volume, 2) << '\n';
    for (const auto& f : dupin::writeLayersVtm(out + "/layers.vtm", volume)) std::cout << "wrote " << f << '\n';
    std::cout << "seconds " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << '\n';
  } catch (const dupin::InputError& e) {
    std::cerr << "write_viz: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "write_viz: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
