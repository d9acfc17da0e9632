#!/usr/bin/env bash
# Renders an lcpr eval report (report.html) to a PNG with Debian's headless Chromium, for the
# README. Not part of `make test`.
#
#   scripts/screenshot.sh EVAL_DIR/report.html [OUT.png] [WIDTHxHEIGHT] [SCALE]
#
# OUT.png defaults to docs/report.png, the size to 1200x2200 (CSS pixels), SCALE (device pixels
# per CSS pixel) to 1; the image is WIDTH*SCALE x HEIGHT*SCALE. Chromium is installed
# from Debian's archive if it is missing (apt-get install chromium). The report is self-contained
# (inline CSS and SVG, nothing fetched), so the page renders offline.
set -euo pipefail

if [ $# -lt 1 ]; then
  echo "usage: $0 REPORT.html [OUT.png] [WIDTHxHEIGHT]" >&2
  exit 2
fi
report=$(realpath "$1")
out=${2:-docs/report.png}
size=${3:-1200x2200}
scale=${4:-1}
[ -f "$report" ] || { echo "screenshot: $report: no such file" >&2; exit 1; }

browser=""
for b in chromium chromium-browser; do
  if command -v "$b" >/dev/null 2>&1; then browser=$b; break; fi
done
if [ -z "$browser" ]; then
  echo "screenshot: installing Debian's chromium" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get install -y chromium >/dev/null
  browser=chromium
fi

mkdir -p "$(dirname "$out")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# A throw-away profile; no sandbox (containers run as root); no network needed.
"$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir="$tmp/profile" \
  --window-size="${size/x/,}" --force-device-scale-factor="$scale" --screenshot="$tmp/shot.png" "file://$report" >"$tmp/log" 2>&1 || {
  cat "$tmp/log" >&2
  echo "screenshot: $browser failed" >&2
  exit 1
}
[ -s "$tmp/shot.png" ] || { cat "$tmp/log" >&2; echo "screenshot: no image written" >&2; exit 1; }
mv "$tmp/shot.png" "$out"
echo "screenshot: $report -> $out ($(du -k "$out" | cut -f1) KB)"
