dupin_add_test(dupin_test_volume SOURCES miquel_test.cpp cyclidic_cell_test.cpp layer_solver_test.cpp volume_structure_test.cpp dof_test.cpp LIBS dupin::volume)
