# dupin_surface: reference surfaces (CGAL closest point), curvature, curvature networks, parameterization.
add_library(dupin_surface reference_surface_cgal.cpp curvature.cpp analytic_surfaces.cpp curvature_network.cpp
                          parameterization.cpp)
add_library(dupin::surface ALIAS dupin_surface)
dupin_module_view(dupin_surface surface ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin_surface PUBLIC dupin::mesh PRIVATE dupin_build_options dupin_ext::cholmod)
# CGAL is header-only and used in these translation units alone (STACK.md, compile cost); its
# interval filters need -frounding-math, which CGAL::CGAL would add to every translation unit of
# the library. Eigen is CGAL's linear-algebra backend for the jet fitting and LSCM.
set_source_files_properties(reference_surface_cgal.cpp curvature.cpp parameterization.cpp PROPERTIES COMPILE_OPTIONS
                                                                                               -frounding-math)
set_source_files_properties(curvature.cpp parameterization.cpp PROPERTIES COMPILE_DEFINITIONS CGAL_EIGEN3_ENABLED)
