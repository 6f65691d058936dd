# libFuzzer targets. They are compiled by clang directly (one command per
# target, whatever compiler the build uses), with
# -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all, and run by
# ctest for a bounded number of executions (EMGYRO_FUZZ_RUNS). Without a
# clang that links libFuzzer (Debian: clang, libclang-rt-14-dev) the smoke
# tests are registered and reported as skipped. scripts/fuzz.sh runs the
# same binaries longer by hand.
option(EMGYRO_FUZZ "Build the libFuzzer targets (clang) and their smoke tests" ON)
set(EMGYRO_FUZZ_RUNS 20000 CACHE STRING "Executions per fuzz smoke test")
find_program(EMGYRO_FUZZ_CC NAMES clang clang-14 clang-15 clang-16)

set(rel_fuzz_reason "")
if(NOT EMGYRO_FUZZ)
  set(rel_fuzz_reason "EMGYRO_FUZZ is OFF")
elseif(NOT EMGYRO_FUZZ_CC)
  set(rel_fuzz_reason "no clang found (install clang and libclang-rt-14-dev)")
else()
  # probed once when it works; again at every configure while it does not
  if(NOT EMGYRO_FUZZ_CC_WORKS OR NOT EMGYRO_FUZZ_CC_WORKS_FOR STREQUAL EMGYRO_FUZZ_CC)
    set(probe_dir ${CMAKE_CURRENT_BINARY_DIR}/probe)
    file(MAKE_DIRECTORY ${probe_dir})
    file(WRITE ${probe_dir}/probe.c
      "#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n")
    execute_process(COMMAND ${EMGYRO_FUZZ_CC} -fsanitize=fuzzer,address,undefined ${probe_dir}/probe.c
                            -o ${probe_dir}/probe
                    RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
    if(probe_rc EQUAL 0)
      set(works ON)
    else()
      set(works OFF)
    endif()
    set(EMGYRO_FUZZ_CC_WORKS ${works} CACHE INTERNAL "clang links -fsanitize=fuzzer")
    set(EMGYRO_FUZZ_CC_WORKS_FOR ${EMGYRO_FUZZ_CC} CACHE INTERNAL "the clang probed")
  endif()
  if(NOT EMGYRO_FUZZ_CC_WORKS)
    set(rel_fuzz_reason "${EMGYRO_FUZZ_CC} cannot link -fsanitize=fuzzer (install libclang-rt-14-dev)")
  endif()
endif()

# rel_fuzz_target(name SOURCES ... INCLUDES ... DEFINES ... LIBS ... FLAGS ... SEEDS dir DICT file MAXLEN n):
# FLAGS are extra libFuzzer options for the smoke test; RUNS its executions
# (default EMGYRO_FUZZ_RUNS).
# build `name` with clang + libFuzzer and register the ctest `rel_fuzz_<name>`.
function(rel_fuzz_target name)
  cmake_parse_arguments(F "" "SEEDS;DICT;MAXLEN;RUNS" "SOURCES;INCLUDES;DEFINES;LIBS;FLAGS" ${ARGN})
  if(NOT F_RUNS)
    set(F_RUNS ${EMGYRO_FUZZ_RUNS})
  endif()
  set(test_name rel_${name})
  if(rel_fuzz_reason)
    add_test(NAME ${test_name} COMMAND sh -c "echo 'skipped: ${rel_fuzz_reason}'; exit 77")
    set_tests_properties(${test_name} PROPERTIES SKIP_RETURN_CODE 77 LABELS "reliability;fuzz")
    return()
  endif()
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set(args -std=c11 -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
           -fno-sanitize-recover=all -Wall -Wextra -Wpedantic)
  foreach(inc ${F_INCLUDES})
    list(APPEND args -I${inc})
  endforeach()
  foreach(def ${F_DEFINES})
    list(APPEND args -D${def})
  endforeach()
  add_custom_command(OUTPUT ${out}
    COMMAND ${EMGYRO_FUZZ_CC} ${args} ${F_SOURCES} -o ${out} ${F_LIBS}
    DEPENDS ${F_SOURCES}
    IMPLICIT_DEPENDS C ${F_SOURCES}
    COMMENT "Building libFuzzer target ${name} (clang)"
    VERBATIM)
  add_custom_target(${name}_build ALL DEPENDS ${out})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-${name})
  # A fresh working corpus each run, in its own folder (mktemp: two ctest
  # runs of one build at once never share one; removed afterwards; the seeds
  # are read, never written), a fixed seed, bounded runs, input length and time.
  add_test(NAME ${test_name}
    COMMAND sh -c "work=$(mktemp -d '${work}-XXXXXX') || exit 1; '${out}' -runs=${F_RUNS} -seed=1 -max_len=${F_MAXLEN} -timeout=20 -max_total_time=600 -print_final_stats=1 ${F_FLAGS} -dict='${F_DICT}' -artifact_prefix='${CMAKE_CURRENT_BINARY_DIR}/crash-${name}-' \"$work\" '${F_SEEDS}' '${CMAKE_CURRENT_SOURCE_DIR}/../regressions/${name}'; rc=$?; rm -rf \"$work\"; exit $rc")
  set_tests_properties(${test_name} PROPERTIES LABELS "reliability;fuzz" TIMEOUT 900
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0;UBSAN_OPTIONS=print_stacktrace=1")
endfunction()

get_target_property(rel_core_sources emgyro_core SOURCES)
get_target_property(rel_core_dir emgyro_core SOURCE_DIR)
set(rel_core_abs "")
foreach(s ${rel_core_sources})
  if(IS_ABSOLUTE ${s})
    list(APPEND rel_core_abs ${s})
  else()
    list(APPEND rel_core_abs ${rel_core_dir}/${s})
  endif()
endforeach()

# The loader is fast (about 60000 inputs/s): ten times the runs.
math(EXPR rel_scene_runs "${EMGYRO_FUZZ_RUNS} * 10")
rel_fuzz_target(fuzz_scene_loader
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene_loader.c ${PROJECT_SOURCE_DIR}/scenes/src/scene/scene.c
          ${PROJECT_SOURCE_DIR}/scenes/src/scene/scene_keys.c ${PROJECT_SOURCE_DIR}/scenes/src/scene/scene_text.c
          ${rel_core_abs}
  INCLUDES ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_BINARY_DIR}/generated/include ${PROJECT_SOURCE_DIR}/scenes/include
           ${PROJECT_BINARY_DIR}/scenes/generated ${CJSON_INCLUDE_DIRS}
  LIBS ${CJSON_LDFLAGS} -lm
  SEEDS ${REL_SCENE_SEEDS}
  DICT ${CMAKE_CURRENT_SOURCE_DIR}/scene.dict
  RUNS ${rel_scene_runs}
  MAXLEN 4096)

