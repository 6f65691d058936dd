foreach(t test_model test_rotation test_torque test_motion test_rk4 test_oracle)
  emgyro_add_test(core_${t} SOURCES ${t}.c LIBS emgyro_core LABELS core)
endforeach()
