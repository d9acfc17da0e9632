#!/usr/bin/env bash
# Installs every Debian package lcpr needs, idempotently: packages already present are not
# touched, and nothing is downloaded from anywhere but Debian's archive.
set -euo pipefail

PACKAGES=(
  # build
  g++ cmake ninja-build pkg-config ccache make git
  # network and tensors
  libtorch-dev libopenblas0-openmp libopenblas-dev libgloo-dev
  # retrieval
  libfaiss-dev zlib1g-dev
  # data layer
  libturbojpeg0-dev nlohmann-json3-dev libyaml-cpp-dev
  # synthetic world (map mask PNG)
  libpng-dev
  # CLI and logging
  libcli11-dev libspdlog-dev libfmt-dev
  # tests, benchmarks, fuzzing and sanitizers
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev libomp-14-dev llvm-14
  # tests that need files written by PyTorch itself (run with /usr/bin/python3)
  python3 python3-torch python3-torchvision python3-numpy
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
