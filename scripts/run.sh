#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build,
# and run `emgyro` on the built-in default scene (the paper's Figure 3
# set-up through `compare`), which prints the table and writes
# emgyro-default.png in the current folder.
# Usage: scripts/run.sh [emgyro arguments...]   (build folder: build/)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
"$here/scripts/install-deps.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release -DEMGYRO_BUILD_TESTS=OFF \
      -DEMGYRO_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build "$here/build" -j"$(nproc)" --target emgyro > /dev/null
exec "$here/build/bin/emgyro" "$@"
