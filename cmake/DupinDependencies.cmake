# Finds every library dupin uses, all from Debian packages (see README "Dependencies").
# Nothing is downloaded. OpenVDB and TetGen ship no usable CMake package files, so imported
# targets are made by hand here.

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(Ceres 2.1 REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(TBB REQUIRED CONFIG)
find_package(Imath REQUIRED CONFIG)
# Debian's VTK exports a VTK::mpi target whose link interface needs MPI::MPI_C.
find_package(MPI QUIET COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML FiltersCore FiltersGeometry
             FiltersSources IOImage RenderingCore RenderingOpenGL2 InteractionStyle RenderingFreeType
             RenderingAnnotation)

# OpenVDB 10: its FindOpenVDB.cmake wants Boost iostreams development files; link directly.
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_library(OPENVDB_LIBRARY openvdb REQUIRED)
if(NOT TARGET dupin_ext::openvdb)
  add_library(dupin_ext::openvdb UNKNOWN IMPORTED)
  set_target_properties(dupin_ext::openvdb PROPERTIES IMPORTED_LOCATION "${OPENVDB_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${OPENVDB_INCLUDE_DIR}")
  target_link_libraries(dupin_ext::openvdb INTERFACE TBB::tbb Imath::Imath Threads::Threads)
endif()

# TetGen 1.5 (libtet1.5-dev): header + library, TETLIBRARY must be defined.
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)
if(NOT TARGET dupin_ext::tetgen)
  add_library(dupin_ext::tetgen UNKNOWN IMPORTED)
  set_target_properties(dupin_ext::tetgen PROPERTIES IMPORTED_LOCATION "${TETGEN_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${TETGEN_INCLUDE_DIR}" INTERFACE_COMPILE_DEFINITIONS TETLIBRARY)
endif()

# CHOLMOD (SuiteSparse, already a dependency of Ceres' SPARSE_NORMAL_CHOLESKY): supernodal sparse
# Cholesky for the large linear least-squares systems (curvature-line networks), through Eigen's
# CholmodSupport.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
if(NOT TARGET dupin_ext::cholmod)
  add_library(dupin_ext::cholmod UNKNOWN IMPORTED)
  set_target_properties(dupin_ext::cholmod PROPERTIES IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
endif()

# Spectra (header-only, Eigen-based Lanczos/Arnoldi; Debian libspectra-dev): sigma_max of the sparse
# constraint Jacobians in volume/sparse_rank.cpp.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)
if(NOT TARGET dupin_ext::spectra)
  add_library(dupin_ext::spectra INTERFACE IMPORTED)
  set_target_properties(dupin_ext::spectra PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${SPECTRA_INCLUDE_DIR}")
endif()

if(DUPIN_BUILD_TESTS)
  find_package(GTest REQUIRED CONFIG)
endif()
find_package(benchmark QUIET CONFIG)

# OpenCASCADE 7.6 (Debian libocct-*-dev): STEP export (viz/step_export.cpp, docs/step.md). Its CMake
# config works, but it declares exact-version compatibility (find_package(OpenCASCADE 7.6) rejects
# 7.6.3), so the version is checked here; only the toolkits the exporter needs are linked, through
# one interface target.
# Its config also appends OCCT's own build definitions (OCC_CONVERT_SIGNALS, HAVE_TBB, HAVE_TK, ...,
# for RelWithDebInfo, the sanitizer build's type) to the COMPILE_DEFINITIONS of the calling
# directory, i.e. to every dupin target: they are put back as they were.
get_directory_property(_dupin_definitions_before COMPILE_DEFINITIONS)
find_package(OpenCASCADE REQUIRED CONFIG)
set_property(DIRECTORY PROPERTY COMPILE_DEFINITIONS "${_dupin_definitions_before}")
if(OpenCASCADE_VERSION VERSION_LESS 7.6)
  message(FATAL_ERROR "OpenCASCADE ${OpenCASCADE_VERSION} found; dupin needs 7.6 or later")
endif()
if(NOT TARGET dupin_ext::occt)
  add_library(dupin_ext::occt INTERFACE IMPORTED)
  set_target_properties(dupin_ext::occt PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${OpenCASCADE_INCLUDE_DIR}")
  target_link_libraries(dupin_ext::occt INTERFACE TKXDESTEP TKXCAF TKLCAF TKCAF TKSTEP TKXSBase TKBRep
                                                  TKTopAlgo TKShHealing TKGeomAlgo TKGeomBase TKG3d TKG2d TKMath
                                                  TKernel)
endif()
