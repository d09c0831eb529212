# cgal_demo_mesh_test.cpp downloads Debian's libcgal-demo at test time (apt-get download) and fails
# without it.
dupin_add_test(dupin_test_surface SOURCES analytic_surfaces_test.cpp reference_surface_test.cpp curvature_test.cpp
               cgal_demo_mesh_test.cpp curvature_network_test.cpp parameterization_test.cpp LIBS dupin::core)
