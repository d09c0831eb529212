#pragma once
/// Versions of the libraries dupin was built with (for `dupin version` and bug reports).
#include <string>
#include <vector>

namespace dupin {

struct LibraryVersion {
  std::string name, version;
};

/// Eigen, Ceres, CGAL, OpenVDB, TetGen (VTK is reported by the viz module).
std::vector<LibraryVersion> coreLibraryVersions();

} // namespace dupin
