# dupin_core: pure geometry, meshes, reference surfaces, circular arc structures.
add_library(dupin_core)
add_library(dupin::core ALIAS dupin_core)
target_include_directories(dupin_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE dupin_build_options
                                        Ceres::ceres dupin_ext::cholmod)
add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(mesh)
add_subdirectory(surface)
add_subdirectory(cas)
