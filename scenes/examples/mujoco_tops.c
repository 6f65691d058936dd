/* mujoco_tops: an ordinary MuJoCo program (a floor and three spinning
 * tops, each a disc on a spherical tip, free joints, MuJoCo's contacts)
 * to which emgyro is added in a handful of lines, marked "emgyro:" below.
 * The tops carry a charge in a vertical magnetic field; they are free
 * bodies: weight by MuJoCo's gravity, the Lorentz force at the charge
 * (with the charge's own velocity), added by the emgyro dispatcher in
 * mjcb_passive at every evaluation (four per step with RK4).
 *
 * Usage: emgyro_mujoco_tops [--steps N] [--h SECONDS] [--integrator euler|implicit|rk4] [--no-emgyro]
 * Prints key=value lines (full precision), one `row` per 100 steps and a
 * summary: the largest total mechanical energy reached, the spins at the
 * end and the number of contacts between two tops. Exit status 0, or 1 with
 * a message on stderr for a bad argument or a failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <mujoco/mujoco.h>
#include "emgyro/emgyro.h"
#include "emgyro/mujoco.h"
#include "example_tops.h"

#define TOP_COUNT 3

/* The scene: three tops with their tip at the body origin O, the centre of
 * mass 4 cm up the axis (disc radius 4 cm, 1 cm thick, 0.2 kg). Top 1
 * slides into top 0. */
static const char k_mjcf[] =
    "<mujoco model=\"tops\">\n"
    "  <option timestep=\"0.001\" gravity=\"0 0 -9.81\">\n"
    "    <flag energy=\"enable\"/>\n"
    "  </option>\n"
    "  <default>\n"
    "    <geom friction=\"0.1\" condim=\"3\"/>\n"
    "  </default>\n"
    "  <worldbody>\n"
    "    <geom name=\"floor\" type=\"plane\" size=\"2 2 0.1\"/>\n"
    "    <body name=\"top0\" pos=\"0 0 0.003\" euler=\"0.05 0 0\">\n"
    "      <freejoint/>\n"
    "      <inertial pos=\"0 0 0.04\" mass=\"0.2\" diaginertia=\"8.1667e-5 8.1667e-5 1.6e-4\"/>\n"
    "      <geom name=\"disc0\" type=\"cylinder\" size=\"0.04 0.005\" pos=\"0 0 0.04\" mass=\"0\"/>\n"
    "      <geom name=\"tip0\" type=\"sphere\" size=\"0.003\" mass=\"0\"/>\n"
    "    </body>\n"
    "    <body name=\"top1\" pos=\"0.1 0.01 0.003\" euler=\"0.1 0.03 0\">\n"
    "      <freejoint/>\n"
    "      <inertial pos=\"0 0 0.04\" mass=\"0.2\" diaginertia=\"8.1667e-5 8.1667e-5 1.6e-4\"/>\n"
    "      <geom name=\"disc1\" type=\"cylinder\" size=\"0.04 0.005\" pos=\"0 0 0.04\" mass=\"0\"/>\n"
    "      <geom name=\"tip1\" type=\"sphere\" size=\"0.003\" mass=\"0\"/>\n"
    "    </body>\n"
    "    <body name=\"top2\" pos=\"-0.2 0.2 0.003\" euler=\"0.15 0.09 0\">\n"
    "      <freejoint/>\n"
    "      <inertial pos=\"0 0 0.04\" mass=\"0.2\" diaginertia=\"8.1667e-5 8.1667e-5 1.6e-4\"/>\n"
    "      <geom name=\"disc2\" type=\"cylinder\" size=\"0.04 0.005\" pos=\"0 0 0.04\" mass=\"0\"/>\n"
    "      <geom name=\"tip2\" type=\"sphere\" size=\"0.003\" mass=\"0\"/>\n"
    "    </body>\n"
    "  </worldbody>\n"
    "</mujoco>\n";

