#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, docs/fuzzing.md) with Debian's clang in build-fuzz/ and
# runs each of them, one after the other, for SECONDS seconds. Fails on any crash, leak, sanitizer
# report, timeout or out-of-memory; the input that caused it is left in build-fuzz/fuzz-artifacts/.
#
#   tools/scripts/fuzz.sh SECONDS [TARGET...]     (targets: obj off ply cas_json volume_json design)
#
# Environment: FUZZ_BUILD (default build-fuzz), FUZZ_CC / FUZZ_CXX (default clang-14 / clang++-14),
# JOBS (build jobs, default nproc). The growing corpus is kept in $FUZZ_BUILD/fuzz-corpus/TARGET
# (the seeds tests/fuzz/corpus/TARGET and tests/fuzz/regressions/TARGET are only read), the logs in $FUZZ_BUILD/fuzz-logs/.
set -euo pipefail
cd "$(dirname "$0")/../.."

seconds=${1:?usage: tools/scripts/fuzz.sh SECONDS [TARGET...]}
shift
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(obj off ply cas_json volume_json design); fi
build=${FUZZ_BUILD:-build-fuzz}
cc=${FUZZ_CC:-clang-14}
cxx=${FUZZ_CXX:-clang++-14}
jobs=${JOBS:-$(nproc)}

# Largest input per target: a little above the largest seed.
max_len() {
  case "$1" in
  cas_json) echo 8192 ;;
  volume_json) echo 16384 ;;
  *) echo 4096 ;;
  esac
}

# Clang and its runtime libraries (libFuzzer, sanitizers): Debian packages, installed if missing.
need=()
command -v "$cxx" >/dev/null || need+=(clang-14)
ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1 || need+=(libclang-rt-14-dev)
if [ ${#need[@]} -gt 0 ]; then
  echo "dupin fuzz: installing ${need[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

if [ ! -f "$build/CMakeCache.txt" ]; then
  mkdir -p "$build"
  CC=$cc CXX=$cxx cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDUPIN_FUZZ=ON >"$build/configure.log" 2>&1 ||
    { cat "$build/configure.log"; exit 1; }
fi
build_targets=()
for t in "${targets[@]}"; do build_targets+=("dupin_fuzz_$t"); done
cmake --build "$build" --target "${build_targets[@]}" -j"$jobs"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
mkdir -p "$build/fuzz-logs"
failed=()
summary=()
for t in "${targets[@]}"; do
  corpus="$build/fuzz-corpus/$t"
  artifacts="$build/fuzz-artifacts/$t/"
  log="$build/fuzz-logs/$t.log"
  mkdir -p "$corpus" "$artifacts"
  seeds=("tests/fuzz/corpus/$t")
  if [ -d "tests/fuzz/regressions/$t" ]; then seeds+=("tests/fuzz/regressions/$t"); fi
  echo "dupin fuzz: $t for $seconds s (log $log)"
  # One process, nice: the machine is shared. -malloc_limit_mb catches huge allocations from absurd
  # header counts, -timeout inputs that take too long.
  if nice -n 10 "$build/tests/fuzz/dupin_fuzz_$t" -max_total_time="$seconds" -max_len="$(max_len "$t")" \
    -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=25 -print_final_stats=1 \
    -dict="tests/fuzz/dict/$t.dict" -artifact_prefix="$artifacts" "$corpus" "${seeds[@]}" >"$log" 2>&1; then
    done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 | sed -E 's/.*DONE +//' || true)
    execs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')
    rate=$(grep -E '^stat::average_exec_per_sec' "$log" | awk '{print $2}')
    summary+=("$(printf '%-12s execs %-10s exec/s %-6s %s' "$t" "$execs" "$rate" "$done_line")")
  else
    failed+=("$t")
    summary+=("$(printf '%-12s FAILED, see %s and %s' "$t" "$log" "$artifacts")")
    grep -E 'ERROR|SUMMARY|runtime error|fuzz property failed|Test unit written' "$log" | head -20 || true
  fi
done
echo "dupin fuzz: $seconds s per target"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "dupin fuzz: findings in ${failed[*]}"
  exit 1
fi
