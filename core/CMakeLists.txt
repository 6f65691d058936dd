# libemgyro: C11 and libm only; no engine header is ever included here.
file(GLOB EMGYRO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
file(GLOB EMGYRO_CORE_HEADERS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/include/emgyro/*.h)
emgyro_add_library(emgyro_core EXPORT_NAME core OUTPUT_NAME emgyro
  SOURCES ${EMGYRO_CORE_SOURCES}
  HEADERS ${EMGYRO_CORE_HEADERS}
  PC_NAME emgyro PC_DESCRIPTION "${PROJECT_DESCRIPTION}" PC_LIBS -lm)
# emgyro/version.h, generated from project(VERSION)
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/include/emgyro/version.h @ONLY)
target_include_directories(emgyro_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)
install(FILES ${PROJECT_BINARY_DIR}/generated/include/emgyro/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/emgyro)
if(UNIX)
  target_link_libraries(emgyro_core PUBLIC m)
endif()
