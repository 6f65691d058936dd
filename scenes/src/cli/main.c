/* emgyro: run a scene, compare engines with RK4, measure convergence,
 * print the exact oracle values. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

/* The commands, in the order usage lists them: name, one line of help, entry point. */
static const struct command {
    const char *name;
    const char *summary;
    int (*run)(int argc, char **argv);
} k_commands[] = {
    {"run", "integrate a scene with one engine, CSV of the states", cli_cmd_run},
    {"compare", "every engine against one reference (DOP853 by default), one row each", cli_cmd_compare},
    {"converge", "errors at H, H/2, ... and the observed order per engine", cli_cmd_converge},
    {"oracle", "invariants and exact nutation bounds and period per gyro", cli_cmd_oracle},
};

static void usage(FILE *f)
{
    fprintf(f,
            "usage: emgyro [COMMAND] [ARGS]\n"
            "\n"
            "The electromagnetic gyroscope (Ismail et al. 2012) in physics engines,\n"
            "cross-validated against RK4 and the exact nutation oracle.\n"
            "\n"
            "commands:\n");
    for (size_t i = 0; i < sizeof k_commands / sizeof k_commands[0]; ++i) {
        char synopsis[32];
        snprintf(synopsis, sizeof synopsis, "%s SCENE", k_commands[i].name);
        fprintf(f, "  %-15s %s\n", synopsis, k_commands[i].summary);
    }
    fprintf(f,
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
    size_t count = sizeof k_commands / sizeof k_commands[0];
    for (size_t i = 0; i < count; ++i)
        if (strcmp(cmd, k_commands[i].name) == 0) return k_commands[i].run(argc - 1, argv + 1);
    char names[128] = "";
    for (size_t i = 0, used = 0; i < count && used < sizeof names; ++i)
        used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", i ? ", " : "", k_commands[i].name);
    fprintf(stderr, "emgyro: unknown command \"%s\" (commands: %s; see emgyro --help)\n", cmd, names);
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
