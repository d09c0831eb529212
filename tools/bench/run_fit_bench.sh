#!/usr/bin/env bash
# Figure 23 rows of `dupin fit` (issues 6, 12) on analytic surfaces, as a markdown table.
# Usage: tools/bench/run_fit_bench.sh [BUILD_DIR] [THREADS] [RUNS]
# T opt is the optimization, T init the surface reading, closest-point tree, parameterization and
# lattice, as reported in figure23.json (process start and file writing are not in either): the
# median of RUNS runs (min–max). The accuracy columns are those of the first run, and "converged"
# says whether the type's goals were met (exit 0; a missed goal is exit 3 and is reported as "no").
set -euo pipefail
build=${1:-build}
threads=${2:-2}
runs=${3:-1}
dupin="$build/tools/dupin"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$dupin" -q surface saddle --axes 1.2,1.6 --radius 1 --resolution 80 -o "$work/saddle.obj"
"$dupin" -q surface ellipsoid-cap --axes 3,2,1.5 --angle 60 --resolution 80 -o "$work/cap.obj"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| surface | type | count | |V| | s_prox | s_pl (°) | s_cons | s_ang | s_Δ,v | s_Δ,e | iterations (rounds) | converged | T opt (s) | T init (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for surface in saddle cap; do
  for spec in "hex 2300" "quad 6000" "tri 500"; do
    set -- $spec
    rows=()
    for ((i = 0; i < runs; ++i)); do
      out="$work/$surface-$1-$i"
      "$dupin" -q --threads "$threads" fit "$work/$surface.obj" --type "$1" --count "$2" -o "$out" --no-png --accept \
        2>/dev/null
      rows+=("$out/cas.json" "$out/figure23.json")
    done
    python3 - "$surface" "$1" "$2" "${rows[@]}" <<'PY'
import json, statistics, sys
surface, kind, count, files = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
cas = [json.load(open(f)) for f in files[0::2]]
rows = [json.load(open(f)) for f in files[1::2]]
r, m = rows[0], cas[0]["metrics"]
f = lambda x: "—" if x is None else f"{x:.2g}"
def spread(key):
    t = [row[key] for row in rows]
    return f"{statistics.median(t):.2f}" + (f" ({min(t):.2f}–{max(t):.2f})" if len(t) > 1 else "")
print(f"| {surface} | {kind} | {count} | {r['V']} | {f(r['s_prox'])} | {f(r['s_pl_deg'])} | "
      f"{f(r['s_cons'])} | {f(r['s_ang'])} | {f(r['s_delta_v'])} | {f(r['s_delta_e'])} | {r['iterations']} ({r['rounds']}) | "
      f"{'yes' if m['converged'] else 'no'} | {spread('T_seconds')} | {spread('T_initialization_seconds')} |")
PY
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
