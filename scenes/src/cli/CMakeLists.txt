# The `emgyro` command: drives every engine only through emgyro/engine.h.
add_executable(emgyro main.c common.c options.c output.c output_check.c output_cleanup.c output_streams.c numfmt.c
  plot.c plot_env.c plot_script.c plot_gnuplot.c compare_opts.c scene_find.c cmd_run.c cmd_oracle.c cmd_compare.c cmd_converge.c)
target_link_libraries(emgyro PRIVATE emgyro_scenes emgyro_core PkgConfig::CJSON)
emgyro_warnings(emgyro)
install(TARGETS emgyro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The shipped scenes are installed in <prefix>/share/emgyro/scenes, and the command finds them by name
# from its own folder through the install's relative layout (scene_find.c); the build tree gets the same
# layout (<build>/share/emgyro/scenes beside <build>/bin), so a built command finds them too.
file(RELATIVE_PATH EMGYRO_BIN_TO_SCENES ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/emgyro/scenes)
target_compile_definitions(emgyro PRIVATE EMGYRO_BIN_TO_SCENES="${EMGYRO_BIN_TO_SCENES}")
file(GLOB EMGYRO_SHIPPED_SCENES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/*.json)
install(FILES ${EMGYRO_SHIPPED_SCENES} DESTINATION ${CMAKE_INSTALL_DATADIR}/emgyro/scenes)
file(COPY ${EMGYRO_SHIPPED_SCENES} DESTINATION ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/emgyro/scenes)