static mjModel *load_model(char *msg, int msg_size)
{
    mjVFS *vfs = malloc(sizeof *vfs);
    if (!vfs) return NULL;
    mj_defaultVFS(vfs);
    mjModel *m = NULL;
    if (mj_makeEmptyFileVFS(vfs, "tops.xml", (int)strlen(k_mjcf)) == 0) {
        memcpy(vfs->filedata[mj_findFileVFS(vfs, "tops.xml")], k_mjcf, strlen(k_mjcf));
        m = mj_loadXML("tops.xml", vfs, msg, msg_size);
    }
    mj_deleteVFS(vfs);
    free(vfs);
    return m;
}

/* Spin about the body's own axis [rad/s]: the free joint's angular velocity is in body axes. */
static double spin(const mjModel *m, const mjData *d, int body)
{
    return d->qvel[m->jnt_dofadr[m->body_jntadr[body]] + 5];
}

/* Each top's spin now [rad/s]. */
static void spins(const mjModel *m, const mjData *d, const int top[TOP_COUNT], double out[TOP_COUNT])
{
    for (int i = 0; i < TOP_COUNT; ++i) out[i] = spin(m, d, top[i]);
}

static const double k_spin0[TOP_COUNT] = {150.0, -120.0, 130.0}; /* rad/s, about each top's axis */

/* Reads the command line into *args and *integrator: 1, or 0 after printing the bad argument. */
static int parse_args(int argc, char **argv, example_tops_args *args, mjtIntegrator *integrator)
{
    *args = example_tops_args_default();
    *integrator = mjINT_EULER;
    for (int i = 1; i < argc; ++i) {
        if (example_tops_common_arg(argc, argv, &i, args)) continue;
        if (!strcmp(argv[i], "--integrator") && i + 1 < argc &&
            (!strcmp(argv[i + 1], "euler") || !strcmp(argv[i + 1], "implicit") || !strcmp(argv[i + 1], "rk4"))) {
            *integrator = !strcmp(argv[i + 1], "euler") ? mjINT_EULER
                : !strcmp(argv[i + 1], "rk4")           ? mjINT_RK4
                                                        : mjINT_IMPLICIT;
            ++i;
            continue;
        }
        fprintf(stderr,
                "mujoco_tops: bad argument '%s' (allowed: --steps N with 1 <= N <= 1e7, --h SECONDS "
                "with 0 < h <= 0.01, --integrator euler|implicit|rk4, --no-emgyro)\n",
                argv[i]);
        return 0;
    }
    return 1;
}

/* ---- an existing MuJoCo scene ---- the tops' bodies and discs (ids into top, disc), spinning, top 1 sliding. */
static void set_up_tops(const mjModel *m, mjData *d, int top[TOP_COUNT], int disc[TOP_COUNT])
{
    for (int i = 0; i < TOP_COUNT; ++i) {
        char name[16];
        snprintf(name, sizeof name, "top%d", i);
        top[i] = mj_name2id(m, mjOBJ_BODY, name);
        snprintf(name, sizeof name, "disc%d", i);
        disc[i] = mj_name2id(m, mjOBJ_GEOM, name);
        int dof = m->jnt_dofadr[m->body_jntadr[top[i]]];
        d->qvel[dof + 5] = k_spin0[i];       /* spin about the body axis */
        if (i == 1) d->qvel[dof + 0] = -0.4; /* slide into top 0 */
    }
}

/* ---- emgyro: charged tops in a vertical field, in a handful of lines ---- (0, or 1 with *err) */
static int add_emgyro(const mjModel *m, mjData *d, const int top[TOP_COUNT], emg_model models[TOP_COUNT],
                      emg_mujoco_gyros **gyros, emg_error *err)
{
    if (emg_mujoco_gyros_create(m, d, gyros, err) != EMG_OK) return 1;
    for (int i = 0; i < TOP_COUNT; ++i) {
        emg_model_def def = emg_model_def_default();
        /* O at the tip (the body origin): the centre of mass is 4 cm up the axis */
        if (emg_mujoco_model_def_from_body(m, top[i], &def, err) != EMG_OK) return 1;
        def.gravity = 9.81;
        def.charge = 0.5 * (i + 1); /* C */
        def.charge_offset = 0.04;   /* m: at the disc's centre */
        def.field_world[2] = 1.0;   /* T */
        if (emg_model_init(&models[i], &def, err) != EMG_OK) return 1;
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = &models[i];
        ad.body_id = top[i];
        if (emg_mujoco_attach(*gyros, &ad, NULL, err) != EMG_OK) return 1;
    }
    return 0;
}

