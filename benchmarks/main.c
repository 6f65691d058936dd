/* emgyro_bench: every benchmark in one program.
 *
 *   emgyro_bench --out DIR [--smoke] [--parts core,ode,bullet,mujoco,precision,cli]
 *                [--reps N] [--max-gyros N] [--gyro-steps X] [--scenes DIR]
 *
 * Writes DIR/<part>.csv, DIR/summary.json (a flat object: every figure under its
 * dotted path, the median under the bare path, _min and _max beside it,
 * and the machine under machine.*) and DIR/summary.md (the README table).
 * Exit status 0, 1 if a part failed, 2 for a bad command line.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>
#include <cjson/cJSON.h>
#include "bench.h"

#ifndef EMGYRO_SCENES_DIR
#define EMGYRO_SCENES_DIR "scenes"
#endif
#ifndef EMGYRO_BENCH_COMPILER
#define EMGYRO_BENCH_COMPILER "unknown"
#endif
#ifndef EMGYRO_BENCH_FLAGS
#define EMGYRO_BENCH_FLAGS "unknown"
#endif
#ifndef EMGYRO_BENCH_CXX_FLAGS
#define EMGYRO_BENCH_CXX_FLAGS "unknown"
#endif
#ifndef EMGYRO_BENCH_CXX_COMPILER
#define EMGYRO_BENCH_CXX_COMPILER "unknown"
#endif
#ifndef EMGYRO_BENCH_BUILD_TYPE
#define EMGYRO_BENCH_BUILD_TYPE "unknown"
#endif

#ifndef EMGYRO_BENCH_HAVE_BULLET
int bench_bullet_run(bench_run *run)
{
    (void)run;
    printf("\n# bullet: skipped: the Bullet adapter (emgyro_bullet) is not built\n");
    return 0;
}
#endif

enum {
    PART_CORE = 1,
    PART_ODE = 2,
    PART_BULLET = 4,
    PART_PRECISION = 8,
    PART_MUJOCO = 16,
    PART_CLI = 32,
    PART_ALL = 63
};

static void usage(FILE *f)
{
    fprintf(
        f,
        "usage: emgyro_bench --out DIR [options]\n"
        "  --out DIR          folder for the CSV and JSON results (created if missing; its parent must exist)\n"
        "  --smoke            tiny sizes and one repetition: checks that every benchmark runs\n"
        "  --parts LIST       comma-separated subset of core,ode,bullet,mujoco,precision,cli (default: all)\n"
        "  --reps N           repetitions per figure after a warm-up, 1..1000 (default 15; smoke 1)\n"
        "  --max-gyros N      largest N of the sweeps N = 1, 10, ... (MuJoCo: at most 1000), 1..100000 (default 10000; smoke 10)\n"
        "  --gyros N          sweep this one N only, 1..100000 (for profiling)\n"
        "  --gyro-steps X     gyro-steps per repetition in the sweeps, 1..1e9 (default 20000; smoke 4)\n"
        "  --scenes DIR       folder with lagrange-top.json and lorentz-strong.json (default %s)\n",
        EMGYRO_SCENES_DIR);
}

static int parse_long(const char *opt, const char *text, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < lo || v > hi) {
        fprintf(stderr, "emgyro_bench: %s '%s' must be an integer in [%ld, %ld]\n", opt, text, lo, hi);
        return 0;
    }
    *out = v;
    return 1;
}

static int parse_parts(const char *text, int *parts)
{
    *parts = 0;
    char buf[256];
    if (strlen(text) >= sizeof buf) {
        fprintf(stderr, "emgyro_bench: --parts '%s' is too long\n", text);
        return 0;
    }
    strcpy(buf, text);
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (strcmp(tok, "core") == 0) *parts |= PART_CORE;
        else if (strcmp(tok, "ode") == 0) *parts |= PART_ODE;
        else if (strcmp(tok, "bullet") == 0) *parts |= PART_BULLET;
        else if (strcmp(tok, "precision") == 0) *parts |= PART_PRECISION;
        else if (strcmp(tok, "mujoco") == 0) *parts |= PART_MUJOCO;
        else if (strcmp(tok, "cli") == 0) *parts |= PART_CLI;
        else {
            fprintf(stderr,
                    "emgyro_bench: --parts: unknown part '%s' (allowed: core, ode, bullet, mujoco, "
                    "precision, cli)\n",
                    tok);
            return 0;
        }
    }
    if (!*parts) {
        fprintf(stderr,
                "emgyro_bench: --parts '%s' names no part (allowed: core, ode, bullet, mujoco, "
                "precision, cli)\n",
                text);
        return 0;
    }
    return 1;
}

static void read_cpu_model(char *out, size_t size)
{
    snprintf(out, size, "unknown");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f) return;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) == 0) {
            char *colon = strchr(line, ':');
            if (colon) {
                colon++;
                while (*colon == ' ' || *colon == '\t') colon++;
                colon[strcspn(colon, "\n")] = 0;
                snprintf(out, size, "%s", colon);
            }
            break;
        }
    }
    fclose(f);
}

static double read_loadavg(void)
{
    double load = -1.0;
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf", &load) != 1) load = -1.0;
        fclose(f);
    }
    return load;
}

/* Median cost of one bench_now_ns call [ns]. */
static double timer_cost(void)
{
    double v[9];
    for (int r = 0; r < 9; ++r) {
        const int calls = 20000;
        volatile double sink = 0.0;
        double t0 = bench_now_ns();
        for (int i = 0; i < calls; ++i) sink += bench_now_ns();
        double t1 = bench_now_ns();
        (void)sink;
        v[r] = (t1 - t0) / calls;
    }
    return bench_stats_of(v, 9).median;
}

