#!/usr/bin/env bash
# Build the benchmarks in Release and run them all: writes
# benchmarks/results/*.csv, summary.json (every figure under its dotted
# path), summary.md (the README table) and precision.png (work against
# precision, gnuplot pngcairo), profile.txt (instruction counts per call
# from one callgrind run, when valgrind is installed) and cli_profile.txt
# (the phases of one `emgyro` default job, EMGYRO_PROFILE=1; the command's
# wall times are cli.default_job_s and cli.compare_no_plot_s). About 3
# minutes on a 2-core machine.
# Usage: scripts/bench.sh [--update-results] [emgyro_bench options, e.g. --smoke or --parts ode]
# Build folder: build-bench/ (override with EMGYRO_BENCH_BUILD); results
# folder: build-bench/results/ (override with EMGYRO_BENCH_OUT). The
# committed benchmarks/results/ is refreshed only with --update-results
# (or EMGYRO_BENCH_OUT pointing there). Build jobs: EMGYRO_BENCH_JOBS
# (default nproc). Needs cmake, gnuplot and jq (scripts/install-deps.sh);
# the profile also valgrind. The profile's functions are listed below
# (profile_functions); one missing from the profile is an error.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${EMGYRO_BENCH_BUILD:-$here/build-bench}"
# --update-results is this script's own flag: strip it before the other
# arguments go on to emgyro_bench (which refuses unknown arguments).
update=0
args=()
for arg in "$@"; do
  if [ "$arg" = --update-results ]; then update=1; else args+=("$arg"); fi
done
set -- ${args[@]+"${args[@]}"}
if [ -n "${EMGYRO_BENCH_OUT:-}" ]; then
  out="$EMGYRO_BENCH_OUT"
elif [ "$update" = 1 ]; then
  out="$here/benchmarks/results"
else
  out="$build/results"
fi
# Build jobs: EMGYRO_BENCH_JOBS, else every online core.
jobs="${EMGYRO_BENCH_JOBS:-$(nproc)}"
case "$jobs" in
  '' | *[!0-9]* | 0) echo "bench.sh: EMGYRO_BENCH_JOBS '$jobs' must be a whole number >= 1" >&2; exit 2 ;;
esac
start=$(date +%s)
smoke=0
for arg in "$@"; do [ "$arg" = --smoke ] && smoke=1; done

for tool in cmake gnuplot jq; do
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
  machine=$(jq -r '."machine.cpu" // "unknown"' "$out/summary.json")
  gnuplot -e "csv='$out/precision.csv'; png='$out/precision.png.tmp'; engines='${engines% }'; machine='$machine'" \
          "$here/benchmarks/precision.gp"
  mv "$out/precision.png.tmp" "$out/precision.png"
  echo "bench.sh: wrote $out/precision.png"
fi
# Where the time goes, in instructions (deterministic, unlike the timings on
# a shared machine): one callgrind run at N = 100 gyros, the instruction
# counts per call of the functions that matter, and per gyro for the calls
# that serve a whole world. Skipped without valgrind, for --smoke, or with
# EMGYRO_BENCH_PROFILE=0.
# The functions of the table, by the part of emgyro_bench that calls them (C++ names without their arguments; a
# compiler clone such as rk4_step.part.0 counts as its function, see benchmarks/profile_table.awk). Every one
# must be in the profile of the parts that ran: a function renamed, or inlined by the compiler at every call
# (then it has no calls of its own), stops the script with its name, to be updated here.
# profile_per_world: those that serve every gyro of a world at once (a step, an apply, a pre/post tick).
declare -A profile_functions=(
  [core]="emg_torque_gravity emg_torque_newtonian emg_torque_lorentz emg_torque_dissipative emg_torque_total
          torque_lean_reference rk4_step emg_quat_rotate"
  [ode]="dWorldStep dWorldQuickStep emg_ode_apply lean_apply"
  [bullet]="btDiscreteDynamicsWorld::stepSimulation emg_bullet_pre_tick emg_bullet_post_tick"
)
declare -A profile_per_world=(
  [ode]="dWorldStep dWorldQuickStep emg_ode_apply lean_apply"
  [bullet]="btDiscreteDynamicsWorld::stepSimulation emg_bullet_pre_tick emg_bullet_post_tick"
)
profile_n=100
if [ "${EMGYRO_BENCH_PROFILE:-1}" != 0 ] && [ "$smoke" = 0 ] && command -v valgrind > /dev/null \
   && command -v callgrind_annotate > /dev/null; then
  echo "bench.sh: profiling with callgrind (N = $profile_n)"
  valgrind --tool=callgrind --callgrind-out-file="$build/bench.callgrind" \
    "$build/bin/emgyro_bench" --out "$build/profile-results" --parts core,ode,bullet --reps 1 \
    --gyros "$profile_n" --gyro-steps 2000 > "$build/bench-profile.log" 2>&1 \
    || { tail -n 20 "$build/bench-profile.log" >&2; exit 1; }
  # The parts the profiled run measured (the first word of its figures' paths): a part that is not built
  # (emgyro_bench prints why and skips it) has no function to find.
  parts_run=" $(jq -r 'keys[] | split(".")[0]' "$build/profile-results/summary.json" | sort -u | tr '\n' ' ')"
  want="" per_world=""
  for part in core ode bullet; do
    case "$parts_run" in *" $part "*) ;; *) continue ;; esac
    # shellcheck disable=SC2086 # the unquoted lists split into their names (none has a glob character)
    want="$want $(printf '%s ' ${profile_functions[$part]})"
    # shellcheck disable=SC2086
    per_world="$per_world $(printf '%s ' ${profile_per_world[$part]:-})"
  done
  callgrind_annotate --inclusive=yes --tree=calling --threshold=100 "$build/bench.callgrind" \
    > "$build/bench.callgrind.txt" 2> /dev/null
  {
    echo "# emgyro_bench under valgrind --tool=callgrind (instructions, Ir), N = $profile_n gyros:"
    echo "#   $(realpath -m --relative-to="$here" "$build")/bin/emgyro_bench --parts core,ode,bullet --reps 1 --gyros $profile_n --gyro-steps 2000"
    echo "# Ir_per_call: inclusive instructions per call; Ir_per_gyro: the same over N for calls that serve"
    echo "# every gyro of a world at once (a step, an apply, a pre/post tick); calls: number of calls."
    awk -v n="$profile_n" -v want="$want" -v per_world="$per_world" -f "$here/benchmarks/profile_table.awk" \
      "$build/bench.callgrind.txt"
  } > "$out/profile.txt.tmp" || { rm -f "$out/profile.txt.tmp"; echo "bench.sh: profile.txt not written" >&2; exit 1; }
  mv "$out/profile.txt.tmp" "$out/profile.txt"
  echo "bench.sh: wrote $out/profile.txt"
fi
echo "bench.sh: results in $out"
echo "bench.sh: done in $(( $(date +%s) - start )) s (build + run)"
