/* ode_accurate: the accurate mode in an ordinary 60 Hz ODE program. Two
 * identical worlds side by side, one plain, one with emgyro's accurate mode
 * (lines marked "emgyro:"): a floor, a box on it, a pivoted heavy top (the
 * lagrange-top scene: A = 1, C = 1.3 kg m^2, m = 1 kg, z_G = 0.4 m, theta0 =
 * 0.7 rad, w_body = (0, 0.5, 20) rad/s, its pivot 1 m above the floor) and a
 * free charged top spinning on its tip on the floor. Each world is stepped
 * at 60 Hz for 10 s. The pivoted top's nutation angle theta is compared with
 * the truth, the core's RK4 at 1/3840 s.
 *
 * Usage: emgyro_ode_accurate [--out PREFIX] [--t-end SECONDS]
 * Writes PREFIX.csv (t, theta of the pivoted top plain / accurate / truth,
 * tilt of the free top plain / accurate, box x plain / accurate) and, when
 * gnuplot is on PATH, PREFIX.png (theta against the truth). PREFIX defaults
 * to "ode_accurate". Prints key=value lines: the largest |theta - truth| of
 * each world, the free tops' largest tilts, whether the plot was drawn.
 * Exit status 0, or 1 with a message on stderr.
 */
#define _POSIX_C_SOURCE 200809L /* popen */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ode/ode.h>
#include "emgyro/emgyro.h"
#include "emgyro/ode.h"
#include "example_ode.h"

#define H (1.0 / 60.0)
#define TRUTH_DIVISIONS 64
#define MAX_CONTACTS 4
#define PIVOT_Z 1.0

typedef struct world {
    dWorldID world;
    dSpaceID space;
    dJointGroupID contacts;
    dBodyID pivoted, free_top, box;
    emg_ode_gyros *gyros; /* emgyro: the set */
    int pivoted_index, free_index;
} world;

/* The usual ODE near callback: contact joints with friction. */
static void near_callback(void *data, dGeomID a, dGeomID b)
{
    world *w = data;
    dSurfaceParameters surface;
    memset(&surface, 0, sizeof surface);
    surface.mode = dContactApprox1;
    surface.mu = 0.5;
    example_ode_collide(w->world, w->contacts, a, b, MAX_CONTACTS, &surface);
}

static int fail(const char *what, const emg_error *err)
{
    fprintf(stderr, "emgyro_ode_accurate: %s: %s\n", what, err ? err->message : "failed");
    return 1;
}

/* The pivoted top's and the free top's models. */
static int make_models(emg_model *pivoted, emg_model *free_top)
{
    emg_error err;
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.4;
    d.gravity = 9.81;
    if (emg_model_init(pivoted, &d, &err) != EMG_OK) return fail("pivoted top", &err);
    d = emg_model_def_default();
    d.mass = 0.2;
    d.com_offset = 0.04;
    d.A = 1.5e-4 + d.mass * d.com_offset * d.com_offset;
    d.C = 2.5e-4;
    d.gravity = 9.81;
    d.charge = 0.1;
    d.charge_offset = 0.04;
    d.field_world[2] = 1.0;
    if (emg_model_init(free_top, &d, &err) != EMG_OK) return fail("free top", &err);
    return 0;
}

