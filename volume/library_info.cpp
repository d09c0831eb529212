#include "volume/library_info.h"

#include <CGAL/version.h>
#include <Eigen/Core>
#include <ceres/version.h>
#include <openvdb/version.h>
#include <tetgen.h>

#define DUPIN_STRINGIFY_(x) #x
#define DUPIN_STRINGIFY(x) DUPIN_STRINGIFY_(x)

namespace dupin {

std::vector<LibraryVersion> coreLibraryVersions() {
  return {
      {"Eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                    std::to_string(EIGEN_MINOR_VERSION)},
      {"Ceres Solver", CERES_VERSION_STRING},
      {"CGAL", DUPIN_STRINGIFY(CGAL_VERSION)},
      {"OpenVDB", openvdb::getLibraryVersionString()},
      {"TetGen", sizeof(tetgenio) > 0 ? "1.5" : "?"},
  };
}

} // namespace dupin
