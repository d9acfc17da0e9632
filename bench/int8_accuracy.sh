#!/usr/bin/env bash
# int8 against float32 with trained weights on a synthetic evaluation: calibrates a checkpoint
# (lcpr calibrate on its training role), describes the database and the test queries of a splits
# file at both precisions and compares them: descriptor cosine (every frame), top-1 agreement
# (each query's nearest database frame, squared L2 as lcpr eval ranks; and the share of queries
# whose int8 answer lies within 10 m of the fp32 answer), and lcpr eval's Recall@1
# and max F1 at each precision; bf16's cosine and agreement too where the CPU runs bf16. Writes
# OUT/int8_accuracy.json and prints a line for each.
# BENCHMARKS.md "int8 inference" holds the results on the benchmark world (bench/learning.sh).
#
# Usage: bench/int8_accuracy.sh BUILD_DIR DATAROOT SPLITS CHECKPOINT OUT_DIR
# Environment: IMAGE_SIZE [32x96]  RANGE_SIZE [8x144]  THREADS [2]  FRAMES [64]  HELD_OUT [32]
#   CALIBRATION_ROLE [train]  RANGES [min-max] (lcpr calibrate --ranges: min-max or least-squares)
set -euo pipefail
usage="usage: bench/int8_accuracy.sh BUILD_DIR DATAROOT SPLITS CHECKPOINT OUT_DIR"
build=${1:?$usage}
dataroot=${2:?$usage}
splits=${3:?$usage}
checkpoint=${4:?$usage}
out=${5:?$usage}
lcpr="$(cd "$build" && pwd)/lcpr"
sizes="--image-size ${IMAGE_SIZE:-32x96} --range-size ${RANGE_SIZE:-8x144} --threads ${THREADS:-2} --quiet"
data="--dataroot $dataroot --splits $splits"
mkdir -p "$out"
cal="$out/calibration.json"
"$lcpr" calibrate --checkpoint "$checkpoint" $data --role "${CALIBRATION_ROLE:-train}" \
  --frames "${FRAMES:-64}" --held-out "${HELD_OUT:-32}" \
  --ranges "${RANGES:-min-max}" $sizes --out "$cal"
for p in fp32 int8; do
  for role in database test; do
    "$lcpr" describe --checkpoint "$checkpoint" $data --role $role --precision $p --calibration "$cal" \
      $sizes --out "$out/$p-$role.npy" > /dev/null
  done
  "$lcpr" eval --checkpoint "$checkpoint" $data --precision $p --calibration "$cal" $sizes \
    --experiments none --out "$out/eval-$p" > /dev/null
done
# bf16 for comparison where this CPU runs it (AVX512_BF16; refused elsewhere, one line).
bf16=1
for role in database test; do
  "$lcpr" describe --checkpoint "$checkpoint" $data --role $role --precision bf16 $sizes \
    --out "$out/bf16-$role.npy" > "$out/bf16-$role.log" 2>&1 || { bf16=0; break; }
done
[ $bf16 = 1 ] || { echo "bf16 not compared: $(tail -1 "$out/bf16-$role.log")"; rm -f "$out"/bf16-*.npy; }
/usr/bin/python3 - "$out" "$cal" <<'PY'
import json, sys
import numpy as np
out, cal = sys.argv[1], sys.argv[2]
d = {p: {r: np.load(f"{out}/{p}-{r}.npy").astype(np.float64) for r in ("database", "test")} for p in ("fp32", "int8")}
cos = np.concatenate([(d["fp32"][r] * d["int8"][r]).sum(1) for r in ("database", "test")])
def top1(p):
    db, q = d[p]["database"], d[p]["test"]
    dist = (q * q).sum(1)[:, None] - 2 * q @ db.T + (db * db).sum(1)[None, :]
    return dist.argmin(1)
answer = {p: top1(p) for p in ("fp32", "int8")}
agree = float((answer["fp32"] == answer["int8"]).mean())
# Where the answers differ, how far apart the two database frames are (metres, in the plane).
pos = np.load(f"{out}/fp32-database.positions.npy")[:, :2]
apart = np.linalg.norm(pos[answer["fp32"]] - pos[answer["int8"]], axis=1)
within_10m = float((apart <= 10.0).mean())
def metrics(p):
    m = json.load(open(f"{out}/eval-{p}/results.json"))["models"][0]["experiments"][0]["metrics"]
    return m["recall_at_n_percent"]["1"], m["max_f1_sweep"]
c = json.load(open(cal))
r = {"frames": int(cos.size), "min_cosine": float(cos.min()), "mean_cosine": float(cos.mean()),
     "top1_agreement": agree, "top1_within_10m": within_10m, "queries": int(d["fp32"]["test"].shape[0]),
     "recall_at_1": {p: metrics(p)[0] for p in ("fp32", "int8")},
     "max_f1": {p: metrics(p)[1] for p in ("fp32", "int8")},
     "calibration": {"frames": c["frames"], "range_method": c.get("range_method", "min-max"),
                     "held_out_min_cosine": c["accuracy"]["min_cosine"],
                     "ms_per_frame": c["timing"]["ms_per_frame"], "cpu": c["timing"]["cpu"]}}
import os
if os.path.exists(f"{out}/bf16-test.npy"):
    d["bf16"] = {r: np.load(f"{out}/bf16-{r}.npy").astype(np.float64) for r in ("database", "test")}
    bcos = np.concatenate([(d["fp32"][r] * d["bf16"][r]).sum(1) for r in ("database", "test")])
    r["bf16"] = {"min_cosine": float(bcos.min()), "mean_cosine": float(bcos.mean()),
                 "top1_agreement": float((answer["fp32"] == top1("bf16")).mean())}
json.dump(r, open(f"{out}/int8_accuracy.json", "w"), indent=1)
print(f"int8 ({r['calibration']['range_method']} ranges) vs fp32 on {r['frames']} frames: cosine min {r['min_cosine']:.6f} mean {r['mean_cosine']:.6f}; "
      f"top-1 agreement {100 * agree:.2f} % of {r['queries']} queries ({100 * within_10m:.2f} % within 10 m); R@1 fp32 {r['recall_at_1']['fp32']:.2f} "
      f"int8 {r['recall_at_1']['int8']:.2f}; max F1 fp32 {r['max_f1']['fp32']:.4f} int8 {r['max_f1']['int8']:.4f}")
if "bf16" in r:
    b = r["bf16"]
    print(f"bf16 vs fp32 for comparison: cosine min {b['min_cosine']:.6f} mean {b['mean_cosine']:.6f}; "
          f"top-1 agreement {100 * b['top1_agreement']:.2f} %")
PY
