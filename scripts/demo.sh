#!/usr/bin/env bash
# make demo: the main job end to end on a synthetic world, with no dataset on the machine.
#   1. lcpr synth    a small nuScenes-format city (5 drives on different days, 2 of them at night)
#   2. lcpr prepare  database / train / validation / test splits of the training city
#   3. lcpr train    a short triplet training at reduced resolution (validation Recall@N each epoch)
#   4. lcpr eval     the untrained network (the epoch-0 checkpoint) on the test queries, then the
#                    trained one with every experiment of the paper -> results.json, report.html
#                    (with the training curves); both test Recall@1 are printed at the end
# Usage: scripts/demo.sh [BUILD_DIR]   (environment: LCPR_DEMO_DIR, default ./demo-run;
#        LCPR_DEMO_SEED, the training seed, default 1)
# Each step is skipped when its output exists from an earlier complete run (delete the folder to
# start over); an interrupted training resumes where it stopped.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-build}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
lcpr="$build/lcpr"
out="${LCPR_DEMO_DIR:-$root/demo-run}"
seed="${LCPR_DEMO_SEED:-1}"
[ -x "$lcpr" ] || { echo "demo: $lcpr is not built (run make demo)" >&2; exit 1; }
mkdir -p "$out"

# Reduced resolution for 2 CPU cores: 32 x 64 camera images, 8 x 96 range images (w = 6 W / 4),
# one LibTorch thread (on a busy 2-core machine two threads wait on each other: BENCHMARKS.md).
image_size=32x64
range_size=8x96
start=$(date +%s)
step() { printf '\n== [%s, %ds] %s\n' "$(date +%H:%M:%S)" "$(($(date +%s) - start))" "$*"; }

world="$out/world"
if [ ! -f "$world/.complete" ]; then
  step "1/4 synthetic world -> $world"
  rm -rf "$world" "$out/train" "$out/eval"  # a new world invalidates what was trained on the old one
  "$lcpr" synth --out "$world" --seed 2 --locations synth-city-a --logs 5 --scenes 4 --frames 16 \
    --image-size 36x64 --city-size 500 --night-every 2 --threads 2
  touch "$world/.complete"
else
  step "1/4 synthetic world: reusing $world"
fi

splits="$out/splits.json"
step "2/4 splits of synth-city-a -> $splits"
"$lcpr" prepare --dataroot "$world" --location synth-city-a --trains --train-days 110 \
  --val-fraction 0.5 --out "$splits"

train="$out/train"
step "3/4 training at $image_size / $range_size -> $train"
if [ -f "$train/.complete" ]; then
  echo "reusing the finished training in $train"
else
  resume=()
  [ -f "$train/last.pth.tar" ] && resume=(--resume)
  # Four epochs: training first moves BatchNorm's running statistics away from the untrained
  # network's, which costs retrieval for an epoch or two before the learnt weights pay it back;
  # lr 3e-4 (30x the reference's, for a short run) halved every epoch (StepLR step 1): a constant
  # 3e-4 was measured to be unstable on this small world (docs/LEARNING.md).
  printf 'step_size: 1\ngamma: 0.5\n' > "$out/demo-schedule.yaml"
  "$lcpr" train --dataroot "$world" --splits "$splits" --out "$train" --config "$out/demo-schedule.yaml" \
    --image-size "$image_size" --range-size "$range_size" --epochs 4 --lr 3e-4 --threads 1 \
    --seed "$seed" --validate-initial "${resume[@]}"
  touch "$train/.complete"
fi

eval_dir="$out/eval"
untrained_dir="$out/eval-untrained"
step "4/4 evaluation: the untrained network, then the trained one with every experiment -> $eval_dir"
rm -rf "$eval_dir" "$untrained_dir"
recall1() { sed -n 's/^Recall@1 \([0-9.]*\) %.*/\1/p' "$1" | tail -1; }
"$lcpr" eval --checkpoint "$train/checkpoints/LCPR_epoch_0.pth.tar" --dataroot "$world" --splits "$splits" \
  --image-size "$image_size" --range-size "$range_size" --experiments none --quiet --out "$untrained_dir" \
  | tee "$out/eval-untrained.log"
"$lcpr" eval --checkpoint "$train/last.pth.tar" --dataroot "$world" --splits "$splits" \
  --image-size "$image_size" --range-size "$range_size" --out "$eval_dir" | tee "$out/eval.log"

step "done in $(($(date +%s) - start)) s"
echo "test Recall@1: untrained $(recall1 "$out/eval-untrained.log") % -> trained $(recall1 "$out/eval.log") %"
echo "report (with the training curves): $eval_dir/report.html"
