# dupin_viz: the only code that includes VTK (VTK files, renders).
add_library(dupin_viz cas_vtk.cpp vtk_util.cpp volume_vtk.cpp render.cpp tets_vtk.cpp paraview_script.cpp
                      isosurface_vtk.cpp spectrum_plot.cpp)
target_sources(dupin_viz PRIVATE strips_vtk.cpp)
target_sources(dupin_viz PRIVATE image_strip.cpp)
add_library(dupin::viz ALIAS dupin_viz)
dupin_module_view(dupin_viz viz ${CMAKE_CURRENT_SOURCE_DIR})
# X11: render.cpp checks that a display can be opened before VTK's GLX window would abort.
target_link_libraries(dupin_viz PUBLIC dupin::core dupin::volume PRIVATE dupin_build_options ${VTK_LIBRARIES} X11::X11)
vtk_module_autoinit(TARGETS dupin_viz MODULES ${VTK_LIBRARIES})

# dupin_step: the only code that includes OpenCASCADE (STEP export, docs/step.md).
add_library(dupin_step step_export.cpp)
add_library(dupin::step ALIAS dupin_step)
dupin_module_view(dupin_step viz ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin_step PUBLIC dupin::core dupin::volume PRIVATE dupin_build_options dupin_ext::occt Threads::Threads)
