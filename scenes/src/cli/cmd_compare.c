/* emgyro compare / converge / (no arguments): engines against a converged
 * RK4 reference, errors measured as docs/physics.md section 8 says. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli.h"

extern char **environ;

#define MAX_ENGINES 16
#define M_PI_VALUE 3.14159265358979323846
/* Largest number of stored samples (states) of one trajectory. */
#define MAX_STORED_STATES 40000000L

/* ---- trajectories ------------------------------------------------------ */

/* States of every gyro at the sampled steps of one run. */
typedef struct traj {
    int gyro_count;
    long n;           /* samples stored */
    long cap;         /* samples allocated */
    double *t;        /* [n] s */
    emg_state *s;     /* [n * gyro_count] */
} traj;

static void traj_free(traj *tr)
{
    free(tr->t);
    free(tr->s);
    memset(tr, 0, sizeof *tr);
}

static int traj_init(traj *tr, int gyro_count, long samples, emg_error *err)
{
    memset(tr, 0, sizeof *tr);
    if ((double)samples * gyro_count > (double)MAX_STORED_STATES) {
        emg_fail(err, EMG_ERR_NOMEM, "every",
                 "%ld samples x %d gyros is more than the %ld states a comparison may store; sample less "
                 "often (raise --every) or shorten --t-end",
                 samples, gyro_count, MAX_STORED_STATES);
        return -1;
    }
    tr->gyro_count = gyro_count;
    tr->cap = samples;
    tr->t = malloc((size_t)samples * sizeof *tr->t);
    tr->s = malloc((size_t)samples * (size_t)gyro_count * sizeof *tr->s);
    if (!tr->t || !tr->s) {
        traj_free(tr);
        emg_fail(err, EMG_ERR_NOMEM, NULL, "out of memory for %ld samples", samples);
        return -1;
    }
    return 0;
}

static int traj_append(void *ctx, long step, double t, const emg_state *states, int gyro_count, emg_error *err)
{
    traj *tr = ctx;
    (void)step;
    if (tr->n >= tr->cap) {
        emg_fail(err, EMG_ERR_INVALID, NULL, "internal: more samples than expected (%ld)", tr->cap);
        return 1;
    }
    tr->t[tr->n] = t;
    memcpy(&tr->s[tr->n * gyro_count], states, (size_t)gyro_count * sizeof *states);
    tr->n += 1;
    return 0;
}

/* Samples a run of `steps` steps sampled every `every` takes (step 0, the
 * multiples of every, and the last step). */
static long sample_count(long steps, long every)
{
    return steps / every + 1 + (steps % every != 0);
}

/* Largest state difference between two trajectories sampled at the same
 * times: max over samples and gyros of the world-frame symmetry axis
 * difference and the body angular velocity difference relative to
 * max(1, |w|) (dimensionless). */
static double traj_diff(const traj *a, const traj *b)
{
    double d = 0.0;
    long n = a->n < b->n ? a->n : b->n;
    for (long i = 0; i < n * a->gyro_count; ++i) {
        double za[3], zb[3];
        cli_axis_world(&a->s[i], za);
        cli_axis_world(&b->s[i], zb);
        double dz = 0.0, dw = 0.0, wn = 0.0;
        for (int k = 0; k < 3; ++k) {
            dz += (za[k] - zb[k]) * (za[k] - zb[k]);
            double e = a->s[i].w_body[k] - b->s[i].w_body[k];
            dw += e * e;
            wn += b->s[i].w_body[k] * b->s[i].w_body[k];
        }
        dz = sqrt(dz);
        dw = sqrt(dw) / fmax(1.0, sqrt(wn));
        if (dz > d) d = dz;
        if (dw > d) d = dw;
    }
    return d;
}

/* ---- errors of an engine against the reference ------------------------- */

typedef struct errors {
    double axis;     /* max |axis_world - axis_ref| (unit vectors; ~ angle, rad) */
    double theta;    /* rad */
    double psi;      /* rad: |psi - psi_ref| reduced modulo 2 pi to [0, pi] */
    double w_norm;   /* rad/s: max ||w| - |w_ref|| */
    double w_body;   /* rad/s: max |w_body - w_body_ref| */
    double d_energy; /* J: max |E - E_ref| */
    double d_axial;  /* kg m^2/s: max |C wz - (C wz)_ref| */
    double d_p_psi;  /* kg m^2/s: max |p_psi - p_psi_ref| */
} errors;

