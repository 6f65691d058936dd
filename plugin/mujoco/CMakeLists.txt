# libemgyro_mujoco: the C adapter that adds the core's forces to MuJoCo
# models through mjcb_passive (emgyro/mujoco.h). Arrows: plugin -> core.
# Its pkg-config file, emgyro-mujoco.pc, names -lmujoco itself: Debian's
# MuJoCo ships no mujoco.pc to require.
emgyro_add_library(emgyro_mujoco EXPORT_NAME mujoco OUTPUT_NAME emgyro_mujoco
  SOURCES src/mujoco.c src/check.c src/build.c src/registry.c src/attach_body.c
  HEADERS emgyro/mujoco.h emgyro/mujoco_body.h
  PC_NAME emgyro-mujoco PC_DESCRIPTION "emgyro's MuJoCo adapter: the gyro forces on MuJoCo bodies through mjcb_passive"
  PC_REQUIRES emgyro PC_LIBS -lmujoco)
target_link_libraries(emgyro_mujoco PUBLIC emgyro_core mujoco::mujoco)
# The body table shared with the ODE adapter (header-only, private to the adapters).
target_include_directories(emgyro_mujoco PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
