/* Option parsing shared by the `emgyro` subcommands. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

#define CLI_STRINGIFY_(x) #x
#define CLI_STRINGIFY(x) CLI_STRINGIFY_(x)

int cli_take_value(int argc, char **argv, int *index, const char *name, const char **value)
{
    const char *arg = argv[*index];
    size_t n = strlen(name);
    if (strncmp(arg, name, n) != 0) return 0;
    if (arg[n] == '=') {
        *value = arg + n + 1;
        *index += 1;
    } else if (arg[n] != '\0') {
        return 0;
    } else if (*index + 1 >= argc) {
        fprintf(stderr, "emgyro: option %s needs a value\n", name);
        return -1;
    } else {
        *value = argv[*index + 1];
        *index += 2;
    }
    if (!(*value)[0]) {
        /* (--csv= would name no file: an open of "" fails as if the disk did) */
        fprintf(stderr, "emgyro: option %s needs a value, got an empty one (usage: %s VALUE or %s=VALUE)\n", name, name,
                name);
        return -1;
    }
    return 1;
}

int cli_check_plot_path(const char *cmd, const char *path)
{
    if (strcmp(path, "-") == 0) {
        fprintf(stderr,
                "emgyro %s: --plot - is not allowed: the plot needs a file name (gnuplot writes the PNG to it and "
                "its data beside it, FILE.csv; standard output cannot hold both)\n",
                cmd);
        return -1;
    }
    return 0;
}

int cli_parse_positive(const char *name, const char *text, int allow_zero, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    int parsed = end != text && *end == '\0';
    /* strtod gives ERANGE for a denormal or a value it rounds to 0 (1e-320, 1e-400) and for an overflow */
    int underflows = parsed && errno == ERANGE && fabs(v) < DBL_MIN;
    if (!parsed || errno == ERANGE || !isfinite(v) || v < 0.0 || (v > 0.0 && v < DBL_MIN) ||
        (!allow_zero && v == 0.0)) {
        fprintf(stderr,
                "emgyro: %s = \"%s\" is not allowed%s (allowed: %sa finite number from 2.2250738585072014e-308, the "
                "smallest normal double)\n",
                name, text,
                underflows || (v > 0.0 && v < DBL_MIN) ? ": it is below the smallest normal double, so it reads as 0 "
                                                         "or a denormal"
                                                       : "",
                allow_zero ? "0 or " : "");
        return -1;
    }
    *out = v;
    return 0;
}