static void errors_eval(const emg_scene *scene, const traj *e, const traj *ref, errors *out)
{
    memset(out, 0, sizeof *out);
    int G = scene->gyro_count;
    for (int g = 0; g < G; ++g) {
        double pe[3], pr[3];
        memcpy(pe, scene->gyros[g].euler0, sizeof pe);
        memcpy(pr, scene->gyros[g].euler0, sizeof pr);
        const emg_model *m = &scene->gyros[g].model;
        long n = e->n < ref->n ? e->n : ref->n;
        for (long i = 0; i < n; ++i) {
            const emg_state *se = &e->s[i * G + g], *sr = &ref->s[i * G + g];
            cli_euler_unwrapped(se, pe);
            cli_euler_unwrapped(sr, pr);
            double ze[3], zr[3];
            cli_axis_world(se, ze);
            cli_axis_world(sr, zr);
            double dz[3] = {ze[0] - zr[0], ze[1] - zr[1], ze[2] - zr[2]};
            double dw[3] = {se->w_body[0] - sr->w_body[0], se->w_body[1] - sr->w_body[1],
                            se->w_body[2] - sr->w_body[2]};
            emg_invariants ie, ir;
            emg_invariants_eval(m, se, &ie);
            emg_invariants_eval(m, sr, &ir);
            out->axis = fmax(out->axis, emg_vec3_norm(dz));
            out->theta = fmax(out->theta, fabs(pe[1] - pr[1]));
            /* modulo 2 pi: robust to a wrap that sparse samples miss in one of the two */
            out->psi = fmax(out->psi, fabs(remainder(pe[0] - pr[0], 2.0 * M_PI_VALUE)));
            out->w_norm = fmax(out->w_norm, fabs(emg_vec3_norm(se->w_body) - emg_vec3_norm(sr->w_body)));
            out->w_body = fmax(out->w_body, emg_vec3_norm(dw));
            out->d_energy = fmax(out->d_energy, fabs(ie.energy - ir.energy));
            out->d_axial = fmax(out->d_axial, fabs(ie.axial_momentum - ir.axial_momentum));
            out->d_p_psi = fmax(out->d_p_psi, fabs(ie.p_psi - ir.p_psi));
        }
    }
}

/* ---- the reference ----------------------------------------------------- */

typedef struct reference {
    traj tr;            /* the accepted (finest) reference run */
    double h;           /* s: its step */
    int halvings;       /* h = dt / 2^halvings */
    double change;      /* traj_diff between the last two levels */
    int converged;      /* change < tol */
    double tol;
    long steps;         /* steps of the accepted run */
    double wall_s;      /* total wall time of all levels */
} reference;

/* RK4 at dt / 2^k, k = k_min, k_min + 1, ..., until halving the step
 * changes the sampled states by less than tol (traj_diff), or k_max. */
static int reference_build(const emg_scene *scene, double dt, long steps, long every, int k_min, int k_max,
                           double tol, int quiet, reference *ref, emg_error *err)
{
    memset(ref, 0, sizeof *ref);
    ref->tol = tol;
    ref->change = INFINITY;
    const emg_engine *rk4 = emg_engine_find("rk4");
    traj prev = {0};
    int have_prev = 0;
    for (int k = k_min; k <= k_max; ++k) {
        double scale = ldexp(1.0, k);
        long s = steps * (long)scale, ev = every * (long)scale;
        traj cur;
        if (traj_init(&cur, scene->gyro_count, sample_count(steps, every), err) != 0) {
            if (have_prev) traj_free(&prev);
            return -1;
        }
        char label[64];
        snprintf(label, sizeof label, "reference h=dt/%ld", (long)scale);
        cli_progress p;
        cli_progress_start(&p, label);
        cli_run_info info;
        emg_status st = cli_run_engine(rk4, scene, dt / scale, s, ev, traj_append, &cur, &p, &info, err);
        cli_progress_end(&p);
        ref->wall_s += info.wall_s;
        if (st != EMG_OK) {
            traj_free(&cur);
            if (have_prev) traj_free(&prev);
            return -1;
        }
        if (have_prev) {
            ref->change = traj_diff(&prev, &cur);
            traj_free(&prev);
        }
        prev = cur;
        have_prev = 1;
        ref->h = dt / scale;
        ref->halvings = k;
        ref->steps = s;
        if (!quiet && isatty(STDERR_FILENO))
            fprintf(stderr, "reference: RK4 h = %.6g s, change on halving %.3g\n", ref->h, ref->change);
        if (ref->change < tol) {
            ref->converged = 1;
            break;
        }
    }
    ref->tr = prev;
    return 0;
}

/* ---- engine runs ------------------------------------------------------- */

typedef struct engine_row {
    const emg_engine *engine;
    int created;        /* create succeeded */
    int ok;             /* ran to the end */
    char reason[640];   /* why not, when !ok */
    traj tr;
    errors err;
    long steps;
    double wall_per_step_s;
    char warning[256];
} engine_row;

static void engine_row_run(engine_row *row, const emg_scene *scene, double dt, long steps, long every,
                           const reference *ref)
{
    emg_error err;
    if (traj_init(&row->tr, scene->gyro_count, sample_count(steps, every), &err) != 0) {
        snprintf(row->reason, sizeof row->reason, "%s", err.message);
        return;
    }
    char label[64];
    snprintf(label, sizeof label, "engine %s", row->engine->name);
    cli_progress p;
    cli_progress_start(&p, label);
    cli_run_info info;
    emg_status st = cli_run_engine(row->engine, scene, dt, steps, every, traj_append, &row->tr, &p, &info, &err);
    cli_progress_end(&p);
    row->created = info.created;
    row->steps = info.steps_done;
    row->wall_per_step_s = info.steps_done > 0 ? info.wall_s / (double)info.steps_done : 0.0;
    snprintf(row->warning, sizeof row->warning, "%s", info.warning);
    if (st != EMG_OK) {
        if (!info.created)
            snprintf(row->reason, sizeof row->reason, "cannot run this scene: %s", err.message);
        else
            snprintf(row->reason, sizeof row->reason, "failed after %ld steps (t = %.17g s): %s", info.steps_done,
                     (double)info.steps_done * dt, err.message);
    } else {
        row->ok = 1;
    }
    if (row->tr.n > 0) errors_eval(scene, &row->tr, &ref->tr, &row->err);
}

/* ---- plot -------------------------------------------------------------- */

