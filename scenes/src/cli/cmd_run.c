/* emgyro run: one engine over a scene, CSV of every gyro's state. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "cli.h"
#include "plot.h"

static void run_help(FILE *f)
{
    fprintf(f,
            "usage: emgyro run SCENE [--engine E] [--dt H] [--t-end T] [--every N] [--csv FILE]\n"
            "                  [--json FILE] [--plot FILE.png] [--plot-timeout S] [--quiet]\n"
            "\n"
            "Integrate SCENE (a JSON scene file) with engine E (default rk4) at step H s\n"
            "(default: the scene's dt) to time T s (default: the scene's t_end; the run takes\n"
            "round(T/H) steps), and write a CSV row per gyro every N steps (default: the\n"
            "scene's output_every) and at the last step:\n"
            "\n"
            "  t,gyro,wx,wy,wz,psi,theta,phi,energy,axial_momentum,p_psi\n"
            "\n"
            "t [s]; w [rad/s] in body axes; z-x-z Euler angles [rad] with psi and phi\n"
            "continuous (unwrapped from the scene's angles at every sample: the engine is\n"
            "read every gcd(N, output_every) steps, the scene's sampling interval when N is\n"
            "a multiple of it, as compare samples; the blow-up check runs there too); energy [J],\n"
            "axial momentum C wz and p_psi [kg m^2/s] as in docs/physics.md section 4 (the\n"
            "core's emg_invariants_eval). Every number with %%.17g. FILE defaults to\n"
            "standard output (also \"-\"); a file is written to a temporary name and renamed\n"
            "when complete, so a failed run leaves no partial file (a symlink is followed\n"
            "and kept; a device or named pipe such as /dev/null is written in place).\n"
            "\n"
            "--json FILE (\"-\": standard output) writes a summary: the engine, dt, steps,\n"
            "wall time [s], and per gyro the final state (q, w_body, unwrapped Euler\n"
            "angles), its invariants and the largest drift |I(t) - I(0)| of each over\n"
            "the rows.\n"
            "--plot FILE.png draws |w|, theta and psi of the first 4 gyros against t with\n"
            "gnuplot, from the min/max of the rows in each pixel column, and theta over its\n"
            "first 3 nutation periods from a sample at every step (the engine run again\n"
            "over them). When the plot cannot be drawn (no gnuplot) the\n"
            "command says so and exits 1; its other outputs are still written. gnuplot may\n"
            "draw for at most S s (--plot-timeout; default 30 s plus 30 s per million\n"
            "numbers it reads), then it is stopped and the command exits 1.\n"
            "With --json or --plot and no --csv, no CSV is written.\n"
            "An output that is the scene file or the other output is refused (exit 2).\n"
            "\n"
            "engines:\n");
    cli_print_engines(f);
}

typedef struct run_ctx {
    cli_out *out; /* the CSV (NULL: none, with --json only) */
    const emg_scene *scene;
    double *prev_euler;                    /* 3 per gyro */
    emg_run_drift *drift;                  /* per gyro: the invariants' drift over the rows */
    emg_state *last;                       /* per gyro: the state of the last row */
    double t_last;                         /* s */
    long every;                            /* steps between rows */
    long steps;                            /* the last step (always a row) */
    plot_env *env, *zoom;                  /* --plot: the envelopes of |w|, theta, psi per gyro (NULL: no plot) */
    double *vals;                          /* [4 * gyro_count]: one row of the envelopes */
    double lo[3], hi[3], zlo, zhi, t_zoom; /* the panels' data ranges */
} run_ctx;

/* Called at every sampled step (the scene's sampling interval dividing
 * `every`): psi and phi are unwrapped sample by sample (so they stay
 * continuous however sparse the rows), a row is written every `every`
 * steps and at the last. */
