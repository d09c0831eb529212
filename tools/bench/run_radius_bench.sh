#!/usr/bin/env bash
# Radius-repetitive quad CAS (`dupin fit --repeat-radius`, issue 17) on a catenoid patch, against the
# paper's Figure 23 row 13 (3054 vertices), as a markdown table.
# Usage: tools/bench/run_radius_bench.sh [BUILD_DIR] [RUNS] [COUNT] [ROUNDS] [ITERATIONS]
# T opt is the optimization as reported in figure23.json (median of RUNS runs, min–max); the
# accuracy columns are those of the first run; "converged" is exit 0 (every goal and the 1e-6 radius
# spread met), a refused fit (exit 3) is written with --accept and reported as "no".
set -euo pipefail
build=${1:-build}
runs=${2:-3}
count=${3:-3054}
rounds=${4:-14}
iterations=${5:-10}
dupin="$build/tools/dupin"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$dupin" -q surface catenoid --z-range -0.8,0.8 --angle 150 --resolution 80 -o "$work/catenoid.obj"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| mode | K | |V| | groups | distinct radii | max spread | s_prox | s_pl (°) | s_cons | s_ang | iterations (rounds) | converged | T opt (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for spec in "along 0" "across 0" "across 4"; do
  set -- $spec
  rows=()
  codes=()
  for ((i = 0; i < runs; ++i)); do
    out="$work/$1-$2-$i"
    code=0
    "$dupin" -q fit "$work/catenoid.obj" --type quad --count "$count" --repeat-radius "$1" --radius-groups "$2" \
      --radius-iterations "$iterations" --max-rounds "$rounds" -o "$out" --no-png --accept 2>"$out.err" || code=$?
    grep -q "written anyway" "$out.err" && code=3
    rows+=("$out/figure23.json")
    codes+=("$code")
  done
  /usr/bin/python3 - "$1" "$2" "${codes[0]}" "${rows[@]}" <<'PY'
import json, statistics, sys
mode, k, code, files = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
rows = [json.load(open(f)) for f in files]
r = rows[0]
g = lambda x: f"{x:.2g}"
t = [row["T_seconds"] for row in rows]
print(f"| {mode} | {k} | {r['V']} | {r['radius_groups']} | {r['distinct_radii']} | {g(r['max_radius_spread'])} | "
      f"{g(r['s_prox'])} | {g(r['s_pl_deg'])} | {g(r['s_cons'])} | {g(r['s_ang'])} | {r['iterations']} ({r['rounds']}) | "
      f"{'yes' if code == '0' else 'no'} | {statistics.median(t):.1f} ({min(t):.1f}–{max(t):.1f}) |")
PY
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