/* Is `name` an executable on PATH? */
static int on_path(const char *name)
{
    const char *path = getenv("PATH");
    if (!path) return 0;
    char buf[4096];
    while (*path) {
        const char *colon = strchr(path, ':');
        size_t len = colon ? (size_t)(colon - path) : strlen(path);
        if (len > 0 && len + strlen(name) + 2 < sizeof buf) {
            memcpy(buf, path, len);
            buf[len] = '/';
            strcpy(buf + len + 1, name);
            if (access(buf, X_OK) == 0) return 1;
        }
        path += len;
        if (*path == ':') ++path;
    }
    return 0;
}

/* Write `s` as a gnuplot single-quoted string ('' escapes a quote). */
static void gp_quoted(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; ++s) {
        if (*s == '\'') fputc('\'', f);
        fputc(*s, f);
    }
    fputc('\'', f);
}

/* The plot data as a wide CSV: t, then for the reference and every engine
 * that produced samples, per gyro: w_norm [rad/s], theta, psi (unwrapped)
 * [rad], err_axis (|axis_world - axis_world_ref|, 0 for the reference).
 * Samples after an engine failed are empty fields. */
static int write_plot_csv(const char *path, const emg_scene *scene, const reference *ref, engine_row *rows,
                          int nrows)
{
    cli_out out;
    if (cli_out_open(&out, path) != 0) return -1;
    int G = scene->gyro_count;
    const traj *series[MAX_ENGINES + 1];
    const char *names[MAX_ENGINES + 1];
    int ns = 0;
    series[ns] = &ref->tr;
    names[ns++] = "reference";
    for (int r = 0; r < nrows; ++r)
        if (rows[r].tr.n > 0) {
            series[ns] = &rows[r].tr;
            names[ns++] = rows[r].engine->name;
        }
    fprintf(out.f, "t");
    for (int s = 0; s < ns; ++s)
        for (int g = 0; g < G; ++g)
            fprintf(out.f, ",%s.g%d.w_norm,%s.g%d.theta,%s.g%d.psi,%s.g%d.err_axis", names[s], g, names[s], g,
                    names[s], g, names[s], g);
    fprintf(out.f, "\n");
    double *prev = malloc((size_t)ns * (size_t)G * 3 * sizeof *prev);
    if (!prev) {
        cli_out_abort(&out);
        fprintf(stderr, "emgyro: out of memory\n");
        return -1;
    }
    for (int s = 0; s < ns; ++s)
        for (int g = 0; g < G; ++g) memcpy(&prev[(s * G + g) * 3], scene->gyros[g].euler0, 3 * sizeof(double));
    for (long i = 0; i < ref->tr.n; ++i) {
        fprintf(out.f, "%.17g", ref->tr.t[i]);
        for (int s = 0; s < ns; ++s)
            for (int g = 0; g < G; ++g) {
                if (i >= series[s]->n) {
                    fprintf(out.f, ",,,,");
                    continue;
                }
                const emg_state *st = &series[s]->s[i * G + g];
                double *e = &prev[(s * G + g) * 3];
                cli_euler_unwrapped(st, e);
                double za[3], zr[3];
                cli_axis_world(st, za);
                cli_axis_world(&ref->tr.s[i * G + g], zr);
                double dz[3] = {za[0] - zr[0], za[1] - zr[1], za[2] - zr[2]};
                fprintf(out.f, ",%.17g,%.17g,%.17g,%.17g", emg_vec3_norm(st->w_body), e[1], e[0], emg_vec3_norm(dz));
            }
        fprintf(out.f, "\n");
    }
    free(prev);
    return cli_out_commit(&out);
}

/* A fixed colour per engine, so plots of different scenes read alike. */
static const char *engine_colour(const char *name)
{
    static const struct { const char *name, *rgb; } k[] = {
        {"rk4", "#1f77b4"}, {"averaged", "#d62728"}, {"ode", "#2ca02c"}, {"ode-quick", "#ff7f0e"},
        {"bullet", "#9467bd"},
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; ++i)
        if (strcmp(k[i].name, name) == 0) return k[i].rgb;
    return "#000000";
}

/* Draw |w|(t), theta(t), psi(t) of every series and each engine's axis
 * error (log scale) from the data CSV into png_path with gnuplot
 * (pngcairo), through a temporary file. Returns 0, 1 when gnuplot is
 * missing (said on stderr), -1 on failure. */
