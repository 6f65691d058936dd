# emgyro_bench: every benchmark in one program (scripts/bench.sh
# builds it in Release and runs it; tests/benchmarks runs it once with tiny
# sizes). Arrows: benchmarks -> scenes, plugin, core. Each part appears when
# its target exists (emgyro_ode, emgyro_bullet, emgyro_mujoco); otherwise it is skipped
# with a message.
add_executable(emgyro_bench
  main.c
  bench_common.c
  alloc_hook.c
  bench_core.c
  bench_ode.c
  bench_ode_extra.c
  bench_mujoco.c
  bench_precision.c
  bench_cli.c)
target_link_libraries(emgyro_bench PRIVATE emgyro_scenes emgyro_core PkgConfig::CJSON)
set_target_properties(emgyro_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
emgyro_warnings(emgyro_bench)

# The machine and build go into every result file.
string(TOUPPER "${CMAKE_BUILD_TYPE}" EMGYRO_BENCH_BT)
set(EMGYRO_BENCH_FLAGS_TEXT "${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${EMGYRO_BENCH_BT}}")
string(STRIP "${EMGYRO_BENCH_FLAGS_TEXT}" EMGYRO_BENCH_FLAGS_TEXT)
set(EMGYRO_BENCH_CXX_FLAGS_TEXT "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${EMGYRO_BENCH_BT}}")
string(STRIP "${EMGYRO_BENCH_CXX_FLAGS_TEXT}" EMGYRO_BENCH_CXX_FLAGS_TEXT)
target_compile_definitions(emgyro_bench PRIVATE
  EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  EMGYRO_BENCH_COMPILER="${CMAKE_C_COMPILER_ID} ${CMAKE_C_COMPILER_VERSION}"
  EMGYRO_BENCH_FLAGS="${EMGYRO_BENCH_FLAGS_TEXT}"
  EMGYRO_BENCH_CXX_FLAGS="${EMGYRO_BENCH_CXX_FLAGS_TEXT}"
  EMGYRO_BENCH_CXX_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  EMGYRO_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

# The malloc-family replacement that counts allocations (alloc_hook.c);
# not with the sanitizers, which own malloc.
if(NOT EMGYRO_SANITIZE AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_compile_definitions(emgyro_bench PRIVATE EMGYRO_BENCH_ALLOC_HOOK=1)
endif()

# The command's figures (bench_cli.c) run the emgyro built beside it.
if(TARGET emgyro)
  add_dependencies(emgyro_bench emgyro)
  target_compile_definitions(emgyro_bench PRIVATE EMGYRO_BENCH_CLI_EXE="$<TARGET_FILE:emgyro>")
endif()

if(TARGET emgyro_ode)
  target_link_libraries(emgyro_bench PRIVATE emgyro_ode)
  target_compile_definitions(emgyro_bench PRIVATE EMGYRO_BENCH_HAVE_ODE=1)
endif()
if(TARGET emgyro_bullet)
  target_sources(emgyro_bench PRIVATE bench_bullet.cpp)
  target_link_libraries(emgyro_bench PRIVATE emgyro_bullet)
  target_compile_definitions(emgyro_bench PRIVATE EMGYRO_BENCH_HAVE_BULLET=1)
endif()
if(TARGET emgyro_mujoco)
  target_link_libraries(emgyro_bench PRIVATE emgyro_mujoco)
  target_compile_definitions(emgyro_bench PRIVATE EMGYRO_BENCH_HAVE_MUJOCO=1)
endif()
