# The `emgyro` command: drives every engine only through emgyro/engine.h.
add_executable(emgyro main.c common.c options.c output.c output_check.c output_cleanup.c output_streams.c numfmt.c
  plot.c plot_env.c plot_script.c plot_gnuplot.c compare_opts.c cmd_run.c cmd_oracle.c cmd_compare.c cmd_converge.c)
target_link_libraries(emgyro PRIVATE emgyro_scenes emgyro_core PkgConfig::CJSON)
emgyro_warnings(emgyro)
install(TARGETS emgyro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
