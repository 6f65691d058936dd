#!/usr/bin/env bash
# clang-tidy (the checks of .clang-tidy; tests/.clang-tidy drops the analyzer there) over the project's own
# sources in a build folder's compile_commands.json: core, plugin, scenes (with the command and examples),
# tests and benchmarks. Every finding is an error; only the files with findings are printed.
# Usage: scripts/tidy.sh [build-dir]   (default: build-test, the folder scripts/test.sh builds; it must have
#        been configured, which writes compile_commands.json). TIDY_JOBS sets the parallel jobs (default nproc).
# Exit status 0 when clean, 1 with findings, 2 when clang-tidy or the compile database is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd -P)"
build="${1:-build-test}"
db="$build/compile_commands.json"
jobs="${TIDY_JOBS:-$(nproc)}"

# shellcheck source=scripts/llvm-tool.sh
. scripts/llvm-tool.sh
find_llvm_tool tidy.sh clang-tidy
tidy="$llvm_tool"
if [ ! -f "$db" ]; then
  echo "tidy.sh: $db not found (configure first: cmake -S . -B $build; CMAKE_EXPORT_COMPILE_COMMANDS is on)" >&2
  exit 2
fi

# The project's translation units, each once (a file built into two targets is checked with its first flags).
mapfile -t files < <(python3 - "$db" "$root" <<'EOF'
import json, os, sys
db, root = sys.argv[1], sys.argv[2]
seen = []
for entry in json.load(open(db)):
    path = os.path.realpath(os.path.join(entry.get("directory", ""), entry["file"]))
    rel = os.path.relpath(path, root)
    if rel.split(os.sep)[0] in ("core", "plugin", "scenes", "tests", "benchmarks") and rel not in seen:
        seen.append(rel)
print("\n".join(seen))
EOF
)
if [ ${#files[@]} -eq 0 ]; then
  echo "tidy.sh: no project sources in $db" >&2
  exit 2
fi

# The analyzer's budget per function: 75000 exploded-graph nodes (the budget of its "shallow" mode), not the
# default 225000, which takes about 3 times as long on the command's largest files.
analyzer_args="--extra-arg=-Xclang --extra-arg=-analyzer-config --extra-arg=-Xclang --extra-arg=max-nodes=75000"

out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
t0=$(date +%s)
# One clang-tidy per file, $jobs at a time; a file's output is kept only when it has findings.
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -I{} sh -c '
  log="$3/$(echo "$1" | tr / _).log"
  if ! "$0" -quiet -p "$2" $4 "$1" >"$log" 2>&1; then mv "$log" "$log.failed"; fi
' "$tidy" {} "$build" "$out" "$analyzer_args"
failed=("$out"/*.failed)
if [ -e "${failed[0]}" ]; then
  for f in "${failed[@]}"; do grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$' "$f" || true; done
  echo "tidy.sh: findings in ${#failed[@]} of ${#files[@]} files ($(( $(date +%s) - t0 )) s)" >&2
  exit 1
fi
echo "tidy.sh: ${#files[@]} files clean ($tidy, $jobs jobs, $(( $(date +%s) - t0 )) s)"
