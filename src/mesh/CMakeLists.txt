# dupin_mesh: polygon meshes, their files and topology, generated circular nets.
add_library(dupin_mesh polygon_mesh.cpp mesh_io.cpp mesh_topology.cpp vertex_normals.cpp circular_nets.cpp)
add_library(dupin::mesh ALIAS dupin_mesh)
dupin_module_view(dupin_mesh mesh ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dupin_mesh PUBLIC dupin::common dupin::geometry PRIVATE dupin_build_options)
