/* compare.h: what the compare and converge commands share (internal to the
 * command): their options and the printing of the run layer's results. */
#ifndef EMGYRO_CLI_COMPARE_H
#define EMGYRO_CLI_COMPARE_H

#include <stdio.h>
#include "cli.h"

struct cJSON;

/* Options of compare and converge. */
typedef struct cmp_opts {
    const char *scene_path;      /* the scene file */
    const char *engines;         /* NULL: all */
    const char *plot;            /* --plot FILE.png or NULL (compare) */
    int json;                    /* --json */
    cli_step_opts step;          /* --dt, --t-end, --every */
    long levels;                 /* --levels (converge), 2 to 12, default 4 */
    double ref_tol;              /* --ref-tol, default 1e-10 */
    long ref_max_halvings;       /* --ref-max-halvings, 1 to 24, default 10 (the rk4 reference) */
    emg_reference_kind ref_kind; /* --ref dop853 (default) or rk4 */
    long jobs;                   /* --jobs, 1 to 64; 0 (default): the online CPUs */
    double plot_timeout;         /* --plot-timeout [s] (compare); 0 (default): 30 s + 30 s per million numbers drawn */
    int strict;                  /* --strict: exit 1 when any engine's row failed or was unavailable */
} cmp_opts;

/* Defaults of cmp_opts (no scene). */
void cmp_opts_default(cmp_opts *o);

/* The run layer's options of the command's comparison or convergence
 * study: steps dt [s] over `steps`, sampled every `every`, the rk4
 * reference's halvings ref_k_min .. ref_k_max, the trajectories kept when
 * o has a plot, progress through `hooks` (kept, not copied). */
emg_compare_opts cmp_run_opts(const cmp_opts *o, double dt, long steps, long every, int ref_k_min, int ref_k_max,
                              const emg_run_hooks *hooks);

/* Parse the options of compare (converge = 0) or converge (1) into *o.
 * Returns 0, 1 after printing help (to stdout), or -1 after an error. */
int cmp_parse(int argc, char **argv, int converge, cmp_opts *o, void (*help)(FILE *));

/* Print the options both commands' --help share. */
void cmp_help_common(FILE *f);

/* Add the reference's description under "reference" of `root`. */
void cmp_json_reference(struct cJSON *root, const emg_reference *ref);

/* Add every metric of `e` (emg_metric_table) under its group ("max_error",
 * "max_invariant_drift") of `obj`, in the table's order. */
void cmp_json_errors(struct cJSON *obj, const emg_run_errors *e);

/* Print `root` to stdout and free it. Returns 0, or -1 (said on stderr). */
int cmp_print_json(struct cJSON *root);

/* The reference line of the human output. */
void cmp_print_reference(const emg_reference *ref, double dt);

/* Width of a table's engine column: the longest of `names` (n of them),
 * at least 10 (the columns after it line up whatever the engines). */
int cmp_name_width(const char *const *names, int n);

#endif
