# Reliability (issue 8): the bad-input table against the loader and the
# emgyro command, fuzz targets (libFuzzer, clang) with their smoke tests, and
# replays of the committed fuzz regression inputs.
emgyro_add_test(rel_test_scene_bad SOURCES test_scene_bad.c LIBS emgyro_scenes LABELS reliability TIMEOUT 120)
target_compile_definitions(rel_test_scene_bad PRIVATE _POSIX_C_SOURCE=200809L)

# Seed corpus for the scene fuzzer: the shipped scenes (copied, so libFuzzer
# never writes into the source tree).
set(REL_SCENE_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/fuzz-seeds-scene)
file(GLOB rel_scene_jsons CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/*.json)
file(REMOVE_RECURSE ${REL_SCENE_SEEDS})
file(COPY ${rel_scene_jsons} DESTINATION ${REL_SCENE_SEEDS})
list(LENGTH rel_scene_jsons rel_scene_seed_count)

# The scene fuzz target as an ordinary program replaying seeds and regressions
# (runs in every build, with whatever compiler and sanitizers the build has).
emgyro_add_test(rel_test_replay_scene SOURCES test_fuzz_replay.c fuzz/fuzz_scene_loader.c LIBS emgyro_scenes
                LABELS reliability TIMEOUT 120)
target_compile_definitions(rel_test_replay_scene PRIVATE _POSIX_C_SOURCE=200809L
  REL_SEED_DIR="${REL_SCENE_SEEDS}" REL_MIN_SEEDS=${rel_scene_seed_count}
  REL_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regressions/fuzz_scene_loader")

# The bad-input table against the emgyro command of this build.
if(TARGET emgyro)
  emgyro_add_test(rel_test_cli_bad SOURCES test_cli_bad.c LIBS emgyro_core LABELS reliability TIMEOUT 600)
  target_compile_definitions(rel_test_cli_bad PRIVATE _POSIX_C_SOURCE=200809L EMGYRO_BIN="$<TARGET_FILE:emgyro>")
  add_dependencies(rel_test_cli_bad emgyro)
endif()

add_subdirectory(fuzz)
