/* emgyro run: one engine over a scene, CSV of every gyro's state. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static void run_help(FILE *f)
{
    fprintf(f,
            "usage: emgyro run SCENE [--engine E] [--dt H] [--t-end T] [--every N] [--csv FILE]\n"
            "\n"
            "Integrate SCENE (a JSON scene file) with engine E (default rk4) at step H s\n"
            "(default: the scene's dt) to time T s (default: the scene's t_end; the run takes\n"
            "round(T/H) steps), and write a CSV row per gyro every N steps (default: the\n"
            "scene's output_every) and at the last step:\n"
            "\n"
            "  t,gyro,wx,wy,wz,psi,theta,phi,energy,axial_momentum,p_psi\n"
            "\n"
            "t [s]; w [rad/s] in body axes; z-x-z Euler angles [rad] with psi and phi\n"
            "continuous (unwrapped step by step, starting from the scene's angles); energy [J],\n"
            "axial momentum C wz and p_psi [kg m^2/s] as in PHYSICS.md section 4 (the\n"
            "core's emg_invariants_eval). Every number with %%.17g. FILE defaults to\n"
            "standard output; a file is written to a temporary name and renamed when\n"
            "complete, so a failed run leaves no partial file.\n"
            "\n"
            "engines:\n");
    cli_print_engines(f);
}

typedef struct run_ctx {
    cli_out *out;
    const emg_scene *scene;
    double *prev_euler; /* 3 per gyro */
    long every;         /* steps between rows */
    long steps;         /* the last step (always a row) */
} run_ctx;

/* Called at every step: psi and phi are unwrapped step by step (so they
 * stay continuous however sparse the rows), a row is written every
 * `every` steps and at the last. */
static int on_row(void *ctx_, long step, double t, const emg_state *states, int gyro_count, emg_error *err)
{
    run_ctx *ctx = ctx_;
    for (int g = 0; g < gyro_count; ++g) cli_euler_unwrapped(&states[g], &ctx->prev_euler[3 * g]);
    if (step % ctx->every != 0 && step != ctx->steps) return 0;
    for (int g = 0; g < gyro_count; ++g) {
        double *e = &ctx->prev_euler[3 * g];
        emg_invariants inv;
        emg_invariants_eval(&ctx->scene->gyros[g].model, &states[g], &inv);
        const double *w = states[g].w_body;
        if (fprintf(ctx->out->f, "%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, g, w[0], w[1], w[2],
                    e[0], e[1], e[2], inv.energy, inv.axial_momentum, inv.p_psi) < 0) {
            cli_out_write_failed(ctx->out, errno);
            emg_fail(err, EMG_ERR_IO, "csv", "cannot write %s at t = %.17g s", cli_out_name(ctx->out), t);
            return 1;
        }
    }
    return 0;
}