static void put_machine(bench_run *run)
{
    char cpu[256], text[512];
    read_cpu_model(cpu, sizeof cpu);
    bench_put_str(run, "machine.cpu", cpu);
    bench_put(run, "machine.cores_online", (double)sysconf(_SC_NPROCESSORS_ONLN));
    struct utsname u;
    if (uname(&u) == 0) {
        snprintf(text, sizeof text, "%s %s %s", u.sysname, u.release, u.machine);
        bench_put_str(run, "machine.kernel", text);
    }
    bench_put_str(run, "machine.compiler", EMGYRO_BENCH_COMPILER);
#ifdef __VERSION__
    bench_put_str(run, "machine.compiler_version", __VERSION__);
#endif
    bench_put_str(run, "machine.flags", EMGYRO_BENCH_FLAGS);
    bench_put_str(run, "machine.cxx_compiler", EMGYRO_BENCH_CXX_COMPILER);
    bench_put_str(run, "machine.cxx_flags", EMGYRO_BENCH_CXX_FLAGS);
    bench_put_str(run, "machine.build_type", EMGYRO_BENCH_BUILD_TYPE);
    bench_put_str(run, "machine.emgyro_version", emg_version());
    time_t now = time(NULL);
    struct tm tm_utc;
    gmtime_r(&now, &tm_utc);
    strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm_utc);
    bench_put_str(run, "machine.date_utc", text);
    bench_put(run, "machine.loadavg_1min_start", read_loadavg());
    bench_put(run, "machine.timer_ns", run->timer_ns);
    bench_put(run, "machine.alloc_hook", bench_alloc_now().active ? 1.0 : 0.0);
    bench_put(run, "config.smoke", run->config->smoke);
    bench_put(run, "config.reps", run->config->reps);
    bench_put(run, "config.min_gyros", run->config->min_gyros);
    bench_put(run, "config.max_gyros", run->config->max_gyros);
    bench_put(run, "config.gyro_steps", run->config->gyro_steps);
}

static double get_or_nan(const bench_run *run, const char *path)
{
    double v;
    return bench_get(run, path, &v) ? v : (double)NAN;
}

/* Issue 7's targets, judged on this run's figures: the plugin's overhead at
 * most 2 % of dWorldStep at N = 1000, and an RK4 step at least 5 times
 * cheaper than ODE's step (with the plugin) for the same gyro. */