# The emgyro command line, the whole command in process (main renamed), with
# the library's engine registry and run layer, built with a small work limit
# (EMG_RUN_MAX_WORK gyro-steps per command) so every input ends quickly.
if(TARGET emgyro)
  file(GLOB rel_cli_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/src/cli/*.c)
  file(GLOB rel_run_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/src/run/*.c)
  set(rel_cli_engine_sources ${PROJECT_SOURCE_DIR}/scenes/src/scene/scene.c ${PROJECT_SOURCE_DIR}/scenes/src/scene/scene_keys.c
      ${PROJECT_SOURCE_DIR}/scenes/src/scene/scene_text.c
      ${PROJECT_SOURCE_DIR}/scenes/src/engines/engines.c
      ${PROJECT_SOURCE_DIR}/scenes/src/engines/engine_rk4.c ${PROJECT_SOURCE_DIR}/scenes/src/engines/engine_averaged.c
      ${rel_run_sources})
  set(rel_cli_includes ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_BINARY_DIR}/generated/include ${PROJECT_SOURCE_DIR}/scenes/include
      ${PROJECT_SOURCE_DIR}/scenes/src/cli ${PROJECT_BINARY_DIR}/scenes/generated ${CJSON_INCLUDE_DIRS})
  set(rel_cli_defines main=emgyro_cli_main EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes" EMG_RUN_MAX_WORK=2e5)
  set(rel_cli_libs ${CJSON_LDFLAGS} -pthread)
  if(TARGET emgyro_ode)
    file(GLOB rel_ode_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugin/ode/src/*.c)
    list(APPEND rel_cli_engine_sources ${PROJECT_SOURCE_DIR}/scenes/src/engines/engine_ode.c ${rel_ode_sources})
    list(APPEND rel_cli_includes ${PROJECT_SOURCE_DIR}/plugin/ode/include ${PROJECT_SOURCE_DIR}/core/src ${ODE_INCLUDE_DIRS})
    list(APPEND rel_cli_defines EMGYRO_HAVE_ODE=1)
    list(APPEND rel_cli_libs ${ODE_CFLAGS_OTHER} ${ODE_LDFLAGS})
  endif()
  rel_fuzz_target(fuzz_cli
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_cli.c ${rel_cli_sources} ${rel_cli_engine_sources} ${rel_core_abs}
    INCLUDES ${rel_cli_includes}
    DEFINES ${rel_cli_defines}
    LIBS ${rel_cli_libs} -lm
    SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_cli
    DICT ${CMAKE_CURRENT_SOURCE_DIR}/cli.dict
    FLAGS -close_fd_mask=3
    MAXLEN 512)
endif()

# The core's numerics (model validation, torques, invariants, nutation oracle,
# RK4, averaged predictor) on arbitrary parameters and states.
rel_fuzz_target(fuzz_core
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_core.c ${rel_core_abs}
  INCLUDES ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_BINARY_DIR}/generated/include
  LIBS -lm
  SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_core
  DICT ${CMAKE_CURRENT_SOURCE_DIR}/core.dict
  MAXLEN 256)
