# Reliability: the bad-input table against the loader and the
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

  # Numeric faults (blow-ups) in the core's RK4 and through the command.
  emgyro_add_test(rel_test_numeric_faults SOURCES test_numeric_faults.c LIBS emgyro_core LABELS reliability
                  TIMEOUT 300)
  target_compile_definitions(rel_test_numeric_faults PRIVATE _POSIX_C_SOURCE=200809L
    EMGYRO_BIN="$<TARGET_FILE:emgyro>" EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  add_dependencies(rel_test_numeric_faults emgyro)

  # SIGINT / SIGTERM during a long run: a message, no file left.
  emgyro_add_test(rel_test_signals SOURCES test_signals.c LIBS emgyro_core LABELS reliability TIMEOUT 300)
  target_compile_definitions(rel_test_signals PRIVATE _POSIX_C_SOURCE=200809L
    EMGYRO_BIN="$<TARGET_FILE:emgyro>" EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  add_dependencies(rel_test_signals emgyro)

  # The command-line fuzz target as an ordinary program (the command's
  # sources compiled again with main renamed), replaying its seeds and regressions.
  file(GLOB rel_cli_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/src/cli/*.c)
  emgyro_add_test(rel_test_replay_cli SOURCES test_fuzz_replay.c fuzz/fuzz_cli.c ${rel_cli_sources}
                  LIBS emgyro_scenes emgyro_core PkgConfig::CJSON LABELS reliability TIMEOUT 300)
  set_source_files_properties(${rel_cli_sources} PROPERTIES COMPILE_DEFINITIONS main=emgyro_cli_main)
  # the renamed main has no prototype (fuzz_cli.c declares it)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/scenes/src/cli/main.c PROPERTIES
                              COMPILE_OPTIONS -Wno-missing-prototypes)
  target_include_directories(rel_test_replay_cli PRIVATE ${PROJECT_SOURCE_DIR}/scenes/src/cli)
  file(GLOB rel_cli_seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_cli/*)
  list(LENGTH rel_cli_seeds rel_cli_seed_count)
  target_compile_definitions(rel_test_replay_cli PRIVATE _POSIX_C_SOURCE=200809L
    EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    REL_SEED_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_cli" REL_MIN_SEEDS=${rel_cli_seed_count}
    REL_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regressions/fuzz_cli")
endif()

# The core fuzz target replaying its seeds and regressions.
emgyro_add_test(rel_test_replay_core SOURCES test_fuzz_replay.c fuzz/fuzz_core.c LIBS emgyro_core
                LABELS reliability TIMEOUT 120)
file(GLOB rel_core_seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_core/*)
list(LENGTH rel_core_seeds rel_core_seed_count)
target_compile_definitions(rel_test_replay_core PRIVATE _POSIX_C_SOURCE=200809L
  REL_SEED_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus_core" REL_MIN_SEEDS=${rel_core_seed_count}
  REL_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regressions/fuzz_core")

add_subdirectory(fuzz)