static int on_row(void *ctx_, long step, double t, const emg_state *states, int gyro_count, emg_error *err)
{
    run_ctx *ctx = ctx_;
    for (int g = 0; g < gyro_count; ++g) emg_run_euler_unwrapped(&states[g], &ctx->prev_euler[3 * g]);
    if (step % ctx->every != 0 && step != ctx->steps) return 0;
    for (int g = 0; g < gyro_count; ++g) {
        double *e = &ctx->prev_euler[3 * g];
        emg_invariants inv;
        emg_invariants_eval(&ctx->scene->gyros[g].model, &states[g], &inv);
        emg_run_drift_add(&ctx->drift[g], &inv);
        ctx->last[g] = states[g];
        ctx->t_last = t;
        if (ctx->env) {
            double *v = &ctx->vals[4 * g];
            emg_run_series_values(&states[g], e, NULL, v);
            for (int q = 0; q < 3; ++q) {
                ctx->lo[q] = fmin(ctx->lo[q], v[q]);
                ctx->hi[q] = fmax(ctx->hi[q], v[q]);
            }
            if (t <= ctx->t_zoom) {
                ctx->zlo = fmin(ctx->zlo, v[1]);
                ctx->zhi = fmax(ctx->zhi, v[1]);
            }
        }
        const double *w = states[g].w_body;
        if (ctx->out &&
            fprintf(ctx->out->f, "%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, g, w[0], w[1],
                    w[2], e[0], e[1], e[2], inv.energy, inv.axial_momentum, inv.p_psi) < 0) {
            cli_out_write_failed(ctx->out, errno);
            emg_fail(err, EMG_ERR_IO, "csv", "cannot write %s at t = %.17g s", cli_out_name(ctx->out), t);
            return 1;
        }
    }
    if (ctx->env) {
        plot_env_add(ctx->env, t, ctx->vals);
        plot_env_add(ctx->zoom, t, ctx->vals);
    }
    return 0;
}

/* A JSON array of n numbers (%.17g). */
static void json_array(cJSON *obj, const char *key, const double *v, int n)
{
    cJSON *a = cJSON_AddArrayToObject(obj, key);
    for (int i = 0; i < n; ++i) {
        char text[32];
        snprintf(text, sizeof text, "%.17g", v[i]);
        cJSON_AddItemToArray(a, isfinite(v[i]) ? cJSON_CreateRaw(text) : cJSON_CreateNull());
    }
}

/* The --json summary of a run that completed. */
static cJSON *run_summary(const run_ctx *ctx, const emg_engine *engine, double dt, const emg_run_info *info)
{
    const emg_scene *scene = ctx->scene;
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "command", "run");
    cJSON_AddStringToObject(root, "scene", scene->name);
    cJSON_AddStringToObject(root, "engine", engine->name);
    cli_json_number(root, "gyros", scene->gyro_count);
    cli_json_number(root, "dt", dt);
    cli_json_number(root, "t_end", ctx->t_last);
    cli_json_number(root, "steps", (double)info->steps_done);
    cli_json_number(root, "every", (double)ctx->every);
    cli_json_number(root, "wall_time", info->wall_s);
    cli_json_number(root, "wall_time_per_step", info->steps_done > 0 ? info->wall_s / (double)info->steps_done : 0.0);
    if (info->warning[0]) cJSON_AddStringToObject(root, "warning", info->warning);
    cJSON *arr = cJSON_AddArrayToObject(root, "final");
    for (int g = 0; g < scene->gyro_count; ++g) {
        const emg_state *s = &ctx->last[g];
        const emg_invariants *drift = &ctx->drift[g].max;
        cJSON *o = cJSON_CreateObject();
        cli_json_number(o, "gyro", g);
        cli_json_number(o, "t", ctx->t_last);
        json_array(o, "q", s->q, 4);
        json_array(o, "w_body", s->w_body, 3);
        json_array(o, "euler", &ctx->prev_euler[3 * g], 3);
        emg_invariants inv;
        emg_invariants_eval(&scene->gyros[g].model, s, &inv);
        cJSON *iv = cJSON_AddObjectToObject(o, "invariants");
        cli_json_number(iv, "energy", inv.energy);
        cli_json_number(iv, "axial_momentum", inv.axial_momentum);
        cli_json_number(iv, "p_psi", inv.p_psi);
        cJSON *d = cJSON_AddObjectToObject(o, "max_drift");
        cli_json_number(d, "energy", drift->energy);
        cli_json_number(d, "axial_momentum", drift->axial_momentum);
        cli_json_number(d, "p_psi", drift->p_psi);
        cJSON_AddItemToArray(arr, o);
    }
    return root;
}

/* The command line of run. */
typedef struct run_args {
    const char *scene_path, *engine_name, *csv_path, *json_path, *plot_path;
    double plot_timeout; /* s; 0: plot_timeout_default */
    cli_step_opts step;
} run_args;

/* Parse run's command line into *a. Returns -1 (go on), or the exit status:
 * CLI_EXIT_OK after --help, CLI_EXIT_USAGE after an error (said on stderr). */
