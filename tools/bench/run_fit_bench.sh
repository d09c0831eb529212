#!/usr/bin/env bash
# Figure 23 rows of `dupin fit` (issue 6) and `dupin network` timings (issue 5) on analytic
# surfaces, as a markdown table. Usage: tools/bench/run_fit_bench.sh [BUILD_DIR] [THREADS]
# T opt is the optimization, T init the surface reading, closest-point tree, parameterization and
# lattice, as reported in figure23.json (process start and file writing are not in either).
set -euo pipefail
build=${1:-build}
threads=${2:-2}
dupin="$build/tools/dupin"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$dupin" -q surface saddle --axes 1.2,1.6 --radius 1 --resolution 80 -o "$work/saddle.obj"
"$dupin" -q surface ellipsoid-cap --axes 3,2,1.5 --angle 60 --resolution 80 -o "$work/cap.obj"
echo "| surface | type | count | |V| | s_prox | s_pl (°) | s_cons | s_ang | s_Δ,v | s_Δ,e | iterations | T opt (s) | T init (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for surface in saddle cap; do
  for spec in "hex 2300" "quad 6000" "tri 500"; do
    set -- $spec
    out="$work/$surface-$1"
    "$dupin" -q --threads "$threads" fit "$work/$surface.obj" --type "$1" --count "$2" -o "$out" --no-png
    python3 - "$out/figure23.json" "$surface" "$1" "$2" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = lambda x: "—" if x is None else f"{x:.2g}"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {r['V']} | {f(r['s_prox'])} | {f(r['s_pl_deg'])} | "
      f"{f(r['s_cons'])} | {f(r['s_ang'])} | {f(r['s_delta_v'])} | {f(r['s_delta_e'])} | {r['iterations']} | "
      f"{r['T_seconds']:.2f} | {r['T_initialization_seconds']:.2f} |")
PY
  done
done
