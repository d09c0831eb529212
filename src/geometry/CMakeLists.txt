# dupin_geometry: circles, arcs, reflections, Möbius maps, cyclide patches. Depends on Eigen alone.
add_library(dupin_geometry circular_arc.cpp circle.cpp reflection.cpp cyclide_patch.cpp mobius.cpp)
add_library(dupin::geometry ALIAS dupin_geometry)
dupin_module_view(dupin_geometry geometry ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin_geometry PUBLIC Eigen3::Eigen PRIVATE dupin_build_options)
