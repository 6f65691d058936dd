/* emgyro converge: each engine's errors at H, H/2, ... against one
 * reference and the observed orders, through the run layer. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "compare.h"

static void converge_help(FILE *f)
{
    fprintf(f,
            "usage: emgyro converge SCENE [--engines LIST] [--dt H] [--levels K] [--t-end T]\n"
            "                       [--every N] [--json] [--ref-tol TOL] [--ref-max-halvings M]\n"
            "                       [--ref dop853|rk4] [--jobs N] [--strict]\n"
            "\n"
            "Run every engine of LIST (default: all) on SCENE at steps H, H/2, ..., H/2^(K-1)\n"
            "(H default: the scene's dt; K default 4, 2 to 12) to T (default: the scene's\n"
            "t_end), sampled at the same instants (every N steps of H), and measure each\n"
            "against one reference at the same instants (--ref, below; the rk4 reference is\n"
            "refined from H/2^K). Per engine and step: the maximum axis error (the angle\n"
            "between the world-frame symmetry axes) [rad] and body w error [rad/s], and the\n"
            "observed order log2(e(h)/e(h/2)) of each. Choose H so that the finest errors\n"
            "stay well above the reference's estimated error (printed), or the last orders\n"
            "measure the reference.\n"
            "\n"
            "An engine whose errors do not move with h is flagged h-independent (JSON\n"
            "\"h_independent\"); one whose last two axis orders differ by more than 0.5, or\n"
            "whose last order is more than 0.5 from every whole number >= 1, is flagged as\n"
            "not yet in its asymptotic regime (\"not_asymptotic\": its orders are not its order\n"
            "of convergence; use smaller steps). --json prints one JSON document.\n"
            "\n"
            "A level that fails (an engine blowing up at h) is marked FAILED (JSON: the\n"
            "level's \"status\": \"failed\" and \"reason\") and the halved steps still run:\n"
            "an order is observed between every two successive levels that ran\n"
            "(\"has_order\"). The exit status is 0 when at least one engine gave an order\n"
            "(1 with --strict if any engine failed at some level or was unavailable), 1\n"
            "when none did.\n"
            "\n");
    cmp_help_common(f);
    fprintf(f, "\nengines:\n");
    cli_print_engines(f);
}

static cJSON *converge_json(const emg_scene *scene, const emg_convergence *cv, double H, double t_end)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "command", "converge");
    cJSON_AddStringToObject(root, "scene", scene->name);
    cli_json_number(root, "dt", H);
    cli_json_number(root, "t_end", t_end);
    cli_json_number(root, "levels", cv->level_count);
    cmp_json_reference(root, &cv->ref);
    cJSON *arr = cJSON_AddArrayToObject(root, "engines");
    for (int r = 0; r < cv->row_count; ++r) {
        const emg_converge_row *row = &cv->rows[r];
        cJSON *ej = cJSON_CreateObject();
        cJSON_AddStringToObject(ej, "engine", row->engine->name);
        cJSON *lv = cJSON_AddArrayToObject(ej, "levels");
        for (int j = 0; j < row->levels_done; ++j) {
            const emg_converge_level *l = &row->levels[j];
            cJSON *o = cJSON_CreateObject();
            cli_json_number(o, "h", l->h);
            cli_json_number(o, "err_axis_world", l->err_axis);
            cli_json_number(o, "err_w_body", l->err_w_body);
            cli_json_number(o, "order_axis_world", l->order_axis); /* null at the first level */
            cli_json_number(o, "order_w_body", l->order_w_body);
            cli_json_number(o, "steps", (double)l->steps);
            cli_json_number(o, "wall_time_per_step", l->wall_per_step_s);
            cJSON_AddStringToObject(o, "status", l->failed ? "failed" : "ok");
            if (l->failed) cJSON_AddStringToObject(o, "reason", l->reason);
            cJSON_AddItemToArray(lv, o);
        }
        if (strcmp(row->status, "ok") != 0) cJSON_AddStringToObject(ej, "reason", row->reason);
        cJSON_AddBoolToObject(ej, "has_order", row->has_order);
        cJSON_AddBoolToObject(ej, "h_independent", row->h_independent);
        cJSON_AddBoolToObject(ej, "not_asymptotic", row->not_asymptotic);
        cJSON_AddStringToObject(ej, "status", row->status);
        cJSON_AddItemToArray(arr, ej);
    }
    return root;
}