static int draw_plot(const char *png_path, const char *csv_path, const emg_scene *scene, const reference *ref,
                     engine_row *rows, int nrows, double t_end)
{
    if (!on_path("gnuplot")) {
        fprintf(stderr, "emgyro: gnuplot is not installed (not on PATH): no plot drawn; the data is in %s\n",
                csv_path);
        return 1;
    }
    cli_out png;
    if (cli_out_open(&png, png_path) != 0) return -1;
    fclose(png.f); /* gnuplot writes the temporary file by name */
    png.f = NULL;
    char script_path[4300];
    snprintf(script_path, sizeof script_path, "%s.gp-XXXXXX", png.tmp_path);
    int fd = mkstemp(script_path);
    if (fd < 0) {
        fprintf(stderr, "emgyro: cannot write the gnuplot script beside %s: %s\n", png_path, strerror(errno));
        cli_out_abort(&png);
        return -1;
    }
    cli_cleanup_add(script_path);
    FILE *f = fdopen(fd, "w");
    int G = scene->gyro_count;
    int gshow = G < 4 ? G : 4; /* at most 4 gyros in the plot */
    fprintf(f, "set terminal pngcairo size 1200,1600 enhanced font 'Sans,11'\nset output ");
    gp_quoted(f, png.tmp_path);
    fprintf(f, "\nset datafile separator ','\nset key outside right top\nset grid\nset xrange [0:%.17g]\n", t_end);
    /* the same plot width in every panel, whatever the key's width */
    fprintf(f, "set lmargin at screen 0.08\nset rmargin at screen %s\n", G > 1 ? "0.60" : "0.80");
    fprintf(f, "set multiplot layout 4,1 title ");
    char title[512];
    snprintf(title, sizeof title, "%s: engines against the RK4 reference (h = %.3g s), t = 0 to %g s%s", scene->name,
             ref->h, t_end, G > gshow ? " (first 4 gyros)" : "");
    gp_quoted(f, title);
    fprintf(f, "\n");
    static const char *const quantity[4] = {"|w| [rad/s]", "theta [rad]", "psi [rad]",
                                            "|axis - axis_{ref}| (world)"};
    for (int q = 0; q < 4; ++q) {
        fprintf(f, "set ylabel '%s'\n", quantity[q]);
        if (q == 3) fprintf(f, "set logscale y\nset format y '10^{%%L}'\nset xlabel 't [s]'\n");
        fprintf(f, "plot ");
        int first = 1, col_series = 0;
        for (int s = 0; s <= nrows; ++s) {
            const char *name;
            if (s == 0) {
                name = "RK4 reference";
            } else {
                if (rows[s - 1].tr.n == 0) continue;
                name = rows[s - 1].engine->name;
            }
            for (int g = 0; g < gshow && !(q == 3 && s == 0); ++g) {
                int col = 2 + (col_series * G + g) * 4 + q;
                if (!first) fprintf(f, ", \\\n     ");
                gp_quoted(f, csv_path);
                char t[128];
                if (G > 1)
                    snprintf(t, sizeof t, "%s gyro %d", name, g);
                else
                    snprintf(t, sizeof t, "%s", name);
                if (s == 0)
                    fprintf(f, " using 1:%d with lines lw 4 lc rgb '#b8b8b8' title ", col);
                else if (q == 3)
                    fprintf(f, " using 1:($%d > 0 ? $%d : 1/0) with lines lw 1 lc rgb '%s' dt %d title ", col, col,
                            engine_colour(name), 1 + g);
                else
                    fprintf(f, " using 1:%d with lines lw 1 lc rgb '%s' dt %d title ", col, engine_colour(name),
                            1 + g);
                gp_quoted(f, t);
                first = 0;
            }
            ++col_series;
        }
        if (first) fprintf(f, "NaN notitle");
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\nset output\n");
    if (fclose(f) != 0) {
        fprintf(stderr, "emgyro: cannot write the gnuplot script %s\n", script_path);
        remove(script_path);
        cli_cleanup_remove(script_path);
        cli_out_abort(&png);
        return -1;
    }
    char *argv[] = {"gnuplot", script_path, NULL};
    pid_t pid;
    int rc = posix_spawnp(&pid, "gnuplot", NULL, NULL, argv, environ);
    int status = 0;
    if (rc == 0) {
        while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
    }
    remove(script_path);
    cli_cleanup_remove(script_path);
    struct stat sb;
    if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0 || stat(png.tmp_path, &sb) != 0 ||
        sb.st_size == 0) {
        fprintf(stderr, "emgyro: gnuplot failed to draw %s (%s); the data is in %s\n", png_path,
                rc != 0 ? strerror(rc) : "non-zero exit status", csv_path);
        cli_out_abort(&png);
        return -1;
    }
    mode_t mask = umask(0);
    umask(mask);
    chmod(png.tmp_path, 0666 & ~mask);
    if (rename(png.tmp_path, png.path) != 0) {
        fprintf(stderr, "emgyro: cannot write %s: %s\n", png_path, strerror(errno));
        cli_out_abort(&png);
        return -1;
    }
    cli_cleanup_remove(png.tmp_path);
    return 0;
}

/* FILE.png -> FILE.csv (or FILE.png.csv when it does not end in .png). */
static void csv_path_for(const char *png, char *out, size_t size)
{
    size_t n = strlen(png);
    if (n > 4 && strcmp(png + n - 4, ".png") == 0)
        snprintf(out, size, "%.*s.csv", (int)(n - 4), png);
    else
        snprintf(out, size, "%s.csv", png);
}

/* ---- options shared by compare and converge ---------------------------- */

typedef struct cmp_opts {
    const char *scene_path;  /* NULL: the built-in default */
    const char *engines;     /* NULL: all */
    const char *plot;        /* --plot FILE.png or NULL */
    int json;
    int have_dt, have_t_end, have_every;
    double dt, t_end;
    long every;
    long levels;             /* converge */
    double ref_tol;
    long ref_max_halvings;
} cmp_opts;

/* Parse the options of compare (converge = 0) or converge (1). Returns 0,
 * 1 after printing help, or -1 after an error. */
