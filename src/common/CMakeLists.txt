target_sources(dupin_core PRIVATE error.cpp log.cpp atomic_file.cpp expression.cpp json_file.cpp output_folder.cpp units.cpp format.cpp)
