/* emgyro compare and emgyro (no arguments): engines against one reference
 * (DOP853, or RK4 halved with --ref rk4), through the run layer (emgyro/run.h). */
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "compare.h"
#include "plot.h"

static void compare_help(FILE *f)
{
    fprintf(f,
            "usage: emgyro compare SCENE [--engines LIST] [--dt H] [--t-end T] [--every N]\n"
            "                      [--plot FILE.png] [--json] [--ref-tol TOL] [--ref-max-halvings K]\n"
            "                      [--ref dop853|rk4] [--jobs N] [--plot-timeout S] [--strict]\n"
            "\n"
            "Run every engine of LIST (comma-separated; default: all built in) on SCENE at\n"
            "step H (default: the scene's dt) to T (default: the scene's t_end), sample the\n"
            "states every N steps (default: output_every), and compare them with a reference\n"
            "at the same instants (--ref, below; TOL default 1e-10, K default 10).\n"
            "\n"
            "A row per engine: the maximum over the samples of the axis error\n"
            "(err_axis_world, the angle between the world-frame symmetry axes), the errors in\n"
            "theta, psi (unwrapped) [rad], |w| and body w [rad/s]; the largest difference of\n"
            "each invariant (energy [J], C wz and p_psi [kg m^2/s]) from the reference's value\n"
            "at the same time (= its drift when the scene has no damping); steps; wall time\n"
            "per step [s]. Tables print each number in its shortest exact form; JSON and CSV\n"
            "use %%.17g. An engine that cannot run the scene (e.g. the averaged predictor\n"
            "refusing it) gets a row saying why, and one that fails (blows up) its errors up\n"
            "to the failure and why (JSON: \"status\" \"failed\" or \"unavailable\" and\n"
            "\"reason\"; the plot's CSV: its columns named ENGINE(failed).gG....). Exit 0 all\n"
            "the same; --strict: exit 1. --json prints one JSON document: per engine\n"
            "the errors merged over the gyros (max_error, max_invariant_drift) and per gyro\n"
            "(per_gyro[g]).\n"
            "\n"
            "--plot FILE.png draws |w|(t), theta(t), psi(t) for the reference and every\n"
            "engine with gnuplot (pngcairo) and writes the data to FILE.csv (columns per\n"
            "gyro: w_norm, theta, psi, err_axis = the axis error in rad); without gnuplot it\n"
            "says so, still writes the CSV and exits 1 (a plot asked for was not drawn).\n"
            "gnuplot may draw for at most S s (--plot-timeout; default 30 s plus 30 s per\n"
            "million numbers it reads), then it is stopped and the command exits 1.\n"
            "\n");
    cmp_help_common(f);
    fprintf(f, "\nengines:\n");
    cli_print_engines(f);
}

static void compare_json(const emg_scene *scene, const emg_comparison *cmp, double dt, double t_end, long every,
                         const char *note, cJSON *root)
{
    cJSON_AddStringToObject(root, "command", "compare");
    cJSON_AddStringToObject(root, "scene", scene->name);
    cli_json_number(root, "gyros", scene->gyro_count);
    cli_json_number(root, "dt", dt);
    cli_json_number(root, "t_end", t_end);
    cli_json_number(root, "scene_t_end", scene->t_end);
    cli_json_number(root, "every", (double)every);
    cli_json_number(root, "samples", (double)cmp->ref.tr.n);
    if (note) cJSON_AddStringToObject(root, "note", note);
    cmp_json_reference(root, &cmp->ref);
    cJSON *arr = cJSON_AddArrayToObject(root, "engines");
    for (int r = 0; r < cmp->row_count; ++r) {
        const emg_compare_row *row = &cmp->rows[r];
        cJSON *e = cJSON_CreateObject();
        cJSON_AddStringToObject(e, "engine", row->engine->name);
        cJSON_AddStringToObject(e, "status", row->ok ? "ok" : (row->created ? "failed" : "unavailable"));
        if (!row->ok) cJSON_AddStringToObject(e, "reason", row->reason);
        if (row->samples > 0) {
            cmp_json_errors(e, &row->errors);
            cJSON *pg = cJSON_AddArrayToObject(e, "per_gyro");
            for (int g = 0; g < scene->gyro_count; ++g) {
                cJSON *o = cJSON_CreateObject();
                cli_json_number(o, "gyro", g);
                cmp_json_errors(o, &row->per_gyro[g]);
                cJSON_AddItemToArray(pg, o);
            }
        }
        cli_json_number(e, "steps", (double)row->steps);
        cli_json_number(e, "wall_time_per_step", row->wall_per_step_s);
        if (row->warning[0]) cJSON_AddStringToObject(e, "warning", row->warning);
        cJSON_AddItemToArray(arr, e);
    }
}

