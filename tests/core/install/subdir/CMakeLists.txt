# A user's project that builds emgyro from source with add_subdirectory:
# only the libraries are defined (no tests, benchmarks, examples, no
# cmocka), and emgyro::core links.
cmake_minimum_required(VERSION 3.21)
project(emgyro_subdir_user C)
add_subdirectory(${EMGYRO_SOURCE_DIR} emgyro)
foreach(t core_test_model scenes_cli_run emgyro_bench emgyro_ode_tops)
  if(TARGET ${t})
    message(FATAL_ERROR "add_subdirectory(emgyro) defined the top-level-only target ${t}")
  endif()
endforeach()
if(DEFINED CMOCKA_FOUND)
  message(FATAL_ERROR "add_subdirectory(emgyro) looked for cmocka")
endif()
if(NOT TARGET emgyro::core OR NOT TARGET emgyro::scenes)
  message(FATAL_ERROR "add_subdirectory(emgyro) did not define emgyro::core and emgyro::scenes")
endif()
add_executable(consumer ${CMAKE_CURRENT_SOURCE_DIR}/../consumer.c)
target_link_libraries(consumer PRIVATE emgyro::core)
