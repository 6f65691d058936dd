#!/usr/bin/env bash
# Check or apply the project's C/C++ formatting (usage: below, or scripts/format.sh --help).
usage() {
  cat <<'EOF_USAGE'
Check or apply the project's C/C++ formatting (.clang-format, clang-format 14).
Usage: scripts/format.sh --check   list the files that differ from the style, exit 1 if any (no file changed)
       scripts/format.sh --fix     reformat those files in place
The files are the tracked C and C++ sources and headers (git ls-files): core, plugin, scenes, tests,
benchmarks and examples. Generated files (emgyro/version.h, the embedded scene) live in the build folder,
are not tracked and so are not formatted.
EOF_USAGE
}
set -euo pipefail
cd "$(dirname "$0")/.."

mode="${1:-}"
case "$mode" in
  --check|--fix) ;;
  -h|--help) usage; exit 0 ;;
  *) echo "format.sh: unknown or missing option '${mode}' (allowed: --check, --fix)" >&2; exit 2 ;;
esac

# shellcheck source=scripts/llvm-tool.sh
. scripts/llvm-tool.sh
find_llvm_tool format.sh clang-format
clang_format="$llvm_tool"

version="$("$clang_format" --version | grep -oE 'version [0-9]+' | grep -oE '[0-9]+' || true)"
if [ "$version" != 14 ]; then
  echo "format.sh: warning: $clang_format is version ${version:-unknown}; .clang-format is written for 14 (other versions may format differently)" >&2
fi

mapfile -t files < <(git ls-files -- '*.c' '*.h' '*.cpp' '*.hpp' '*.cc')
if [ ${#files[@]} -eq 0 ]; then
  echo "format.sh: no tracked C/C++ files (run inside the git checkout)" >&2
  exit 2
fi

if [ "$mode" = --fix ]; then
  printf '%s\0' "${files[@]}" | xargs -0 -n 20 -P 2 "$clang_format" -i --style=file
  echo "format.sh: ${#files[@]} files formatted with $clang_format"
  exit 0
fi

# --check: clang-format --dry-run reports each file that would change (one "file:line:col: error:" line, as
# --ferror-limit=1 asks); nothing is written. Twenty files per process, one process at a time (so that
# their reports do not interleave).
report="$(printf '%s\0' "${files[@]}" |
  xargs -0 -n 20 "$clang_format" --style=file --dry-run -Werror --ferror-limit=1 2>&1 || true)"
mapfile -t differ < <(printf '%s\n' "$report" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: .*/\1/p' | sort -u)
if [ ${#differ[@]} -eq 0 ] && printf '%s\n' "$report" | grep -q .; then
  echo "format.sh: clang-format failed:" >&2
  printf '%s\n' "$report" >&2
  exit 2
fi
if [ ${#differ[@]} -gt 0 ]; then
  echo "format.sh: ${#differ[@]} of ${#files[@]} files differ from .clang-format (scripts/format.sh --fix rewrites them):" >&2
  printf '  %s\n' "${differ[@]}" >&2
  exit 1
fi
echo "format.sh: ${#files[@]} files match .clang-format"
