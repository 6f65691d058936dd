# Tests of the MuJoCo adapter (plugin/mujoco) and the engines mujoco-euler,
# mujoco-implicit, mujoco-rk4 (mujoco_flags: the built model's disable flags
# change no result). Without MuJoCo (find_package(mujoco) fails,
# or EMGYRO_WITH_MUJOCO=OFF) every test is still registered, as a stub that
# ctest reports as SKIPPED (not passed).
set(EMG_MUJOCO_TESTS mujoco_order mujoco_force mujoco_sets mujoco_crossval mujoco_flags mujoco_threads
  mujoco_body mujoco_body_energy mujoco_body_refused mujoco_gimbal_top)

if(TARGET emgyro_mujoco)
  foreach(name IN LISTS EMG_MUJOCO_TESTS)
    emgyro_add_test(${name} SOURCES test_${name}.c LIBS emgyro_scenes emgyro_mujoco LABELS mujoco TIMEOUT 180)
    target_compile_definitions(${name} PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  endforeach()
  # MuJoCo's messages and resets, the library's and the command's (it runs `emgyro`).
  emgyro_add_test(mujoco_messages SOURCES test_mujoco_messages.c LIBS emgyro_scenes emgyro_mujoco PkgConfig::CJSON
    LABELS mujoco TIMEOUT 180)
  target_compile_definitions(mujoco_messages PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    EMGYRO_CLI_EXE="$<TARGET_FILE:emgyro>")
  add_dependencies(mujoco_messages emgyro)
  # The MuJoCo engines' models of at most 16 gyros: linear set-up, the numbers of one model.
  emgyro_add_test(mujoco_setup SOURCES test_mujoco_setup.c LIBS emgyro_scenes emgyro_mujoco LABELS mujoco TIMEOUT 300)
  target_compile_definitions(mujoco_setup PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  emgyro_add_test(mujoco_example SOURCES test_mujoco_example.c LIBS emgyro_core LABELS mujoco TIMEOUT 120)
  target_compile_definitions(mujoco_example PRIVATE EMG_MUJOCO_TOPS_EXE="$<TARGET_FILE:emgyro_mujoco_tops>")
  add_dependencies(mujoco_example emgyro_mujoco_tops)
  emgyro_add_test(mujoco_gimbal_example SOURCES test_mujoco_gimbal_example.c LIBS emgyro_core LABELS mujoco TIMEOUT 120)
  target_compile_definitions(mujoco_gimbal_example PRIVATE EMG_MUJOCO_GIMBAL_EXE="$<TARGET_FILE:emgyro_mujoco_gimbal>")
  add_dependencies(mujoco_gimbal_example emgyro_mujoco_gimbal)
else()
  foreach(name IN LISTS EMG_MUJOCO_TESTS ITEMS mujoco_example mujoco_gimbal_example mujoco_messages mujoco_setup)
    add_test(NAME ${name}
             COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: ${name} needs MuJoCo (find_package(mujoco), EMGYRO_WITH_MUJOCO=ON)")
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: " LABELS mujoco)
  endforeach()
endif()