static int run_parse(int argc, char **argv, run_args *a)
{
    *a = (run_args){.engine_name = "rk4"};
    for (int i = 1; i < argc;) {
        const char *v;
        int r;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            run_help(stdout);
            return CLI_EXIT_OK;
        }
        if ((r = cli_take_value(argc, argv, &i, "--engine", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            a->engine_name = v;
        } else if ((r = cli_take_step_option(argc, argv, &i, &a->step))) {
            if (r < 0) return CLI_EXIT_USAGE;
        } else if ((r = cli_take_value(argc, argv, &i, "--csv", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            a->csv_path = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--json", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            a->json_path = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--plot", &v))) {
            if (r < 0 || cli_check_plot_path("run", v) != 0) return CLI_EXIT_USAGE;
            a->plot_path = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--plot-timeout", &v))) {
            if (r < 0 || cli_parse_positive("--plot-timeout", v, 0, &a->plot_timeout)) return CLI_EXIT_USAGE;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "emgyro run: unknown option \"%s\" (see emgyro run --help)\n", argv[i]);
            return CLI_EXIT_USAGE;
        } else if (!a->scene_path) {
            a->scene_path = cli_find_scene(argv[i++]);
        } else {
            fprintf(stderr, "emgyro run: one scene only (got \"%s\" and \"%s\")\n", a->scene_path, argv[i]);
            return CLI_EXIT_USAGE;
        }
    }
    if (a->plot_path && plot_path_refused("emgyro run", "--plot", a->plot_path) != 0) return CLI_EXIT_USAGE;
    if (!a->scene_path) {
        fprintf(stderr, "emgyro run: no scene file given (usage: emgyro run SCENE ...; see --help)\n");
        return CLI_EXIT_USAGE;
    }
    return -1;
}

/* A run set up: its engine, scene, steps and open outputs. */
typedef struct run_plan {
    const emg_engine *engine;
    emg_scene scene;
    double dt, t_end; /* s */
    long steps, every;
    int want_csv; /* a CSV is written (with --json or --plot only, none) */
    cli_out out, json_out;
} run_plan;

/* Check the outputs of `a` against each other and the scene, then open
 * them (an unwritable one fails before any work). Returns CLI_EXIT_OK or
 * the exit status (said on stderr; nothing left open). */
static int run_open_outputs(const run_args *a, run_plan *p)
{
    /* with --json or --plot only, no CSV; both on standard output would mix */
    p->want_csv = a->csv_path || (!a->json_path && !a->plot_path);
    int csv_stdout = p->want_csv && (!a->csv_path || strcmp(a->csv_path, "-") == 0);
    if (a->json_path && csv_stdout && strcmp(a->json_path, "-") == 0) {
        fprintf(stderr,
                "emgyro run: the CSV and the --json summary cannot both go to standard output (give "
                "--csv FILE, or --json FILE)\n");
        return CLI_EXIT_USAGE;
    }
    const char *inputs[] = {a->scene_path}, *outputs[] = {p->want_csv ? a->csv_path : NULL, a->json_path, a->plot_path};
    if (cli_out_check_distinct("run", inputs, 1, outputs, 3) != 0 || cli_out_check_stdout("run", a->plot_path, 1) != 0)
        return CLI_EXIT_USAGE;
    if ((p->want_csv && cli_out_open(&p->out, a->csv_path) != 0) ||
        (a->json_path && cli_out_open(&p->json_out, a->json_path) != 0) ||
        (a->plot_path && cli_out_probe(a->plot_path) != 0)) {
        cli_out_abort(&p->out);
        cli_out_abort(&p->json_out);
        return CLI_EXIT_FAILURE;
    }
    return CLI_EXIT_OK;
}

/* Find the engine, load the scene, resolve the steps and open the outputs.
 * Returns CLI_EXIT_OK (p filled: free its scene) or the exit status (p
 * holds nothing). */
static int run_plan_init(const run_args *a, run_plan *p)
{
    memset(p, 0, sizeof *p);
    p->engine = emg_engine_find(a->engine_name);
    if (!p->engine) {
        fprintf(stderr, "emgyro run: --engine: unknown engine \"%s\"; the engines built in are:\n", a->engine_name);
        cli_print_engines(stderr);
        return CLI_EXIT_USAGE;
    }
    if (cli_load_scene(a->scene_path, &p->scene) != 0) return CLI_EXIT_USAGE;
    int rc = CLI_EXIT_USAGE;
    if (cli_resolve_steps("run", &p->scene, &a->step, 1.0, &p->dt, &p->steps, &p->t_end, &p->every) == 0 &&
        cli_check_setup_work("run", &p->scene, &p->engine, 1, 1, (double)p->steps * p->scene.gyro_count) == 0)
        rc = run_open_outputs(a, p);
    if (rc != CLI_EXIT_OK) emg_scene_free(&p->scene);
    return rc;
}

