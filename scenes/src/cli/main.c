/* emgyro: run a scene, compare engines with RK4, measure convergence,
 * print the exact oracle values. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: emgyro [COMMAND] [ARGS]\n"
            "\n"
            "The electromagnetic gyroscope (Ismail et al. 2012) in physics engines,\n"
            "cross-validated against RK4 and the exact nutation oracle.\n"
            "\n"
            "commands:\n"
            "  run SCENE       integrate a scene with one engine, CSV of the states\n"
            "  compare SCENE   every engine against a converged RK4 reference, one row each\n"
            "  converge SCENE  errors at H, H/2, ... and the observed order per engine\n"
            "  oracle SCENE    invariants and exact nutation bounds and period per gyro\n"
            "\n"
            "With no command: the built-in default scene (paper-fig3, the paper's Figure 3)\n"
            "through compare; prints the table and writes emgyro-default.png here.\n"
            "\n"
            "  emgyro COMMAND --help   help for one command\n"
            "  emgyro --version        version\n"
            "  --quiet, -q             (any command) no progress report on stderr; without it\n"
            "                          a long command draws a bar on a terminal, and writes a\n"
            "                          line every few seconds when stderr is a file or pipe\n"
            "\n"
            "Exit status: 0 success; 1 a run failed, or an output (standard output too)\n"
            "could not be written, or a requested plot could not be drawn; 2 bad command\n"
            "line or bad scene file, or an output that would overwrite an input or\n"
            "another output.\n"
            "\n"
            "engines built in:\n");
    cli_print_engines(f);
}

/* Run the command argv[1] (none: the default comparison). */
static int dispatch(int argc, char **argv)
{
    if (argc < 2) return cli_cmd_default();
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        usage(stdout);
        return CLI_EXIT_OK;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("emgyro %s\n", emg_version());
        return CLI_EXIT_OK;
    }
    if (strcmp(cmd, "run") == 0) return cli_cmd_run(argc - 1, argv + 1);
    if (strcmp(cmd, "compare") == 0) return cli_cmd_compare(argc - 1, argv + 1);
    if (strcmp(cmd, "converge") == 0) return cli_cmd_converge(argc - 1, argv + 1);
    if (strcmp(cmd, "oracle") == 0) return cli_cmd_oracle(argc - 1, argv + 1);
    fprintf(stderr, "emgyro: unknown command \"%s\" (commands: run, compare, converge, oracle; see emgyro --help)\n",
            cmd);
    return CLI_EXIT_USAGE;
}

int main(int argc, char **argv)
{
    cli_streams_init();
    cli_profile_init();
    cli_engine_messages_init();
    /* --quiet / -q, anywhere on the line and for every command: no progress */
    int kept = 0;
    for (int i = 0; i < argc; ++i) {
        if (i > 0 && (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0)) {
            cli_progress_set_quiet(1);
            continue;
        }
        argv[kept++] = argv[i];
    }
    argv[kept] = NULL;
    return cli_streams_finish(dispatch(kept, argv));
}
