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
  if(NOT DEFINED EMGYRO_FUZZ_CC_WORKS OR NOT EMGYRO_FUZZ_CC_WORKS_FOR STREQUAL EMGYRO_FUZZ_CC)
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

# rel_fuzz_target(name SOURCES ... INCLUDES ... LIBS ... SEEDS dir DICT file MAXLEN n):
# build `name` with clang + libFuzzer and register the ctest `rel_fuzz_<name>`.
function(rel_fuzz_target name)
  cmake_parse_arguments(F "" "SEEDS;DICT;MAXLEN" "SOURCES;INCLUDES;DEFINES;LIBS" ${ARGN})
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
  # A fresh working corpus each run (the seeds are read, never written), a
  # fixed seed, bounded runs, input length and time.
  add_test(NAME ${test_name}
    COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '${out}' -runs=${EMGYRO_FUZZ_RUNS} -seed=1 -max_len=${F_MAXLEN} -timeout=20 -max_total_time=600 -print_final_stats=1 -dict='${F_DICT}' -artifact_prefix='${CMAKE_CURRENT_BINARY_DIR}/crash-${name}-' '${work}' '${F_SEEDS}' '${CMAKE_CURRENT_SOURCE_DIR}/../regressions/${name}'")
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

rel_fuzz_target(fuzz_scene_loader
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene_loader.c ${PROJECT_SOURCE_DIR}/scenes/src/scene.c ${rel_core_abs}
  INCLUDES ${PROJECT_SOURCE_DIR}/core/include ${PROJECT_SOURCE_DIR}/scenes/include
           ${PROJECT_BINARY_DIR}/scenes/generated ${CJSON_INCLUDE_DIRS}
  LIBS ${CJSON_LDFLAGS} -lm
  SEEDS ${REL_SCENE_SEEDS}
  DICT ${CMAKE_CURRENT_SOURCE_DIR}/scene.dict
  MAXLEN 4096)
