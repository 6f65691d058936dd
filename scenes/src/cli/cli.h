/* cli.h: the pieces the `emgyro` command's subcommands share (internal to
 * the command, not a public API): exit codes, option parsing, the output
 * layer (output.h), and the runner that drives any engine through
 * emgyro/engine.h and samples its states. */
#ifndef EMGYRO_CLI_H
#define EMGYRO_CLI_H

#include <stdio.h>
#include "emgyro/emgyro.h"
#include "emgyro/engine.h"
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
 * returns -1 (message on stderr) when the value is missing; 0 when
 * argv[*index] is not this option. */
int cli_take_value(int argc, char **argv, int *index, const char *name, const char **value);

/* Parse `text` as a finite double > 0 (or >= 0 when allow_zero) for option
 * `name`. Returns 0 and sets *out, or prints the error and returns -1. */
int cli_parse_positive(const char *name, const char *text, int allow_zero, double *out);

/* Parse `text` as a whole number in [lo, hi] for option `name`. Returns 0
 * and sets *out, or prints the error and returns -1. */
int cli_parse_long(const char *name, const char *text, long lo, long hi, long *out);

/* Load the scene named on the command line ("-" is not accepted); prints
 * "emgyro: <message>" and returns -1 on failure. */
int cli_load_scene(const char *path, emg_scene *scene_out);

/* Resolve a comma-separated engine list ("all" or NULL: every built-in
 * engine) into out[] (at most `cap`). Returns the count, or -1 after
 * printing an error naming the unknown engine and the known ones. */
int cli_parse_engines(const char *list, const emg_engine **out, int cap);

/* Print the built-in engines, one a line, to `f`. */
void cli_print_engines(FILE *f);

/* ---- the runner -------------------------------------------------------- */

/* Called at every sampled step with the states of all gyros (gyro_count
 * entries, read through the engine interface) and the step number; return
 * 0 to continue, non-zero to stop the run (reported as EMG_ERR_INVALID with
 * the message the callback wrote into err). */
typedef int cli_sample_fn(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err);

/* Outcome of one run of an engine. */
typedef struct cli_run_info {
    int created;              /* create succeeded */
    long steps_done;          /* steps taken */
    double wall_s;            /* wall time of the stepping (and reads), s */
    emg_engine_stats stats;   /* the engine's own counters (zero if it has none) */
    int has_stats;
    char warning[256];        /* the engine's warning at the end ("" if none) */
} cli_run_info;

/* Create `engine` for `scene`, sample at step 0, take `steps` steps of h,
 * sampling every `sample_every` steps and at the last step, destroy.
 * A state that is not finite stops the run with EMG_ERR_NONFINITE naming
 * the gyro and time. Returns EMG_OK or the first error (err filled). */
emg_status cli_run_engine(const emg_engine *engine, const emg_scene *scene, double h, long steps, long sample_every,
                          cli_sample_fn *on_sample, void *ctx, cli_progress *progress, cli_run_info *info,
                          emg_error *err);

/* Number of steps of size h covering t_end (at least 1): round(t_end / h). */
long cli_steps_for(double t_end, double h);

/* Euler angles of a state with psi and phi unwrapped against prev[3]
 * (updated in place; pass the previous output, or the initial angles). */
void cli_euler_unwrapped(const emg_state *state, double prev_euler[3]);

/* World-frame symmetry axis (R e_z) of a state. */
void cli_axis_world(const emg_state *state, double axis_world[3]);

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
