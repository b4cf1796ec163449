#!/usr/bin/env bash
# Installs every build and test dependency of partflow from Debian's
# packages. Idempotent: asks apt only for what is missing.
set -euo pipefail
packages=(
  g++ cmake make
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libhdf5-dev libfftw3-dev pkg-config
  libgtest-dev libbenchmark-dev
  clang-14 clang-format-14 libomp-14-dev libclang-rt-14-dev
  python3 python3-numpy python3-h5py python3-matplotlib
  libopenmpi-dev openmpi-bin python3-scipy
  libhwy-dev
  libfftw3-mpi-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all dependencies present"
fi