/* The per-gyro storage of a run's context (3 angles, a drift, a state per
 * gyro), the plot's envelopes when `plot_path`. Returns 0, or -1 out of
 * memory (said on stderr; run_ctx_free frees what was made). */
static int run_ctx_init(run_ctx *ctx, run_plan *p, const char *plot_path, plot_env *env, plot_env *zoom, char *zoom_why,
                        size_t zoom_why_cap)
{
    const emg_scene *scene = &p->scene;
    int G = scene->gyro_count;
    *ctx = (run_ctx){.out = p->want_csv ? &p->out : NULL,
                     .scene = scene,
                     .prev_euler = malloc(3 * sizeof(double) * (size_t)G),
                     .drift = calloc((size_t)G, sizeof(emg_run_drift)),
                     .last = malloc((size_t)G * sizeof(emg_state)),
                     .every = p->every,
                     .steps = p->steps,
                     .lo = {INFINITY, INFINITY, INFINITY},
                     .hi = {-INFINITY, -INFINITY, -INFINITY},
                     .zlo = INFINITY,
                     .zhi = -INFINITY};
    if (plot_path) {
        double t_run = (double)p->steps * p->dt;
        plot_zoom_window(&scene->gyros[0].model, &scene->gyros[0].state0, t_run, &ctx->t_zoom, zoom_why, zoom_why_cap);
        ctx->vals = malloc(4 * sizeof(double) * (size_t)G);
        if (!ctx->vals || plot_env_init(env, 800, 4 * G, 0.0, t_run) != 0 ||
            plot_env_init(zoom, 800, 4 * G, 0.0, ctx->t_zoom) != 0) {
            fprintf(stderr, "emgyro run: out of memory for the plot\n");
            return -1;
        }
        ctx->env = env;
        ctx->zoom = zoom;
    }
    if (!ctx->prev_euler || !ctx->drift || !ctx->last) {
        fprintf(stderr, "emgyro run: out of memory for %d gyros\n", G);
        return -1;
    }
    for (int g = 0; g < G; ++g) memcpy(&ctx->prev_euler[3 * g], scene->gyros[g].euler0, 3 * sizeof(double));
    return 0;
}

static void run_ctx_free(run_ctx *ctx)
{
    free(ctx->prev_euler);
    free(ctx->drift);
    free(ctx->last);
    free(ctx->vals);
}

/* Run the engine over the plan with the rows written by on_row. The engine
 * is read (its states checked, psi and phi unwrapped) every `sample` steps,
 * the scene's sampling interval that divides the row interval:
 * gcd(every, output_every), as compare samples. */
static emg_status run_steps(run_plan *p, run_ctx *ctx, emg_run_info *info, emg_error *err)
{
    if (ctx->out && fprintf(p->out.f, "t,gyro,wx,wy,wz,psi,theta,phi,energy,axial_momentum,p_psi\n") < 0)
        cli_out_write_failed(&p->out, errno);
    cli_run_progress progress;
    cli_run_progress_init(&progress, 0);
    char label[64];
    snprintf(label, sizeof label, "run %s", p->engine->name);
    progress.hooks.begin(progress.hooks.ctx, label);
    long sample = p->every, other = p->scene.output_every > 0 ? p->scene.output_every : 1;
    while (other != 0) {
        long r = sample % other;
        sample = other;
        other = r;
    }
    emg_status st = emg_run_engine(p->engine, &p->scene, p->dt, p->steps, sample, on_row, ctx, &progress.hooks, info,
                                   err);
    progress.hooks.end(progress.hooks.ctx);
    return st;
}

/* Write the --json summary of a run that completed. Returns CLI_EXIT_OK or
 * CLI_EXIT_FAILURE (said on stderr). */
static int run_write_summary(run_plan *p, const run_ctx *ctx, const emg_run_info *info)
{
    int rc = CLI_EXIT_OK;
    cJSON *root = run_summary(ctx, p->engine, p->dt, info);
    char *text = root ? cJSON_Print(root) : NULL;
    if (!text) {
        fprintf(stderr, "emgyro run: out of memory for the --json summary\n");
        rc = CLI_EXIT_FAILURE;
    } else if (fprintf(p->json_out.f, "%s\n", text) < 0) {
        cli_out_write_failed(&p->json_out, errno);
    }
    cJSON_free(text);
    cJSON_Delete(root);
    if (rc == CLI_EXIT_OK && cli_out_commit(&p->json_out) != 0) rc = CLI_EXIT_FAILURE;
    return rc;
}

