target_sources(dupin_core PRIVATE circularity.cpp circularize.cpp frame_field.cpp reference_frames.cpp cyclidic_cas.cpp cas_json.cpp lattice.cpp
                                  general_cas.cpp cyclidic_fit.cpp)
target_sources(dupin_core PRIVATE mean_curvature.cpp mean_curvature_fit.cpp)
target_sources(dupin_core PRIVATE radius_repetition.cpp)
target_sources(dupin_core PRIVATE cas_quality.cpp)
target_sources(dupin_core PRIVATE panels.cpp panel_files.cpp)
target_sources(dupin_core PRIVATE strips.cpp strip_files.cpp)
