#!/bin/sh
# Circularization benchmark (docs/benchmarks.md, "Circularization (issue 5)"): dupin and the scipy
# reference implementation on the same two inputs (an exact 48×48-vertex circular net with
# Gaussian noise of 1% and 14% of the median edge), then a side-by-side time-to-accuracy table.
#
# Usage: tools/bench/run_circularize_bench.sh [BUILD_DIR=build] [OUT_DIR=/tmp/dupin_circularize_bench]
# Environment: SCIPY_BUDGET (seconds per input, default 150), REPEATS (dupin runs, default 5),
# THREADS (default 2). Needs Debian's /usr/bin/python3 with python3-scipy.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
out=${2:-/tmp/dupin_circularize_bench}
budget=${SCIPY_BUDGET:-150}
repeats=${REPEATS:-5}
threads=${THREADS:-2}
mkdir -p "$out"

echo "== dupin ($threads threads, median of $repeats runs) =="
"$build/tools/bench/dupin_bench_circularize" --out "$out" --sigma 0.01,0.14 --threads "$threads" --repeats "$repeats" \
  > "$out/dupin.txt"
grep -E "^sigma|time to|result|converged" "$out/dupin.txt"

for s in 0.01 0.14; do
  echo "== scipy, sigma $s (budget $budget s) =="
  /usr/bin/python3 "$here/circularize_scipy.py" "$out/noisy_$s.obj" "$out/scipy_$s.csv" --budget "$budget" |
    tee "$out/scipy_$s.txt"
done

/usr/bin/python3 - "$out" <<'EOF'
import csv, sys
out = sys.argv[1]

def curve(path):
    with open(path) as f:
        return [(float(r["seconds"]), float(r["max_circularity"])) for r in csv.DictReader(f)]

def first(c, level):
    for t, v in c:
        if v <= level:
            return t
    return None

def fmt(t):
    return "—" if t is None else f"{t:.3g}"

print()
print("| input | scipy best max circularity | scipy time to it (s) | dupin time to it (s) | speed-up "
      "| dupin time to 1e-10 (s) | dupin final |")
print("|---|---|---|---|---|---|---|")
for s in ("0.01", "0.14"):
    d, p = curve(f"{out}/dupin_{s}.csv"), curve(f"{out}/scipy_{s}.csv")
    best = min(v for _, v in p)
    ts, td = first(p, best), first(d, best)
    ratio = "—" if td is None else f"{ts / td:.0f}×"
    print(f"| σ = {float(s) * 100:g}% | {best:.3g} | {fmt(ts)} | {fmt(td)} | {ratio} | {fmt(first(d, 1e-10))} "
          f"| {d[-1][1]:.3g} |")
print()
print("Time to accuracy (seconds until the max circularity first reaches the level):")
levels = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
print("| input | solver | " + " | ".join(f"{l:.0e}" for l in levels) + " |")
print("|---|---|" + "---|" * len(levels))
for s in ("0.01", "0.14"):
    for name in ("dupin", "scipy"):
        c = curve(f"{out}/{name}_{s}.csv")
        print(f"| σ = {float(s) * 100:g}% | {name} | " + " | ".join(fmt(first(c, l)) for l in levels) + " |")
EOF