static void compare_table(const emg_scene *scene, const emg_comparison *cmp, double dt, double t_end, long steps,
                          long every, const char *note)
{
    char a[32], b[32];
    printf("scene %s: %d gyro%s, dt = %s s, t_end = %s s, %ld steps, sampled every %ld steps (%ld samples)\n",
           scene->name, scene->gyro_count, scene->gyro_count == 1 ? "" : "s", emg_run_fmt_shortest(dt, a),
           emg_run_fmt_shortest(t_end, b), steps, every, cmp->ref.tr.n);
    if (note) printf("note: %s\n", note);
    cmp_print_reference(&cmp->ref, dt);
    printf("max over the run, against the reference; err_axis_world = angle between the symmetry axes; "
           "drift = max |I - I_ref| of each invariant\n");
    const char *names[EMG_COMPARE_MAX_ENGINES];
    for (int r = 0; r < cmp->row_count; ++r) names[r] = cmp->rows[r].engine->name;
    int w = cmp_name_width(names, cmp->row_count);
    int metric_count;
    const emg_metric *metrics = emg_metric_table(&metric_count);
    printf("%-*s", w, "engine");
    for (int k = 0; k < metric_count; ++k) printf(" %-23s", metrics[k].column);
    printf(" %-10s %s\n", "steps", "wall_s/step");
    for (int r = 0; r < cmp->row_count; ++r) {
        const emg_compare_row *row = &cmp->rows[r];
        if (!row->ok && row->samples <= 1) {
            printf("%-*s %s\n", w, row->engine->name, row->reason);
            if (row->warning[0]) printf("%-*s   warning: %s\n", w, "", row->warning);
            continue;
        }
        printf("%-*s", w, row->engine->name);
        for (int k = 0; k < metric_count; ++k)
            printf(" %-23s", emg_run_fmt_shortest(emg_metric_value(&metrics[k], &row->errors), a));
        printf(" %-10ld %.3g\n", row->steps, row->wall_per_step_s);
        if (!row->ok) printf("%-*s   (errors up to the failure) %s\n", w, "", row->reason);
        if (row->warning[0]) printf("%-*s   warning: %s\n", w, "", row->warning);
    }
}

/* Check the --plot paths of `o` and write the CSV's path beside the plot
 * into csv_path (cap bytes): the plot and its CSV may be neither the scene
 * nor each other, and must be writable. Returns CLI_EXIT_OK, or the exit
 * status of the refusal (said on stderr). */
static int compare_plot_paths(const cmp_opts *o, char *csv_path, size_t cap)
{
    if (plot_path_refused("emgyro compare", "--plot", o->plot) != 0) return CLI_EXIT_USAGE;
    plot_csv_path_for(o->plot, csv_path, cap);
    const char *inputs[] = {o->scene_path}, *outputs[] = {o->plot, csv_path};
    if (cli_out_check_distinct("compare", inputs, 1, outputs, 2) != 0 ||
        cli_out_check_stdout("compare", o->plot, 1) != 0)
        return CLI_EXIT_USAGE;
    if (cli_out_probe(o->plot) != 0 || cli_out_probe(csv_path) != 0) return CLI_EXIT_FAILURE;
    return CLI_EXIT_OK;
}

/* Draw the --plot of a comparison that ran (gnuplot started in `job`) and
 * write its CSV. Returns CLI_EXIT_OK, or CLI_EXIT_FAILURE when the CSV
 * could not be written or the plot was not drawn (docs/cli.md). */
static int compare_plot(const cmp_opts *o, const emg_scene *scene, const emg_comparison *cmp,
                        const emg_compare_opts *co, double t_end, const char *csv_path, plot_job *job)
{
    /* gnuplot draws (its own process) while the CSV is written */
    double t_phase = cli_profile_now();
    plot_values pv;
    int p = -1, csv_rc = -1;
    if (plot_values_compute(scene, cmp, co, &pv) == 0) {
        cli_profile("plot: values", t_phase);
        t_phase = cli_profile_now();
        p = plot_draw_start(o->plot, scene, cmp, co, &pv, t_end, job);
        cli_profile("plot: envelope, gnuplot drawing", t_phase);
        t_phase = cli_profile_now();
        csv_rc = plot_write_csv(csv_path, &pv);
        cli_profile("csv", t_phase);
    }
    plot_values_free(&pv);
    t_phase = cli_profile_now();
    if (csv_rc != 0) return CLI_EXIT_FAILURE;
    if (p == 0) p = plot_render_finish(job);
    cli_profile("plot: waited for gnuplot", t_phase);
    if (!o->json) {
        if (p == 0) printf("plot: %s (|w|, theta, psi against t), data: %s\n", o->plot, csv_path);
        else printf("plot: %s not drawn; wrote only %s\n", o->plot, csv_path);
    }
    return p == 0 ? CLI_EXIT_OK : CLI_EXIT_FAILURE; /* a plot asked for and not drawn is a failure */
}

/* Compare with options `o`; `scene` is owned by the caller. `note` (may be
 * NULL) is printed under the header. */