static void put_targets(bench_run *run)
{
    double pct, ratio;
    bench_put(run, "targets.plugin_overhead_pct_max", 2.0);
    bench_put(run, "targets.ode_step_over_rk4_step_min", 5.0);
    if (bench_get(run, "ode.dWorldStep.N1000.overhead_pct", &pct))
        bench_put(run, "targets.ode.dWorldStep.N1000.overhead_met", pct <= 2.0 ? 1.0 : 0.0);
    if (bench_get(run, "ratio.ode_step_over_rk4_step.dWorldStep.N1", &ratio))
        bench_put(run, "targets.ode.dWorldStep.N1.rk4_ratio_met", ratio >= 5.0 ? 1.0 : 0.0);
    if (bench_get(run, "ratio.ode_step_over_rk4_step.dWorldStep.N1000", &ratio))
        bench_put(run, "targets.ode.dWorldStep.N1000.rk4_ratio_met", ratio >= 5.0 ? 1.0 : 0.0);
}

static const char *str_of(const bench_run *run, const char *path)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive((const cJSON *)run->summary, path);
    return cJSON_IsString(item) ? item->valuestring : "?";
}

/* The number under the path `prefix` `suffix` (the two joined), or NaN if absent. */
static double get_or_nan_at(const bench_run *run, const char *prefix, const char *suffix)
{
    char key[256];
    snprintf(key, sizeof key, "%s%s", prefix, suffix);
    return get_or_nan(run, key);
}

/* summary.md's first table, the core's rows: each figure with its min and max. */
static void md_core_rows(FILE *f, const bench_run *run)
{
    static const char *const core_rows[][2] = {
        {"core.torque.gravity.ns", "torque: weight (ns/call)"},
        {"core.torque.newtonian.ns", "torque: Newtonian (ns/call)"},
        {"core.torque.lorentz.ns", "torque: Lorentz (ns/call)"},
        {"core.torque.dissipative.ns", "torque: dissipative (ns/call)"},
        {"core.torque.total.ns", "torque: sum of all terms (ns/call)"},
        {"core.torque.call_overhead.ns", "(loop + call of an empty function, ns)"},
        {"core.rk4_step.ns", "RK4: one step of one gyro, every term (ns)"},
    };
    for (size_t i = 0; i < sizeof core_rows / sizeof core_rows[0]; ++i) {
        double med = get_or_nan(run, core_rows[i][0]);
        if (med != med) continue;
        double mn = get_or_nan_at(run, core_rows[i][0], "_min");
        double mx = get_or_nan_at(run, core_rows[i][0], "_max");
        fprintf(f, "| %s | %.1f | %.1f | %.1f |\n", core_rows[i][1], med, mn, mx);
    }
}

/* summary.md's first table, the averaged predictor's rows (one per scene it ran on). */
static void md_averaged_rows(FILE *f, const bench_run *run)
{
    static const char *const scenes[] = {"lagrange-top", "lorentz-strong"};
    for (int s = 0; s < 2; ++s) {
        char p[128];
        snprintf(p, sizeof p, "core.averaged.%s", scenes[s]);
        double sp = get_or_nan_at(run, p, ".speedup_eval_over_rk4");
        if (sp != sp) continue;
        double ev = get_or_nan_at(run, p, ".eval_ns");
        double rk = get_or_nan_at(run, p, ".rk4_to_t_far_ns");
        double tf = get_or_nan_at(run, p, ".t_far_s");
        fprintf(f, "| averaged predictor on %s at t = %g s: eval %.0f ns vs RK4 %.3g ms: speed-up | %.3g | | |\n",
                scenes[s], tf, ev, rk * 1e-6, sp);
    }
}

