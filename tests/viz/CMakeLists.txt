# Helper program for tests/cli/test_viz.py: writes the VTK files of a volume.json.
add_executable(write_viz write_viz_main.cpp)
target_link_libraries(write_viz PRIVATE dupin::volume dupin::viz dupin_build_options)
# The ParaView script writer (the script itself is run by pvbatch: ctest pvpython_script).
dupin_add_test(dupin_test_viz SOURCES paraview_script_test.cpp LIBS dupin::viz)
# STEP export read back by OpenCASCADE's reader (names, surfaces, solids' volumes, arcs).
dupin_add_test(dupin_test_step SOURCES step_export_test.cpp LIBS dupin::step dupin::volume dupin_ext::occt)