static int compare_scene(const emg_scene *scene, const cmp_opts *o, const char *note)
{
    const emg_engine *engines[EMG_COMPARE_MAX_ENGINES];
    int ne = cli_parse_engines(o->engines, engines, EMG_COMPARE_MAX_ENGINES);
    if (ne < 0) return CLI_EXIT_USAGE;
    double dt, t_end;
    long steps, every;
    if (cli_resolve_steps("compare", scene, &o->step, 1.0, &dt, &steps, &t_end, &every) != 0 ||
        cli_check_setup_work("compare", scene, engines, ne, 1, (double)steps * scene->gyro_count * ne) != 0)
        return CLI_EXIT_USAGE;
    cli_run_progress progress;
    cli_run_progress_init(&progress, o->json);
    emg_compare_opts co = cmp_run_opts(o, dt, steps, every, 1, (int)o->ref_max_halvings, &progress.hooks);
    emg_error err;
    if (emg_compare_check(scene, ne, &co, &err) != EMG_OK) {
        fprintf(stderr, "emgyro compare: %s\n", err.message);
        return CLI_EXIT_USAGE;
    }
    /* open the outputs first: an unwritable path fails before any work */
    char csv_path[4200] = "";
    int rc = o->plot ? compare_plot_paths(o, csv_path, sizeof csv_path) : CLI_EXIT_OK;
    if (rc != CLI_EXIT_OK) return rc;

    /* gnuplot starts now, its set-up beside the comparison */
    plot_job job;
    plot_job_init(&job);
    job.timeout_s = o->plot_timeout;
    if (o->plot) plot_gnuplot_start(&job);
    emg_comparison cmp;
    double t_phase = cli_profile_now();
    if (emg_compare(scene, engines, ne, &co, &cmp, &err) != EMG_OK) {
        plot_render_abort(&job);
        fprintf(stderr, "emgyro compare: the %s reference failed: %s\n", emg_reference_kind_name(o->ref_kind),
                err.message);
        return CLI_EXIT_FAILURE;
    }
    cli_profile("compare (reference and engines)", t_phase);
    t_phase = cli_profile_now();
    if (o->json) {
        cJSON *root = cJSON_CreateObject();
        compare_json(scene, &cmp, dt, t_end, every, note, root);
        if (cmp_print_json(root) != 0) rc = CLI_EXIT_FAILURE;
    } else {
        compare_table(scene, &cmp, dt, t_end, steps, every, note);
    }
    cli_profile("table", t_phase);
    if (o->plot && compare_plot(o, scene, &cmp, &co, t_end, csv_path, &job) != CLI_EXIT_OK) rc = CLI_EXIT_FAILURE;
    plot_render_abort(&job); /* after plot_render_finish: nothing left to do */
    /* a comparison that ran is a result (the failed rows are marked); --strict makes them a failure */
    int failed = 0;
    for (int r = 0; r < cmp.row_count; ++r) failed += !cmp.rows[r].ok;
    if (o->strict && failed > 0) {
        fprintf(stderr, "emgyro compare: --strict: %d of %d engines failed or were unavailable\n", failed,
                cmp.row_count);
        rc = CLI_EXIT_FAILURE;
    }
    emg_comparison_free(&cmp);
    return rc;
}

int cli_cmd_compare(int argc, char **argv)
{
    cmp_opts o;
    int p = cmp_parse(argc, argv, 0, &o, compare_help);
    if (p != 0) return p > 0 ? CLI_EXIT_OK : CLI_EXIT_USAGE;
    emg_scene scene;
    if (cli_load_scene(o.scene_path, &scene) != 0) return CLI_EXIT_USAGE;
    int rc = compare_scene(&scene, &o, NULL);
    emg_scene_free(&scene);
    return rc;
}

/* Default compare of `emgyro` with no arguments: the paper's Figure 3
 * scene over at most DEFAULT_T_END seconds (its full 300 s). */
#define DEFAULT_T_END 300.0

int cli_cmd_default(void)
{
    emg_scene scene;
    emg_error err;
    if (emg_scene_load_default(&scene, &err) != EMG_OK) {
        fprintf(stderr, "emgyro: the built-in scene does not load: %s\n", err.message);
        return CLI_EXIT_FAILURE;
    }
    cmp_opts o;
    cmp_opts_default(&o);
    o.plot = "emgyro-default.png";
    o.step.have_t_end = 1;
    o.step.t_end = DEFAULT_T_END < scene.t_end ? DEFAULT_T_END : scene.t_end;
    char note[512] = "";
    if (o.step.t_end < scene.t_end)
        snprintf(note, sizeof note,
                 "the built-in scene %s (the paper's Figure 3) compared over t = 0 to %g s of its %g s, to keep this "
                 "quick; the full run: emgyro compare scenes/paper-fig3.json --plot FILE.png",
                 scene.name, o.step.t_end, scene.t_end);
    printf("emgyro %s: no command given, running the default comparison (emgyro --help for the commands)\n",
           emg_version());
    int rc = compare_scene(&scene, &o, note[0] ? note : NULL);
    if (rc == CLI_EXIT_OK) printf("wrote emgyro-default.png and emgyro-default.csv in the current folder\n");
    emg_scene_free(&scene);
    return rc;
}
