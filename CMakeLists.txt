cmake_minimum_required(VERSION 3.20)
project(dupin VERSION 0.1.0 LANGUAGES C CXX) # C: only for find_package(MPI), needed by VTK's targets

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DUPIN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DUPIN_SANITIZERS "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DUPIN_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(DUPIN_FUZZ "Build the libFuzzer targets of tests/fuzz (needs Clang; docs/fuzzing.md)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/DupinDependencies.cmake)
include(cmake/DupinModules.cmake)

# Warnings and sanitizers are set per target through this interface library, never globally.
add_library(dupin_build_options INTERFACE)
target_compile_options(dupin_build_options INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(DUPIN_WARNINGS_AS_ERRORS)
  target_compile_options(dupin_build_options INTERFACE -Werror)
endif()
if(DUPIN_SANITIZERS)
  target_compile_options(dupin_build_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                       -fno-sanitize-recover=undefined)
  target_link_options(dupin_build_options INTERFACE -fsanitize=address,undefined)
  # Eigen turns off its "glibc malloc is 16-byte aligned" shortcut under -fsanitize=address and then
  # frees with an offset that only its own aligned_malloc wrote; Debian's libceres is built without
  # ASan and keeps the shortcut. Eigen objects allocated in one and freed in the other (e.g.
  # ceres::GradientChecker::ProbeResults) are then invalid frees. ASan's malloc is 16-byte aligned
  # as well, so keep the shortcut everywhere: the same Eigen ABI as the system libraries.
  target_compile_definitions(dupin_build_options INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# libFuzzer: every library gets coverage instrumentation plus ASan and UBSan; the fuzz binaries
# themselves link -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt).
if(DUPIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DUPIN_FUZZ needs Clang and libFuzzer, e.g. CC=clang-14 CXX=clang++-14 (libclang-rt-14-dev)")
  endif()
  target_compile_options(dupin_build_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(dupin_build_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
add_subdirectory(volume)
add_subdirectory(viz)
add_subdirectory(tools)
if(DUPIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DUPIN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
