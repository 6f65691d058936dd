# emgyro_add_library(<target> EXPORT_NAME <name> OUTPUT_NAME <file> SOURCES <src>...
#                    [INCLUDE_DIR <dir>] [HEADERS <header>...]
#                    [PC_NAME <pc> PC_DESCRIPTION <text> PC_REQUIRES <pc>... PC_LIBS <flag>...])
#
# The one library block every emgyro library uses (core, ode, bullet, scenes,
# and any new one, e.g. plugin/mujoco):
#   - the target <target>, its alias emgyro::<name>, file lib<file>.so (or .a
#     with BUILD_SHARED_LIBS=OFF), SONAME lib<file>.so.<major>, versioned
#     symlinks, position-independent code;
#   - hidden default visibility: only declarations marked EMG_API
#     (emgyro/export.h) are exported;
#   - INCLUDE_DIR (default: ./include) as its public include folder in the
#     build tree, ${CMAKE_INSTALL_INCLUDEDIR} once installed;
#   - the project's warning flags;
#   - install of the library into its own export set emgyro-<name>-targets
#     (find_package(emgyro COMPONENTS <name>) loads it, and only the
#     dependencies of the components asked for) and of HEADERS (paths
#     relative to INCLUDE_DIR, e.g. emgyro/ode.h) under
#     ${CMAKE_INSTALL_INCLUDEDIR};
#   - with PC_NAME: a pkg-config file <pc>.pc giving -l<file>, Requires:
#     PC_REQUIRES (other .pc names, e.g. "emgyro ode") and PC_LIBS (extra
#     flags for Libs:, e.g. -lm).
# Link dependencies are added by the caller with target_link_libraries
# (PUBLIC for what the public headers include).
function(emgyro_add_library target)
  cmake_parse_arguments(L "" "EXPORT_NAME;OUTPUT_NAME;INCLUDE_DIR;PC_NAME;PC_DESCRIPTION"
                        "SOURCES;HEADERS;PC_REQUIRES;PC_LIBS" ${ARGN})
  if(NOT L_EXPORT_NAME OR NOT L_OUTPUT_NAME OR NOT L_SOURCES)
    message(FATAL_ERROR "emgyro_add_library(${target}): EXPORT_NAME, OUTPUT_NAME and SOURCES are required")
  endif()
  if(NOT L_INCLUDE_DIR)
    set(L_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
  add_library(${target} ${L_SOURCES})
  add_library(emgyro::${L_EXPORT_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME ${L_OUTPUT_NAME} EXPORT_NAME ${L_EXPORT_NAME}
    POSITION_INDEPENDENT_CODE ON
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_definitions(${target} PRIVATE EMGYRO_BUILDING=1)
  # Hidden visibility keeps every non-API function local, but the API
  # functions call one another (emg_rk4_step -> emg_motion_rhs_quat ->
  # emg_torque_total -> emg_mat_from_quat), and ELF lets a program interpose
  # an exported symbol, so GCC neither inlines nor binds those calls locally
  # in PIC code unless told that nobody interposes them (clang's default).
  # Measured (Release, emgyro_bench --parts core --reps 3): core.rk4_step
  # 214 ns with the flag, 623 ns without. Results are bit-identical.
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  endif()
  # and the calls between a shared library's own API functions go straight
  # to its own definitions, not through the PLT (as Debian and Ubuntu link
  # many libraries)
  if(BUILD_SHARED_LIBS AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(${target} PRIVATE -Wl,-Bsymbolic-functions)
    # exactly the API is exported: hidden visibility still exports the weak
    # instances of the standard library's templates (std::vector<int>)
    target_link_options(${target} PRIVATE -Wl,--version-script=${PROJECT_SOURCE_DIR}/cmake/emgyro.map)
    set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/emgyro.map)
  endif()
  if(NOT BUILD_SHARED_LIBS)
    target_compile_definitions(${target} PUBLIC EMGYRO_STATIC=1)
  endif()
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${L_INCLUDE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  emgyro_warnings(${target})
  set_property(GLOBAL APPEND PROPERTY EMGYRO_EXPORTED_COMPONENTS ${L_EXPORT_NAME})
  install(TARGETS ${target} EXPORT emgyro-${L_EXPORT_NAME}-targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} NAMELINK_COMPONENT Development
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  foreach(h ${L_HEADERS})
    get_filename_component(hdir ${h} DIRECTORY)
    install(FILES ${L_INCLUDE_DIR}/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${hdir})
  endforeach()
  if(L_PC_NAME)
    set(EMGYRO_PC_NAME ${L_PC_NAME})
    set(EMGYRO_PC_DESCRIPTION "${L_PC_DESCRIPTION}")
    list(JOIN L_PC_REQUIRES " " EMGYRO_PC_REQUIRES)
    list(JOIN L_PC_LIBS " " EMGYRO_PC_LIBS)
    set(EMGYRO_PC_LIBNAME ${L_OUTPUT_NAME})
    set(EMGYRO_PC_CFLAGS "")
    if(NOT BUILD_SHARED_LIBS)
      set(EMGYRO_PC_CFLAGS "-DEMGYRO_STATIC=1")
    endif()
    configure_file(${PROJECT_SOURCE_DIR}/cmake/emgyro.pc.in ${PROJECT_BINARY_DIR}/pkgconfig/${L_PC_NAME}.pc @ONLY)
    install(FILES ${PROJECT_BINARY_DIR}/pkgconfig/${L_PC_NAME}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  endif()
endfunction()
