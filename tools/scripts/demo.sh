#!/usr/bin/env bash
# The demo job: `dupin shell` on the bundled default design (data/designs/default.json), a
# multilayer roof over a Möbius image of a dome. Renders need a display: without one the job runs
# under xvfb-run.
set -euo pipefail
build=${1:-build}
out=${2:-out/demo}
dupin="$build/tools/dupin"
run=()
if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null 2>&1; then
  run=(xvfb-run -a -s "-noreset -screen 0 1280x1024x24")
fi
"${run[@]}" "$dupin" shell data/designs/default.json -o "$out"
cat <<TXT

The demo wrote its files to $out/ (see README.md, "What the demo writes"):
  cas.json, volume.json      the cyclidic CAS and the 3D cyclidic structure (docs/cas-json.md, docs/volume-json.md)
  cells.vtu, layers.vtm      exact Bezier cells and per-layer patches/arcs/frames for ParaView
  shell.vdb, shell.png       level sets of the shell and each layer; a picture
  shell.step                 every cell an exact closed solid for CAD (FreeCAD: File > Import; docs/step.md)
  open_in_paraview.py        a ready ParaView view of the folder
  .dupin-manifest.json       the files dupin wrote there (a rerun replaces only those; docs/output-folders.md)
Look at it: paraview --script=$out/open_in_paraview.py   (or open cells.vtu, Nonlinear Subdivision Level >= 2)
TXT
