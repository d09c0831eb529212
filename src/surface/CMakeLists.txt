target_sources(dupin_core PRIVATE reference_surface_cgal.cpp curvature.cpp analytic_surfaces.cpp curvature_network.cpp parameterization.cpp)
# CGAL is header-only and used in these translation units alone (STACK.md, compile cost); its
# interval filters need -frounding-math, which CGAL::CGAL would add to every translation unit of
# the library. Eigen is CGAL's linear-algebra backend for the jet fitting and LSCM.
set_source_files_properties(reference_surface_cgal.cpp curvature.cpp parameterization.cpp TARGET_DIRECTORY dupin_core
                            PROPERTIES COMPILE_OPTIONS -frounding-math)
set_source_files_properties(curvature.cpp parameterization.cpp TARGET_DIRECTORY dupin_core PROPERTIES
                            COMPILE_DEFINITIONS CGAL_EIGEN3_ENABLED)
