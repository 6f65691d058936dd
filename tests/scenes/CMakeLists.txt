# Tests of the scene loader and the `emgyro` command (driven as a subprocess).
emgyro_add_test(scenes_load SOURCES test_scene_load.c LIBS emgyro_scenes LABELS scenes TIMEOUT 60)
target_compile_definitions(scenes_load PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

# One program per command (test_cli_<command>.c, sharing cli_test.h): run (with --help and the error paths),
# compare (with the default command), converge (with both tables' layout and failed rows), oracle.
foreach(command run compare converge oracle)
  emgyro_add_test(scenes_cli_${command} SOURCES test_cli_${command}.c LIBS emgyro_scenes PkgConfig::CJSON
    LABELS scenes TIMEOUT 300)
  target_compile_definitions(scenes_cli_${command} PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    EMGYRO_CLI_EXE="$<TARGET_FILE:emgyro>" EMGYRO_CLI_DIR="$<TARGET_FILE_DIR:emgyro>")
  add_dependencies(scenes_cli_${command} emgyro)
endforeach()

# The command's outputs (sharing cli_outputs.h): what sits at an output path; the outputs refused and a failed
# write to standard output.
foreach(outputs outputs outputs_refused)
  emgyro_add_test(scenes_cli_${outputs} SOURCES test_cli_${outputs}.c LIBS emgyro_scenes LABELS scenes TIMEOUT 120)
  target_compile_definitions(scenes_cli_${outputs} PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    EMGYRO_CLI_EXE="$<TARGET_FILE:emgyro>")
  add_dependencies(scenes_cli_${outputs} emgyro)
endforeach()

# The plot's envelope, error range and script: the command's plot_env.c and plot_script.c compiled in.
emgyro_add_test(scenes_plot_env SOURCES test_plot_env.c ${PROJECT_SOURCE_DIR}/scenes/src/cli/plot_env.c
  ${PROJECT_SOURCE_DIR}/scenes/src/cli/plot_script.c
  ${PROJECT_SOURCE_DIR}/scenes/src/cli/numfmt.c
  ${PROJECT_SOURCE_DIR}/scenes/src/cli/output.c ${PROJECT_SOURCE_DIR}/scenes/src/cli/output_cleanup.c
  ${PROJECT_SOURCE_DIR}/scenes/src/cli/output_streams.c LIBS emgyro_scenes m LABELS scenes TIMEOUT 180)
target_include_directories(scenes_plot_env PRIVATE ${PROJECT_SOURCE_DIR}/scenes/src/cli)

# The run layer (emgyro/run.h) on its own: metrics, threads, checks, reference.
emgyro_add_test(scenes_run SOURCES test_run.c LIBS emgyro_scenes LABELS scenes TIMEOUT 120)
target_compile_definitions(scenes_run PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

# The series a plot draws (run_series.c): values, a comparison's series, the undamped nutation period.
emgyro_add_test(scenes_run_series SOURCES test_run_series.c LIBS emgyro_scenes m LABELS scenes TIMEOUT 60)
target_compile_definitions(scenes_run_series PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

# The command's printf-free %.17g (numfmt.c) against printf itself.
emgyro_add_test(scenes_numfmt SOURCES test_numfmt.c ${PROJECT_SOURCE_DIR}/scenes/src/cli/numfmt.c LIBS m
  LABELS scenes TIMEOUT 60)
target_include_directories(scenes_numfmt PRIVATE ${PROJECT_SOURCE_DIR}/scenes/src/cli)

# The compare command's early gnuplot when the comparison or gnuplot fails (a stand-in gnuplot on PATH).
emgyro_add_test(scenes_cli_gnuplot SOURCES test_cli_gnuplot.c LIBS emgyro_scenes LABELS scenes TIMEOUT 120)
target_compile_definitions(scenes_cli_gnuplot PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  EMGYRO_CLI_EXE="$<TARGET_FILE:emgyro>")
add_dependencies(scenes_cli_gnuplot emgyro)

# Nothing a user gives (a scene's name, an output path) reaches gnuplot as code (the real gnuplot, skipped without).
emgyro_add_test(scenes_cli_plot_safety SOURCES test_cli_plot_safety.c LIBS emgyro_scenes LABELS scenes TIMEOUT 180)
target_compile_definitions(scenes_cli_plot_safety PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  EMGYRO_CLI_EXE="$<TARGET_FILE:emgyro>")
add_dependencies(scenes_cli_plot_safety emgyro)