/* Draw run --plot from the envelopes. Returns CLI_EXIT_OK, or
 * CLI_EXIT_FAILURE when it was not drawn (the other outputs stay). */
static int run_draw(const run_args *a, const run_plan *p, const run_ctx *ctx, const char *zoom_why)
{
    const char *names[1] = {p->engine->name};
    int G = p->scene.gyro_count;
    plot_desc d = plot_desc_default();
    d.scene_name = p->scene.name;
    d.dt = p->dt;
    d.t_end = (double)p->steps * p->dt;
    d.t_zoom = ctx->t_zoom;
    d.zoom_why = zoom_why;
    d.gyro_count = G;
    d.gyro_shown = G < 4 ? G : 4;
    d.series_count = 1;
    d.names = names;
    d.zoom_lo = ctx->zlo;
    d.zoom_hi = ctx->zhi;
    d.no_reference = 1;
    memcpy(d.lo, ctx->lo, sizeof d.lo);
    memcpy(d.hi, ctx->hi, sizeof d.hi);
    /* the zoom from every step of its window (the rows' samples when that fails) */
    plot_run_zoom(p->engine, &p->scene, p->dt, ctx->zoom, &d.zoom_lo, &d.zoom_hi);
    return plot_render(a->plot_path, &d, ctx->env, ctx->zoom, a->plot_timeout) != 0 ? CLI_EXIT_FAILURE : CLI_EXIT_OK;
}

/* Say how a run ended and write what it leaves: the CSV committed, the
 * summary, the plot. Returns the command's exit status. */
static int run_finish(const run_args *a, run_plan *p, const run_ctx *ctx, emg_status st, const emg_run_info *info,
                      const emg_error *err, const char *zoom_why)
{
    const char *name = p->engine->name;
    if (p->out.write_errno) {
        /* the output failed, not the engine: blame it, with the system's reason */
        fprintf(stderr, "emgyro run: cannot write %s: %s (stopped at t = %.17g s)\n", cli_out_name(&p->out),
                strerror(p->out.write_errno), (double)info->steps_done * p->dt);
        return CLI_EXIT_FAILURE;
    }
    if (st != EMG_OK) {
        if (!info->created)
            fprintf(stderr, "emgyro run: engine %s cannot run %s: %s\n", name, a->scene_path, err->message);
        else
            fprintf(stderr, "emgyro run: engine %s failed after %ld steps (t = %.17g s): %s\n", name, info->steps_done,
                    (double)info->steps_done * p->dt, err->message);
        /* the engine's warning often says why it failed (a step too large) */
        if (info->warning[0]) fprintf(stderr, "emgyro run: warning from %s: %s\n", name, info->warning);
        return CLI_EXIT_FAILURE;
    }
    if (info->warning[0]) fprintf(stderr, "emgyro run: warning from %s: %s\n", name, info->warning);
    int rc = CLI_EXIT_OK;
    if (p->want_csv && cli_out_commit(&p->out) != 0) rc = CLI_EXIT_FAILURE;
    if (rc == CLI_EXIT_OK && a->json_path) rc = run_write_summary(p, ctx, info);
    /* a plot asked for and not drawn is a failure (exit 1); the other outputs stay */
    if (rc == CLI_EXIT_OK && a->plot_path) rc = run_draw(a, p, ctx, zoom_why);
    return rc;
}

int cli_cmd_run(int argc, char **argv)
{
    run_args a;
    int rc = run_parse(argc, argv, &a);
    if (rc >= 0) return rc;
    run_plan p;
    rc = run_plan_init(&a, &p);
    if (rc != CLI_EXIT_OK) return rc;
    run_ctx ctx;
    plot_env env, zoom;
    memset(&env, 0, sizeof env);
    memset(&zoom, 0, sizeof zoom);
    char zoom_why[96] = "";
    if (run_ctx_init(&ctx, &p, a.plot_path, &env, &zoom, zoom_why, sizeof zoom_why) != 0) {
        rc = CLI_EXIT_FAILURE;
    } else {
        emg_run_info info;
        emg_error err;
        emg_status st = run_steps(&p, &ctx, &info, &err);
        rc = run_finish(&a, &p, &ctx, st, &info, &err, zoom_why);
    }
    cli_out_abort(&p.out);
    cli_out_abort(&p.json_out);
    run_ctx_free(&ctx);
    plot_env_free(&env);
    plot_env_free(&zoom);
    emg_scene_free(&p.scene);
    return rc;
}
