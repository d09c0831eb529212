#!/bin/sh
# Circularization benchmark (docs/benchmarks.md, "Circularization"): dupin against a lean scipy
# baseline (tools/bench/circularize_scipy.py) on the same inputs — exact n×n-vertex Dupin cyclide
# nets with Gaussian noise of σ × the median edge — then a table of the time each solver needs to
# reach each accuracy (max face circularity / bounding-box diagonal), the best accuracy each reaches,
# and the speed-ups at equal accuracy.
#
# Usage: tools/bench/run_circularize_bench.sh [BUILD_DIR=build] [OUT_DIR=/tmp/dupin_circularize_bench]
# Environment:
#   CASES      inputs as n:sigma:seed (default "48:0.01:1 48:0.01:2 48:0.01:3 100:0.01:1")
#   REPEATS    runs of dupin (in one process) and of the scipy LM (one process each) per input (5)
#   THREADS    dupin threads (2)
#   LSQ_REPEATS runs of scipy least_squares (trf/lsmr, x_scale='jac') per input (3; 0 = skip it)
#   LSQ_BUDGET seconds per least_squares run at most (300)
# Needs Debian's /usr/bin/python3 with python3-scipy. Timings exclude reading the input; the scipy
# ones also exclude measuring. Peak memory is the whole process's maximum resident set.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
out=${2:-/tmp/dupin_circularize_bench}
cases=${CASES:-"48:0.01:1 48:0.01:2 48:0.01:3 100:0.01:1"}
repeats=${REPEATS:-5}
threads=${THREADS:-2}
lsq_repeats=${LSQ_REPEATS:-3}
lsq_budget=${LSQ_BUDGET:-300}
mkdir -p "$out"
echo "start: $(uptime)" | tee "$out/load.txt"

for c in $cases; do
  n=${c%%:*}
  rest=${c#*:}
  sigma=${rest%%:*}
  seed=${rest#*:}
  dir="$out/n${n}_sigma${sigma}_seed${seed}"
  mkdir -p "$dir"
  echo "== $n×$n, sigma $sigma, seed $seed: dupin ($threads threads, $repeats runs) =="
  /usr/bin/time -f "%M" -o "$dir/dupin.maxrss" "$build/tools/bench/dupin_bench_circularize" --n "$n" \
    --sigma "$sigma" --seed "$seed" --threads "$threads" --repeats "$repeats" --out "$dir" >"$dir/dupin.txt"
  grep -E "time to|converged" "$dir/dupin.txt"
  echo "dupin peak memory $(($(cat "$dir/dupin.maxrss") / 1024)) MB"
  echo "== scipy LM ($repeats runs) =="
  k=1
  while [ "$k" -le "$repeats" ]; do
    /usr/bin/python3 "$here/circularize_scipy.py" "$dir/noisy_$sigma.obj" "$dir/lm_run$k.csv" --method lm \
      --clean "$dir/clean_$sigma.obj" >"$dir/lm_run$k.txt"
    cat "$dir/lm_run$k.txt"
    k=$((k + 1))
  done
  echo "== scipy least_squares trf/lsmr ($lsq_repeats runs, budget $lsq_budget s each) =="
  k=1
  while [ "$k" -le "$lsq_repeats" ]; do
    /usr/bin/python3 "$here/circularize_scipy.py" "$dir/noisy_$sigma.obj" "$dir/lsq_run$k.csv" --method lsq \
      --budget "$lsq_budget" --clean "$dir/clean_$sigma.obj" >"$dir/lsq_run$k.txt"
    cat "$dir/lsq_run$k.txt"
    k=$((k + 1))
  done
done
echo "end: $(uptime)" | tee -a "$out/load.txt"

/usr/bin/python3 - "$out" "$cases" <<'EOF'
import csv, glob, os, re, statistics, sys

out, cases = sys.argv[1], sys.argv[2].split()
levels = [1e-6, 1e-7, 1e-8, 1e-10]


def curve(path):
    with open(path) as f:
        return [(float(r["seconds"]), float(r["max_circularity"])) for r in csv.DictReader(f)]


def first(c, level):
    return next((t for t, v in c if v <= level), None)


def med(xs):
    """Median over runs; None (not reached) counts as slower than any time."""
    xs = sorted(xs, key=lambda x: float("inf") if x is None else x)
    return xs[len(xs) // 2]


def fmt(t):
    return "—" if t is None else f"{t:.3g}"


rows, ratios = [], []
for c in cases:
    n, sigma, seed = c.split(":")
    d = f"{out}/n{n}_sigma{sigma}_seed{seed}"
    label = f"{n}×{n}, σ = {float(sigma) * 100:g}%, seed {seed}"
    solvers = {"dupin": sorted(glob.glob(f"{d}/dupin_{sigma}_run*.csv")),
               "scipy LM (Schur + banded Cholesky)": sorted(glob.glob(f"{d}/lm_run*.csv")),
               "scipy least_squares trf/lsmr": sorted(glob.glob(f"{d}/lsq_run*.csv"))}
    mem = {"dupin": int(open(f"{d}/dupin.maxrss").read().split()[-1]) / 1024.0}
    for key, pat in (("scipy LM (Schur + banded Cholesky)", "lm_run*.txt"), ("scipy least_squares trf/lsmr", "lsq_run*.txt")):
        peaks = [float(re.search(r"peak (\d+) MB", open(p).read()).group(1)) for p in glob.glob(f"{d}/{pat}")]
        if peaks:
            mem[key] = statistics.median(peaks)
    times = {}
    for name, files in solvers.items():
        if not files:
            continue
        cs = [curve(p) for p in files]
        t = {l: med([first(cv, l) for cv in cs]) for l in levels}
        best = statistics.median([min(v for _, v in cv) for cv in cs])
        total = med([cv[-1][0] for cv in cs])
        times[name] = t
        rows.append(f"| {label} | {name} | {len(cs)} | " + " | ".join(fmt(t[l]) for l in levels) +
                    f" | {best:.2g} | {total:.3g} | {mem.get(name, 0):.0f} MB |")
    for other in ("scipy LM (Schur + banded Cholesky)", "scipy least_squares trf/lsmr"):
        if other in times and "dupin" in times:
            r = []
            for l in (1e-7, 1e-10):
                a, b = times["dupin"][l], times[other][l]
                r.append("—" if a is None or b is None else f"{b / a:.1f}×")
            ratios.append(f"| {label} | {other} | {r[0]} | {r[1]} |")

print()
print("Median time (s) until the max circularity first reaches each level; best = median of the best reached:")
print()
print("| input | solver | runs | " + " | ".join(f"{l:.0e}" for l in levels) + " | best | total (s) | peak memory |")
print("|---|---|---|" + "---|" * len(levels) + "---|---|---|")
print("\n".join(rows))
print()
print("dupin's speed-up at equal accuracy (ratio of the median times to reach the level):")
print()
print("| input | against | to 1e-7 | to 1e-10 |")
print("|---|---|---|---|")
print("\n".join(ratios))
EOF
