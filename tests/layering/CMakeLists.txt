# The layering of cmake/DupinModules.cmake, checked by building probes that include a header of a
# higher module: each must fail to compile for that header alone, and the control must compile.
# The probes are not part of `all`; check_layering.py builds them one by one.
set(dupin_layering_probes geometry_includes_cas=dupin::geometry mesh_includes_surface=dupin::mesh
                          geometry_includes_common=dupin::geometry volume_includes_viz=dupin::volume
                          cas_includes_volume=dupin::core viz_includes_everything_below=dupin::viz)
set(dupin_layering_args)
foreach(probe IN LISTS dupin_layering_probes)
  string(REPLACE "=" ";" parts ${probe})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_library(dupin_layering_${name} OBJECT EXCLUDE_FROM_ALL ${name}.cpp)
  target_link_libraries(dupin_layering_${name} PRIVATE ${lib})
  list(APPEND dupin_layering_args ${name})
endforeach()
add_test(NAME layering_enforced_by_the_build
         COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${CMAKE_COMMAND}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR} ${dupin_layering_args})
set_tests_properties(layering_enforced_by_the_build PROPERTIES RUN_SERIAL TRUE)
