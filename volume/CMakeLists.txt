# dupin_volume: 3D cyclidic structures (hexahedral layers, cells, offsets, DOF), level sets and
# tetrahedral meshes. OpenVDB and TetGen are each kept in one translation unit.
add_library(dupin_volume miquel.cpp library_info.cpp cyclidic_cell.cpp grid_layout.cpp layer_solver.cpp
                         constrained_layer.cpp volume_structure.cpp volume_json.cpp design.cpp dof.cpp sparse_rank.cpp
                         tessellation.cpp self_intersection.cpp level_set.cpp tet_mesh.cpp)
add_library(dupin::volume ALIAS dupin_volume)
dupin_module_view(dupin_volume volume ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin_volume PUBLIC dupin::core PRIVATE dupin_build_options dupin_ext::openvdb dupin_ext::tetgen
                                          dupin_ext::cholmod dupin_ext::spectra
                                          Ceres::ceres)
# CGAL is header-only and used in self_intersection.cpp alone; its interval filters need
# -frounding-math, which CGAL::CGAL would add to every translation unit of the library.
set_source_files_properties(self_intersection.cpp PROPERTIES COMPILE_OPTIONS -frounding-math)
# Its exact fallback number type (CGAL::Mpzf) calls GMP's low-level mpn functions.
find_library(DUPIN_GMP_LIBRARY gmp REQUIRED)
# LAPACK (dgesvd: the dense reference SVD of the degree-of-freedom experiments, dof.cpp).
find_library(DUPIN_LAPACK_LIBRARY lapack REQUIRED)
target_link_libraries(dupin_volume PRIVATE ${DUPIN_LAPACK_LIBRARY})
target_link_libraries(dupin_volume PRIVATE ${DUPIN_GMP_LIBRARY})
target_sources(dupin_volume PRIVATE volume_panels.cpp)
