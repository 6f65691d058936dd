cmake_minimum_required(VERSION 3.21)  # PROJECT_IS_TOP_LEVEL (Debian 12 has 3.25)
project(emgyro VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Electromagnetic gyroscope torques and averaged predictor for physics engines")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  # compile_commands.json for clang-tidy (scripts/tidy.sh) and editors
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
endif()

option(EMGYRO_WITH_ODE "Build the ODE adapter (plugin/ode)" ON)
option(EMGYRO_WITH_BULLET "Build the Bullet adapter (plugin/bullet) when Bullet float64 is found" ON)
option(EMGYRO_WITH_MUJOCO "Build the MuJoCo adapter (plugin/mujoco) when MuJoCo is found" ON)
# Tests, benchmarks and examples (and cmocka) only when emgyro is the top-level
# project: add_subdirectory(emgyro) in another project builds the libraries.
option(EMGYRO_BUILD_TESTS "Build the test suite (cmocka, ctest)" ${PROJECT_IS_TOP_LEVEL})
option(EMGYRO_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(EMGYRO_BUILD_EXAMPLES "Build the example programs (scenes/examples)" ${PROJECT_IS_TOP_LEVEL})
# Shared libraries with SONAME and versioned symlinks, as Debian's -dev
# packages ship them; OFF builds static archives (a parent project's
# BUILD_SHARED_LIBS wins when emgyro is a subdirectory).
option(BUILD_SHARED_LIBS "Build emgyro's libraries as shared libraries" ON)
option(EMGYRO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EMGYRO_WERROR "Treat compiler warnings as errors" OFF)

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)

# Warning flags for every target of the project (not for dependencies).
set(EMGYRO_WARNINGS -Wall -Wextra -Wpedantic $<$<COMPILE_LANGUAGE:C>:-Wmissing-prototypes -Wshadow>)
if(EMGYRO_WERROR)
  list(APPEND EMGYRO_WARNINGS -Werror)
endif()
if(EMGYRO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

# emgyro_warnings(target): apply the project's warning flags to a target.
function(emgyro_warnings target)
  target_compile_options(${target} PRIVATE ${EMGYRO_WARNINGS})
endfunction()

# Installed programs find the installed libraries next to them.
if(PROJECT_IS_TOP_LEVEL AND NOT DEFINED CMAKE_INSTALL_RPATH)
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()
# emgyro_add_library(): the one library block (visibility, SONAME, install, export, .pc)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmgyroLibrary.cmake)
# The .pc files locate the prefix from their own folder, so `cmake --install --prefix P` works.
file(RELATIVE_PATH EMGYRO_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")

add_subdirectory(core)

if(EMGYRO_WITH_ODE)
  pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
  pkg_check_modules(CCD IMPORTED_TARGET ccd)
  add_subdirectory(plugin/ode)
endif()

if(EMGYRO_WITH_BULLET)
  pkg_check_modules(BULLET64 IMPORTED_TARGET bullet-float64)
  if(BULLET64_FOUND)
    add_subdirectory(plugin/bullet)
  else()
    message(STATUS "emgyro: bullet-float64 not found, the Bullet adapter is not built")
  endif()
endif()

if(EMGYRO_WITH_MUJOCO)
  find_package(mujoco QUIET)
  if(TARGET mujoco::mujoco)
    # Debian's 2.2.2 package names an include folder it does not ship (libqhull_r): keep the existing ones.
    get_target_property(_emg_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
    set(_emg_mj_inc_ok "")
    foreach(_dir IN LISTS _emg_mj_inc)
      if(EXISTS "${_dir}")
        list(APPEND _emg_mj_inc_ok "${_dir}")
      endif()
    endforeach()
    set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_emg_mj_inc_ok}")
    add_subdirectory(plugin/mujoco)
  else()
    message(STATUS "emgyro: MuJoCo (find_package(mujoco)) not found, the MuJoCo adapter is not built")
  endif()
endif()

pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
add_subdirectory(scenes)
# The command lands at <build>/bin/emgyro, the path the README and scripts use
# (scenes/src/cli installs it).
if(TARGET emgyro)
  set_target_properties(emgyro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

if(EMGYRO_BUILD_TESTS AND PROJECT_IS_TOP_LEVEL)
  enable_testing()
  add_subdirectory(tests)
endif()

if(EMGYRO_BUILD_BENCHMARKS AND PROJECT_IS_TOP_LEVEL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()

# Package config: find_package(emgyro [COMPONENTS ...]) gives emgyro::core and
# the components asked for (emgyro::ode, emgyro::bullet, emgyro::mujoco when
# built, emgyro::scenes), each loading only its own dependencies.
include(CMakePackageConfigHelpers)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/emgyroConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
# the components in the order they were added (core, the adapters, scenes)
get_property(_emg_components GLOBAL PROPERTY EMGYRO_EXPORTED_COMPONENTS)
set(EMGYRO_CONFIG_STATIC OFF)
if(NOT BUILD_SHARED_LIBS)
  set(EMGYRO_CONFIG_STATIC ON)
endif()
string(REPLACE ";" " " EMGYRO_CONFIG_COMPONENTS "${_emg_components}")
configure_package_config_file(cmake/emgyroConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/emgyroConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emgyro)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/emgyroConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/emgyroConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emgyro)
# One export file per component (emgyro-<name>-targets.cmake), so a program
# that asks for COMPONENTS mujoco needs neither ODE nor Bullet; emgyroTargets.cmake
# loads them all, in dependency order.
set(_emg_all_targets "# every emgyro component this install has, in dependency order\n")
foreach(_comp IN LISTS _emg_components)
  install(EXPORT emgyro-${_comp}-targets NAMESPACE emgyro:: FILE emgyro-${_comp}-targets.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emgyro)
  string(APPEND _emg_all_targets "include(\"\${CMAKE_CURRENT_LIST_DIR}/emgyro-${_comp}-targets.cmake\")\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/emgyroTargets.cmake "${_emg_all_targets}")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/emgyroTargets.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/emgyro)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/emgyro)
