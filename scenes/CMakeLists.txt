# libemgyro_scenes: the scene loader, the engine interface and its engines,
# and the `emgyro` command. Arrows: scenes -> plugin, core.
# Installed as emgyro::scenes (libemgyro_scenes, emgyro-scenes.pc) with the
# headers listed in HEADERS: a new public header of scenes/ goes there.
emgyro_add_library(emgyro_scenes EXPORT_NAME scenes OUTPUT_NAME emgyro_scenes
  SOURCES
    src/scene/scene.c
    src/scene/scene_keys.c
    src/scene/scene_text.c
    src/engines/engines.c
    src/engines/engine_rk4.c
    src/engines/engine_averaged.c
    src/run/run.c
    src/run/run_metrics.c
    src/run/run_compare.c
    src/run/run_reference.c
    src/run/run_jobs.c
    src/run/run_series.c
  HEADERS emgyro/scene.h emgyro/engine.h emgyro/run.h
  PC_NAME emgyro-scenes PC_DESCRIPTION "emgyro's scene loader, engine interface and run layer (RK4, averaged, ODE, Bullet, MuJoCo)"
  PC_REQUIRES emgyro)
find_package(Threads REQUIRED)
target_link_libraries(emgyro_scenes PUBLIC emgyro_core Threads::Threads PRIVATE PkgConfig::CJSON)
# The built-in default scene is scenes/paper-fig3.json, embedded as bytes
# (re-generated whenever the file changes).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/paper-fig3.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/paper-fig3.json EMGYRO_DEFAULT_SCENE_HEX HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," EMGYRO_DEFAULT_SCENE_HEX "${EMGYRO_DEFAULT_SCENE_HEX}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_fig3_json.inc.new "${EMGYRO_DEFAULT_SCENE_HEX}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/paper_fig3_json.inc.new
               ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_fig3_json.inc COPYONLY)
target_include_directories(emgyro_scenes PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
if(TARGET emgyro_ode)
  target_sources(emgyro_scenes PRIVATE src/engines/engine_ode.c)
  target_link_libraries(emgyro_scenes PUBLIC emgyro_ode)
  target_compile_definitions(emgyro_scenes PUBLIC EMGYRO_HAVE_ODE=1)
endif()
if(TARGET emgyro_bullet)
  target_sources(emgyro_scenes PRIVATE src/engines/engine_bullet.cpp)
  target_link_libraries(emgyro_scenes PUBLIC emgyro_bullet)
  target_compile_definitions(emgyro_scenes PUBLIC EMGYRO_HAVE_BULLET=1)
endif()
if(TARGET emgyro_mujoco)
  target_sources(emgyro_scenes PRIVATE src/engines/engine_mujoco.c)
  target_link_libraries(emgyro_scenes PUBLIC emgyro_mujoco)
  target_compile_definitions(emgyro_scenes PUBLIC EMGYRO_HAVE_MUJOCO=1)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/CMakeLists.txt)
  add_subdirectory(src/cli)
endif()
if(EMGYRO_BUILD_EXAMPLES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt
   AND (TARGET emgyro_ode OR TARGET emgyro_mujoco))
  add_subdirectory(examples)
endif()