/* The contacts between the discs of two tops in d's current contacts. */
static long disc_disc_contacts(const mjData *d, const int disc[TOP_COUNT])
{
    long count = 0;
    for (int c = 0; c < d->ncon; ++c) {
        int a = d->contact[c].geom1, b = d->contact[c].geom2;
        for (int i = 0; i < TOP_COUNT; ++i)
            for (int j = 0; j < TOP_COUNT; ++j)
                if (i != j && a == disc[i] && b == disc[j]) ++count;
    }
    return count;
}

/* ---- the ordinary simulation loop ---- with its output; 0, 1 after a failure of emgyro's (in *err), or 2 after
 * printing that the state is not finite. */
static int simulate(const mjModel *m, mjData *d, const int top[TOP_COUNT], const int disc[TOP_COUNT],
                    const example_tops_args *args, emg_mujoco_gyros *gyros, emg_error *err)
{
    mj_forward(m, d);
    double e0 = d->energy[0] + d->energy[1], spin_now[TOP_COUNT];
    example_energy_range range = {e0, e0};
    long top_top_contacts = 0;
    printf("tops=%d h=%.17g steps=%ld integrator=%s emgyro=%d\n", TOP_COUNT, args->h, args->steps,
           emg_mujoco_integrator_name(m->opt.integrator), args->use_emgyro);
    printf("energy_initial=%.17g\n", e0);
    for (long k = 0; k < args->steps; ++k) {
        mj_step(m, d);                                                            /* emgyro: forces inside */
        if (args->use_emgyro && emg_mujoco_check(gyros, err) != EMG_OK) return 1; /* emgyro: after each step */
        top_top_contacts += disc_disc_contacts(d, disc);
        mj_energyPos(m, d);
        mj_energyVel(m, d);
        double e = d->energy[0] + d->energy[1];
        if (!isfinite(e) || d->warning[mjWARN_BADQACC].number) {
            fprintf(stderr, "mujoco_tops: the state is not finite at t = %.17g s\n", d->time);
            return 2;
        }
        example_energy_seen(&range, e);
        if ((k + 1) % 100 == 0) {
            spins(m, d, top, spin_now);
            example_tops_row(d->time, e, spin_now, top_top_contacts);
        }
    }
    spins(m, d, top, spin_now);
    example_tops_summary(&range, k_spin0, spin_now, top_top_contacts);
    return 0;
}

int main(int argc, char **argv)
{
    example_tops_args args;
    mjtIntegrator integrator;
    if (!parse_args(argc, argv, &args, &integrator)) return 1;

    char msg[300] = "";
    mjModel *m = load_model(msg, (int)sizeof msg);
    if (!m) {
        fprintf(stderr, "mujoco_tops: MuJoCo refused the model: %s\n", msg);
        return 1;
    }
    m->opt.timestep = args.h;
    m->opt.integrator = integrator;
    mjData *d = mj_makeData(m);
    int top[TOP_COUNT], disc[TOP_COUNT];
    set_up_tops(m, d, top, disc);

    emg_error err;
    emg_error_clear(&err);
    emg_mujoco_gyros *gyros = NULL;
    emg_model models[TOP_COUNT];
    if (args.use_emgyro && add_emgyro(m, d, top, models, &gyros, &err) != 0) goto fail;
    switch (simulate(m, d, top, disc, &args, gyros, &err)) {
    case 0: break;
    case 1: goto fail;
    default: return 1;
    }

    emg_mujoco_gyros_destroy(gyros); /* emgyro: before the model and data go */
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
fail:
    fprintf(stderr, "mujoco_tops: %s: %s\n", err.field, err.message);
    return 1;
}
