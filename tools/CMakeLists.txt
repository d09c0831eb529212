# The dupin command-line program: one file per subcommand.
add_executable(dupin cli/main.cpp cli/cli_common.cpp cli/cmd_generate.cpp cli/cmd_cas.cpp cli/cmd_info.cpp cli/cmd_dof.cpp
                     cli/cmd_volume.cpp cli/cmd_shell.cpp cli/shell_outputs.cpp cli/cmd_render.cpp
                     cli/cmd_circularize.cpp cli/cmd_network.cpp cli/cmd_fit.cpp)
target_sources(dupin PRIVATE cli/cas_quality_cli.cpp)
target_include_directories(dupin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin PRIVATE dupin::core dupin::volume dupin::viz CLI11::CLI11 dupin_build_options)

add_subdirectory(bench)
target_sources(dupin PRIVATE cli/cmd_panels.cpp)
target_sources(dupin PRIVATE cli/radius_cli.cpp)
