# Sourced by scripts/format.sh and scripts/tidy.sh (not run on its own).
# find_llvm_tool SCRIPT TOOL: sets llvm_tool to TOOL-14 if it is on PATH, else to TOOL; when neither is installed,
# prints "SCRIPT: TOOL not found (need TOOL 14: ...)" on stderr and exits with status 2.
find_llvm_tool() {
  llvm_tool=""
  local candidate
  for candidate in "$2-14" "$2"; do
    if command -v "$candidate" > /dev/null 2>&1; then
      llvm_tool="$candidate"
      return 0
    fi
  done
  echo "$1: $2 not found (need $2 14: apt-get install $2, or scripts/install-deps.sh)" >&2
  exit 2
}
