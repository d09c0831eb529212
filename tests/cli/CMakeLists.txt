# End-to-end tests through the dupin program, read back with independent readers (python3-vtk9).
find_program(DUPIN_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME cli_end_to_end COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py $<TARGET_FILE:dupin>
                                     ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_end_to_end PROPERTIES LABELS cli TIMEOUT 600)
# Bad input of every kind: exit code 2, one line naming the file, nothing left behind (issue 7).
add_test(NAME cli_bad_input COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_input.py
                                    $<TARGET_FILE:dupin> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_bad_input PROPERTIES LABELS cli TIMEOUT 900)
# From a reference surface: dupin surface -> network -> circularize -> cas, and dupin shell on a
# design with a surface base (judged against the exact principal directions of a saddle).
add_test(NAME cli_network COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_network.py $<TARGET_FILE:dupin>
                                  ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_network PROPERTIES LABELS cli TIMEOUT 600)
# dupin fit: general quad/hex/tri CAS on a saddle, arcs rebuilt from cas.json with own geometry.
add_test(NAME cli_fit COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fit.py $<TARGET_FILE:dupin>)
set_tests_properties(cli_fit PROPERTIES LABELS cli TIMEOUT 600)
# dupin fit --type cyclidic: a cyclidic CAS on a saddle, judged from cas.json and cas_nodes.vtu; the bundled
# designs with a surface base through dupin shell, judged against their meshes by VTK.
add_test(NAME cli_fit_cyclidic COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_cyclidic.py
                                       $<TARGET_FILE:dupin> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_fit_cyclidic PROPERTIES LABELS cli TIMEOUT 600)

# VTK files (cells.vtu, cells_linear.vtu, layers.vtm via tests/viz/write_viz) and `dupin render`,
# read back with python3-vtk9; the renders run under xvfb-run (started by the script).
find_program(XVFB_RUN xvfb-run)
# The same job twice, and with 1 and 2 threads: byte-identical files (docs/determinism.md).
add_test(NAME cli_determinism COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_determinism.py
                                      $<TARGET_FILE:dupin> ${PROJECT_SOURCE_DIR}/data ${XVFB_RUN})
set_tests_properties(cli_determinism PROPERTIES LABELS cli TIMEOUT 900 RESOURCE_LOCK xvfb)
find_program(DUPIN_PVBATCH pvbatch)
# ParaView's Python modules: Debian's python3-paraview conflicts with python3-vtk9 (needed by
# libvtk9-dev), so tools/scripts/install-deps.sh unpacks it into /opt/dupin/python3-paraview.
find_path(DUPIN_PARAVIEW_PYTHONPATH paraview/simple.py PATHS /usr/lib/python3/dist-packages
          /opt/dupin/python3-paraview/usr/lib/python3/dist-packages NO_DEFAULT_PATH)
set(_dupin_viz_args --dupin $<TARGET_FILE:dupin> --write-viz $<TARGET_FILE:write_viz> --xvfb-run "${XVFB_RUN}"
                    --pvbatch "${DUPIN_PVBATCH}" --paraview-python "${DUPIN_PARAVIEW_PYTHONPATH}")
add_test(NAME viz_end_to_end COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_viz.py ${_dupin_viz_args}
                                     VizFiles VizRender LayerNumbering Isosurfaces)
set_tests_properties(viz_end_to_end PROPERTIES LABELS "cli;viz" TIMEOUT 600 RESOURCE_LOCK xvfb)
# ParaView 5.11 (pvbatch, offscreen) opens and renders cells.vtu and layers.vtm; fails without it.
add_test(NAME pvpython_render COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_viz.py ${_dupin_viz_args}
                                      ParaViewRender)
set_tests_properties(pvpython_render PROPERTIES LABELS "cli;viz;paraview" TIMEOUT 300 RESOURCE_LOCK xvfb)
# Output folders (manifest, --force, stale files, failed runs), units and their warnings (issue 12).
add_test(NAME cli_output_folders COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_output_folders.py
                                         $<TARGET_FILE:dupin> ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_output_folders PROPERTIES LABELS cli TIMEOUT 600)
# open_in_paraview.py of dupin shell / dupin cas folders (moved), run by pvbatch as a file and as the
# paraview GUI runs a --script: its pipeline, the layer numbers ParaView sees, the cut-away, the picture.
add_test(NAME pvpython_script COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_viz.py ${_dupin_viz_args}
                                      ParaViewScript)
