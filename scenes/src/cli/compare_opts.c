/* Options and output helpers shared by `emgyro compare` and `emgyro converge`. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "compare.h"

void cmp_opts_default(cmp_opts *o)
{
    memset(o, 0, sizeof *o);
    o->levels = 4;
    o->ref_tol = 1e-10;
    o->ref_max_halvings = 10;
    o->jobs = 0;
}

emg_compare_opts cmp_run_opts(const cmp_opts *o, double dt, long steps, long every, int ref_k_min, int ref_k_max,
                              const emg_run_hooks *hooks)
{
    emg_compare_opts co = emg_compare_opts_default();
    co.dt = dt;
    co.steps = steps;
    co.every = every;
    co.ref_kind = o->ref_kind;
    co.ref_k_min = ref_k_min;
    co.ref_k_max = ref_k_max;
    co.ref_tol = o->ref_tol;
    co.keep_trajectories = o->plot != NULL;
    co.jobs = (int)o->jobs;
    co.hooks = hooks;
    return co;
}

int cmp_parse(int argc, char **argv, int converge, cmp_opts *o, void (*help)(FILE *))
{
    cmp_opts_default(o);
    const char *cmd = converge ? "converge" : "compare";
    for (int i = 1; i < argc;) {
        const char *v;
        int r;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help(stdout);
            return 1;
        }
        if (strcmp(argv[i], "--json") == 0) {
            o->json = 1;
            ++i;
        } else if (strcmp(argv[i], "--strict") == 0) {
            o->strict = 1;
            ++i;
        } else if ((r = cli_take_step_option(argc, argv, &i, &o->step))) {
            if (r < 0) return -1;
        } else if ((r = cli_take_value(argc, argv, &i, "--engines", &v))) {
            if (r < 0) return -1;
            o->engines = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--ref-tol", &v))) {
            if (r < 0 || cli_parse_positive("--ref-tol", v, 0, &o->ref_tol)) return -1;
        } else if ((r = cli_take_value(argc, argv, &i, "--ref-max-halvings", &v))) {
            if (r < 0 || cli_parse_long("--ref-max-halvings", v, 1, 24, &o->ref_max_halvings)) return -1;
        } else if ((r = cli_take_value(argc, argv, &i, "--ref", &v))) {
            if (r < 0) return -1;
            if (strcmp(v, "dop853") == 0) {
                o->ref_kind = EMG_REF_DOP853;
            } else if (strcmp(v, "rk4") == 0) {
                o->ref_kind = EMG_REF_RK4_HALVING;
            } else {
                fprintf(stderr, "emgyro %s: --ref \"%s\" is not a reference (allowed: dop853, rk4)\n", cmd, v);
                return -1;
            }
        } else if ((r = cli_take_value(argc, argv, &i, "--jobs", &v))) {
            if (r < 0 || cli_parse_long("--jobs", v, 1, 64, &o->jobs)) return -1;
        } else if (!converge && (r = cli_take_value(argc, argv, &i, "--plot", &v))) {
            if (r < 0 || cli_check_plot_path(cmd, v) != 0) return -1;
            o->plot = v;
        } else if (!converge && (r = cli_take_value(argc, argv, &i, "--plot-timeout", &v))) {
            if (r < 0 || cli_parse_positive("--plot-timeout", v, 0, &o->plot_timeout)) return -1;
        } else if (converge && (r = cli_take_value(argc, argv, &i, "--levels", &v))) {
            if (r < 0 || cli_parse_long("--levels", v, 2, EMG_CONVERGE_MAX_LEVELS, &o->levels)) return -1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "emgyro %s: unknown option \"%s\" (see emgyro %s --help)\n", cmd, argv[i], cmd);
            return -1;
        } else if (!o->scene_path) {
            o->scene_path = cli_find_scene(argv[i++]);
        } else {
            fprintf(stderr, "emgyro %s: one scene only (got \"%s\" and \"%s\")\n", cmd, o->scene_path, argv[i]);
            return -1;
        }
    }
    if (!o->scene_path) {
        fprintf(stderr, "emgyro %s: no scene file given (usage: emgyro %s SCENE ...; see --help)\n", cmd, cmd);
        return -1;
    }
    return 0;
}

void cmp_help_common(FILE *f)
{
    fprintf(f,
            "--ref dop853 (default) measures against the core's DOP853 integrator (order 8,\n"
            "error control with rtol = atol = TOL/1000, dense output at the samples); --ref rk4\n"
            "against RK4 refined by halving its step from H/2 until the samples change by\n"
            "less than TOL (at most K halvings). Which reference was used and its estimated\n"
            "error are printed (JSON: \"reference\").\n"
            "\n"
            "Errors (one definition each, docs/physics.md \"Error metrics\"): err_axis_world is\n"
            "the angle [rad] between the engine's and the reference's world-frame symmetry\n"
            "axes, atan2(|a x b|, a . b); err_theta, err_psi (modulo 2 pi) [rad]; err_|w| and\n"
            "err_w_body (|w_body - w_body_ref|) [rad/s]; each the maximum over the samples and\n"
            "the gyros. The reference has converged when halving its step changes the samples\n"
            "(axis angle, and body w relative to max(1, |w|)) by less than TOL.\n"
            "\n"
            "--jobs N runs N engines at once (threads; default: the online CPUs); the results\n"
            "are the same, bit for bit, whatever N. A command whose work (gyro-steps of every\n"
            "engine and every reference level it may run) would exceed %.3g is refused\n"
            "before any work, with the estimate.\n"
            "\n"
            "--strict exits 1 when any engine's row failed (a blow-up, an engine error) or\n"
            "was unavailable; without it a comparison that ran is a result (exit 0) with\n"
            "those rows marked in every output.\n",
            (double)EMG_RUN_MAX_WORK);
}

void cmp_json_errors(cJSON *o, const emg_run_errors *e)
{
    int count;
    const emg_metric *metrics = emg_metric_table(&count);
    for (int i = 0; i < count; ++i) {
        cJSON *group = cJSON_GetObjectItemCaseSensitive(o, metrics[i].group);
        if (!group) group = cJSON_AddObjectToObject(o, metrics[i].group);
        cli_json_number(group, metrics[i].key, emg_metric_value(&metrics[i], e));
    }
}

void cmp_json_reference(cJSON *root, const emg_reference *ref)
{
    cJSON *r = cJSON_AddObjectToObject(root, "reference");
    cJSON_AddStringToObject(r, "engine", emg_reference_kind_name(ref->kind));
    cli_json_number(r, "tolerance", ref->tol);
    cJSON_AddBoolToObject(r, "converged", ref->converged);
    cli_json_number(r, "error_estimate", ref->error_estimate);
    cli_json_number(r, "steps", (double)ref->steps);
    cli_json_number(r, "wall_s", ref->wall_s);
    if (ref->kind == EMG_REF_RK4_HALVING) {
        cli_json_number(r, "h", ref->h);
        cli_json_number(r, "halvings", ref->halvings);
        cli_json_number(r, "change_on_halving", ref->change);
    } else {
        cli_json_number(r, "rtol", ref->tol * EMG_REF_DOP853_TOL_FACTOR);
        cli_json_number(r, "change_on_check", ref->change);
        cli_json_number(r, "integrator_error_estimate", ref->integrator_estimate);
        cli_json_number(r, "rejected", (double)ref->rejected);
        cli_json_number(r, "h_min", ref->h_min);
        cli_json_number(r, "h_max", ref->h_max);
    }
}

int cmp_print_json(cJSON *root)
{
    char *text = cJSON_Print(root);
    int bad = !text || printf("%s\n", text) < 0 || !cli_stdout_ok();
    int e = errno;
    cJSON_free(text);
    cJSON_Delete(root);
    if (bad) cli_stdout_report(text ? e : ENOMEM);
    return bad ? -1 : 0;
}

void cmp_print_reference(const emg_reference *ref, double dt)
{
    char h[32], d[32];
    emg_run_fmt_shortest(ref->h, h);
    emg_run_fmt_shortest(dt, d);
    if (ref->kind == EMG_REF_DOP853) {
        printf("reference: DOP853 (rtol = atol = %.3g, %ld steps, h from %.3g to %.3g s, dense output at the samples): "
               "estimated error %.3g (from a check run at %g x rtol, which differs by %.3g)%s\n",
               ref->tol * EMG_REF_DOP853_TOL_FACTOR, ref->steps, ref->h_min, ref->h_max, ref->error_estimate,
               EMG_REF_DOP853_CHECK_FACTOR, ref->change, ref->converged ? "" : ": NOT below --ref-tol");
        return;
    }
    if (ref->converged)
        printf("reference: RK4 at h = %s s (dt/2^%d, %ld steps): halving it changes the states by %.3g < %.3g, "
               "estimated error %.3g\n",
               h, ref->halvings, ref->steps, ref->change, ref->tol, ref->error_estimate);
    else
        printf("reference: RK4 at h = %s s (dt/2^%d = %s/2^%d, %ld steps): NOT converged, halving it still "
               "changes the states by %.3g >= %.3g (raise --ref-max-halvings or loosen --ref-tol)\n",
               h, ref->halvings, d, ref->halvings, ref->steps, ref->change, ref->tol);
}

int cmp_name_width(const char *const *names, int n)
{
    size_t w = 10;
    for (int i = 0; i < n; ++i)
        if (strlen(names[i]) > w) w = strlen(names[i]);
    return (int)w;
}