static int cmp_parse(int argc, char **argv, int converge, cmp_opts *o, void (*help)(FILE *))
{
    memset(o, 0, sizeof *o);
    o->levels = 4;
    o->ref_tol = 1e-10;
    o->ref_max_halvings = 10;
    const char *cmd = converge ? "converge" : "compare";
    for (int i = 1; i < argc;) {
        const char *v;
        int r;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help(stdout);
            return 1;
        }
        if (strcmp(argv[i], "--json") == 0) {
            o->json = 1;
            ++i;
        } else if ((r = cli_take_value(argc, argv, &i, "--engines", &v))) {
            if (r < 0) return -1;
            o->engines = v;
        } else if ((r = cli_take_value(argc, argv, &i, "--dt", &v))) {
            if (r < 0 || cli_parse_positive("--dt", v, 0, &o->dt)) return -1;
            o->have_dt = 1;
        } else if ((r = cli_take_value(argc, argv, &i, "--t-end", &v))) {
            if (r < 0 || cli_parse_positive("--t-end", v, 0, &o->t_end)) return -1;
            o->have_t_end = 1;
        } else if ((r = cli_take_value(argc, argv, &i, "--every", &v))) {
            if (r < 0 || cli_parse_long("--every", v, 1, 1000000000L, &o->every)) return -1;
            o->have_every = 1;
        } else if ((r = cli_take_value(argc, argv, &i, "--ref-tol", &v))) {
            if (r < 0 || cli_parse_positive("--ref-tol", v, 0, &o->ref_tol)) return -1;
        } else if ((r = cli_take_value(argc, argv, &i, "--ref-max-halvings", &v))) {
            if (r < 0 || cli_parse_long("--ref-max-halvings", v, 1, 24, &o->ref_max_halvings)) return -1;
        } else if (!converge && (r = cli_take_value(argc, argv, &i, "--plot", &v))) {
            if (r < 0) return -1;
            o->plot = v;
        } else if (converge && (r = cli_take_value(argc, argv, &i, "--levels", &v))) {
            if (r < 0 || cli_parse_long("--levels", v, 2, 12, &o->levels)) return -1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "emgyro %s: unknown option \"%s\" (see emgyro %s --help)\n", cmd, argv[i], cmd);
            return -1;
        } else if (!o->scene_path) {
            o->scene_path = argv[i++];
        } else {
            fprintf(stderr, "emgyro %s: one scene only (got \"%s\" and \"%s\")\n", cmd, o->scene_path, argv[i]);
            return -1;
        }
    }
    if (!o->scene_path) {
        fprintf(stderr, "emgyro %s: no scene file given (usage: emgyro %s SCENE ...; see --help)\n", cmd, cmd);
        return -1;
    }
    return 0;
}

static void add_errors_json(cJSON *o, const errors *e)
{
    cJSON *x = cJSON_AddObjectToObject(o, "max_error");
    cli_json_number(x, "axis_world", e->axis);
    cli_json_number(x, "theta", e->theta);
    cli_json_number(x, "psi", e->psi);
    cli_json_number(x, "w_norm", e->w_norm);
    cli_json_number(x, "w_body", e->w_body);
    cJSON *d = cJSON_AddObjectToObject(o, "max_invariant_drift");
    cli_json_number(d, "energy", e->d_energy);
    cli_json_number(d, "axial_momentum", e->d_axial);
    cli_json_number(d, "p_psi", e->d_p_psi);
}

static void add_reference_json(cJSON *root, const reference *ref)
{
    cJSON *r = cJSON_AddObjectToObject(root, "reference");
    cJSON_AddStringToObject(r, "engine", "rk4");
    cli_json_number(r, "h", ref->h);
    cli_json_number(r, "halvings", ref->halvings);
    cli_json_number(r, "steps", (double)ref->steps);
    cli_json_number(r, "change_on_halving", ref->change);
    cli_json_number(r, "tolerance", ref->tol);
    cJSON_AddBoolToObject(r, "converged", ref->converged);
}

static int print_json(cJSON *root)
{
    char *text = cJSON_Print(root);
    int bad = !text || printf("%s\n", text) < 0 || !cli_stdout_ok();
    int e = errno;
    cJSON_free(text);
    cJSON_Delete(root);
    if (bad) cli_stdout_report(text ? e : ENOMEM);
    return bad ? -1 : 0;
}

static void print_reference(const reference *ref, double dt)
{
    if (ref->converged)
        printf("reference: RK4 at h = %.17g s (dt/2^%d, %ld steps): halving it changes the states by %.3g < %.3g\n",
               ref->h, ref->halvings, ref->steps, ref->change, ref->tol);
    else
        printf("reference: RK4 at h = %.17g s (dt/2^%d = %.17g/2^%d, %ld steps): NOT converged, halving it still "
               "changes the states by %.3g >= %.3g (raise --ref-max-halvings or loosen --ref-tol)\n",
               ref->h, ref->halvings, dt, ref->halvings, ref->steps, ref->change, ref->tol);
}

/* ---- compare ----------------------------------------------------------- */

