# dupin_common: errors, logging, files written atomically, expressions, JSON, units, number formats.
add_library(dupin_common error.cpp log.cpp atomic_file.cpp expression.cpp json_file.cpp output_folder.cpp units.cpp
                         format.cpp)
add_library(dupin::common ALIAS dupin_common)
dupin_module_view(dupin_common common ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE dupin_build_options)