set_tests_properties(pvpython_script PROPERTIES LABELS "cli;viz;paraview" TIMEOUT 600 RESOURCE_LOCK xvfb)
# Torn CAS around singular vertices and along rings with holonomy: refused with exit 3 (issue 13).
add_test(NAME cli_torn_edges COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_torn_edges.py
                                     $<TARGET_FILE:dupin>)
set_tests_properties(cli_torn_edges PROPERTIES LABELS cli TIMEOUT 300)
# The quality gate of a cyclidic CAS (issue 14): a wild CAS refused by cas, volume and shell with
# the elements and flags named; the VTK quality arrays against VTK's own evaluation of the cells.
add_test(NAME cli_quality COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_quality.py $<TARGET_FILE:dupin>
                                  ${PROJECT_SOURCE_DIR}/tests/data)
set_tests_properties(cli_quality PROPERTIES LABELS cli TIMEOUT 300)
# Mean curvature per node (issue 17, paper Lemma 3 / Definition 4): cas.json, cas_nodes.vtu (python3-vtk9) and
# dupin info against a sphere and a torus (cyclidic CAS) and Lemma 3 recomputed on a fitted hex CAS.
add_test(NAME cli_mean_curvature COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_mean_curvature.py
                                         $<TARGET_FILE:dupin>)
set_tests_properties(cli_mean_curvature PROPERTIES LABELS cli TIMEOUT 300)
# dupin dof: sparse path against the dense SVD, too-large experiments skipped (issue 18).
add_test(NAME cli_dof COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_dof.py $<TARGET_FILE:dupin>
                              ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli_dof PROPERTIES LABELS cli TIMEOUT 300)
# dupin panels (issue 16): planarity, the cutting sheet's lengths/overlaps/labels, panels.obj through VTK,
# the gap against patches sampled in the test; bad input, an edited file and crossed quads refused.
foreach(_panels_case PanelFiles Refusals CrossedQuads)
  add_test(NAME cli_panels_${_panels_case} COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_panels.py
                                                   $<TARGET_FILE:dupin> ${PROJECT_SOURCE_DIR}/tests/data ${_panels_case})
  set_tests_properties(cli_panels_${_panels_case} PROPERTIES LABELS cli TIMEOUT 300)
endforeach()
# dupin sweep (issue 18): a study through snakemake, results.csv against separate single runs, a failed
# case as a row, reruns that execute nothing, bad manifests and foreign folders refused.
foreach(_sweep_case Study FailedCase DofGrids Refusals BundledManifests)
  add_test(NAME cli_sweep_${_sweep_case} COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py
                                                 $<TARGET_FILE:dupin> ${PROJECT_SOURCE_DIR}/data ${_sweep_case})
  set_tests_properties(cli_sweep_${_sweep_case} PROPERTIES LABELS cli TIMEOUT 600)
endforeach()
# dupin strips (issue 16, developable strip model): cones tangent to the patches, G1 nodes, planar conic
# seams, strips.vtu through VTK, developed lengths in strips_flat.svg; bad input (exit 2) and an edited file (exit 3).
foreach(_strips_case StripFiles Refusals)
  add_test(NAME cli_strips_${_strips_case} COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_strips.py
                                                   $<TARGET_FILE:dupin> ${_strips_case})
  set_tests_properties(cli_strips_${_strips_case} PROPERTIES LABELS cli TIMEOUT 300)
endforeach()
# dupin fit --mean-curvature / --boundary-only / the soap-film sequence, judged by H_v recomputed from
# cas.json; the Meusnier spheres of a CAS and of its image under --invert (issue 17, paper §2.3).
add_test(NAME cli_fit_mean_curvature COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_mean_curvature.py
                                             $<TARGET_FILE:dupin>)
set_tests_properties(cli_fit_mean_curvature PROPERTIES LABELS cli TIMEOUT 300)
# dupin export --step and outputs.step (issue 16), read back by gmsh's own STEP reader (python3-gmsh).
add_test(NAME cli_step COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_step.py $<TARGET_FILE:dupin>)
set_tests_properties(cli_step PROPERTIES LABELS cli TIMEOUT 300)
# dupin fit --repeat-radius (issue 17): radius-repetitive quad CAS on a catenoid, radii measured from cas.json with
# own geometry; figure23.json, radii.csv and the radius_group cell data of cas_arcs.vtu checked against it.
add_test(NAME cli_fit_radius COMMAND ${DUPIN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_radius.py
                                     $<TARGET_FILE:dupin>)
set_tests_properties(cli_fit_radius PROPERTIES LABELS cli TIMEOUT 300)
