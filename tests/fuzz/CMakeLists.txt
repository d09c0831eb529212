# Fuzz targets for the readers (docs/fuzzing.md). Each fuzz_<target>.cpp defines dupinFuzzOne().
#  - DUPIN_FUZZ=ON (Clang): libFuzzer binaries dupin_fuzz_<target> (custom target dupin_fuzzers);
#    dupin_build_options then instruments every library with fuzzer-no-link, ASan and UBSan.
#  - otherwise: plain replay programs dupin_fuzz_replay_<target>, run by ctest (fuzz_replay_<target>)
#    over the seed corpus corpus/<target>/ and the findings kept in regressions/<target>/.

# Target name and the one library its reader lives in.
set(DUPIN_FUZZ_TARGETS obj off ply cas_json volume_json design)
set(DUPIN_FUZZ_LIB_obj dupin::core)
set(DUPIN_FUZZ_LIB_off dupin::core)
set(DUPIN_FUZZ_LIB_ply dupin::core)
set(DUPIN_FUZZ_LIB_cas_json dupin::core)
set(DUPIN_FUZZ_LIB_volume_json dupin::volume)
set(DUPIN_FUZZ_LIB_design dupin::volume)

if(DUPIN_FUZZ)
  add_custom_target(dupin_fuzzers)
  foreach(target IN LISTS DUPIN_FUZZ_TARGETS)
    add_executable(dupin_fuzz_${target} fuzz_${target}.cpp libfuzzer_main.cpp)
    target_link_libraries(dupin_fuzz_${target} PRIVATE ${DUPIN_FUZZ_LIB_${target}} dupin_build_options)
    target_link_options(dupin_fuzz_${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(dupin_fuzzers dupin_fuzz_${target})
  endforeach()
else()
  foreach(target IN LISTS DUPIN_FUZZ_TARGETS)
    add_executable(dupin_fuzz_replay_${target} fuzz_${target}.cpp replay_main.cpp)
    target_link_libraries(dupin_fuzz_replay_${target} PRIVATE ${DUPIN_FUZZ_LIB_${target}} dupin_build_options)
    add_test(NAME fuzz_replay_${target}
             COMMAND dupin_fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS fuzz)
  endforeach()
endif()
