# ctest script (core_install): install the build tree into a scratch prefix,
# then, from that prefix alone:
#   1. check the layout: headers (version.h too), shared libraries with
#      SONAME symlinks, the CMake package, the .pc files, the command, the
#      shipped scenes (found by name from another folder);
#      only emg_* symbols are exported;
#   2. build the README's C example ("Using the core from C") with the
#      README's line: cc main.c $(pkg-config --cflags --libs emgyro);
#   3. build and run one consumer per target through find_package(emgyro)
#      (emgyro::core, emgyro::scenes, emgyro::ode, emgyro::bullet,
#      emgyro::mujoco), and the MuJoCo one through COMPONENTS mujoco alone
#      with ODE and Bullet out of pkg-config's reach;
#   4. build and run the same consumers through each .pc file;
#   5. build emgyro with add_subdirectory in a user's project: only the
#      libraries are defined.
# Arguments: -DBUILD_DIR -DSOURCE_DIR (this folder) -DPROJECT_DIR -DWORK_DIR
#            -DCC -DCXX -DHAVE_ODE -DHAVE_BULLET -DHAVE_MUJOCO -DLIBDIR -DVERSION
cmake_minimum_required(VERSION 3.21)
# WORK_DIR is one fixed folder of the build tree: two ctest runs of the same
# build at once (two shells, a loop beside the suite) would each wipe and
# rebuild it under the other. The second waits here until the first ends
# (the lock is the kernel's, released when this process exits, however).
file(LOCK ${WORK_DIR}.lock GUARD PROCESS RESULT_VARIABLE lock_rc)
if(NOT lock_rc EQUAL 0)
  message(FATAL_ERROR "cannot lock ${WORK_DIR}.lock: ${lock_rc}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
set(libdir ${prefix}/${LIBDIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
endfunction()
# programs built by hand find the libraries through LD_LIBRARY_PATH
function(run_installed exe)
  run(${CMAKE_COMMAND} -E env LD_LIBRARY_PATH=${libdir} ${exe})
  string(STRIP "${last_out}" o)
  message(STATUS "${o}")
endfunction()

# 1. layout
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
set(libs emgyro emgyro_scenes)
set(pcs emgyro emgyro-scenes)
if(HAVE_ODE)
  list(APPEND libs emgyro_ode)
  list(APPEND pcs emgyro-ode)
endif()
if(HAVE_BULLET)
  list(APPEND libs emgyro_bullet)
  list(APPEND pcs emgyro-bullet)
endif()
if(HAVE_MUJOCO)
  list(APPEND libs emgyro_mujoco)
  list(APPEND pcs emgyro-mujoco)
endif()
string(REGEX MATCH "^[0-9]+" major "${VERSION}")
foreach(f include/emgyro/emgyro.h include/emgyro/torque.h include/emgyro/export.h include/emgyro/version.h
          include/emgyro/scene.h include/emgyro/engine.h bin/emgyro
          ${LIBDIR}/cmake/emgyro/emgyroConfig.cmake ${LIBDIR}/cmake/emgyro/emgyroTargets.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "install did not put ${f}")
  endif()
endforeach()
find_program(NM nm)
foreach(l ${libs})
  # lib<l>.so -> lib<l>.so.<major> -> lib<l>.so.<version>, as a Debian -dev package ships it
  foreach(pair "lib${l}.so;lib${l}.so.${major}" "lib${l}.so.${major};lib${l}.so.${VERSION}")
    list(GET pair 0 link)
    list(GET pair 1 target)
    if(NOT IS_SYMLINK ${libdir}/${link})
      message(FATAL_ERROR "${libdir}/${link} is not a symlink (a shared library with SONAME was expected)")
    endif()
    file(READ_SYMLINK ${libdir}/${link} got)
    if(NOT got STREQUAL target)
      message(FATAL_ERROR "${libdir}/${link} points at ${got}, expected ${target}")
    endif()
  endforeach()
  if(NOT EXISTS ${libdir}/lib${l}.so.${VERSION})
    message(FATAL_ERROR "install did not put ${libdir}/lib${l}.so.${VERSION}")
  endif()
  if(NM)
    # hidden default visibility: every exported function or object is an emg_ one
    run(${NM} -D --defined-only ${libdir}/lib${l}.so.${VERSION})
    string(REGEX MATCHALL "[^\n]+" syms "${last_out}")
    set(count 0)
    foreach(line ${syms})
      # every kind nm gives a defined dynamic symbol: text, data, read-only,
      # bss, weak (W, V: the standard library's template instances), unique
      # (u), small data (G, S), indirect (i)
      if(line MATCHES " [TDRBWVuGSi] ([A-Za-z_][A-Za-z0-9_.]*)$")
        set(sym ${CMAKE_MATCH_1})
        if(sym MATCHES "^(__bss_start|_edata|_end|_init|_fini)$")
          continue() # the linker's own markers
        endif()
        if(NOT sym MATCHES "^emg_")
          message(FATAL_ERROR "lib${l} exports ${sym}, which is not part of the API (EMG_API)")
        endif()
        math(EXPR count "${count} + 1")
      endif()
    endforeach()
    if(count EQUAL 0)
      message(FATAL_ERROR "lib${l} exports no emg_ symbol")
    endif()
    message(STATUS "lib${l}: ${count} exported functions and objects, all emg_*")
  endif()
endforeach()
# the shipped scenes are installed and the installed command finds them by name from any folder
if(NOT EXISTS ${prefix}/share/emgyro/scenes/lagrange-top.json)
  message(FATAL_ERROR "install did not put share/emgyro/scenes/lagrange-top.json")
endif()
file(MAKE_DIRECTORY ${WORK_DIR}/elsewhere)
execute_process(COMMAND ${prefix}/bin/emgyro -q oracle lagrange-top WORKING_DIRECTORY ${WORK_DIR}/elsewhere
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "^scene lagrange-top:")
  message(FATAL_ERROR "the installed emgyro does not find the scene lagrange-top by name (exit ${rc}): ${out}${err}")
endif()
message(STATUS "installed emgyro finds lagrange-top by name")
run(${prefix}/bin/emgyro --version)
string(STRIP "${last_out}" o)
if(NOT o STREQUAL "emgyro ${VERSION}")
  message(FATAL_ERROR "installed command says '${o}', expected 'emgyro ${VERSION}'")
endif()

# 2. the README's C example through the README's pkg-config line
set(ENV{PKG_CONFIG_PATH} ${libdir}/pkgconfig)
file(READ ${PROJECT_DIR}/README.md readme)
string(FIND "${readme}" "## Using the core from C" at)
if(at LESS 0)
  message(FATAL_ERROR "README.md has no section 'Using the core from C'")
endif()
string(SUBSTRING "${readme}" ${at} -1 readme)
string(FIND "${readme}" "```c\n" open)
string(SUBSTRING "${readme}" ${open} -1 readme)
string(LENGTH "```c\n" skip)
string(SUBSTRING "${readme}" ${skip} -1 readme)
string(FIND "${readme}" "\n```" close)
string(SUBSTRING "${readme}" 0 ${close} example)
file(WRITE ${WORK_DIR}/readme/main.c "${example}\n")
run(pkg-config --cflags --libs emgyro)
string(STRIP "${last_out}" flags)
message(STATUS "pkg-config --cflags --libs emgyro: ${flags}")
separate_arguments(flags UNIX_COMMAND "${flags}")
execute_process(COMMAND ${CC} main.c ${flags} -o readme_example WORKING_DIRECTORY ${WORK_DIR}/readme
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the README's example does not build with `cc main.c $(pkg-config --cflags --libs emgyro)`:\n${err}")
endif()
run_installed(${WORK_DIR}/readme/readme_example)

# 3. find_package consumers
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/consumer -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_C_COMPILER=${CC} -DCMAKE_CXX_COMPILER=${CXX} -DEXPECT_ODE=${HAVE_ODE} -DEXPECT_BULLET=${HAVE_BULLET}
    -DEXPECT_MUJOCO=${HAVE_MUJOCO})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)
set(consumers consumer consumer_scenes)
if(HAVE_ODE)
  list(APPEND consumers consumer_ode)
endif()
if(HAVE_BULLET)
  list(APPEND consumers consumer_bullet)
endif()
if(HAVE_MUJOCO)
  list(APPEND consumers consumer_mujoco)
endif()
foreach(c ${consumers})
  run(${WORK_DIR}/consumer/${c})
  string(STRIP "${last_out}" o)
  message(STATUS "find_package ${c}: ${o}")
endforeach()

# 3b. find_package(emgyro COMPONENTS mujoco) needs neither ODE nor Bullet:
# configured with pkg-config searching only an empty folder (so neither
# "ode" nor "bullet-float64" can be found), it must define emgyro::core and
# emgyro::mujoco and nothing else, and its consumer must build and run.
if(HAVE_MUJOCO)
  file(MAKE_DIRECTORY ${WORK_DIR}/no-pkgconfig)
  run(${CMAKE_COMMAND} -E env --unset=PKG_CONFIG_PATH PKG_CONFIG_LIBDIR=${WORK_DIR}/no-pkgconfig
      ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/consumer-mujoco-only -DCMAKE_PREFIX_PATH=${prefix}
      -DCMAKE_C_COMPILER=${CC} -DCMAKE_CXX_COMPILER=${CXX} -DONLY_MUJOCO=ON)
  run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer-mujoco-only)
  run(${WORK_DIR}/consumer-mujoco-only/consumer_mujoco)
  string(STRIP "${last_out}" o)
  message(STATUS "find_package COMPONENTS mujoco alone: ${o}")
endif()

# 4. the same consumers through each .pc file
foreach(pair "emgyro;consumer.c;${CC}" "emgyro-scenes;consumer_scenes.c;${CC}"
             "emgyro-ode;consumer_ode.c;${CC}" "emgyro-bullet;consumer_bullet.cpp;${CXX}"
             "emgyro-mujoco;consumer_mujoco.c;${CC}")
  list(GET pair 0 pc)
  list(GET pair 1 src)
  list(GET pair 2 compiler)
  if(NOT pc IN_LIST pcs)
    continue()
  endif()
  run(pkg-config --cflags --libs ${pc})
  string(STRIP "${last_out}" flags)
  separate_arguments(flags UNIX_COMMAND "${flags}")
  get_filename_component(name ${src} NAME_WE)
  run(${compiler} ${SOURCE_DIR}/${src} ${flags} -o ${WORK_DIR}/${name}_pc)
  run_installed(${WORK_DIR}/${name}_pc)
endforeach()

# 5. add_subdirectory(emgyro) in a user's project builds only the libraries
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/subdir -B ${WORK_DIR}/subdir -DEMGYRO_SOURCE_DIR=${PROJECT_DIR}
    -DCMAKE_C_COMPILER=${CC} -DCMAKE_CXX_COMPILER=${CXX} -DEMGYRO_WITH_BULLET=OFF)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/subdir --target consumer)
run(${WORK_DIR}/subdir/consumer)
string(STRIP "${last_out}" o)
message(STATUS "add_subdirectory consumer: ${o}")