static void converge_table(const emg_scene *scene, const emg_convergence *cv, double H, double t_end)
{
    char a[32], b[32];
    printf("scene %s: %d gyro%s, H = %s s, t_end = %s s, %d levels H ... H/%ld\n", scene->name, scene->gyro_count,
           scene->gyro_count == 1 ? "" : "s", emg_run_fmt_shortest(H, a), emg_run_fmt_shortest(t_end, b),
           cv->level_count, 1L << (cv->level_count - 1));
    cmp_print_reference(&cv->ref, H);
    const char *names[EMG_COMPARE_MAX_ENGINES];
    for (int r = 0; r < cv->row_count; ++r) names[r] = cv->rows[r].engine->name;
    int w = cmp_name_width(names, cv->row_count);
    printf("%-*s %-23s %-23s %-8s %-23s %-8s %-10s %s\n", w, "engine", "h[s]", "err_axis_world[rad]", "order",
           "err_w_body[rad/s]", "order", "steps", "wall_s/step");
    for (int r = 0; r < cv->row_count; ++r) {
        const emg_converge_row *row = &cv->rows[r];
        const char *name = row->engine->name;
        for (int j = 0; j < row->levels_done; ++j) {
            const emg_converge_level *l = &row->levels[j];
            if (l->failed) {
                printf("%-*s %-23s FAILED: %s\n", w, name, emg_run_fmt_shortest(l->h, a), l->reason);
                continue;
            }
            char so[32] = "-", sw[32] = "-", c[32];
            if (!isnan(l->order_axis)) {
                snprintf(so, sizeof so, "%.3f", l->order_axis);
                snprintf(sw, sizeof sw, "%.3f", l->order_w_body);
            }
            printf("%-*s %-23s %-23s %-8s ", w, name, emg_run_fmt_shortest(l->h, a),
                   emg_run_fmt_shortest(l->err_axis, b), so);
            printf("%-23s %-8s %-10ld %.3g\n", emg_run_fmt_shortest(l->err_w_body, c), sw, l->steps,
                   l->wall_per_step_s);
        }
        if (strcmp(row->status, "unavailable") == 0)
            printf("%-*s %-23s unavailable: %s\n", w, name, emg_run_fmt_shortest(row->failed_h, a), row->reason);
        else if (strcmp(row->status, "ok") != 0)
            printf("%-*s first failure at h = %s s: %s%s\n", w, name, emg_run_fmt_shortest(row->failed_h, a),
                   row->reason, row->has_order ? "" : " (no two successive levels ran: no order)");
        if (row->h_independent)
            printf("%-*s the error does not depend on h (|order| < 0.05): no order of convergence to observe\n", w,
                   name);
        if (row->not_asymptotic)
            printf("%-*s not yet in its asymptotic regime (the orders have not settled near a whole number): "
                   "these orders are not its order of convergence; try smaller steps\n",
                   w, name);
    }
}

int cli_cmd_converge(int argc, char **argv)
{
    cmp_opts o;
    int p = cmp_parse(argc, argv, 1, &o, converge_help);
    if (p != 0) return p > 0 ? CLI_EXIT_OK : CLI_EXIT_USAGE;
    emg_scene scene;
    if (cli_load_scene(o.scene_path, &scene) != 0) return CLI_EXIT_USAGE;
    const emg_engine *engines[EMG_COMPARE_MAX_ENGINES];
    int ne = cli_parse_engines(o.engines, engines, EMG_COMPARE_MAX_ENGINES);
    int K = (int)o.levels;
    double H, t_end;
    long steps, every;
    if (ne < 0 || cli_resolve_steps("converge", &scene, &o.step, ldexp(1.0, K - 1), &H, &steps, &t_end, &every) != 0 ||
        cli_check_setup_work("converge", &scene, engines, ne, K,
                             (double)steps * (ldexp(1.0, K) - 1.0) * scene.gyro_count * ne) != 0) {
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    int kmax = (int)o.ref_max_halvings;
    if (kmax < K + 1) kmax = K + 1;
    cli_run_progress progress;
    cli_run_progress_init(&progress, o.json);
    emg_compare_opts co = cmp_run_opts(&o, H, steps, every, K, kmax, &progress.hooks);
    emg_error err;
    if (emg_converge_check(&scene, ne, K, &co, &err) != EMG_OK) {
        fprintf(stderr, "emgyro converge: %s\n", err.message);
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    emg_convergence cv;
    if (emg_converge(&scene, engines, ne, K, &co, &cv, &err) != EMG_OK) {
        fprintf(stderr, "emgyro converge: the %s reference failed: %s\n", emg_reference_kind_name(o.ref_kind),
                err.message);
        emg_scene_free(&scene);
        return CLI_EXIT_FAILURE;
    }
    int rc = CLI_EXIT_OK;
    if (o.json) {
        if (cmp_print_json(converge_json(&scene, &cv, H, t_end)) != 0) rc = CLI_EXIT_FAILURE;
    } else {
        converge_table(&scene, &cv, H, t_end);
    }
    /* a study that ran is a result (failed levels marked); no order at all is a failed run */
    int ordered = 0, failed = 0;
    for (int r = 0; r < cv.row_count; ++r) {
        ordered += cv.rows[r].has_order;
        failed += strcmp(cv.rows[r].status, "ok") != 0;
    }
    if (ordered == 0) {
        fprintf(stderr,
                "emgyro converge: no engine gave an order (each failed or was unavailable at all but at most one "
                "level of each pair H/2^j, H/2^(j+1))\n");
        rc = CLI_EXIT_FAILURE;
    } else if (o.strict && failed > 0) {
        fprintf(stderr, "emgyro converge: --strict: %d of %d engines failed at some level or were unavailable\n",
                failed, cv.row_count);
        rc = CLI_EXIT_FAILURE;
    }
    emg_convergence_free(&cv);
    emg_scene_free(&scene);
    return rc;
}
