# The core modules (cmake/DupinModules.cmake): dupin_common, dupin_geometry, dupin_mesh,
# dupin_surface, and dupin_core for the circular arc structures (src/cas), each linked only downward.
add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(mesh)
add_subdirectory(surface)

add_library(dupin_core)
add_library(dupin::core ALIAS dupin_core)
add_library(dupin::cas ALIAS dupin_core)
dupin_module_view(dupin_core cas ${CMAKE_CURRENT_SOURCE_DIR}/cas)
target_link_libraries(dupin_core PUBLIC dupin::surface nlohmann_json::nlohmann_json PRIVATE dupin_build_options
                                        Ceres::ceres dupin_ext::cholmod)
add_subdirectory(cas)
