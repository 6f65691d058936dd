#!/usr/bin/env bash
# Mutation check: each patch in tests/mutants/ is a small, plausible bug that
# the test suite must catch. For each one, in a scratch copy of this tree (the
# tracked and untracked, not ignored, files as they are now): apply it, build,
# run the tests its header names, and count the failures. A mutant is killed
# when at least 2 of its tests fail (one at the unit level, one at the engine
# or command level); a build that breaks, or a patch that no longer applies,
# is reported as an error of the mutant, not a kill.
#
# A patch file starts with two header lines, then the diff (patch -p1):
#     # mutant: what the bug is
#     # tests: ctest -R regex of the tests that must catch it
#
# Usage: scripts/mutants.sh [-j JOBS] [-k] [PATCH...]   (default: every tests/mutants/*.patch)
#   -k   keep the scratch copy (its path is printed)
# Exit status: 0 when every mutant is killed, 1 when one survives or errs,
# 2 for bad usage. Not part of .ci/run (one build of the project plus one
# rebuild and a test run per mutant: about 15 minutes on a shared 2-core machine).
# ccache, when installed, is used as the compiler launcher (CCACHE_BASEDIR set
# to the scratch folder, so repeated runs hit the cache).
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$(pwd)"
jobs="$(nproc)"
keep=0
while getopts "j:k" opt; do
    case "$opt" in
    j) jobs="$OPTARG" ;;
    k) keep=1 ;;
    *)
        echo "usage: scripts/mutants.sh [-j JOBS] [-k] [PATCH...]" >&2
        exit 2
        ;;
    esac
done
shift $((OPTIND - 1))
if [ $# -gt 0 ]; then patches=("$@"); else patches=("$repo"/tests/mutants/*.patch); fi
for p in "${patches[@]}"; do
    [ -f "$p" ] || { echo "mutants.sh: no patch file '$p'" >&2; exit 2; }
    grep -q '^# tests: ' "$p" || { echo "mutants.sh: '$p' has no '# tests: REGEX' header line" >&2; exit 2; }
done
patches_abs=()
for p in "${patches[@]}"; do patches_abs+=("$(cd "$(dirname "$p")" && pwd)/$(basename "$p")"); done

scratch="$(mktemp -d "${TMPDIR:-/tmp}/emgyro-mutants.XXXXXX")"
if [ "$keep" = 1 ]; then echo "mutants.sh: scratch copy in $scratch"; else trap 'rm -rf "$scratch"' EXIT; fi
src="$scratch/src"
build="$scratch/build"
mkdir -p "$src"
# (a tracked file deleted in the work tree is left out: --ignore-failed-read)
git ls-files -z --cached --others --exclude-standard | tar --null --ignore-failed-read -T - -cf - 2>/dev/null |
    tar -xf - -C "$src"

launcher=()
if command -v ccache >/dev/null 2>&1; then
    export CCACHE_BASEDIR="$scratch"
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
echo "mutants.sh: building the unmutated copy"
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEMGYRO_BUILD_TESTS=ON -DEMGYRO_BUILD_BENCHMARKS=OFF \
    -DEMGYRO_WERROR=ON -DEMGYRO_FUZZ=OFF "${launcher[@]}" >"$scratch/configure.log" 2>&1 ||
    { cat "$scratch/configure.log" >&2; echo "mutants.sh: configure failed" >&2; exit 1; }
cmake --build "$build" -j"$jobs" >"$scratch/build.log" 2>&1 ||
    { tail -50 "$scratch/build.log" >&2; echo "mutants.sh: the unmutated copy does not build" >&2; exit 1; }

survivors=0
summary=()
for p in "${patches_abs[@]}"; do
    name="$(basename "$p" .patch)"
    regex="$(sed -n 's/^# tests: //p' "$p" | head -1)"
    echo "mutants.sh: $name: tests '$regex'"
    # a dry run first: a patch that half applies would leave its other half in the copy
    if ! (cd "$src" && patch -p1 --fuzz=3 --dry-run -s <"$p" >/dev/null &&
        patch -p1 --fuzz=3 --no-backup-if-mismatch -s <"$p"); then
        summary+=("$name: ERROR the patch does not apply")
        survivors=$((survivors + 1))
        continue
    fi
    log="$scratch/$name.log"
    if ! cmake --build "$build" -j"$jobs" >"$log" 2>&1; then
        summary+=("$name: ERROR the mutated tree does not build ($log)")
        survivors=$((survivors + 1))
    else
        set +e
        ctest --test-dir "$build" -R "$regex" -j"$jobs" --timeout 300 >"$log.ctest" 2>&1
        set -e
        ran="$(sed -n 's/^.*tests passed, [0-9]* tests\{0,1\} failed out of \([0-9]*\).*/\1/p' "$log.ctest")"
        failed="$(sed -n '/The following tests FAILED:/,$ s/^[[:space:]]*[0-9]* - \([^ ]*\) .*/\1/p' "$log.ctest" | tr '\n' ' ')"
        count="$(echo "$failed" | wc -w)"
        passed="$(sed -n 's/^ *[0-9]*\/[0-9]* Test *#[0-9]*: \([^ ]*\) .*Passed.*/\1/p' "$log.ctest" | tr '\n' ' ')"
        passed="${passed% }"
        if [ "${ran:-0}" = 0 ]; then
            summary+=("$name: ERROR no test matches '$regex'")
            survivors=$((survivors + 1))
        elif [ "$count" -ge 2 ]; then
            summary+=("$name: KILLED, $count of $ran failed: ${failed% }; passed: ${passed:-none}")
        else
            summary+=("$name: SURVIVED, $count of $ran failed: ${failed:-none}; passed: ${passed:-none}")
            survivors=$((survivors + 1))
        fi
    fi
    (cd "$src" && patch -p1 -R --fuzz=3 --no-backup-if-mismatch -s <"$p") ||
        { echo "mutants.sh: could not take $name back out" >&2; exit 1; }
done

echo
echo "mutants.sh: summary (killed = at least 2 of the named tests fail)"
for line in "${summary[@]}"; do echo "  $line"; done
if [ "$survivors" -gt 0 ]; then
    echo "mutants.sh: $survivors of ${#patches_abs[@]} mutants not killed"
    exit 1
fi
echo "mutants.sh: all ${#patches_abs[@]} mutants killed"
