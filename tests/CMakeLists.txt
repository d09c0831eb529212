include(GoogleTest)

# Shared fixtures (random seeds, tolerances, paths) for every test executable.
add_library(dupin_test_support INTERFACE)
target_include_directories(dupin_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(dupin_test_support INTERFACE DUPIN_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                                        DUPIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(dupin_test_support INTERFACE GTest::gtest_main dupin_build_options)

# dupin_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable per module.
function(dupin_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE dupin_test_support ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()

add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(mesh)
add_subdirectory(surface)
add_subdirectory(cas)
add_subdirectory(volume)
add_subdirectory(viz)
add_subdirectory(cli)
add_subdirectory(layering)
if(NOT DUPIN_FUZZ) # the fuzz build adds tests/fuzz itself, with libFuzzer binaries instead of replays
  add_subdirectory(fuzz)
endif()
