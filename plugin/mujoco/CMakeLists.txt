# libemgyro_mujoco: the C adapter that adds the core's forces to MuJoCo
# models through mjcb_passive (emgyro/mujoco.h). Arrows: plugin -> core.
add_library(emgyro_mujoco src/mujoco.c src/build.c)
add_library(emgyro::mujoco ALIAS emgyro_mujoco)
set_target_properties(emgyro_mujoco PROPERTIES OUTPUT_NAME emgyro_mujoco EXPORT_NAME mujoco
  POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(emgyro_mujoco PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emgyro_mujoco PUBLIC emgyro_core mujoco::mujoco)
emgyro_warnings(emgyro_mujoco)
install(TARGETS emgyro_mujoco EXPORT emgyroTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/emgyro/mujoco.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/emgyro)
