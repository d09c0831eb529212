target_sources(dupin_core PRIVATE circular_arc.cpp circle.cpp reflection.cpp cyclide_patch.cpp mobius.cpp)
