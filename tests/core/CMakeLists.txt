foreach(t test_model test_rotation test_torque test_motion test_rk4 test_oracle test_symmetry test_status test_free_body
          test_accurate test_apply test_body test_body_top test_body_inertia test_dop853)
  emgyro_add_test(core_${t} SOURCES ${t}.c LIBS emgyro_core LABELS core)
endforeach()
# emgyro/version.h against emg_version() and project(VERSION)
emgyro_add_test(core_test_version SOURCES test_version.c LIBS emgyro_core LABELS core)
target_compile_definitions(core_test_version PRIVATE EMG_TEST_PROJECT_VERSION="${PROJECT_VERSION}")

# every public declaration carries EMG_API (else it is hidden in the shared library)
add_test(NAME core_api_marks
  COMMAND ${CMAKE_COMMAND} -DPROJECT_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/api_marks.cmake)
set_tests_properties(core_api_marks PROPERTIES LABELS core TIMEOUT 60)

# cmake --install gives a usable package: shared libraries with SONAME, the
# README's example through pkg-config, find_package(emgyro) and every .pc
# file, add_subdirectory(emgyro) (tests/core/install/install_test.cmake).
# (Not in the sanitizer build: the consumers are built without the sanitizer runtime.)
if(NOT EMGYRO_SANITIZE)
  set(have_ode OFF)
  set(have_bullet OFF)
  if(TARGET emgyro_ode)
    set(have_ode ON)
  endif()
  if(TARGET emgyro_bullet)
    set(have_bullet ON)
  endif()
  set(have_mujoco OFF)
  if(TARGET emgyro_mujoco)
    set(have_mujoco ON)
  endif()
  add_test(NAME core_install
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install
            -DPROJECT_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test
            -DCC=${CMAKE_C_COMPILER} -DCXX=${CMAKE_CXX_COMPILER} -DHAVE_ODE=${have_ode}
            -DHAVE_BULLET=${have_bullet} -DHAVE_MUJOCO=${have_mujoco} -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DVERSION=${PROJECT_VERSION}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
  set_tests_properties(core_install PROPERTIES LABELS core TIMEOUT 300)
endif()

# The DOP853 reference against RK4's refinement on every shipped scene (needs the scene loader).
if(TARGET emgyro_scenes)
  emgyro_add_test(core_dop853_scenes SOURCES test_dop853_scenes.c LIBS emgyro_core emgyro_scenes LABELS core)
  target_compile_definitions(core_dop853_scenes PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endif()
