#!/usr/bin/env bash
# Run emgyro's libFuzzer targets longer than the ctest smoke tests, by hand (usage: below, or scripts/fuzz.sh -h).
usage() {
  cat <<'EOF_USAGE'
Run emgyro's libFuzzer targets longer than the ctest smoke tests, by hand.
Needs clang with libFuzzer (Debian: clang libclang-rt-14-dev; see
scripts/install-deps.sh).

Usage: scripts/fuzz.sh [-t SECONDS] [-b BUILD_DIR] [TARGET...]
  -t SECONDS   time per target (default 300)
  -b BUILD_DIR build folder (default build-fuzz)
  -h           print this help
  TARGET       fuzz_scene_loader, fuzz_cli, fuzz_core (default: all three)

The working corpus of each target is kept in BUILD_DIR/corpus-TARGET
between runs (it only grows); seeds come from scenes/*.json (the loader),
tests/reliability/fuzz/corpus_cli (the command line),
tests/reliability/fuzz/corpus_core (the core's numerics) and the committed
regressions. A crash, leak, timeout or broken contract writes the input to
BUILD_DIR/crashes/; make it a regression test by copying it to
tests/reliability/regressions/TARGET/ (rel_test_replay_* replays that
folder in every build), fixing the bug, and committing both.
EOF_USAGE
}
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=300
build=build-fuzz
while getopts "t:b:h" opt; do
  case "$opt" in
    t) seconds="$OPTARG" ;;
    b) build="$OPTARG" ;;
    h) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_scene_loader fuzz_cli fuzz_core)

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEMGYRO_BUILD_TESTS=ON \
      -DEMGYRO_BUILD_BENCHMARKS=OFF -DEMGYRO_FUZZ=ON > /dev/null
fuzz_dir="$build/tests/reliability/fuzz"
for t in "${targets[@]}"; do
  cmake --build "$build" -j2 --target "${t}_build"
  [ -x "$fuzz_dir/$t" ] || { echo "fuzz.sh: $t was not built (is clang with libFuzzer installed?)" >&2; exit 1; }
done

mkdir -p "$build/crashes"
status=0
for t in "${targets[@]}"; do
  corpus="$build/corpus-$t"
  mkdir -p "$corpus"
  case "$t" in
    fuzz_scene_loader)
      seeds=("$build/tests/reliability/fuzz-seeds-scene"); dict=tests/reliability/fuzz/scene.dict; extra=(-max_len=4096) ;;
    fuzz_cli)
      seeds=(tests/reliability/fuzz/corpus_cli); dict=tests/reliability/fuzz/cli.dict
      extra=(-max_len=512 -close_fd_mask=3) ;;
    fuzz_core)
      seeds=(tests/reliability/fuzz/corpus_core); dict=tests/reliability/fuzz/core.dict; extra=(-max_len=256) ;;
    *) echo "fuzz.sh: unknown target $t" >&2; exit 2 ;;
  esac
  echo "fuzz.sh: $t for $seconds s (corpus $corpus)"
  if ! "$fuzz_dir/$t" -max_total_time="$seconds" -timeout=20 -print_final_stats=1 -dict="$dict" \
        -artifact_prefix="$build/crashes/$t-" "${extra[@]}" "$corpus" "${seeds[@]}" \
        "tests/reliability/regressions/$t"; then
    echo "fuzz.sh: $t found a failing input, see $build/crashes/ (copy it to tests/reliability/regressions/$t/)" >&2
    status=1
  fi
done
exit $status
