#!/usr/bin/env bash
# The demo job: an exact circular net for a freeform-looking roof (a Möbius image of a dome),
# turned into a cyclidic CAS with two constant-distance offset layers.
set -euo pipefail
build=${1:-build}
out=${2:-out/demo}
dupin="$build/tools/dupin"
mkdir -p "$out"
"$dupin" generate dome --rows 16 --cols 32 --invert 13,-21,17,25 -o "$out/roof.obj"
"$dupin" cas "$out/roof.obj" -o "$out" --offsets 0.25,0.5
cat <<TXT

The demo wrote its files to $out/:
  roof.obj                 the circular quad mesh (vertices of the CAS)
  cas.json                 the cyclidic CAS: frames, arcs, exact patches, metrics (docs/cas-json.md)
  cas_patches.vtu          exact rational Bezier patches       } open in ParaView; set
  cas_arcs.vtu             the circular arcs                   } "Nonlinear Subdivision Level"
  cas_nodes.vtu            node frames (e1, e2, normal)        } to 3 or more
  cas_offset1.*, cas_offset2.*  the same at offsets 0.25 m and 0.5 m
Look at it: paraview $out/cas_patches.vtu $out/cas_arcs.vtu
TXT
