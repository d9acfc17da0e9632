#!/usr/bin/env bash
# lcpr's forward at each precision against the reference PyTorch forward, on this machine, in one
# run: the reference (bench/reference_forward.py, which first reproduces the parity fixtures) and
# bench_forward with this CPU's layout at fp32, int8 and (where the CPU runs it) bf16, alternated
# ROUNDS times, all at paper size, batch 1, THREADS threads, with the same allocator settings.
# Prints the CPU and one line per measurement. BENCHMARKS.md "Goals per CPU" holds the results.
#
# Usage: bench/reference_vs_lcpr.sh BUILD_DIR PARITY_DIR
# Environment: THREADS [2]  ROUNDS [2]  ITERATIONS [8]
set -euo pipefail
build=${1:?usage: bench/reference_vs_lcpr.sh BUILD_DIR PARITY_DIR}
parity=${2:?usage: bench/reference_vs_lcpr.sh BUILD_DIR PARITY_DIR}
root="$(cd "$(dirname "$0")/.." && pwd)"
threads=${THREADS:-2}
iterations=${ITERATIONS:-8}
# lcpr's allocator settings (core/AllocatorTuning) for the reference too: no trimming.
export MALLOC_MMAP_THRESHOLD_=1073741824 MALLOC_TRIM_THRESHOLD_=18446744073709551615
"$root/bench/cpu_line.sh"
for round in $(seq "${ROUNDS:-2}"); do
  echo "== round $round, load average $(cut -d' ' -f1-3 /proc/loadavg)"
  /usr/bin/python3 "$root/bench/reference_forward.py" --parity "$parity" --threads "$threads" \
    --iterations "$iterations" --warmup 2 | tail -1
  for p in fp32 int8 bf16; do
    # bf16 where lcpr runs it: a CPU without AVX512_BF16 (or capped below it) refuses it in one
    # line, which is printed in its place; any other failure stops the script.
    if ! out=$("$build/bench/bench_forward" --cpu-layout --precision "$p" --threads "$threads" \
      --iterations "$iterations" --warmup 2 2>&1); then
      if [[ $p == bf16 && $out == *"lacks"* ]]; then
        echo "lcpr bf16: not run: ${out##*error: }"
        continue
      fi
      echo "$out" >&2
      exit 1
    fi
    grep -E '^\s+\S.*\[' <<<"$out" | sed "s/^ */lcpr $p: /"
  done
done