static int build_world(world *w, const emg_model *pivoted, const emg_state *pivoted0, const emg_model *free_top,
                       int accurate)
{
    emg_error err;
    memset(w, 0, sizeof *w);
    w->world = dWorldCreate();
    dWorldSetGravity(w->world, 0, 0, -9.81);
    w->space = dHashSpaceCreate(0);
    w->contacts = dJointGroupCreate(0);
    dCreatePlane(w->space, 0, 0, 1, 0);
    /* the box */
    w->box = dBodyCreate(w->world);
    dMass m;
    dMassSetBoxTotal(&m, 1.0, 0.3, 0.3, 0.3);
    dBodySetMass(w->box, &m);
    dBodySetPosition(w->box, 1.5, 0.0, 0.15);
    dGeomSetBody(dCreateBox(w->space, 0.3, 0.3, 0.3), w->box);
    /* emgyro: the set, then the pivoted top (body + ball joint at O) */
    if (emg_ode_gyros_create(w->world, &w->gyros, &err) != EMG_OK) return fail("set", &err);
    emg_ode_build_def bd = emg_ode_build_def_default();
    bd.model = pivoted;
    bd.state0 = *pivoted0;
    bd.fixed_point_world[2] = PIVOT_Z;
    dJointID joint;
    if (emg_ode_build_gyro(w->world, &bd, &w->pivoted, &joint, &err) != EMG_OK) return fail("pivoted top", &err);
    emg_ode_attach_def ad = emg_ode_attach_def_default();
    ad.model = pivoted;
    ad.body = w->pivoted;
    ad.fixed_point_world[2] = PIVOT_Z;
    if (emg_ode_attach(w->gyros, &ad, &w->pivoted_index, &err) != EMG_OK) return fail("attach", &err);
    /* the free top: tilted 0.3 rad, 100 rad/s, its tip a 5 mm sphere on the floor */
    bd = emg_ode_build_def_default();
    bd.model = free_top;
    bd.fixed = 0;
    const double e0[3] = {0.0, 0.3, 0.0}, w0[3] = {0.0, 0.0, 100.0};
    emg_state_from_euler(&bd.state0, 0.0, e0, w0, NULL);
    bd.fixed_point_world[0] = -1.0;
    bd.fixed_point_world[2] = 0.005;
    if (emg_ode_build_gyro(w->world, &bd, &w->free_top, NULL, &err) != EMG_OK) return fail("free top", &err);
    dGeomID tip = dCreateSphere(w->space, 0.005);
    dGeomSetBody(tip, w->free_top);
    dGeomSetOffsetPosition(tip, 0, 0, -free_top->def.com_offset);
    ad = emg_ode_attach_def_default();
    ad.model = free_top;
    ad.body = w->free_top;
    ad.fixed = 0;
    if (emg_ode_attach(w->gyros, &ad, &w->free_index, &err) != EMG_OK) return fail("attach", &err);
    /* emgyro: the accurate mode, per gyro */
    if (accurate &&
        (emg_ode_accurate_enable(w->gyros, w->pivoted_index, NULL, &err) != EMG_OK ||
         emg_ode_accurate_enable(w->gyros, w->free_index, NULL, &err) != EMG_OK))
        return fail("accurate mode", &err);
    return 0;
}

static void destroy_world(world *w)
{
    emg_ode_gyros_destroy(w->gyros);
    if (w->contacts) dJointGroupDestroy(w->contacts);
    if (w->space) dSpaceDestroy(w->space);
    if (w->world) dWorldDestroy(w->world);
}

static int step_world(world *w, double t)
{
    emg_error err;
    dSpaceCollide(w->space, w, near_callback);
    /* emgyro: apply, dWorldStep, correct (all three in one call) */
    if (emg_ode_step(w->gyros, t, H, EMG_ODE_STEPPER_WORLD, &err) != EMG_OK) return fail("step", &err);
    dJointGroupEmpty(w->contacts);
    return 0;
}

static double theta_of(const emg_ode_gyros *set, int index, double t)
{
    emg_ode_reading r;
    if (emg_ode_read(set, index, t, &r, NULL) != EMG_OK) return NAN;
    return r.euler[1];
}

static double tilt_of(dBodyID b) { return acos(fmax(-1.0, fmin(1.0, (double)dBodyGetRotation(b)[10]))); }

static int on_path(const char *name)
{
    const char *path = getenv("PATH");
    char buf[4096];
    if (!path) return 0;
    for (const char *p = path; *p;) {
        const char *end = strchr(p, ':');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (len > 0 && len + strlen(name) + 2 < sizeof buf) {
            /* NOLINTNEXTLINE(bugprone-not-null-terminated-result): the snprintf below terminates it */
            memcpy(buf, p, len);
            snprintf(buf + len, sizeof buf - len, "/%s", name);
            FILE *f = fopen(buf, "r");
            if (f) {
                fclose(f);
                return 1;
            }
        }
        if (!end) break;
        p = end + 1;
    }
    return 0;
}