int cli_cmd_run(int argc, char **argv)
{
    const char *scene_path = NULL, *engine_name = "rk4", *csv_path = NULL;
    const char *dt_text = NULL, *t_end_text = NULL, *every_text = NULL;
    for (int i = 1; i < argc;) {
        const char *v;
        int r;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            run_help(stdout);
            return CLI_EXIT_OK;
        }
        if ((r = cli_take_value(argc, argv, &i, "--engine", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            engine_name = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--dt", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            dt_text = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--t-end", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            t_end_text = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--every", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            every_text = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--csv", &v))) {
            if (r < 0) return CLI_EXIT_USAGE;
            csv_path = v;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "emgyro run: unknown option \"%s\" (see emgyro run --help)\n", argv[i]);
            return CLI_EXIT_USAGE;
        } else if (!scene_path) {
            scene_path = argv[i++];
        } else {
            fprintf(stderr, "emgyro run: one scene only (got \"%s\" and \"%s\")\n", scene_path, argv[i]);
            return CLI_EXIT_USAGE;
        }
    }
    if (!scene_path) {
        fprintf(stderr, "emgyro run: no scene file given (usage: emgyro run SCENE ...; see --help)\n");
        return CLI_EXIT_USAGE;
    }
    const emg_engine *engine = emg_engine_find(engine_name);
    if (!engine) {
        fprintf(stderr, "emgyro run: --engine: unknown engine \"%s\"; the engines built in are:\n", engine_name);
        cli_print_engines(stderr);
        return CLI_EXIT_USAGE;
    }
    emg_scene scene;
    if (cli_load_scene(scene_path, &scene) != 0) return CLI_EXIT_USAGE;
    double dt = scene.dt, t_end = scene.t_end;
    long every = scene.output_every;
    if ((dt_text && cli_parse_positive("--dt", dt_text, 0, &dt)) ||
        (t_end_text && cli_parse_positive("--t-end", t_end_text, 0, &t_end)) ||
        (every_text && cli_parse_long("--every", every_text, 1, 1000000000L, &every))) {
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    if (dt > t_end) {
        fprintf(stderr, "emgyro run: the step dt = %.17g s is larger than t_end = %.17g s (allowed: dt <= t_end)\n", dt,
                t_end);
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    if (t_end / dt > 2e9) {
        fprintf(stderr, "emgyro run: --t-end / --dt = %.17g steps is too many (allowed: at most 2e9)\n", t_end / dt);
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    long steps = cli_steps_for(t_end, dt);

    const char *inputs[] = {scene_path}, *outputs[] = {csv_path};
    if (cli_out_check_distinct("run", inputs, 1, outputs, 1) != 0) {
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    cli_out out;
    if (cli_out_open(&out, csv_path) != 0) {
        emg_scene_free(&scene);
        return CLI_EXIT_FAILURE;
    }
    run_ctx ctx = {&out, &scene, malloc(3 * sizeof(double) * (size_t)scene.gyro_count), every, steps};
    if (!ctx.prev_euler) {
        fprintf(stderr, "emgyro run: out of memory\n");
        cli_out_abort(&out);
        emg_scene_free(&scene);
        return CLI_EXIT_FAILURE;
    }
    for (int g = 0; g < scene.gyro_count; ++g) memcpy(&ctx.prev_euler[3 * g], scene.gyros[g].euler0, 3 * sizeof(double));
    if (fprintf(out.f, "t,gyro,wx,wy,wz,psi,theta,phi,energy,axial_momentum,p_psi\n") < 0) cli_out_write_failed(&out, errno);
    cli_progress progress;
    char label[64];
    snprintf(label, sizeof label, "run %s", engine->name);
    cli_progress_start(&progress, label);
    cli_run_info info;
    emg_error err;
    emg_status st = cli_run_engine(engine, &scene, dt, steps, 1, on_row, &ctx, &progress, &info, &err);
    cli_progress_end(&progress);
    free(ctx.prev_euler);
    int rc = CLI_EXIT_OK;
    if (out.write_errno) {
        /* the output failed, not the engine: blame it, with the system's reason */
        fprintf(stderr, "emgyro run: cannot write %s: %s (stopped at t = %.17g s)\n", cli_out_name(&out),
                strerror(out.write_errno), (double)info.steps_done * dt);
        cli_out_abort(&out);
        rc = CLI_EXIT_FAILURE;
    } else if (st != EMG_OK) {
        if (!info.created)
            fprintf(stderr, "emgyro run: engine %s cannot run %s: %s\n", engine->name, scene_path, err.message);
        else
            fprintf(stderr, "emgyro run: engine %s failed after %ld steps (t = %.17g s): %s\n", engine->name,
                    info.steps_done, (double)info.steps_done * dt, err.message);
        cli_out_abort(&out);
        rc = CLI_EXIT_FAILURE;
    } else {
        if (info.warning[0]) fprintf(stderr, "emgyro run: warning from %s: %s\n", engine->name, info.warning);
        if (cli_out_commit(&out) != 0) rc = CLI_EXIT_FAILURE;
    }
    emg_scene_free(&scene);
    return rc;
}
