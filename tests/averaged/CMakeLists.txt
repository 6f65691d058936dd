# The averaged predictor: accuracy orders against RK4, refusals, limits,
# the live monitor, and the "averaged" engine.
emgyro_add_test(test_averaged_accuracy SOURCES test_averaged_accuracy.c avg_cases.c LIBS emgyro_core
                TIMEOUT 120 LABELS averaged)
emgyro_add_test(test_averaged_api SOURCES test_averaged_api.c LIBS emgyro_core TIMEOUT 60 LABELS averaged)
emgyro_add_test(test_averaged_engine SOURCES test_averaged_engine.c LIBS emgyro_scenes TIMEOUT 60
                LABELS averaged)

# Prints docs/averaged-accuracy.md's table: <build>/tests/averaged/avg_accuracy_table
add_executable(avg_accuracy_table avg_accuracy_table.c avg_cases.c)
target_link_libraries(avg_accuracy_table PRIVATE emgyro_scenes)
emgyro_warnings(avg_accuracy_table)
target_compile_definitions(avg_accuracy_table PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
