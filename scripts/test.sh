#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: install what is
# missing, configure, build with warnings as errors, run ctest.
# Usage: scripts/test.sh [build-dir]   (default: build-test)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-test}"
scripts/install-deps.sh
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEMGYRO_BUILD_TESTS=ON \
      -DEMGYRO_BUILD_BENCHMARKS=ON -DEMGYRO_WERROR=ON
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"
