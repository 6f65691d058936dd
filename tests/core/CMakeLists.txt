foreach(t test_model test_rotation test_torque test_motion test_rk4 test_oracle test_status test_free_body test_accurate
          test_dop853)
  emgyro_add_test(core_${t} SOURCES ${t}.c LIBS emgyro_core LABELS core)
endforeach()

# cmake --install gives a usable package: find_package(emgyro) and pkg-config.
# (Not in the sanitizer build: the consumer is built without the sanitizer runtime.)
if(NOT EMGYRO_SANITIZE)
add_test(NAME core_install
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test -DCC=${CMAKE_C_COMPILER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
set_tests_properties(core_install PROPERTIES LABELS core TIMEOUT 300)
endif()

# The DOP853 reference against RK4's refinement on every shipped scene (needs the scene loader).
if(TARGET emgyro_scenes)
  emgyro_add_test(core_dop853_scenes SOURCES test_dop853_scenes.c LIBS emgyro_core emgyro_scenes LABELS core)
  target_compile_definitions(core_dop853_scenes PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endif()
