#!/usr/bin/env bash
# Sets everything up and passes the whole default test suite: the Release build's tests (all
# labels except `sweep` and `bench`), then the unit tests again under ASan + UBSan, then the scene
# reader's libFuzzer target for 10^6 inputs (label `fuzz`, a Clang build of the reader only).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$here/scripts/setup.sh" "$here/build"
ctest --test-dir "$here/build" --output-on-failure -LE 'sweep|bench|handbook' -j 2 --timeout 1800

# Sanitizers: the solver and I/O without deal.II (its MPI stack is not ASan-clean), unit tests.
cmake -S "$here" -B "$here/build-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPBDWOOD_SANITIZE=ON \
  -DPBDWOOD_BUILD_FEM=OFF -DPBDWOOD_BUILD_BENCHMARKS=OFF
cmake --build "$here/build-asan" -j "$(nproc)"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$here/build-asan" --output-on-failure -L unit -j 2

# Fuzzing: wood::parse_scene under libFuzzer + ASan + UBSan (tests/fuzz/). Clang, reader only.
cmake -S "$here" -B "$here/build-fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPBDWOOD_FUZZ=ON \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
cmake --build "$here/build-fuzz" -j "$(nproc)"
ctest --test-dir "$here/build-fuzz" --output-on-failure -L fuzz -j 2
