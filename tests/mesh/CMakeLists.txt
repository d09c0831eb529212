dupin_add_test(dupin_test_mesh SOURCES polygon_mesh_test.cpp mesh_io_test.cpp mesh_topology_test.cpp
               circular_nets_test.cpp LIBS dupin::core)
