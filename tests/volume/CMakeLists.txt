dupin_add_test(dupin_test_volume SOURCES miquel_test.cpp cyclidic_cell_test.cpp layer_solver_test.cpp volume_structure_test.cpp interior_thickness_test.cpp dof_test.cpp dof_sparse_test.cpp LIBS dupin::volume)
target_sources(dupin_test_volume PRIVATE shell_outputs_test.cpp)
# Level sets read back by an independent reader (python3-openvdb, Debian's /usr/bin/python3).
add_executable(dupin_write_level_set write_level_set_main.cpp)
target_link_libraries(dupin_write_level_set PRIVATE dupin::volume dupin_build_options)
add_test(NAME level_set_python COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_level_set.py
                                       $<TARGET_FILE:dupin_write_level_set>)
set_tests_properties(level_set_python PROPERTIES LABELS dupin_test_volume TIMEOUT 300)
dupin_add_test(dupin_test_volume_panels SOURCES volume_panels_test.cpp LIBS dupin::volume)
