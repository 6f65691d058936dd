#!/usr/bin/env bash
# benchmarks/profile_table.awk (scripts/bench.sh's profile.txt) on a hand-written callgrind_annotate text
# (profile_sample.txt), against the figures computed by hand from it:
#   solve: 300 Ir in 2 calls from main = 150 per call; its own calls to solve.part.0 (its split-off part) and the
#          cycle solve.part.0'2 are inside those 300 and do not count again;
#   helper: called only through its clones helper.part.0 (90 Ir, 3x), helper.constprop.0 (30, 1x) and
#           helper.isra.0 (40, 4x): 160 / 8 = 20 per call, 8 calls;
#   ns::Klass::step (C++, with a file prefix and arguments): 400 / 4 = 100 per call, per gyro 100 / n = 10.
# Then: a wanted name the profile does not have is an error naming it (exit 1, no table).
# Usage: test_profile_table.sh AWK_SCRIPT SAMPLE
set -u
awk_script="$1"
sample="$2"
fail=0
check() { # check WHAT EXPECTED ACTUAL
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s:\n  expected: %s\n  actual:   %s\n' "$1" "$2" "$3"
    fail=1
  fi
}

table="$(awk -v n=10 -v want="solve helper ns::Klass::step" -v per_world="ns::Klass::step" \
  -f "$awk_script" "$sample")"
check "exit status with every name present" 0 $?
row() { printf '%s\n' "$table" | awk -v f="$1" '$1 == f { print $2, $3, $4 }'; }
check "header" "function Ir_per_call Ir_per_gyro calls" "$(printf '%s\n' "$table" | head -n 1 | tr -s ' ')"
check "solve (its own part not counted twice)" "150.0 - 2" "$(row solve)"
check "helper (through its three clones)" "20.0 - 8" "$(row helper)"
check "ns::Klass::step (per gyro over n = 10)" "100.0 10.0 4" "$(row ns::Klass::step)"
check "rows in the order asked" "solve helper ns::Klass::step" "$(printf '%s\n' "$table" | awk 'NR > 1 { printf "%s%s", sep, $1; sep = " " }')"

err="$(awk -v n=10 -v want="solve body_state" -v per_world="" -f "$awk_script" "$sample" 2>&1 > /dev/null)"
status=$?
check "exit status with a missing name" 1 "$status"
case "$err" in
  *"'body_state' has no call in the profile"*) ;;
  *) check "the missing name in the message" "...'body_state' has no call in the profile..." "$err" ;;
esac
check "no table with a missing name" "" "$(awk -v n=10 -v want="body_state" -f "$awk_script" "$sample" 2> /dev/null)"

[ "$fail" = 0 ] && echo "profile_table: all checks passed"
exit "$fail"
