dupin_add_test(dupin_test_common SOURCES expression_test.cpp output_folder_test.cpp LIBS dupin::core)
