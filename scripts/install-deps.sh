#!/usr/bin/env bash
# Installs windfx's build and test dependencies from Debian's packages (bookworm).
# Idempotent and quiet: when every package is already installed it only checks and exits.
# Nothing is vendored or downloaded from anywhere else. `--fuzz` adds clang and libFuzzer for
# scripts/fuzz-presets.sh.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev
  libopenvdb-dev libboost-dev libboost-iostreams-dev   # OpenVDB's headers need Boost
  libopenvdb-tools                                     # vdb_print and vdb_tool: ctest runs them on our caches
  libblosc-dev                                         # (OpenVDB's own) decodes voxel offsets when a .vdb is checked
  libtbb-dev
  libpng-dev                                           # the PNGs of windfx preview and the wind slices
  libtomlplusplus-dev libcli11-dev
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev
  openmpi-bin libopenmpi-dev                           # MPI ranks (optional to build; ctest runs mpirun)
)
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
