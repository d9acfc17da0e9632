#!/usr/bin/env bash
# Does training make LCPR better? On the benchmark world (lcpr synth --preset bench: a training
# city and a zero-shot city), trains LCPR, LCPR-I and LCPR-L for a fixed budget with several seeds,
# evaluates each network untrained (its epoch-0 checkpoint) and trained on the test queries of both
# cities, with the occlusion experiments on the training city, and writes the tables
# (bench/learning_table.py) to OUT/learning.md. BENCHMARKS.md "Learning" holds the results.
#
# Usage: bench/learning.sh BUILD_DIR OUT_DIR
# Environment (defaults in brackets):
#   SEEDS [1 2 3]  VARIANTS [lcpr lcpr-i lcpr-l]  EPOCHS [6]  IMAGE_SIZE [32x96]  RANGE_SIZE [8x144]
#   THREADS [2]  WORLD_SEED [7]
#   TRAIN_FLAGS [the synthetic recipe: --lr 3e-4 halved every epoch, --config OUT/schedule.yaml]
# The default budget and recipe are the ones docs/LEARNING.md measured: 6 epochs of lr 3e-4 halved
# every epoch (StepLR step 1, gamma 0.5), the reference's mining, random initialisation.
# Every step is skipped when its output exists, and an interrupted training resumes: run it again
# to go on after a stop.
set -euo pipefail
build=${1:?usage: bench/learning.sh BUILD_DIR OUT_DIR}
out=${2:?usage: bench/learning.sh BUILD_DIR OUT_DIR}
root="$(cd "$(dirname "$0")/.." && pwd)"
lcpr="$(cd "$build" && pwd)/lcpr"
seeds=${SEEDS:-1 2 3}
variants=${VARIANTS:-lcpr lcpr-i lcpr-l}
epochs=${EPOCHS:-6}
image_size=${IMAGE_SIZE:-32x96}
range_size=${RANGE_SIZE:-8x144}
threads=${THREADS:-2}
mkdir -p "$out/runs"
printf 'step_size: 1\ngamma: 0.5\n' > "$out/schedule.yaml"
train_flags=${TRAIN_FLAGS:---config $out/schedule.yaml --lr 3e-4}
world="$out/world"
stamp() { printf '== [%s] %s\n' "$(date +%H:%M:%S)" "$*"; }

if [ ! -f "$world/.complete" ]; then
  stamp "benchmark world -> $world"
  rm -rf "$world"
  "$lcpr" synth --preset bench --out "$world" --seed "${WORLD_SEED:-7}" --threads "$threads" --quiet
  touch "$world/.complete"
fi
"$lcpr" prepare --dataroot "$world" --location synth-city-a --trains --out "$out/splits-train.json"
"$lcpr" prepare --dataroot "$world" --location synth-city-b --test-only --out "$out/splits-zeroshot.json"

sizes=(--image-size "$image_size" --range-size "$range_size" --threads "$threads")
for variant in $variants; do
  for seed in $seeds; do
    run="$out/runs/$variant-s$seed"
    if [ ! -f "$run/.trained" ]; then
      stamp "train $variant seed $seed ($epochs epochs) -> $run"
      resume=()
      [ -f "$run/last.pth.tar" ] && resume=(--resume)
      # shellcheck disable=SC2086
      "$lcpr" train --dataroot "$world" --splits "$out/splits-train.json" --out "$run" --variant "$variant" \
        --seed "$seed" --epochs "$epochs" --validate-initial "${sizes[@]}" $train_flags "${resume[@]}" \
        > "$run.train.log" 2>&1 || { tail -5 "$run.train.log"; exit 1; }
      touch "$run/.trained"
    fi
    for state in untrained trained; do
      ck="$run/last.pth.tar"
      [ "$state" = untrained ] && ck="$run/checkpoints/LCPR_epoch_0.pth.tar"
      for city in train zeroshot; do
        ev="$run/eval-$state-$city"
        [ -f "$ev/results.json" ] && continue
        experiments=none
        [ "$city" = train ] && experiments=camera-blackout,lidar-occlusion
        stamp "eval $variant seed $seed $state on the $city city"
        "$lcpr" eval --checkpoint "$ck" --dataroot "$world" --splits "$out/splits-$city.json" "${sizes[@]}" \
          --experiments "$experiments" --out "$ev" --quiet > "$ev.log" 2>&1 || { tail -5 "$ev.log"; exit 1; }
      done
    done
  done
done
/usr/bin/python3 "$root/bench/learning_table.py" "$out" | tee "$out/learning.md"
