#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: install what is
# missing, check the formatting (scripts/format.sh --check: every tracked
# C/C++ file as .clang-format lays it out), then
#   1. a normal build (Release, -O3 as scripts/run.sh builds it: the
#      optimiser's warnings such as -Wformat-truncation show only there;
#      warnings as errors) and ctest, which
#      includes the fuzz smoke tests (libFuzzer, clang) and the bad-input table;
#      then clang-tidy (scripts/tidy.sh, .clang-tidy) on that build's
#      compile_commands.json, every finding an error;
#   2. the same suite again in a build with EMGYRO_SANITIZE
#      (-fsanitize=address,undefined -fno-sanitize-recover=all, leak checks on);
#   3. one valgrind run of the emgyro command on a shipped scene with the ODE
#      engine: no memory errors, no definite leaks.
# Usage: scripts/test.sh [build-dir]   (default: build-test; the sanitizer
# build goes to <build-dir>-asan). Exit status 0 only when all of them pass.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-test}"
asan_build="${build}-asan"
jobs="$(nproc)"
t_start=$(date +%s)
stamp() { echo "test.sh: $1 ($(( $(date +%s) - t_start )) s since start)"; }

scripts/install-deps.sh
scripts/format.sh --check
stamp "format: every C/C++ file matches .clang-format"

# 1. normal build
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DEMGYRO_BUILD_TESTS=ON \
      -DEMGYRO_BUILD_BENCHMARKS=ON -DEMGYRO_WERROR=ON -DEMGYRO_SANITIZE=OFF
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs"
stamp "normal build: suite passed"
scripts/tidy.sh "$build"
stamp "clang-tidy: clean"

# 2. sanitizer build: the same suite under ASan + UBSan. The fuzz smoke tests
# run in build 1 only (their binaries carry their own sanitizers already).
cmake -S . -B "$asan_build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEMGYRO_BUILD_TESTS=ON \
      -DEMGYRO_BUILD_BENCHMARKS=ON -DEMGYRO_WERROR=ON -DEMGYRO_SANITIZE=ON -DEMGYRO_FUZZ=OFF
cmake --build "$asan_build" -j"$jobs"
ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}" \
UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}" \
  ctest --test-dir "$asan_build" --output-on-failure -j"$jobs"
stamp "sanitizer build (ASan + UBSan): suite passed"

# 3. valgrind: the CLI on a scene with the ODE engine (four gyros, 2 s).
out_dir="$(mktemp -d)"
trap 'rm -rf "$out_dir"' EXIT
valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
         --show-leak-kinds=definite "$build/bin/emgyro" run scenes/many-gyros.json --engine ode \
         --t-end 2 --csv "$out_dir/ode.csv"
rows=$(($(wc -l < "$out_dir/ode.csv") - 1))
[ "$rows" -gt 0 ] || { echo "test.sh: valgrind run wrote no rows" >&2; exit 1; }
stamp "valgrind: emgyro run --engine ode, $rows rows, no errors, no definite leaks"
