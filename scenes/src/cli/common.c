/* Shared pieces of the `emgyro` command: options and the runner over the
 * engine interface (the outputs and progress are in output.c). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli.h"

/* ---- option parsing ---------------------------------------------------- */

int cli_take_value(int argc, char **argv, int *index, const char *name, const char **value)
{
    const char *arg = argv[*index];
    size_t n = strlen(name);
    if (strncmp(arg, name, n) != 0) return 0;
    if (arg[n] == '=') {
        *value = arg + n + 1;
        *index += 1;
        return 1;
    }
    if (arg[n] != '\0') return 0;
    if (*index + 1 >= argc) {
        fprintf(stderr, "emgyro: option %s needs a value\n", name);
        return -1;
    }
    *value = argv[*index + 1];
    *index += 2;
    return 1;
}

int cli_parse_positive(const char *name, const char *text, int allow_zero, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0)) {
        fprintf(stderr, "emgyro: %s = \"%s\" is not allowed (allowed: a finite number %s 0)\n", name, text,
                allow_zero ? ">=" : ">");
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
        fprintf(stderr, "emgyro: %s = \"%s\" is not allowed (allowed: a whole number from %ld to %ld)\n", name,
                text, lo, hi);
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
        return -1;
    }
    return 0;
}

void cli_print_engines(FILE *f)
{
    for (int i = 0; i < emg_engine_count(); ++i) {
        const emg_engine *e = emg_engine_at(i);
        fprintf(f, "  %-10s %s\n", e->name, e->description);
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

/* ---- the runner -------------------------------------------------------- */

long cli_steps_for(double t_end, double h)
{
    double n = floor(t_end / h + 0.5);
    if (n < 1.0) n = 1.0;
    if (n > (double)LONG_MAX / 4) n = (double)LONG_MAX / 4;
    return (long)n;
}

void cli_euler_unwrapped(const emg_state *state, double prev_euler[3])
{
    double e[3];
    emg_euler_from_quat(state->q, e);
    prev_euler[0] = emg_angle_unwrap(prev_euler[0], e[0]);
    prev_euler[1] = e[1];
    prev_euler[2] = emg_angle_unwrap(prev_euler[2], e[2]);
}

void cli_axis_world(const emg_state *state, double axis_world[3])
{
    static const double z_body[3] = {0.0, 0.0, 1.0};
    emg_quat_rotate(state->q, z_body, axis_world);
}

static int state_finite(const emg_state *s)
{
    for (int i = 0; i < 4; ++i)
        if (!isfinite(s->q[i])) return 0;
    for (int i = 0; i < 3; ++i)
        if (!isfinite(s->w_body[i])) return 0;
    return 1;
}

/* Kinetic energy (A (wx^2 + wy^2) + C wz^2) / 2 [J] of a state. */
static double kinetic_energy(const emg_model *m, const emg_state *s)
{
    const double *w = s->w_body;
    return 0.5 * (m->def.A * (w[0] * w[0] + w[1] * w[1]) + m->def.C * w[2] * w[2]);
}

/* The most kinetic energy [J] gyro `g` of `scene` can have at time t: the
 * Lorentz torque does no work, damping only removes energy, the potential
 * V (weight, Newtonian term) stays within +-Vmax = |k| + |N (C-A)|/2, and
 * the axial torque tau3 does work tau3 wz with |wz| <= |wz0| + |tau3| t / C,
 * so T(t) <= T0 + 2 Vmax + |tau3| t (|wz0| + |tau3| t / C). */
static double kinetic_energy_bound(const emg_scene_gyro *g, double t)
{
    const emg_model *m = &g->model;
    double vmax = fabs(m->k) + 0.5 * fabs(m->N * (m->def.C - m->def.A));
    double tau3 = fabs(m->def.tau3), wz0 = fabs(g->state0.w_body[2]);
    return kinetic_energy(m, &g->state0) + 2.0 * vmax + tau3 * t * (wz0 + tau3 * t / m->def.C);
}

static emg_status read_all(const emg_engine *engine, void *inst, const emg_scene *scene, double t,
                           emg_state *states, emg_error *err)
{
    for (int g = 0; g < scene->gyro_count; ++g) {
        emg_status st = engine->read(inst, g, &states[g], err);
        if (st != EMG_OK) return st;
        if (!state_finite(&states[g]))
            return emg_fail(err, EMG_ERR_NONFINITE, "state", "%s: gyro %d has a non-finite state at t = %.17g s",
                            engine->name, g, t);
        /* a blow-up: the kinetic energy an order of magnitude above what the
         * torques can give (the floor keeps a gyro at rest from tripping on
         * round-off) */
        const emg_model *m = &scene->gyros[g].model;
        double T = kinetic_energy(m, &states[g]);
        double bound = kinetic_energy_bound(&scene->gyros[g], t);
        if (T > 10.0 * bound + 1e-9 * (m->def.A + m->def.C))
            return emg_fail(err, EMG_ERR_NONFINITE, "state",
                            "%s: gyro %d blew up at t = %.17g s: kinetic energy %.3g J, more than 10 times the %.3g J "
                            "its torques can give (|w| = %.3g rad/s; a step too large for this engine?)",
                            engine->name, g, t, T, bound, emg_vec3_norm(states[g].w_body));
    }
    return EMG_OK;
}

emg_status cli_run_engine(const emg_engine *engine, const emg_scene *scene, double h, long steps, long sample_every,
                          cli_sample_fn *on_sample, void *ctx, cli_progress *progress, cli_run_info *info,
                          emg_error *err)
{
    memset(info, 0, sizeof *info);
    emg_error_clear(err);
    int n = scene->gyro_count;
    emg_state *states = malloc((size_t)n * sizeof *states);
    if (!states) return emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory for %d states", n);
    void *inst = NULL;
    emg_status st = engine->create(scene, &inst, err);
    if (st != EMG_OK || !inst) {
        free(states);
        if (st == EMG_OK) st = emg_fail(err, EMG_ERR_INVALID, NULL, "%s: create returned no instance", engine->name);
        return st;
    }
    info->created = 1;
    double t0 = cli_now_s();
    st = read_all(engine, inst, scene, 0.0, states, err);
    if (st == EMG_OK && on_sample && on_sample(ctx, 0, 0.0, states, n, err) != 0) st = EMG_ERR_INVALID;
    for (long k = 1; st == EMG_OK && k <= steps; ++k) {
        st = engine->step(inst, h, err);
        if (st != EMG_OK) break;
        info->steps_done = k;
        if (k % sample_every == 0 || k == steps) {
            double t = (double)k * h;
            st = read_all(engine, inst, scene, t, states, err);
            if (st != EMG_OK) break;
            if (on_sample && on_sample(ctx, k, t, states, n, err) != 0) {
                st = EMG_ERR_INVALID;
                break;
            }
        }
        if ((k & 1023) == 0) cli_progress_update(progress, (double)k / (double)steps);
    }
    info->wall_s = cli_now_s() - t0;
    if (engine->stats) {
        engine->stats(inst, &info->stats);
        info->has_stats = 1;
    }
    if (engine->warning) {
        const char *w = engine->warning(inst);
        if (w) snprintf(info->warning, sizeof info->warning, "%s", w);
    }
    engine->destroy(inst);
    free(states);
    return st;
}

/* ---- JSON ---------------------------------------------------------- */

void cli_json_number(cJSON *obj, const char *key, double value)
{
    if (!isfinite(value)) {
        cJSON_AddNullToObject(obj, key);
        return;
    }
    char text[32];
    snprintf(text, sizeof text, "%.17g", value);
    cJSON_AddRawToObject(obj, key, text);
}
