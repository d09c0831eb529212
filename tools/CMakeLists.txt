# The dupin command-line program: one file per subcommand.
add_executable(dupin cli/main.cpp cli/cli_common.cpp cli/cmd_generate.cpp cli/cmd_cas.cpp cli/cmd_info.cpp cli/cmd_dof.cpp
                     cli/cmd_volume.cpp cli/cmd_shell.cpp cli/shell_outputs.cpp cli/cmd_render.cpp
                     cli/cmd_circularize.cpp cli/cmd_network.cpp cli/cmd_fit.cpp)
target_sources(dupin PRIVATE cli/cas_quality_cli.cpp)
target_include_directories(dupin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin PRIVATE dupin::core dupin::volume dupin::viz CLI11::CLI11 dupin_build_options)

add_subdirectory(bench)
target_sources(dupin PRIVATE cli/cmd_panels.cpp)
# dupin sweep (docs/sweep.md): the Snakemake workflow's files, embedded into the program.
set(_dupin_sweep_files ${CMAKE_CURRENT_SOURCE_DIR}/sweep/Snakefile ${CMAKE_CURRENT_SOURCE_DIR}/sweep/run_case.py
                       ${CMAKE_CURRENT_SOURCE_DIR}/sweep/collect.py)
string(REPLACE ";" "|" _dupin_sweep_inputs "${_dupin_sweep_files}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/sweep_files.h
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/sweep_files.h "-DINPUTS=${_dupin_sweep_inputs}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep/embed.cmake
  DEPENDS ${_dupin_sweep_files} ${CMAKE_CURRENT_SOURCE_DIR}/sweep/embed.cmake
  COMMENT "Embedding the sweep workflow files"
  VERBATIM)
target_sources(dupin PRIVATE cli/cmd_sweep.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/sweep_files.h)
target_include_directories(dupin PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_sources(dupin PRIVATE cli/cmd_strips.cpp)
target_sources(dupin PRIVATE cli/fit_mean_curvature.cpp)
target_sources(dupin PRIVATE cli/cmd_export.cpp)
target_link_libraries(dupin PRIVATE dupin::step)
target_sources(dupin PRIVATE cli/radius_cli.cpp)
