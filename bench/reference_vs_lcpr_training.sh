#!/usr/bin/env bash
# lcpr's training step against the reference's (bench/reference_train_step.py, PyTorch, after
# reproducing a parity fixture), on this machine, in one run, alternated ROUNDS times: lcpr with
# the reference's arithmetic and layout (fp32), with its default speed-ups on this CPU (default)
# and with --train-precision auto (auto: bf16 autocast where the CPU has AVX512_BF16), at each of
# SIZES, THREADS threads, with the same allocator settings. Prints the CPU and one line per
# measurement. BENCHMARKS.md "Training step" holds the results.
#
# Usage: bench/reference_vs_lcpr_training.sh BUILD_DIR PARITY_DIR
# Environment: THREADS [2]  ROUNDS [2]  ITERATIONS [5]  SIZES ["64x192/8x288 256x704/32x1056"]
#              CONFIGS [fp32,default,auto]: bench_train_step's --configs (e.g. add
#              default+conv-attention on a CPU whose default leaves the attention to LibTorch)
#              SHARED: if set, all CONFIGS in one bench_train_step process, their steps alternated
#              (each has its own network in memory, and the others' steps run in between: a
#              step measured 3-10 % slower with four of them than alone); by default each
#              configuration runs alone in its own process, as `lcpr train` runs one network,
#              right after the reference's process.
set -euo pipefail
build=${1:?usage: bench/reference_vs_lcpr_training.sh BUILD_DIR PARITY_DIR}
parity=${2:?usage: bench/reference_vs_lcpr_training.sh BUILD_DIR PARITY_DIR}
root="$(cd "$(dirname "$0")/.." && pwd)"
threads=${THREADS:-2}
iterations=${ITERATIONS:-5}
configs=${CONFIGS:-fp32,default,auto}
# One bench_train_step process per configuration, or one for all of them with SHARED.
processes=${configs//,/ }
[[ -n "${SHARED:-}" ]] && processes=$configs
# lcpr's allocator settings (core/AllocatorTuning) for the reference too: no trimming.
export MALLOC_MMAP_THRESHOLD_=1073741824 MALLOC_TRIM_THRESHOLD_=18446744073709551615
"$root/bench/cpu_line.sh"
for size in ${SIZES:-64x192/8x288 256x704/32x1056}; do
  image=${size%/*}
  range=${size#*/}
  for round in $(seq "${ROUNDS:-2}"); do
    echo "== $image / $range, round $round, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    /usr/bin/python3 "$root/bench/reference_train_step.py" --parity "$parity" --threads "$threads" \
      --iterations "$iterations" --warmup 1 --image-size "$image" --range-size "$range"
    for group in $processes; do
      "$build/bench/bench_train_step" --configs "$group" --threads "$threads" \
        --iterations "$iterations" --warmup 1 --image-size "$image" --range-size "$range" | grep '^  lcpr'
    done
  done
done
