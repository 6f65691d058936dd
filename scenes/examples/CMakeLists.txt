# Example: adding emgyro to an existing ODE program (built and run by tests/ode).
if(TARGET emgyro_ode)
  add_executable(emgyro_ode_tops ode_tops.c)
  target_link_libraries(emgyro_ode_tops PRIVATE emgyro_ode)
  emgyro_warnings(emgyro_ode_tops)
  # Example: the accurate mode at 60 Hz, plain and accurate side by side (built and run by tests/ode).
  add_executable(emgyro_ode_accurate ode_accurate.c)
  target_link_libraries(emgyro_ode_accurate PRIVATE emgyro_ode)
  emgyro_warnings(emgyro_ode_accurate)
  # Example: demo_buggy's car with a charged front wheel on a hinge2, the any-body path (built and run by tests/ode).
  add_executable(emgyro_ode_car ode_car.c)
  target_link_libraries(emgyro_ode_car PRIVATE emgyro_ode)
  emgyro_warnings(emgyro_ode_car)
endif()
# Example: adding emgyro to an existing MuJoCo program (built and run by tests/mujoco).
if(TARGET emgyro_mujoco)
  add_executable(emgyro_mujoco_tops mujoco_tops.c)
  target_link_libraries(emgyro_mujoco_tops PRIVATE emgyro_mujoco)
  emgyro_warnings(emgyro_mujoco_tops)
  # Example: a gimbal gyroscope in MJCF, its charged rotor attached by name (built and run by tests/mujoco).
  add_executable(emgyro_mujoco_gimbal mujoco_gimbal.c)
  target_link_libraries(emgyro_mujoco_gimbal PRIVATE emgyro_mujoco)
  emgyro_warnings(emgyro_mujoco_gimbal)
endif()
# Example: adding emgyro to an existing Bullet program (built and run by tests/bullet).
if(TARGET emgyro_bullet)
  add_executable(emgyro_bullet_tops bullet_tops.cpp)
  target_link_libraries(emgyro_bullet_tops PRIVATE emgyro_bullet)
  set_target_properties(emgyro_bullet_tops PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  emgyro_warnings(emgyro_bullet_tops)
endif()
