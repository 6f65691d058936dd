#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build,
# and run `emgyro` on the built-in default scene (the paper's Figure 3
# set-up through `compare`), which prints the table and writes
# emgyro-default.png and emgyro-default.csv into out/ (ignored by git, so
# the work tree stays clean).
# Usage: scripts/run.sh [emgyro arguments...]   (build folder: build/)
# With arguments, emgyro runs in the folder run.sh was called from (so
# relative scene and output paths mean what they say there).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
"$here/scripts/install-deps.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release -DEMGYRO_BUILD_TESTS=OFF \
      -DEMGYRO_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build "$here/build" -j"$(nproc)" --target emgyro > /dev/null
if [ "$#" -eq 0 ]; then
  mkdir -p "$here/out"
  cd "$here/out"
  echo "run.sh: outputs go to $here/out/"
fi
exec "$here/build/bin/emgyro" "$@"