int cli_parse_long(const char *name, const char *text, long lo, long hi, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
        fprintf(stderr, "emgyro: %s = \"%s\" is not allowed (allowed: a whole number from %ld to %ld)\n", name, text,
                lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_load_scene(const char *path, emg_scene *scene_out)
{
    emg_error err;
    if (emg_scene_load_file(path, scene_out, &err) != EMG_OK) {
        fprintf(stderr, "emgyro: %s\n", err.message);
        if (path && !strchr(path, '/') && access(path, F_OK) != 0) {
            const char *list = getenv("EMGYRO_SCENES");
            char installed[PATH_MAX];
            if (cli_installed_scenes_dir(installed, sizeof installed) != 0) snprintf(installed, sizeof installed, "?");
            fprintf(stderr,
                    "emgyro: no scene \"%s\" (nor %s.json) in the current folder, in $EMGYRO_SCENES (%s) or in the "
                    "installed scenes (%s)\n",
                    path, path, list && *list ? list : "not set", installed);
        }
        return -1;
    }
    return 0;
}

void cli_print_engines(FILE *f)
{
    size_t w = 10;
    for (int i = 0; i < emg_engine_count(); ++i)
        if (strlen(emg_engine_at(i)->name) > w) w = strlen(emg_engine_at(i)->name);
    for (int i = 0; i < emg_engine_count(); ++i) {
        const emg_engine *e = emg_engine_at(i);
        fprintf(f, "  %-*s %s\n", (int)w, e->name, e->description);
    }
}

int cli_parse_engines(const char *list, const emg_engine **out, int cap)
{
    int n = 0;
    if (!list || strcmp(list, "all") == 0) {
        for (int i = 0; i < emg_engine_count() && n < cap; ++i) out[n++] = emg_engine_at(i);
        return n;
    }
    const char *p = list;
    while (*p) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char name[64];
        if (len == 0 || len >= sizeof name) {
            fprintf(stderr, "emgyro: --engines \"%s\": empty or too long engine name\n", list);
            return -1;
        }
        memcpy(name, p, len);
        name[len] = '\0';
        const emg_engine *e = emg_engine_find(name);
        if (!e) {
            fprintf(stderr, "emgyro: --engines: unknown engine \"%s\"; the engines built in are:\n", name);
            cli_print_engines(stderr);
            return -1;
        }
        int dup = 0;
        for (int i = 0; i < n; ++i) dup |= out[i] == e;
        if (!dup) {
            if (n >= cap) {
                fprintf(stderr, "emgyro: --engines: at most %d engines\n", cap);
                return -1;
            }
            out[n++] = e;
        }
        p += len;
        if (*p == ',') ++p;
    }
    if (n == 0) {
        fprintf(stderr, "emgyro: --engines: no engine named\n");
        return -1;
    }
    return n;
}

/* ---- the step options --------------------------------------------------- */

int cli_take_step_option(int argc, char **argv, int *index, cli_step_opts *o)
{
    const char *v;
    int r;
    if ((r = cli_take_value(argc, argv, index, "--dt", &v))) {
        if (r < 0 || cli_parse_positive("--dt", v, 0, &o->dt)) return -1;
        o->have_dt = 1;
        return 1;
    }
    if ((r = cli_take_value(argc, argv, index, "--t-end", &v))) {
        if (r < 0 || cli_parse_positive("--t-end", v, 0, &o->t_end)) return -1;
        o->have_t_end = 1;
        return 1;
    }
    if ((r = cli_take_value(argc, argv, index, "--every", &v))) {
        if (r < 0 || cli_parse_long("--every", v, 1, 1000000000L, &o->every)) return -1;
        o->have_every = 1;
        return 1;
    }
    return 0;
}

int cli_check_setup_work(const char *cmd, const emg_scene *scene, const emg_engine *const *engines, int engine_count,
                         int instances, double step_work)
{
    double total = step_work, largest = 0.0;
    const emg_engine *costliest = NULL;
    for (int i = 0; i < engine_count; ++i) {
        double w = engines[i]->setup_work ? engines[i]->setup_work(scene) * instances : 0.0;
        total += w;
        if (w > largest) {
            largest = w;
            costliest = engines[i];
        }
    }
    if (total <= EMG_RUN_MAX_WORK || !costliest) return 0;
    fprintf(stderr,
            "emgyro %s: building the models of %d gyros is too much work: %s alone takes about %.3g gyro-steps "
            "(%d instance%s; its set-up grows as the square of the gyro count), %.3g with the steps, more than the "
            "%.3g allowed (use fewer gyros, or leave that engine out)\n",
            cmd, scene->gyro_count, costliest->name, largest, instances, instances == 1 ? "" : "s", total,
            (double)EMG_RUN_MAX_WORK);
    return -1;
}

int cli_resolve_steps(const char *cmd, const emg_scene *scene, const cli_step_opts *o, double finest_factor, double *dt,
                      long *steps, double *t_end, long *every)
{
    double h = o->have_dt ? o->dt : scene->dt;
    double t = o->have_t_end ? o->t_end : scene->t_end;
    long ev = o->have_every ? o->every : scene->output_every;
    if (h > t) {
        fprintf(stderr, "emgyro %s: the step dt = %.17g s is larger than t_end = %.17g s (allowed: dt <= t_end)\n", cmd,
                h, t);
        return -1;
    }
    double n = t / h * finest_factor;
    if (!(n <= EMG_RUN_MAX_STEPS)) {
        fprintf(stderr, "emgyro %s: t_end / dt%s = %.17g steps is too many (allowed: at most %s)\n", cmd,
                finest_factor > 1.0 ? " at the finest level" : "", n, CLI_STRINGIFY(EMG_RUN_MAX_STEPS));
        return -1;
    }
    double work = n * scene->gyro_count;
    if (!(work <= EMG_RUN_MAX_WORK)) {
        fprintf(stderr,
                "emgyro %s: %.17g steps x %d gyros = %.3g gyro-steps is too much work (allowed: at most %.3g)\n", cmd,
                n, scene->gyro_count, work, (double)EMG_RUN_MAX_WORK);
        return -1;
    }
    *dt = h;
    *steps = emg_run_steps_for(t, h);
    *t_end = (double)*steps * h;
    *every = ev > *steps ? *steps : ev;
    return 0;
}