static void compare_help(FILE *f)
{
    fprintf(f,
            "usage: emgyro compare SCENE [--engines LIST] [--dt H] [--t-end T] [--every N]\n"
            "                      [--plot FILE.png] [--json] [--ref-tol TOL] [--ref-max-halvings K]\n"
            "\n"
            "Run every engine of LIST (comma-separated; default: all built in) on SCENE at\n"
            "step H (default: the scene's dt) to T (default: the scene's t_end), sample the\n"
            "states every N steps (default: output_every), and compare them with a reference:\n"
            "RK4 at H/2, H/4, ... until halving the step changes the sampled states (world\n"
            "symmetry axis, and body w relative to max(1, |w|)) by less than TOL (default\n"
            "1e-10), at most K halvings (default 10); the step used is printed.\n"
            "\n"
            "A row per engine: the maximum over the samples of the error in the world-frame\n"
            "symmetry axis (|axis - axis_ref|), theta, psi (unwrapped) [rad], |w| and body w\n"
            "[rad/s]; the largest difference of each invariant (energy [J], C wz and p_psi\n"
            "[kg m^2/s]) from the reference's value at the same time (= its drift when the\n"
            "scene has no damping); steps; wall time per step [s]. An engine that cannot\n"
            "run the scene (e.g. the averaged predictor refusing it) gets a row saying why.\n"
            "\n"
            "--plot FILE.png draws |w|(t), theta(t), psi(t) for the reference and every\n"
            "engine with gnuplot (pngcairo) and writes the data to FILE.csv; without gnuplot\n"
            "it says so and still writes the CSV. --json prints one JSON document instead.\n"
            "\n"
            "engines:\n");
    cli_print_engines(f);
}

/* Compare with options `o`; `scene` is owned by the caller. `note` (may be
 * NULL) is printed under the header. */
static int compare_scene(const emg_scene *scene, const cmp_opts *o, const char *note)
{
    const emg_engine *engines[MAX_ENGINES];
    int ne = cli_parse_engines(o->engines, engines, MAX_ENGINES);
    if (ne < 0) return CLI_EXIT_USAGE;
    double dt = o->have_dt ? o->dt : scene->dt;
    double t_end = o->have_t_end ? o->t_end : scene->t_end;
    long every = o->have_every ? o->every : scene->output_every;
    if (dt > t_end) {
        fprintf(stderr, "emgyro compare: the step dt = %.17g s is larger than t_end = %.17g s (allowed: dt <= t_end)\n",
                dt, t_end);
        return CLI_EXIT_USAGE;
    }
    if (t_end / dt > 2e9) {
        fprintf(stderr, "emgyro compare: t_end / dt = %.17g steps is too many (allowed: at most 2e9)\n", t_end / dt);
        return CLI_EXIT_USAGE;
    }
    long steps = cli_steps_for(t_end, dt);
    t_end = (double)steps * dt;
    if (every > steps) every = steps;

    /* open the outputs first: an unwritable path fails before any work */
    char csv_path[4200] = "";
    if (o->plot) {
        csv_path_for(o->plot, csv_path, sizeof csv_path);
        cli_out probe;
        if (cli_out_open(&probe, o->plot) != 0) return CLI_EXIT_FAILURE;
        cli_out_abort(&probe);
        if (cli_out_open(&probe, csv_path) != 0) return CLI_EXIT_FAILURE;
        cli_out_abort(&probe);
    }

    reference ref;
    emg_error err;
    if (reference_build(scene, dt, steps, every, 1, (int)o->ref_max_halvings, o->ref_tol, o->json, &ref, &err) != 0) {
        fprintf(stderr, "emgyro compare: the RK4 reference failed: %s\n", err.message);
        return CLI_EXIT_FAILURE;
    }
    engine_row rows[MAX_ENGINES];
    memset(rows, 0, sizeof rows);
    for (int r = 0; r < ne; ++r) {
        rows[r].engine = engines[r];
        engine_row_run(&rows[r], scene, dt, steps, every, &ref);
    }

    int rc = CLI_EXIT_OK;
    if (o->json) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "command", "compare");
        cJSON_AddStringToObject(root, "scene", scene->name);
        cli_json_number(root, "gyros", scene->gyro_count);
        cli_json_number(root, "dt", dt);
        cli_json_number(root, "t_end", t_end);
        cli_json_number(root, "scene_t_end", scene->t_end);
        cli_json_number(root, "every", (double)every);
        cli_json_number(root, "samples", (double)ref.tr.n);
        if (note) cJSON_AddStringToObject(root, "note", note);
        add_reference_json(root, &ref);
        cJSON *arr = cJSON_AddArrayToObject(root, "engines");
        for (int r = 0; r < ne; ++r) {
            cJSON *e = cJSON_CreateObject();
            cJSON_AddStringToObject(e, "engine", rows[r].engine->name);
            cJSON_AddStringToObject(e, "status", rows[r].ok ? "ok" : (rows[r].created ? "failed" : "unavailable"));
            if (!rows[r].ok) cJSON_AddStringToObject(e, "reason", rows[r].reason);
            if (rows[r].tr.n > 0) add_errors_json(e, &rows[r].err);
            cli_json_number(e, "steps", (double)rows[r].steps);
            cli_json_number(e, "wall_time_per_step", rows[r].wall_per_step_s);
            if (rows[r].warning[0]) cJSON_AddStringToObject(e, "warning", rows[r].warning);
            cJSON_AddItemToArray(arr, e);
        }
        if (print_json(root) != 0) rc = CLI_EXIT_FAILURE;
    } else {
        printf("scene %s: %d gyro%s, dt = %.17g s, t_end = %.17g s, %ld steps, sampled every %ld steps (%ld samples)\n",
               scene->name, scene->gyro_count, scene->gyro_count == 1 ? "" : "s", dt, t_end, steps, every, ref.tr.n);
        if (note) printf("note: %s\n", note);
        print_reference(&ref, dt);
        printf("max over the run, against the reference; drift = max |I - I_ref| of each invariant\n");
        printf("%-10s %-23s %-23s %-23s %-23s %-23s %-23s %-23s %-23s %-10s %s\n", "engine", "err_axis_world",
               "err_theta[rad]", "err_psi[rad]", "err_|w|[rad/s]", "err_w_body[rad/s]", "drift_energy[J]",
               "drift_C_wz", "drift_p_psi", "steps", "wall_s/step");
        for (int r = 0; r < ne; ++r) {
            const engine_row *row = &rows[r];
            if (!row->ok && row->tr.n <= 1) {
                printf("%-10s %s\n", row->engine->name, row->reason);
                continue;
            }
            const errors *e = &row->err;
            printf("%-10s %-23.17g %-23.17g %-23.17g %-23.17g %-23.17g %-23.17g %-23.17g %-23.17g %-10ld %.3g\n",
                   row->engine->name, e->axis, e->theta, e->psi, e->w_norm, e->w_body, e->d_energy, e->d_axial,
                   e->d_p_psi, row->steps, row->wall_per_step_s);
            if (!row->ok) printf("%-10s   (errors up to the failure) %s\n", "", row->reason);
            if (row->warning[0]) printf("%-10s   warning: %s\n", "", row->warning);
        }
    }
    if (o->plot) {
        if (write_plot_csv(csv_path, scene, &ref, rows, ne) != 0) {
            rc = CLI_EXIT_FAILURE;
        } else {
            int p = draw_plot(o->plot, csv_path, scene, &ref, rows, ne, t_end);
            if (p < 0) rc = CLI_EXIT_FAILURE;
            if (!o->json) {
                if (p == 0)
                    printf("plot: %s (|w|, theta, psi against t), data: %s\n", o->plot, csv_path);
                else
                    printf("plot: not drawn (gnuplot missing or failed), data: %s\n", csv_path);
            }
        }
    }
    for (int r = 0; r < ne; ++r) traj_free(&rows[r].tr);
    traj_free(&ref.tr);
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
 * scene over at most DEFAULT_T_END seconds (its full 300 s: about 15 s of
 * RK4 reference here). */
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
    memset(&o, 0, sizeof o);
    o.plot = "emgyro-default.png";
    o.ref_tol = 1e-10;
    o.ref_max_halvings = 10;
    o.have_t_end = 1;
    o.t_end = DEFAULT_T_END < scene.t_end ? DEFAULT_T_END : scene.t_end;
    char note[512] = "";
    if (o.t_end < scene.t_end)
        snprintf(note, sizeof note,
             "the built-in scene %s (the paper's Figure 3) compared over t = 0 to %g s of its %g s, to keep this quick; "
             "the full run: emgyro compare scenes/paper-fig3.json --plot FILE.png",
             scene.name, o.t_end, scene.t_end);
    printf("emgyro %s: no command given, running the default comparison (emgyro --help for the commands)\n",
           emg_version());
    int rc = compare_scene(&scene, &o, note[0] ? note : NULL);
    if (rc == CLI_EXIT_OK) printf("wrote emgyro-default.png and emgyro-default.csv in the current folder\n");
    emg_scene_free(&scene);
    return rc;
}