static int plot(const char *prefix)
{
    if (!on_path("gnuplot")) return 0;
    FILE *g = popen("gnuplot", "w");
    if (!g) return 0;
    fprintf(g,
            "set terminal pngcairo size 1000,600\nset output '%s.png'\nset datafile separator ','\n"
            "set termoption noenhanced\nset xlabel 't [s]'\nset ylabel 'theta [rad]'\n"
            "set title 'Pivoted heavy top at 60 Hz: plain ODE, accurate mode and the RK4 truth'\n"
            "plot '%s.csv' every ::1 using 1:2 with lines lw 2 title 'plain ODE', "
            "'' every ::1 using 1:3 with lines lw 4 title 'accurate mode', "
            "'' every ::1 using 1:4 with lines lw 1 dt 2 lc rgb 'black' title 'RK4 truth'\n",
            prefix, prefix);
    return pclose(g) == 0;
}

int main(int argc, char **argv)
{
    const char *prefix = "ode_accurate";
    double t_end = 10.0;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            prefix = argv[++i];
        } else if (!strcmp(argv[i], "--t-end") && i + 1 < argc) {
            char *end;
            t_end = strtod(argv[++i], &end);
            if (*end || !(t_end > 0.0 && t_end <= 1000.0)) {
                fprintf(stderr, "emgyro_ode_accurate: --t-end %s must be a number in (0, 1000] s\n", argv[i]);
                return 1;
            }
        } else {
            fprintf(stderr, "usage: emgyro_ode_accurate [--out PREFIX] [--t-end SECONDS]\n");
            return 1;
        }
    }
    emg_model pivoted, free_top;
    if (make_models(&pivoted, &free_top)) return 1;
    emg_state truth;
    const double e0[3] = {0.0, 0.7, 0.0}, w0[3] = {0.0, 0.5, 20.0};
    emg_state_from_euler(&truth, 0.0, e0, w0, NULL);
    dInitODE2(0);
    world plain = {0}, accurate = {0}; /* destroy_world on both even when the first build fails */
    int failed = build_world(&plain, &pivoted, &truth, &free_top, 0) ||
        build_world(&accurate, &pivoted, &truth, &free_top, 1);
    char path[4096];
    snprintf(path, sizeof path, "%s.csv", prefix);
    FILE *csv = failed ? NULL : fopen(path, "w");
    if (!failed && !csv) {
        fprintf(stderr, "emgyro_ode_accurate: cannot write %s\n", path);
        failed = 1;
    }
    double err_plain = 0.0, err_accurate = 0.0, tilt_plain = 0.0, tilt_accurate = 0.0;
    if (csv)
        fprintf(csv,
                "t,theta_plain,theta_accurate,theta_truth,free_tilt_plain,free_tilt_accurate,box_x_plain,"
                "box_x_accurate\n");
    long steps = lround(t_end / H);
    for (long k = 0; k < steps && !failed; ++k) {
        double t = (double)k * H;
        failed = step_world(&plain, t) || step_world(&accurate, t);
        if (failed) break;
        if (emg_rk4_integrate(&pivoted, &truth, H / TRUTH_DIVISIONS, TRUTH_DIVISIONS, NULL) != EMG_OK) failed = 1;
        double e_truth[3];
        emg_euler_from_quat(truth.q, e_truth);
        double th_p = theta_of(plain.gyros, plain.pivoted_index, t + H);
        double th_a = theta_of(accurate.gyros, accurate.pivoted_index, t + H);
        err_plain = fmax(err_plain, fabs(th_p - e_truth[1]));
        err_accurate = fmax(err_accurate, fabs(th_a - e_truth[1]));
        tilt_plain = fmax(tilt_plain, tilt_of(plain.free_top));
        tilt_accurate = fmax(tilt_accurate, tilt_of(accurate.free_top));
        fprintf(csv, "%.6f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t + H, th_p, th_a, e_truth[1],
                tilt_of(plain.free_top), tilt_of(accurate.free_top), (double)dBodyGetPosition(plain.box)[0],
                (double)dBodyGetPosition(accurate.box)[0]);
    }
    if (csv && fclose(csv) != 0) failed = 1;
    destroy_world(&plain);
    destroy_world(&accurate);
    dCloseODE();
    if (failed) return 1;
    int plotted = plot(prefix);
    printf("csv=%s.csv\nplot=%s\ntheta_err_plain=%.17g\ntheta_err_accurate=%.17g\nfree_tilt_max_plain=%.17g\n"
           "free_tilt_max_accurate=%.17g\n",
           prefix, plotted ? "drawn" : "not drawn (no gnuplot)", err_plain, err_accurate, tilt_plain, tilt_accurate);
    return 0;
}
