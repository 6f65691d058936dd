/* Shared pieces of the `emgyro` command: MuJoCo's messages, the progress
 * hooks of the run layer, the profile's times, JSON numbers (%.17g; the
 * tables' shortest round-trip form is the run layer's emg_run_fmt_shortest). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli.h"
#ifdef EMGYRO_HAVE_MUJOCO
#include "emgyro/mujoco.h"
#endif

/* ---- MuJoCo's messages -------------------------------------------------- */

#ifdef EMGYRO_HAVE_MUJOCO
/* A MuJoCo error outside an engine's step (emg_mujoco_messages_capture):
 * say it, remove the temporary files, end with status 1 (no partial output
 * under any name; _exit: the other threads' buffered output is not
 * flushed into a half-written stream). */
static void mujoco_fatal(const char *message)
{
    fprintf(stderr, "emgyro: MuJoCo error: %s (stopped, no partial output file left)\n", message);
    cli_cleanup_now();
    _exit(CLI_EXIT_FAILURE);
}
#endif

void cli_engine_messages_init(void)
{
#ifdef EMGYRO_HAVE_MUJOCO
    emg_mujoco_messages_capture(mujoco_fatal);
#endif
}

/* ---- progress of the run layer ------------------------------------------ */

static void rp_begin(void *ctx, const char *label)
{
    cli_run_progress *rp = ctx;
    cli_progress_start(&rp->bar, label);
}

static void rp_update(void *ctx, double fraction)
{
    cli_run_progress *rp = ctx;
    cli_progress_update(&rp->bar, fraction);
}

static void rp_end(void *ctx)
{
    cli_run_progress *rp = ctx;
    cli_progress_end(&rp->bar);
}

static void rp_reference_level(void *ctx, const emg_reference *ref)
{
    cli_run_progress *rp = ctx;
    if (rp->quiet || !cli_progress_is_on() || !isatty(STDERR_FILENO)) return;
    if (ref->kind == EMG_REF_RK4_HALVING)
        fprintf(stderr, "reference: RK4 h = %.6g s, change on halving %.3g\n", ref->h, ref->change);
    else fprintf(stderr, "reference: DOP853, %ld steps, estimated error %.3g\n", ref->steps, ref->error_estimate);
}

void cli_run_progress_init(cli_run_progress *rp, int quiet)
{
    memset(rp, 0, sizeof *rp);
    rp->quiet = quiet;
    rp->hooks.begin = rp_begin;
    rp->hooks.update = rp_update;
    rp->hooks.end = rp_end;
    rp->hooks.reference_level = rp_reference_level;
    rp->hooks.ctx = rp;
}

/* ---- the phase profile ------------------------------------------------ */

static double g_profile_t0 = -1.0; /* < 0: off */

void cli_profile_init(void)
{
    double t0 = emg_run_now_s();
    if (emg_run_profile_start(t0)) g_profile_t0 = t0; /* the run layer's times count from here too */
}

double cli_profile_now(void) { return g_profile_t0 < 0.0 ? 0.0 : emg_run_now_s(); }

void cli_profile(const char *what, double t_start_s)
{
    if (g_profile_t0 < 0.0) return;
    double t_end_s = emg_run_now_s();
    fprintf(stderr, "emgyro profile: %-34s main     %8.3f .. %8.3f s (%.3f s)\n", what, t_start_s - g_profile_t0,
            t_end_s - g_profile_t0, t_end_s - t_start_s);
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
