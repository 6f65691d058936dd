# libemgyro_ode: the C adapter that applies the core's forces and torques to
# ODE bodies (emgyro/ode.h). Arrows: plugin -> core.
emgyro_add_library(emgyro_ode EXPORT_NAME ode OUTPUT_NAME emgyro_ode
  SOURCES src/ode_set.c src/ode_registry.c src/ode_apply.c src/ode_build.c src/ode_accurate.c src/ode_body.c
  HEADERS emgyro/ode.h
  PC_NAME emgyro-ode PC_DESCRIPTION "emgyro's ODE adapter: the gyro torques on ODE bodies"
  PC_REQUIRES emgyro ode)
target_link_libraries(emgyro_ode PUBLIC emgyro_core PkgConfig::ODE)
# The body table shared with the MuJoCo adapter (header-only, private to the adapters).
target_include_directories(emgyro_ode PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
