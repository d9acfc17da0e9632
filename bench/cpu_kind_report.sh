#!/usr/bin/env bash
# Everything BENCHMARKS.md's per-CPU goals need, in one run on a machine of a CPU kind not
# measured before (an AVX2-only Zen 3, say), printed in order with the CPU first:
#   1. the paper-size forward, the reference's against lcpr's at each precision
#      (bench/reference_vs_lcpr.sh);
#   2. raw frame -> descriptor (lcpr bench runtime), the feature dispatch's inference layout
#      (--layout cpu) against the measured one (--layout measured, timed afresh in a temporary
#      cache), alternated;
#   3. the training step, the reference's against lcpr's: fp32 (the reference's arithmetic),
#      default (the dispatch), measured (lcpr train --layout measured's choice) and auto
#      (bench/reference_vs_lcpr_training.sh).
# The suite itself is checked apart from this: a fresh clone's .ci/run.
#
# Usage: bench/cpu_kind_report.sh BUILD_DIR PARITY_DIR
# Environment: THREADS [2]  ROUNDS [2]  TRAIN_SIZES ["64x192/8x288"] (add "256x704/32x1056" for
#              the paper size: about 4 minutes more per round on a Zen 5, and the measured layout
#              takes 2-4 minutes there)
set -euo pipefail
build=${1:?usage: bench/cpu_kind_report.sh BUILD_DIR PARITY_DIR}
parity=${2:?usage: bench/cpu_kind_report.sh BUILD_DIR PARITY_DIR}
root="$(cd "$(dirname "$0")/.." && pwd)"
threads=${THREADS:-2}
rounds=${ROUNDS:-2}
cache=$(mktemp -d /tmp/lcpr-cpu-kind-report.XXXXXX)
trap 'rm -rf "$cache"' EXIT

echo "### 1. forward at paper size"
THREADS=$threads ROUNDS=$rounds "$root/bench/reference_vs_lcpr.sh" "$build" "$parity"

echo "### 2. raw frame -> descriptor, inference layout by features (cpu) and measured"
for round in $(seq "$rounds"); do
  for layout in cpu measured; do
    echo "== round $round, --layout $layout, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    LCPR_CACHE_DIR=$cache "$build/lcpr" bench runtime --warmup 10 --queries 30 --threads "$threads" \
      --layout "$layout" 2>&1 | grep -E "inference layout measured|descriptor |loading, decoding"
  done
done

echo "### 3. training step"
THREADS=$threads ROUNDS=$rounds SIZES=${TRAIN_SIZES:-64x192/8x288} CONFIGS=fp32,default,measured,auto \
  "$root/bench/reference_vs_lcpr_training.sh" "$build" "$parity"
