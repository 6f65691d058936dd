# scripts/bench.sh's profile table (benchmarks/profile_table.awk) on a hand-written callgrind_annotate text:
# clones counted as their function, a missing function an error. Needs no benchmark build.
if(EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/profile_table.awk)
  add_test(NAME bench_profile_table
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_profile_table.sh ${PROJECT_SOURCE_DIR}/benchmarks/profile_table.awk
            ${CMAKE_CURRENT_SOURCE_DIR}/profile_sample.txt)
  set_tests_properties(bench_profile_table PROPERTIES LABELS benchmarks TIMEOUT 60)
endif()

# Smoke test of the benchmarks: runs emgyro_bench once with tiny sizes
# (--smoke: N = 1 and 10, a few steps, one repetition, one step size per
# engine) so every benchmark keeps building and running, then checks the
# files it writes. No timing asserts. The benchmarks/ folder is added after
# tests/, so the target is named here by generator expression.
if(NOT EMGYRO_BUILD_BENCHMARKS OR NOT EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  return()
endif()
emgyro_add_test(bench_smoke SOURCES test_bench_smoke.c LIBS PkgConfig::CJSON LABELS benchmarks TIMEOUT 120)
add_dependencies(bench_smoke emgyro_bench)
target_compile_definitions(bench_smoke PRIVATE
  EMGYRO_BENCH_EXE="$<TARGET_FILE:emgyro_bench>"
  EMGYRO_BENCH_SMOKE_DIR="${CMAKE_CURRENT_BINARY_DIR}/smoke-results"
  EMGYRO_BENCH_HAVE_ODE_EXPECTED=$<BOOL:$<TARGET_EXISTS:emgyro_ode>>
  EMGYRO_BENCH_HAVE_BULLET_EXPECTED=$<BOOL:$<TARGET_EXISTS:emgyro_bullet>>
  EMGYRO_BENCH_HAVE_MUJOCO_EXPECTED=$<BOOL:$<TARGET_EXISTS:emgyro_mujoco>>)
