#!/usr/bin/env bash
# (Re)generates the seed corpora of the targets whose inputs lcpr itself can produce, from tiny
# `lcpr synth` datasets (never from nuScenes files): pcd_bin, jpeg, nuscenes_table,
# nuscenes_dataset, splits_file. The checkpoint, place database and .npy seeds were written by
# torch.save and our writers (fuzz/README.md) and are left alone.
#   fuzz/make_seeds.sh <build>      (needs <build>/lcpr and Debian's /usr/bin/python3 with PIL)
set -euo pipefail
cd "$(dirname "$0")/.."
lcpr="${1:?usage: fuzz/make_seeds.sh <build>}/lcpr"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
c=fuzz/corpus

# A one-scene dataset (2 frames) and a two-log one (3 frames each), 24 x 40 images.
"$lcpr" synth --out "$tmp/a" --locations synth-a --logs 1 --scenes 1 --frames 2 --image-size 24x40 --threads 1 --quiet >/dev/null
"$lcpr" synth --out "$tmp/b" --locations synth-b --logs 2 --scenes 1 --frames 3 --image-size 24x40 --threads 1 --quiet --seed 7 >/dev/null
tables="sensor calibrated_sensor log scene sample sample_data ego_pose"

rm -rf "$c/nuscenes_table" "$c/nuscenes_dataset" "$c/splits_file" "$c/pcd_bin" "$c/jpeg"
mkdir -p "$c/nuscenes_table" "$c/nuscenes_dataset" "$c/splits_file" "$c/pcd_bin" "$c/jpeg"
for t in $tables; do cp "$tmp/a/v1.0-trainval/$t.json" "$c/nuscenes_table/$t.json"; done
for d in a b; do
  # The seven tables, NUL-separated, in the order fuzz/nuscenes_dataset.cpp reads them.
  first=1
  for t in $tables; do
    [ $first = 1 ] || printf '\0'
    first=0
    cat "$tmp/$d/v1.0-trainval/$t.json"
  done >"$c/nuscenes_dataset/synth_$d"
done
"$lcpr" prepare --dataroot "$tmp/b" --location synth-b --out "$c/splits_file/synth_b.json" >/dev/null
"$lcpr" prepare --dataroot "$tmp/b" --location synth-b --out "$c/splits_file/synth_b_test_only.json" --test-only --float64 >/dev/null

/usr/bin/python3 - "$tmp/a" "$c" <<'PY'
import glob, io, sys
import numpy as np
from PIL import Image
root, c = sys.argv[1], sys.argv[2]
# Sweeps: the first 150 points of a synthetic sweep, and one with NaN / inf / huge values.
pts = np.fromfile(sorted(glob.glob(root + '/samples/LIDAR_TOP/*.pcd.bin'))[0], '<f4').reshape(-1, 5)
pts[:150].tofile(c + '/pcd_bin/synth_150')
odd = pts[:40].copy()
odd[0, 0] = np.nan; odd[1, 1] = np.inf; odd[2, 2] = -np.inf; odd[3, :3] = 3.0e38; odd[4, :3] = 1e-45
odd.tofile(c + '/pcd_bin/non_finite_40')
# JPEGs: the first byte of each input picks the scale (fuzz/jpeg.cpp); the rest is the file.
cam = sorted(glob.glob(root + '/samples/CAM_FRONT/*.jpg'))[0]
img = Image.open(cam).convert('RGB')
def save(name, scale_byte, im, **kw):
    b = io.BytesIO(); im.save(b, 'JPEG', **kw)
    open(c + '/jpeg/' + name, 'wb').write(bytes([scale_byte]) + b.getvalue())
open(c + '/jpeg/synth_scale1', 'wb').write(b'\x00' + open(cam, 'rb').read())
save('q90_420_scale8', 3, img, quality=90)
save('q75_444_scale2', 1, img, quality=75, subsampling=0)
save('grey_scale4', 2, img.convert('L'), quality=80)
save('progressive', 0, img, quality=85, progressive=True)
save('optimized_odd_size', 0, img.crop((0, 0, 17, 23)), quality=60, optimize=True)
save('one_pixel', 0, img.crop((0, 0, 1, 1)), quality=95)
PY
du -sh "$c"/nuscenes_table "$c"/nuscenes_dataset "$c"/splits_file "$c"/pcd_bin "$c"/jpeg
