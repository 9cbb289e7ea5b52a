#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs (only those missing), then configures and
# builds in Release. Idempotent. Usage: scripts/setup.sh [BUILD_DIR] [extra cmake args...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
shift || true

# libopenblas0-serial: an optimised BLAS behind libblas.so.3 (Debian's alternatives pick it over
# the reference BLAS). MUMPS, fem_reference's direct solver, spends its time in dgemm; one
# thread per MPI rank, so the serial build.
# clang-14 and libclang-rt-14-dev (its compiler-rt: libFuzzer, ASan, UBSan runtimes): the fuzz
# build of the scene reader (PBDWOOD_FUZZ, tests/fuzz/).
# python3-paraview (with paraview): ParaView's Python, which the io.paraview test reads every output
# file with. pbdwood writes its VTK files itself: libvtk9-dev cannot be installed beside it (it
# depends on python3-vtk9, which conflicts with python3-paraview). libexpat1-dev: the writer's
# unit test parses the files back with expat. libcgal-dev (with GMP and MPFR, its exact arithmetic)
# and voro++-dev: mesh preprocessing (pbdwood/src/pbdwood/mesh/). libnanoflann-dev: the k-d tree
# of sampled fibre fields (wood/fibre_samples.cpp).
packages=(build-essential cmake libeigen3-dev nlohmann-json3-dev libgtest-dev libgmock-dev
  libbenchmark-dev libhdf5-dev libdeal.ii-dev openmpi-bin gmsh libgmsh-dev
  libopenblas0-serial libsuitesparse-dev python3-matplotlib python3-h5py clang-format
  libexpat1-dev paraview python3-paraview libcli11-dev clang-14 libclang-rt-14-dev
  libcgal-dev libgmp-dev libmpfr-dev voro++-dev libnanoflann-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j "$(nproc)"
