# libemgyro: C11 and libm only; no engine header is ever included here.
file(GLOB EMGYRO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
add_library(emgyro_core ${EMGYRO_CORE_SOURCES})
add_library(emgyro::core ALIAS emgyro_core)
set_target_properties(emgyro_core PROPERTIES OUTPUT_NAME emgyro EXPORT_NAME core
  POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(emgyro_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
if(UNIX)
  target_link_libraries(emgyro_core PUBLIC m)
endif()
emgyro_warnings(emgyro_core)
# PIC code may not inline one public function into another (ELF semantic
# interposition): emg_quat_rotate's emg_vec3_cross calls stayed calls, and
# the torques cost 3x more (benchmarks/: torque total 256 -> 85 ns, RK4
# step 1387 -> 467 ns). Nobody interposes libemgyro's own symbols, and the
# results are bit-identical (-std=c11 keeps FP contraction off).
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(emgyro_core PRIVATE -fno-semantic-interposition)
endif()
install(TARGETS emgyro_core EXPORT emgyroTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/emgyro DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