/* One row of summary.md's engine table: `engine`.`stepper` at N = n, whose overhead is `pct`. */
static void md_engine_row(FILE *f, const bench_run *run, const char *const engine[3], int n, double pct)
{
    char p[160];
    snprintf(p, sizeof p, "%s.%s.N%d", engine[0], engine[1], n);
    double step = get_or_nan_at(run, p, ".step_off_ns_per_gyro");
    double ov = get_or_nan_at(run, p, ".overhead_ns_per_gyro");
    double mn = get_or_nan_at(run, p, ".overhead_pct_min");
    double mx = get_or_nan_at(run, p, ".overhead_pct_max");
    double df = get_or_nan_at(run, p, ".total_diff_pct");
    double al = get_or_nan_at(run, p, ".apply_allocs_per_step");
    double lean_ns = get_or_nan_at(run, p, ".lean_reference_ns_per_gyro");
    double lean_pct = get_or_nan_at(run, p, ".lean_reference_pct");
    char lean_text[64] = "";
    if (lean_ns == lean_ns) snprintf(lean_text, sizeof lean_text, "%.1f (%.2f %%)", lean_ns, lean_pct);
    fprintf(f, "| %s | %d | %.1f | %.1f | %.2f [%.2f, %.2f] | %+.2f | %g | %s |\n", engine[2], n, step, ov, pct, mn, mx,
            df, al, lean_text);
}

