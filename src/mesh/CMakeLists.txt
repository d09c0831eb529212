target_sources(dupin_core PRIVATE polygon_mesh.cpp mesh_io.cpp mesh_topology.cpp vertex_normals.cpp circular_nets.cpp)
