/* Shared pieces of the `emgyro` command: the progress hooks of the run
 * layer, JSON numbers, the shortest round-trip form of a double. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli.h"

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
    else
        fprintf(stderr, "reference: DOP853, %ld steps, estimated error %.3g\n", ref->steps, ref->error_estimate);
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

const char *cli_fmt_shortest(double value, char buf[32])
{
    for (int digits = 15; digits <= 17; ++digits) {
        snprintf(buf, 32, "%.*g", digits, value);
        if (digits == 17 || strtod(buf, NULL) == value) break;
    }
    return buf;
}
