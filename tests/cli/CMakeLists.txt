# End-to-end tests through the dupin program, read back with independent readers (python3-vtk9).
find_program(DUPIN_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME cli_end_to_end COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py $<TARGET_FILE:dupin>
                                     ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_end_to_end PROPERTIES LABELS cli TIMEOUT 600)
