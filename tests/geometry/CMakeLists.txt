dupin_add_test(dupin_test_geometry SOURCES circular_arc_test.cpp circle_test.cpp cyclide_patch_test.cpp mobius_test.cpp
               quaternion_test.cpp
               LIBS dupin::core)
