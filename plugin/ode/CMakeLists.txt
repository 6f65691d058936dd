# libemgyro_ode: the C adapter that applies the core's forces and torques to
# ODE bodies (emgyro/ode.h). Arrows: plugin -> core.
add_library(emgyro_ode src/ode_set.c src/ode_registry.c src/ode_apply.c src/ode_build.c src/ode_accurate.c)
add_library(emgyro::ode ALIAS emgyro_ode)
set_target_properties(emgyro_ode PROPERTIES OUTPUT_NAME emgyro_ode EXPORT_NAME ode
  POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(emgyro_ode PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emgyro_ode PUBLIC emgyro_core PkgConfig::ODE)
emgyro_warnings(emgyro_ode)
# As in core/: let PIC code inline its own public helpers (apply path speed).
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(emgyro_ode PRIVATE -fno-semantic-interposition)
endif()
install(TARGETS emgyro_ode EXPORT emgyroTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/emgyro/ode.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/emgyro)
