# Tests of the ODE adapter (plugin/ode) and the engines ode / ode-quick.
if(NOT TARGET emgyro_ode)
  return()
endif()
foreach(n crossval torque world monitor set accurate contact apply body body_energy body_refusals)
  emgyro_add_test(ode_${n} SOURCES test_ode_${n}.c LIBS emgyro_scenes emgyro_ode LABELS ode TIMEOUT 120)
  target_compile_definitions(ode_${n} PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endforeach()
if(TARGET emgyro_ode_tops)
  emgyro_add_test(ode_example SOURCES test_ode_example.c LIBS emgyro_scenes emgyro_ode LABELS ode TIMEOUT 120)
  target_compile_definitions(ode_example PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    EMG_ODE_TOPS_EXE="$<TARGET_FILE:emgyro_ode_tops>")
  add_dependencies(ode_example emgyro_ode_tops)
endif()
if(TARGET emgyro_ode_accurate)
  emgyro_add_test(ode_accurate_example SOURCES test_ode_accurate_example.c LIBS emgyro_scenes emgyro_ode LABELS ode
    TIMEOUT 120)
  target_compile_definitions(ode_accurate_example PRIVATE EMGYRO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
    EMG_ODE_ACCURATE_EXE="$<TARGET_FILE:emgyro_ode_accurate>")
  add_dependencies(ode_accurate_example emgyro_ode_accurate)
endif()
