/* cli.h: the pieces the `emgyro` command's subcommands share (internal to
 * the command, not a public API): exit codes, option parsing (options.c),
 * the output layer (output.h), the progress hooks of the run layer
 * (emgyro/run.h, which drives the engines) and JSON numbers. */
#ifndef EMGYRO_CLI_H
#define EMGYRO_CLI_H

#include <stdio.h>
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"
#include "emgyro/run.h"
#include "emgyro/scene.h"
#include "output.h"

/* Exit statuses of the command. */
enum {
    CLI_EXIT_OK = 0,      /* success */
    CLI_EXIT_FAILURE = 1, /* a run failed (engine error, blow-up) or an output could not be written */
    CLI_EXIT_USAGE = 2    /* bad command line or bad scene (syntax, unknown key, type, range, missing file) */
};

/* ---- option parsing ---------------------------------------------------- */

/* Argument cursor over argv[*index]: if argv[*index] is `--name VALUE` or
 * `--name=VALUE`, sets *value, advances *index past it and returns 1;
 * returns -1 (message on stderr) when the value is missing or empty; 0 when
 * argv[*index] is not this option. */
int cli_take_value(int argc, char **argv, int *index, const char *name, const char **value);

/* Refuse "-" as the --plot file of command `cmd` (the plot writes a PNG and
 * its data beside it: it needs a file name). Returns 0, or prints why and
 * returns -1 (a usage error). */
int cli_check_plot_path(const char *cmd, const char *path);

/* Parse `text` as a finite double of at least DBL_MIN (the smallest normal
 * double; also 0 when allow_zero) for option `name`. Returns 0 and sets
 * *out, or prints the error and returns -1. */
int cli_parse_positive(const char *name, const char *text, int allow_zero, double *out);

/* Parse `text` as a whole number in [lo, hi] for option `name`. Returns 0
 * and sets *out, or prints the error and returns -1. */
int cli_parse_long(const char *name, const char *text, long lo, long hi, long *out);

/* Load the scene named on the command line ("-" is not accepted); prints
 * "emgyro: <message>" and returns -1 on failure. A name without a '/' that
 * is no file (cli_find_scene found it nowhere) says where it was looked for. */
int cli_load_scene(const char *path, emg_scene *scene_out);

/* The scene a command-line name means: `name` itself when it has a '/' or
 * is a file (of any type) in the current folder; else the first regular
 * file NAME or NAME.json in the folders of $EMGYRO_SCENES (':'-separated),
 * then in the installed scenes (cli_installed_scenes_dir); else `name`
 * (the loader then reports it missing). The path returned is `name` or a
 * static buffer (one per process: the command loads one scene). */
const char *cli_find_scene(const char *name);

/* The installed scenes' folder, <the command's folder>/../share/emgyro/scenes
 * (the install's relative layout, so a moved prefix keeps working), into
 * out[cap]. Returns 0, or -1 when the command's own path is unknown. */
int cli_installed_scenes_dir(char *out, size_t cap);

/* Resolve a comma-separated engine list ("all" or NULL: every built-in
 * engine) into out[] (at most `cap`). Returns the count, or -1 after
 * printing an error naming the unknown engine and the known ones. */
int cli_parse_engines(const char *list, const emg_engine **out, int cap);

/* Print the built-in engines, one a line, to `f`. */
void cli_print_engines(FILE *f);

/* The step options every running command takes: --dt H, --t-end T,
 * --every N (each unset: the scene's value). */
typedef struct cli_step_opts {
    int have_dt, have_t_end, have_every;
    double dt;    /* s, > 0 */
    double t_end; /* s, > 0 */
    long every;   /* 1 to 1e9 */
} cli_step_opts;

/* If argv[*index] is --dt, --t-end or --every (`--name V` or `--name=V`),
 * parse its value into *o and advance *index: returns 1; -1 after printing
 * the error; 0 when it is none of them. */
int cli_take_step_option(int argc, char **argv, int *index, cli_step_opts *o);

/* The steps of command `cmd` on `scene` with options `o`: *dt, *steps =
 * round(t_end / dt), *t_end = steps dt, *every (at most steps). The finest
 * run takes `finest_factor` times as many steps (converge: 2^(levels-1)).
 * Refuses (message, returns -1) dt > t_end, a finest run of more than
 * EMG_RUN_MAX_STEPS steps, and more than EMG_RUN_MAX_WORK gyro-steps;
 * returns 0. */
int cli_resolve_steps(const char *cmd, const emg_scene *scene, const cli_step_opts *o, double finest_factor, double *dt,
                      long *steps, double *t_end, long *every);

/* ---- engines' own messages ------------------------------------------------ */

/* Call once in main, before any engine runs: MuJoCo's warnings and errors
 * go to the engine's row or stderr, never to stdout or MUJOCO_LOG.TXT in
 * the working folder (emg_mujoco_messages_capture; nothing without
 * MuJoCo). */
void cli_engine_messages_init(void);

/* Refuse (message naming the engine, the estimate and the limit; returns
 * -1) when the engines' set-up work (emg_engine.setup_work, `instances`
 * instances of each) and `step_work` gyro-steps together exceed
 * EMG_RUN_MAX_WORK; 0 otherwise. */
int cli_check_setup_work(const char *cmd, const emg_scene *scene, const emg_engine *const *engines, int engine_count,
                         int instances, double step_work);

/* ---- progress of the run layer ------------------------------------------ */

/* Run-layer hooks that draw a progress report per run (labelled by the run
 * layer) and, unless quiet, say each reference level on a terminal. */
typedef struct cli_run_progress {
    cli_progress bar;
    int quiet;
    emg_run_hooks hooks; /* ctx points to this struct */
} cli_run_progress;

/* Set up `rp` (its hooks point into it: do not copy it afterwards). */
void cli_run_progress_init(cli_run_progress *rp, int quiet);

/* ---- the phase profile (EMGYRO_PROFILE=1, docs/cli.md) ------------------ */

/* Start the profile clock when EMGYRO_PROFILE is set (the run layer's
 * emg_run_now_s; its phases count from the same start,
 * emg_run_profile_start). */
void cli_profile_init(void);
/* The clock [s] (emg_run_now_s; 0 when off). */
double cli_profile_now(void);
/* One line on stderr for the phase `what` begun at t_start_s and ending now. */
void cli_profile(const char *what, double t_start_s);

/* ---- JSON ---------------------------------------------------------- */

struct cJSON;
/* Add `value` to JSON object `obj` under `key`, printed with %.17g (cJSON's
 * own printer may drop the last digit); a non-finite value becomes null. */
void cli_json_number(struct cJSON *obj, const char *key, double value);

/* ---- subcommands ------------------------------------------------------- */

int cli_cmd_run(int argc, char **argv);
int cli_cmd_oracle(int argc, char **argv);
int cli_cmd_compare(int argc, char **argv);
int cli_cmd_converge(int argc, char **argv);
/* `emgyro` with no arguments: the default scene through compare, plot to
 * emgyro-default.png in the current folder. */
int cli_cmd_default(void);

#endif
