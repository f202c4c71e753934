#!/usr/bin/env bash
# Installs every Debian package that munsat's build, tests and plots need (run as root).
# Reference codes for benchmarks (yade, liggghts) are NOT installed here: see bench/README.md.
# For lmp_munsat (lammps/) it also installs Debian's LAMMPS and Open MPI and extracts the source
# headers of exactly that LAMMPS version that liblammps-dev lacks (scripts/lammps_headers.sh).
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libsundials-dev libhdf5-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev libfmt-dev nlohmann-json3-dev zlib1g-dev
  python3 python3-dev python3-numpy python3-matplotlib python3-h5py python3-pytest pybind11-dev
  lammps liblammps-dev openmpi-bin libopenmpi-dev xz-utils
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} Debian packages present"
fi
bash "$(dirname "$0")/lammps_headers.sh"
