#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build for FUZZ_SECONDS each and prints, per target, the
# executions, coverage (cov: edges, ft: features), corpus size and the result; exits 1 if any
# target found something (its reproducer is kept under <build>/fuzz-out/<target>/).
#   scripts/fuzz.sh <build> [target ...]       (default: every fuzz_* in <build>/fuzz)
# Environment: FUZZ_SECONDS (default 60), FUZZ_JOBS (targets run at once, default 1),
# FUZZ_RSS_MB (default 2560). New inputs go to <build>/fuzz-out/<target>/corpus, never into the
# committed seeds in fuzz/corpus/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: scripts/fuzz.sh <build> [target ...]}
shift
seconds=${FUZZ_SECONDS:-60}
jobs=${FUZZ_JOBS:-1}
rss=${FUZZ_RSS_MB:-2560}

if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in "$build"/fuzz/fuzz_*; do [ -x "$f" ] && targets+=("$(basename "$f" | sed 's/^fuzz_//')"); done
fi
[ ${#targets[@]} -gt 0 ] || { echo "fuzz.sh: no fuzz targets in $build/fuzz (configure with -DLCPR_BUILD_FUZZERS=ON)" >&2; exit 1; }

# LibTorch, FAISS's BLAS and libjpeg-turbo are Debian's uninstrumented builds: ASan sees their heap
# through its malloc, but not their internals. The options below are what fuzzing needs, not
# suppressions: every report halts, and a sanitizer exit code (86) is told apart from ours.
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=0:exitcode=86:detect_leaks=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1:exitcode=86}"
export OMP_NUM_THREADS=1  # one core per target

run_one() {
  local t=$1 out="$build/fuzz-out/$1"
  mkdir -p "$out/corpus"
  local seeds="fuzz/corpus/$t"
  [ -d "$seeds" ] || { echo "fuzz.sh: no seed corpus $seeds" >&2; return 1; }
  local rc=0
  "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb="$rss" -timeout=30 -print_final_stats=1 \
    -artifact_prefix="$out/" "$out/corpus" "$seeds" >"$out/log" 2>&1 || rc=$?
  echo $rc >"$out/rc"
}

pids=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || true
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || true; done

status=0
printf '%-22s %12s %8s %8s %8s %7s  %s\n' target runs seconds cov ft corpus result
for t in "${targets[@]}"; do
  out="$build/fuzz-out/$t"
  rc=$(cat "$out/rc" 2>/dev/null || echo 1)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/log" | tail -1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$out/log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$out/log" | grep 'cov:' | tail -1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.*corp: \([0-9]*\).*/\1/p' <<<"$last")
  result="ok"
  if [ "$rc" != 0 ]; then
    result="FOUND (rc $rc): $(grep -m1 -E 'ERROR|SUMMARY|deadly|crash-|leak-|timeout-|oom-' "$out/log" || echo see "$out/log")"
    status=1
  fi
  printf '%-22s %12s %8s %8s %8s %7s  %s\n' "$t" "${runs:-?}" "${secs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result"
done
exit $status
