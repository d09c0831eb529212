# dupin_viz: the only code that includes VTK (VTK files, renders).
add_library(dupin_viz cas_vtk.cpp vtk_util.cpp)
add_library(dupin::viz ALIAS dupin_viz)
target_include_directories(dupin_viz PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(dupin_viz PUBLIC dupin::core PRIVATE dupin_build_options ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS dupin_viz MODULES ${VTK_LIBRARIES})
