#!/usr/bin/env bash
# Build the benchmarks in Release and run them all (issue 7): writes
# benchmarks/results/*.csv, summary.json (every figure under its dotted
# path), summary.md (the README table) and precision.png (work against
# precision, gnuplot pngcairo). About 2-3 minutes on a 2-core machine.
# Usage: scripts/bench.sh [emgyro_bench options, e.g. --smoke or --parts ode]
# Build folder: build-bench/ (override with EMGYRO_BENCH_BUILD); results
# folder: benchmarks/results/ (override with EMGYRO_BENCH_OUT).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${EMGYRO_BENCH_BUILD:-$here/build-bench}"
out="${EMGYRO_BENCH_OUT:-$here/benchmarks/results}"
jobs=2
start=$(date +%s)

for tool in cmake gnuplot; do
  if ! command -v "$tool" > /dev/null; then
    echo "bench.sh: '$tool' is not installed (scripts/install-deps.sh installs it)" >&2
    exit 1
  fi
done

mkdir -p "$build"
echo "bench.sh: configuring $build (Release)"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEMGYRO_BUILD_BENCHMARKS=ON \
      -DEMGYRO_WERROR=OFF -DEMGYRO_SANITIZE=OFF \
      -DEMGYRO_BUILD_TESTS=OFF > "$build/bench-configure.log" 2>&1 \
  || { cat "$build/bench-configure.log" >&2; exit 1; }
echo "bench.sh: building emgyro_bench (-j$jobs)"
cmake --build "$build" -j"$jobs" --target emgyro_bench > "$build/bench-build.log" 2>&1 \
  || { tail -n 40 "$build/bench-build.log" >&2; exit 1; }

mkdir -p "$out"
"$build/bin/emgyro_bench" --out "$out" "$@"

# The chart: one line per engine found in the CSV.
if [ -s "$out/precision.csv" ]; then
  engines=$(awk -F, 'NR > 1 && !seen[$2]++ { printf "%s ", $2 }' "$out/precision.csv")
  machine=$(sed -n 's/.*"machine.cpu": *"\([^"]*\)".*/\1/p' "$out/summary.json" | head -n 1)
  gnuplot -e "csv='$out/precision.csv'; png='$out/precision.png.tmp'; engines='${engines% }'; machine='$machine'" \
          "$here/benchmarks/precision.gp"
  mv "$out/precision.png.tmp" "$out/precision.png"
  echo "bench.sh: wrote $out/precision.png"
fi
echo "bench.sh: done in $(( $(date +%s) - start )) s (build + run)"