/* summary.md's engine table: one row per engine and N that has an overhead figure (no table if none has). */
static void md_engine_table(FILE *f, const bench_run *run)
{
    static const char *const engines[][3] = {
        {"ode", "dWorldStep", "ODE dWorldStep"},
        {"ode", "dWorldQuickStep", "ODE dWorldQuickStep"},
        {"bullet", "stepSimulation", "Bullet stepSimulation (1 substep)"},
        {"mujoco", "euler", "MuJoCo mj_step, Euler"},
        {"mujoco", "implicit", "MuJoCo mj_step, implicit"},
        {"mujoco", "rk4", "MuJoCo mj_step, RK4 (4 evaluations)"},
    };
    int any = 0;
    for (size_t e = 0; e < sizeof engines / sizeof engines[0]; ++e) {
        for (int n = run->config->min_gyros; n <= run->config->max_gyros; n *= 10) {
            char p[160];
            snprintf(p, sizeof p, "%s.%s.N%d", engines[e][0], engines[e][1], n);
            double pct = get_or_nan_at(run, p, ".overhead_pct");
            if (pct != pct) continue;
            if (!any) {
                fprintf(f,
                        "\n| engine | N | step (ns/gyro) | plugin (ns/gyro) | overhead %% of the step [min, max] "
                        "| on-off totals %% | allocations/step in apply | lean reference apply (ns/gyro, %% of step) "
                        "|\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
                any = 1;
            }
            md_engine_row(f, run, engines[e], n, pct);
        }
    }
    fprintf(f, "\n");
}

/* summary.md's closing list: the ratios, the memory per gyro and the targets. */
static void md_ratios_and_targets(FILE *f, const bench_run *run)
{
    static const char *const ratios[][2] = {
        {"ratio.ode_step_over_rk4_step.dWorldStep.N1", "ODE dWorldStep + plugin, N = 1, per gyro / RK4 step"},
        {"ratio.ode_step_over_rk4_step.dWorldStep.N1000", "ODE dWorldStep + plugin, N = 1000, per gyro / RK4 step"},
        {"ratio.ode_step_over_rk4_step.dWorldQuickStep.N1", "ODE dWorldQuickStep + plugin, N = 1, per gyro / RK4 step"},
        {"ratio.bullet_step_over_rk4_step.stepSimulation.N1", "Bullet stepSimulation + plugin, N = 1 / RK4 step"},
        {"memory.ode.N1000.attach_bytes_per_gyro", "memory per attached gyro, ODE set, N = 1000 (bytes)"},
        {"memory.bullet.N1000.attach_bytes_per_gyro", "memory per attached gyro, Bullet set, N = 1000 (bytes)"},
    };
    for (size_t i = 0; i < sizeof ratios / sizeof ratios[0]; ++i) {
        double v = get_or_nan(run, ratios[i][0]);
        if (v == v) fprintf(f, "- %s: %.3g (`%s`)\n", ratios[i][1], v, ratios[i][0]);
    }
    double met = get_or_nan(run, "targets.ode.dWorldStep.N1000.overhead_met");
    if (met == met)
        fprintf(f, "- target: plugin overhead <= 2 %% of dWorldStep at N = 1000: %s (%.3g %%)\n",
                met ? "met" : "NOT met", get_or_nan(run, "ode.dWorldStep.N1000.overhead_pct"));
    met = get_or_nan(run, "targets.ode.dWorldStep.N1.rk4_ratio_met");
    if (met == met)
        fprintf(f, "- target: RK4 step >= 5x cheaper than ODE's step for the same gyro (N = 1): %s (%.3g x)\n",
                met ? "met" : "NOT met", get_or_nan(run, "ratio.ode_step_over_rk4_step.dWorldStep.N1"));
}

/* The README's table, from the summary. */
static int write_markdown(const bench_run *run)
{
    FILE *f = bench_open_csv(run, "summary.md");
    if (!f) return 1;
    fprintf(f, "Machine: %s, %g cores online, %s, `%s` (%s), %s; load average at start %.2f.\n\n",
            str_of(run, "machine.cpu"), get_or_nan(run, "machine.cores_online"), str_of(run, "machine.kernel"),
            str_of(run, "machine.flags"), str_of(run, "machine.compiler"), str_of(run, "machine.date_utc"),
            get_or_nan(run, "machine.loadavg_1min_start"));
    fprintf(f, "| figure | median | min | max |\n|---|---:|---:|---:|\n");
    md_core_rows(f, run);
    md_averaged_rows(f, run);
    md_engine_table(f, run);
    md_ratios_and_targets(f, run);
    return bench_close_csv(run, f, "summary.md", 1);
}

/* Print a JSON string (escaped by cJSON) to f; 0 on success. */
static int print_json_string(FILE *f, const char *text)
{
    cJSON *item = cJSON_CreateString(text);
    char *quoted = item ? cJSON_PrintUnformatted(item) : NULL;
    cJSON_Delete(item);
    if (!quoted) return 1;
    fputs(quoted, f);
    cJSON_free(quoted);
    return 0;
}

/* summary.json: the flat object, one figure per line, numbers with %.17g
 * (cJSON's own printer keeps only 15 digits when they read back within its
 * tolerance). A non-finite number is written as null. */
static int write_summary(const bench_run *run)
{
    FILE *f = bench_open_csv(run, "summary.json");
    if (!f) return 1;
    int failed = 0;
    fputs("{\n", f);
    for (const cJSON *item = ((const cJSON *)run->summary)->child; item; item = item->next) {
        fputs("  ", f);
        failed |= print_json_string(f, item->string);
        fputs(": ", f);
        if (cJSON_IsString(item)) failed |= print_json_string(f, item->valuestring);
        else if (isfinite(item->valuedouble)) fprintf(f, "%.17g", item->valuedouble);
        else fputs("null", f);
        fputs(item->next ? ",\n" : "\n", f);
    }
    fputs("}\n", f);
    return bench_close_csv(run, f, "summary.json", !failed) | failed;
}

/* Sets the option `opt` (one that takes a value) from `val`; 1, or 0 after printing why `val` is refused. */
static int set_option(bench_config *cfg, int *parts, const char *opt, const char *val)
{
    /* the options that take a whole number from 1 to `hi` */
    static const struct {
        const char *name;
        long hi;
    } k_numbers[] = {{"--reps", 1000}, {"--max-gyros", 100000}, {"--gyros", 100000}, {"--gyro-steps", 1000000000L}};
    if (strcmp(opt, "--out") == 0) cfg->out_dir = val;
    else if (strcmp(opt, "--scenes") == 0) cfg->scenes_dir = val;
    else if (strcmp(opt, "--parts") == 0) return parse_parts(val, parts);
    for (size_t i = 0; i < sizeof k_numbers / sizeof k_numbers[0]; ++i) {
        long v;
        if (strcmp(opt, k_numbers[i].name) != 0) continue;
        if (!parse_long(opt, val, 1, k_numbers[i].hi, &v)) return 0;
        if (i == 0) cfg->reps = (int)v;
        else if (i == 1) cfg->max_gyros = (int)v;
        else if (i == 2) cfg->min_gyros = cfg->max_gyros = (int)v;
        else cfg->gyro_steps = (double)v;
    }
    return 1;
}

/* Reads the command line into *cfg and *parts: -1 to go on, else the exit status (0 after --help, 2 when refused). */
static int parse_command_line(int argc, char **argv, bench_config *cfg, int *parts)
{
    static const char *const k_with_value[] = {"--out",   "--parts",      "--reps",  "--max-gyros",
                                               "--gyros", "--gyro-steps", "--scenes"};
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *val = (i + 1 < argc) ? argv[i + 1] : NULL;
        int takes_value = 0;
        for (size_t k = 0; k < sizeof k_with_value / sizeof k_with_value[0]; ++k)
            takes_value |= strcmp(a, k_with_value[k]) == 0;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(a, "--smoke") == 0) {
            cfg->smoke = 1;
        } else if (takes_value) {
            if (!val) {
                fprintf(stderr, "emgyro_bench: %s needs a value\n", a);
                usage(stderr);
                return 2;
            }
            ++i;
            if (!set_option(cfg, parts, a, val)) return 2;
        } else {
            fprintf(stderr, "emgyro_bench: unknown argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    return -1;
}

/* Checks the parsed options (the output folder made if missing) and fills the defaults: 1 if usable, else 0
 * after printing why. */
static int check_config(bench_config *cfg)
{
    if (!cfg->out_dir) {
        fprintf(stderr, "emgyro_bench: --out DIR is required\n");
        usage(stderr);
        return 0;
    }
    if (mkdir(cfg->out_dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "emgyro_bench: --out '%s': cannot create the folder: %s\n", cfg->out_dir, strerror(errno));
        return 0;
    }
    struct stat sb;
    if (stat(cfg->out_dir, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        fprintf(stderr, "emgyro_bench: --out '%s' is not a folder\n", cfg->out_dir);
        return 0;
    }
    if (cfg->max_gyros >= 0 && cfg->min_gyros > cfg->max_gyros) {
        fprintf(stderr, "emgyro_bench: --gyros %d is above --max-gyros %d\n", cfg->min_gyros, cfg->max_gyros);
        return 0;
    }
    if (cfg->reps < 0) cfg->reps = cfg->smoke ? 1 : 15;
    if (cfg->max_gyros < 0) cfg->max_gyros = cfg->smoke ? 10 : 10000;
    if (cfg->gyro_steps < 0) cfg->gyro_steps = cfg->smoke ? 4 : 20000;
    return 1;
}

int main(int argc, char **argv)
{
    bench_config cfg = {NULL, EMGYRO_SCENES_DIR, 0, -1, 1, -1, -1.0};
    int parts = PART_ALL;
    int status = parse_command_line(argc, argv, &cfg, &parts);
    if (status >= 0) return status;
    if (!check_config(&cfg)) return 2;

    bench_run run;
    memset(&run, 0, sizeof run);
    run.config = &cfg;
    run.summary = cJSON_CreateObject();
    if (!run.summary) return 1;
    run.timer_ns = timer_cost();
    put_machine(&run);
    printf("emgyro_bench: %s, %s, %s (%s); results in %s\n", str_of(&run, "machine.cpu"),
           str_of(&run, "machine.compiler"), str_of(&run, "machine.flags"), str_of(&run, "machine.build_type"),
           cfg.out_dir);
    double t_start = bench_now_ns();
    int failed = 0;
    if (parts & PART_CORE) failed |= bench_core_run(&run);
    if (parts & PART_ODE) failed |= bench_ode_run(&run);
    if (parts & PART_BULLET) failed |= bench_bullet_run(&run);
    if (parts & PART_MUJOCO) failed |= bench_mujoco_run(&run);
    if (parts & PART_PRECISION) failed |= bench_precision_run(&run);
    if (parts & PART_CLI) failed |= bench_cli_run(&run);
    put_targets(&run);
    bench_put(&run, "machine.loadavg_1min_end", read_loadavg());
    bench_put(&run, "run.wall_s", (bench_now_ns() - t_start) * 1e-9);
    bench_put(&run, "run.failed", failed);
    failed |= write_summary(&run);
    failed |= write_markdown(&run);
    printf("\nemgyro_bench: %s in %.1f s; wrote %s/summary.json\n", failed ? "FAILED" : "done",
           (bench_now_ns() - t_start) * 1e-9, cfg.out_dir);
    cJSON_Delete(run.summary);
    return failed ? 1 : 0;
}
