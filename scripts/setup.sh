#!/usr/bin/env bash
# Installs every Debian package lcpr needs, idempotently: packages already present are not
# touched, and nothing is downloaded from anywhere but Debian's archive.
set -euo pipefail

PACKAGES=(
  # build
  g++ cmake ninja-build pkg-config ccache make git
  # network and tensors
  libtorch-dev libopenblas0-openmp libopenblas-openmp-dev libgloo-dev
  # retrieval
  libfaiss-dev zlib1g-dev
  # data layer
  libturbojpeg0-dev nlohmann-json3-dev libyaml-cpp-dev
  # synthetic world (map mask PNG)
  libpng-dev
  # loop closure: LiDAR registration and pose-graph optimisation
  libopen3d-dev
  # CLI and logging
  libcli11-dev libspdlog-dev libfmt-dev
  # tests, benchmarks, fuzzing and sanitizers
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev libomp-14-dev llvm-14
  # tests that need files written by PyTorch itself (run with /usr/bin/python3)
  python3 python3-torch python3-torchvision python3-numpy
  # the Python module
  pybind11-dev python3-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

SUDO=""
need_root() {
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
      echo "setup: need root (or sudo) to $1" >&2; exit 1; fi
  fi
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  need_root "install: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The system BLAS must be OpenBLAS's OpenMP build (docs/PLATFORM.md: 14x faster products than the
# reference BLAS; FAISS and LibTorch link libblas.so.3). If another package installed the pthread
# build, it wins the alternatives by priority: point them at the OpenMP build explicitly.
arch_dir=/usr/lib/x86_64-linux-gnu
for lib in libblas.so.3 liblapack.so.3; do
  alt="$lib-x86_64-linux-gnu"
  want="$arch_dir/openblas-openmp/$lib"
  [ -e "$want" ] || continue
  if [ "$(readlink -f "$arch_dir/$lib")" != "$(readlink -f "$want")" ]; then
    need_root "select $want"
    $SUDO update-alternatives --set "$alt" "$want" >/dev/null
    echo "setup: $lib -> $want"
  fi
done
echo "setup: ready"
