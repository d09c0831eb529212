dupin_add_test(dupin_test_cas SOURCES frame_field_test.cpp start_frames_test.cpp cyclidic_cas_test.cpp cas_json_test.cpp circularize_test.cpp general_cas_test.cpp cyclidic_fit_test.cpp LIBS
               dupin::core Ceres::ceres)
dupin_add_test(dupin_test_cas_quality SOURCES cas_quality_test.cpp LIBS dupin::core)
dupin_add_test(dupin_test_mean_curvature SOURCES mean_curvature_test.cpp LIBS dupin::core)
dupin_add_test(dupin_test_panels SOURCES panels_test.cpp LIBS dupin::core)
dupin_add_test(dupin_test_strips SOURCES strips_test.cpp LIBS dupin::core)
dupin_add_test(dupin_test_mean_curvature_fit SOURCES mean_curvature_fit_test.cpp LIBS dupin::core Ceres::ceres)
dupin_add_test(dupin_test_radius_repetition SOURCES radius_repetition_test.cpp LIBS dupin::core)