/* ---- converge ---------------------------------------------------------- */

static void converge_help(FILE *f)
{
    fprintf(f,
            "usage: emgyro converge SCENE [--engines LIST] [--dt H] [--levels K] [--t-end T]\n"
            "                       [--every N] [--json] [--ref-tol TOL] [--ref-max-halvings M]\n"
            "\n"
            "Run every engine of LIST (default: all) on SCENE at steps H, H/2, ..., H/2^(K-1)\n"
            "(H default: the scene's dt; K default 4, 2 to 12) to T (default: the scene's\n"
            "t_end), sampled at the same instants (every N steps of H), and measure each\n"
            "against an RK4 reference refined from H/2^K until halving changes it by less\n"
            "than TOL (default 1e-10). Per engine and step: the maximum error in the world-\n"
            "frame symmetry axis and in body w [rad/s] (docs/physics.md section 8), and the\n"
            "observed order log2(e(h)/e(h/2)) of each. Choose H so that the finest errors\n"
            "stay well above the reference's own error (about TOL/15), or the last orders\n"
            "measure the reference. --json prints one JSON document.\n"
            "\n"
            "engines:\n");
    cli_print_engines(f);
}

int cli_cmd_converge(int argc, char **argv)
{
    cmp_opts o;
    int p = cmp_parse(argc, argv, 1, &o, converge_help);
    if (p != 0) return p > 0 ? CLI_EXIT_OK : CLI_EXIT_USAGE;
    emg_scene scene;
    if (cli_load_scene(o.scene_path, &scene) != 0) return CLI_EXIT_USAGE;
    const emg_engine *engines[MAX_ENGINES];
    int ne = cli_parse_engines(o.engines, engines, MAX_ENGINES);
    if (ne < 0) {
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    double H = o.have_dt ? o.dt : scene.dt;
    double t_end = o.have_t_end ? o.t_end : scene.t_end;
    long every = o.have_every ? o.every : scene.output_every;
    int K = (int)o.levels;
    if (H > t_end) {
        fprintf(stderr, "emgyro converge: the step dt = %.17g s is larger than t_end = %.17g s (allowed: dt <= t_end)\n",
                H, t_end);
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    if (t_end / H * ldexp(1.0, K - 1) > 2e9) {
        fprintf(stderr, "emgyro converge: t_end / (H / 2^(K-1)) = %.3g steps is too many (allowed: at most 2e9)\n",
                t_end / H * ldexp(1.0, K - 1));
        emg_scene_free(&scene);
        return CLI_EXIT_USAGE;
    }
    long steps = cli_steps_for(t_end, H);
    t_end = (double)steps * H;
    if (every > steps) every = steps;
    int kmax = (int)o.ref_max_halvings;
    if (kmax < K + 1) kmax = K + 1;
    reference ref;
    emg_error err;
    if (reference_build(&scene, H, steps, every, K, kmax, o.ref_tol, o.json, &ref, &err) != 0) {
        fprintf(stderr, "emgyro converge: the RK4 reference failed: %s\n", err.message);
        emg_scene_free(&scene);
        return CLI_EXIT_FAILURE;
    }
    cJSON *root = NULL, *arr = NULL;
    if (o.json) {
        root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "command", "converge");
        cJSON_AddStringToObject(root, "scene", scene.name);
        cli_json_number(root, "dt", H);
        cli_json_number(root, "t_end", t_end);
        cli_json_number(root, "levels", K);
        add_reference_json(root, &ref);
        arr = cJSON_AddArrayToObject(root, "engines");
    } else {
        printf("scene %s: %d gyro%s, H = %.17g s, t_end = %.17g s, %d levels H ... H/%ld\n", scene.name,
               scene.gyro_count, scene.gyro_count == 1 ? "" : "s", H, t_end, K, (long)ldexp(1.0, K - 1));
        print_reference(&ref, H);
        printf("%-10s %-23s %-23s %-8s %-23s %-8s %-10s %s\n", "engine", "h[s]", "err_axis_world", "order",
               "err_w_body[rad/s]", "order", "steps", "wall_s/step");
    }
    for (int r = 0; r < ne; ++r) {
        cJSON *ej = NULL, *lv = NULL;
        if (o.json) {
            ej = cJSON_CreateObject();
            cJSON_AddStringToObject(ej, "engine", engines[r]->name);
            lv = cJSON_AddArrayToObject(ej, "levels");
            cJSON_AddItemToArray(arr, ej);
        }
        double prev_axis = 0.0, prev_w = 0.0, max_abs_order = 0.0;
        int have_prev = 0, levels_done = 0;
        const char *status = "ok";
        for (int j = 0; j < K; ++j) {
            double scale = ldexp(1.0, j);
            engine_row row;
            memset(&row, 0, sizeof row);
            row.engine = engines[r];
            engine_row_run(&row, &scene, H / scale, steps * (long)scale, every * (long)scale, &ref);
            if (!row.ok) {
                status = row.created ? "failed" : "unavailable";
                if (o.json) {
                    cJSON_AddStringToObject(ej, "reason", row.reason);
                } else {
                    printf("%-10s %-23.17g %s\n", engines[r]->name, H / scale, row.reason);
                }
                traj_free(&row.tr);
                break;
            }
            double oa = have_prev ? log2(prev_axis / row.err.axis) : NAN;
            double ow = have_prev ? log2(prev_w / row.err.w_body) : NAN;
            if (have_prev) max_abs_order = fmax(max_abs_order, fmax(fabs(oa), fabs(ow)));
            ++levels_done;
            if (o.json) {
                cJSON *l = cJSON_CreateObject();
                cli_json_number(l, "h", H / scale);
                cli_json_number(l, "err_axis_world", row.err.axis);
                cli_json_number(l, "err_w_body", row.err.w_body);
                if (have_prev && isfinite(oa)) cli_json_number(l, "order_axis_world", oa);
                else cJSON_AddNullToObject(l, "order_axis_world");
                if (have_prev && isfinite(ow)) cli_json_number(l, "order_w_body", ow);
                else cJSON_AddNullToObject(l, "order_w_body");
                cli_json_number(l, "steps", (double)row.steps);
                cli_json_number(l, "wall_time_per_step", row.wall_per_step_s);
                cJSON_AddItemToArray(lv, l);
            } else {
                char so[32] = "-", sw[32] = "-";
                if (have_prev) {
                    snprintf(so, sizeof so, "%.3f", oa);
                    snprintf(sw, sizeof sw, "%.3f", ow);
                }
                printf("%-10s %-23.17g %-23.17g %-8s %-23.17g %-8s %-10ld %.3g\n", engines[r]->name, H / scale,
                       row.err.axis, so, row.err.w_body, sw, row.steps, row.wall_per_step_s);
            }
            prev_axis = row.err.axis;
            prev_w = row.err.w_body;
            have_prev = 1;
            traj_free(&row.tr);
        }
        /* An error that does not move with h (the averaged predictor: a closed form, h only
         * sets the output times) has no order of convergence: say so rather than "0.000". */
        int h_independent = levels_done >= 2 && strcmp(status, "ok") == 0 && max_abs_order < 0.05;
        if (o.json && ej) cJSON_AddBoolToObject(ej, "h_independent", h_independent);
        else if (!o.json && h_independent)
            printf("%-10s the error does not depend on h (|order| < 0.05): no order of convergence to observe\n",
                   engines[r]->name);
        if (o.json) cJSON_AddStringToObject(ej, "status", status);
    }
    int rc = CLI_EXIT_OK;
    if (o.json && print_json(root) != 0) rc = CLI_EXIT_FAILURE;
    traj_free(&ref.tr);
    emg_scene_free(&scene);
    return rc;
}
