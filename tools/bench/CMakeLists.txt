# Benchmarks (not tests): figures go to docs/benchmarks.md.
add_executable(dupin_bench_cas bench_cas.cpp)
target_link_libraries(dupin_bench_cas PRIVATE dupin::core dupin_build_options)
add_executable(dupin_bench_volume bench_volume.cpp)
target_link_libraries(dupin_bench_volume PRIVATE dupin::volume dupin_build_options)
add_executable(dupin_bench_level_set bench_level_set.cpp)
target_link_libraries(dupin_bench_level_set PRIVATE dupin::volume dupin_build_options)
add_executable(dupin_bench_circularize bench_circularize.cpp)
target_link_libraries(dupin_bench_circularize PRIVATE dupin::core dupin_build_options)
