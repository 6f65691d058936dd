/* Timing, statistics, the results sink and the benchmark model (bench.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <errno.h>
#include <math.h>
#include <cjson/cJSON.h>
#include "bench.h"

double bench_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

bench_stats bench_stats_of(double *values, int n)
{
    bench_stats s = {0.0, 0.0, 0.0, n};
    if (n < 1) return s;
    qsort(values, (size_t)n, sizeof *values, cmp_double);
    s.min = values[0];
    s.max = values[n - 1];
    s.median = (n % 2) ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    return s;
}

void bench_put(bench_run *run, const char *path, double value)
{
    cJSON *obj = run->summary;
    cJSON_DeleteItemFromObjectCaseSensitive(obj, path);
    cJSON_AddItemToObject(obj, path, cJSON_CreateNumber(value));
}

void bench_put_str(bench_run *run, const char *path, const char *value)
{
    cJSON *obj = run->summary;
    cJSON_DeleteItemFromObjectCaseSensitive(obj, path);
    cJSON_AddItemToObject(obj, path, cJSON_CreateString(value ? value : ""));
}

void bench_put_stats(bench_run *run, const char *path, bench_stats s)
{
    char key[256];
    bench_put(run, path, s.median);
    snprintf(key, sizeof key, "%.200s_min", path);
    bench_put(run, key, s.min);
    snprintf(key, sizeof key, "%.200s_max", path);
    bench_put(run, key, s.max);
}

/* bench_putf and bench_put_statsf: the path formatted from fmt and ap, then the number value (s == NULL) or the
 * statistics *s under it. */
static void put_formatted(bench_run *run, const bench_stats *s, double value, const char *fmt, va_list ap)
{
    char key[256];
    vsnprintf(key, sizeof key, fmt, ap);
    if (s) bench_put_stats(run, key, *s);
    else bench_put(run, key, value);
}

void bench_putf(bench_run *run, double value, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    put_formatted(run, NULL, value, fmt, ap);
    va_end(ap);
}

void bench_put_statsf(bench_run *run, bench_stats s, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    put_formatted(run, &s, 0.0, fmt, ap);
    va_end(ap);
}

FILE *bench_open_csv(const bench_run *run, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.tmp", run->config->out_dir, name);
    FILE *f = fopen(path, "w");
    if (!f) fprintf(stderr, "emgyro_bench: cannot write %s: %s\n", path, strerror(errno));
    return f;
}

int bench_close_csv(const bench_run *run, FILE *f, const char *name, int ok)
{
    char tmp[4096], final_path[4096];
    if (!f) return 1;
    snprintf(tmp, sizeof tmp, "%s/%s.tmp", run->config->out_dir, name);
    snprintf(final_path, sizeof final_path, "%s/%s", run->config->out_dir, name);
    int write_failed = ferror(f);
    if (fclose(f) != 0) write_failed = 1;
    if (!ok || write_failed) {
        if (write_failed) fprintf(stderr, "emgyro_bench: writing %s failed\n", tmp);
        remove(tmp);
        return 1;
    }
    if (rename(tmp, final_path) != 0) {
        fprintf(stderr, "emgyro_bench: cannot rename %s to %s: %s\n", tmp, final_path, strerror(errno));
        remove(tmp);
        return 1;
    }
    return 0;
}

emg_status bench_model(emg_model *model_out, emg_error *err)
{
    emg_model_def def = emg_model_def_default();
    def.A = 1.0;
    def.C = 1.3;
    def.mass = 1.0;
    def.com_offset = 0.1;
    def.gravity = 9.81;
    def.charge = 1000.0;
    def.charge_offset = 0.1;
    def.field_world[0] = 0.0;
    def.field_world[1] = 0.0;
    def.field_world[2] = 1.0;
    def.newtonian = EMG_NEWTONIAN_N;
    def.newtonian_N = 3.0;
    def.newtonian_dir_world[0] = 0.0;
    def.newtonian_dir_world[1] = 0.0;
    def.newtonian_dir_world[2] = -1.0;
    def.I1 = 1e-3;
    def.I3 = 1e-3;
    def.tau3 = 1e-3;
    return emg_model_init(model_out, &def, err);
}

void bench_state(int i, emg_state *state_out)
{
    const double euler[3] = {0.37 * (double)i, 0.6, 0.0};
    const double w_body[3] = {0.5, 0.2, 20.0};
    emg_state_from_euler(state_out, 0.0, euler, w_body, NULL);
}

emg_status bench_load_scene(const bench_run *run, const char *name, emg_scene *scene)
{
    char path[4096];
    emg_error err;
    snprintf(path, sizeof path, "%s/%s.json", run->config->scenes_dir, name);
    emg_status st = emg_scene_load_file(path, scene, &err);
    if (st != EMG_OK) fprintf(stderr, "emgyro_bench: %s\n", err.message);
    return st;
}

int bench_get(const bench_run *run, const char *path, double *value)
{
    const cJSON *item = cJSON_GetObjectItemCaseSensitive((const cJSON *)run->summary, path);
    if (!cJSON_IsNumber(item)) return 0;
    *value = item->valuedouble;
    return 1;
}
