# The layering of dupin's modules, enforced by the build (issue 19):
#
#   common   geometry
#       \      /
#         mesh  <-  surface  <-  cas (dupin_core)  <-  volume  <-  viz  <-  tools, tests
#
# Every module is its own library and links only the modules below it. A module's headers are
# reached as "module/header.h" through one include folder per module, build/include-views/<module>,
# which holds a single link named after the module to its sources. A target's include path has the
# views of its own module and, through PUBLIC linking, of the modules below: `#include "cas/..."`
# in geometry, or `#include "viz/..."` in volume, does not compile.
function(dupin_module_view target module source_dir)
  set(view "${PROJECT_BINARY_DIR}/include-views/${module}")
  file(MAKE_DIRECTORY "${view}")
  file(CREATE_LINK "${source_dir}" "${view}/${module}" SYMBOLIC)
  target_include_directories(${target} PUBLIC "${view}")
endfunction()
