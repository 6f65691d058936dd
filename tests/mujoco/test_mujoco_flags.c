/* The disable flags of the model emg_mujoco_build writes
 * (EMG_MUJOCO_BUILD_DISABLEFLAGS: contacts, constraints, sensors,
 * actuation):
 * - the built model has them, and nothing that those stages could act on
 *   (no geom, equality, limit, friction loss, tendon, sensor, actuator);
 * - a user's model keeps its own flags through create, attach, steps and
 *   destroy (only the builder sets flags);
 * - the engines mujoco-euler, mujoco-implicit and mujoco-rk4 (which step the
 *   built model) give, bit for bit, what the same model gives with the
 *   flags cleared, step after step: qpos, qvel, qacc and qfrc_passive of the
 *   two models, and the engine's readings against the flags-off model's, on
 *   scenes of one and of four gyros, with the weight by MuJoCo's gravity and
 *   added by the dispatcher (different g), with Lorentz, Newtonian and
 *   dissipative torques. A flag that changed a result fails here at the
 *   first step it did.
 */
#include "mj_fixture.h"

#define STEPS 1500

/* Gyro i of `scene` for emg_mujoco_build, as the engines build it (ball joint at the fixed point). */
static emg_mujoco_build_gyro build_gyro(const emg_scene *scene, int i)
{
    emg_mujoco_build_gyro g;
    memset(&g, 0, sizeof g);
    g.model = &scene->gyros[i].model;
    g.state0 = scene->gyros[i].state0;
    for (int k = 0; k < 3; ++k) g.fixed_point_world[k] = scene->gyros[i].fixed_point[k];
    g.fixed = 1;
    return g;
}

/* A model of `scene` built as the engine builds it, its flags kept or
 * cleared (then mj_forward again), with every gyro attached. */
typedef struct run {
    mjModel *m;
    mjData *d;
    emg_mujoco_gyros *set;
} run;

static void run_make(const emg_scene *scene, mjtIntegrator integrator, int clear_flags, run *r)
{
    emg_mujoco_build_gyro bg[8];
    int body[8];
    assert_true(scene->gyro_count <= 8);
    int same_g = 1;
    for (int i = 0; i < scene->gyro_count; ++i) {
        bg[i] = build_gyro(scene, i);
        if (scene->gyros[i].model.def.gravity != scene->gyros[0].model.def.gravity) same_g = 0;
    }
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = bg;
    bd.gyro_count = scene->gyro_count;
    bd.integrator = integrator;
    bd.timestep = scene->dt;
    emg_error err;
    if (emg_mujoco_build(&bd, &r->m, &r->d, body, &err) != EMG_OK) fail_msg("build: %s", err.message);
    assert_int_equal(r->m->opt.disableflags, EMG_MUJOCO_BUILD_DISABLEFLAGS);
    if (clear_flags) {
        r->m->opt.disableflags = 0;
        mj_forward(r->m, r->d);
    }
    assert_int_equal(emg_mujoco_gyros_create(r->m, r->d, &r->set, NULL), EMG_OK);
    for (int i = 0; i < scene->gyro_count; ++i) {
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = &scene->gyros[i].model;
        ad.body_id = body[i];
        ad.weight = same_g ? EMG_MUJOCO_WEIGHT_MODEL_GRAVITY : EMG_MUJOCO_WEIGHT_FORCE;
        if (emg_mujoco_attach(r->set, &ad, NULL, &err) != EMG_OK) fail_msg("attach: %s", err.message);
    }
}

static void run_free(run *r)
{
    emg_mujoco_gyros_destroy(r->set);
    mj_deleteData(r->d);
    mj_deleteModel(r->m);
}

/* 1 if a and b are the same 64 bits (so -0 differs from 0, and a NaN is itself). */
static int same_bits(double a, double b)
{
    uint64_t ua, ub;
    memcpy(&ua, &a, sizeof ua);
    memcpy(&ub, &b, sizeof ub);
    return ua == ub;
}

/* Fail unless the n values of a and b are the same bits. */
static void expect_same_bits(const mjtNum *a, const mjtNum *b, int n, const char *what, const char *label, long step)
{
    for (int i = 0; i < n; ++i)
        if (!same_bits(a[i], b[i]))
            fail_msg("%s, step %ld: %s[%d] = %.17g with the flags, %.17g without", label, step, what, i, a[i], b[i]);
}

static int same_state_bits(const emg_state *a, const emg_state *b)
{
    int same = same_bits(a->t, b->t);
    for (int k = 0; k < 4; ++k) same &= same_bits(a->q[k], b->q[k]);
    for (int k = 0; k < 3; ++k) same &= same_bits(a->w_body[k], b->w_body[k]);
    return same;
}

static void test_built_model_has_the_flags_and_nothing_they_skip(void **state)
{
    (void)state;
    emg_scene scene;
    mj_load_scene("many-gyros", &scene);
    run r;
    run_make(&scene, mjINT_RK4, 0, &r);
    const mjModel *m = r.m;
    assert_int_equal(m->opt.disableflags, EMG_MUJOCO_BUILD_DISABLEFLAGS);
    assert_int_equal(m->opt.enableflags, 0);
    assert_int_equal(m->ngeom, 0);
    assert_int_equal(m->neq, 0);
    assert_int_equal(m->ntendon, 0);
    assert_int_equal(m->nsensor, 0);
    assert_int_equal(m->nu, 0);
    assert_int_equal(m->npair, 0);
    for (int j = 0; j < m->njnt; ++j) assert_int_equal(m->jnt_limited[j], 0);
    for (int k = 0; k < m->nv; ++k) assert_true(m->dof_frictionloss[k] == 0.0);
    mj_step(r.m, r.d);
    assert_int_equal(r.d->nefc, 0);
    assert_int_equal(r.d->ncon, 0);
    run_free(&r);
    emg_scene_free(&scene);
}

/* A user's model (its own flags: sensors off, energy on; a geom and a
 * floor, contacts on) keeps its opt.disableflags and opt.enableflags
 * through create, attach, steps and destroy. */
static void test_user_model_keeps_its_flags(void **state)
{
    (void)state;
    emg_model model;
    mj_reference_model(&model);
    mjModel *m = mj_load_mjcf("<mujoco><option gravity=\"0 0 -9.81\"><flag sensor=\"disable\" energy=\"enable\"/>"
                              "</option><worldbody><geom type=\"plane\" size=\"5 5 0.1\" pos=\"0 0 -2\"/>"
                              "<body><joint type=\"ball\"/><geom type=\"sphere\" size=\"0.1\" mass=\"0\"/>"
                              "<inertial pos=\"0 0 0.4\" mass=\"1\" diaginertia=\"0.84 0.84 1.3\"/></body>"
                              "</worldbody></mujoco>");
    const int disable0 = m->opt.disableflags, enable0 = m->opt.enableflags;
    assert_int_equal(disable0, mjDSBL_SENSOR);
    assert_int_equal(enable0, mjENBL_ENERGY);
    mjData *d = mj_makeData(m);
    emg_mujoco_gyros *set;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &model;
    ad.body_id = 1;
    assert_int_equal(emg_mujoco_attach(set, &ad, NULL, NULL), EMG_OK);
    d->qvel[2] = 20.0;
    for (int k = 0; k < 10; ++k) mj_step(m, d);
    assert_int_equal(emg_mujoco_check(set, NULL), EMG_OK);
    assert_int_equal(emg_mujoco_evaluations(set), 10);
    emg_mujoco_gyros_destroy(set);
    assert_int_equal(m->opt.disableflags, disable0);
    assert_int_equal(m->opt.enableflags, enable0);
    mj_deleteData(d);
    mj_deleteModel(m);
}

/* Engine `name` on `scene` against the built model with and without the flags. */
static void check_engine(const emg_scene *scene, const char *label, const char *name, mjtIntegrator integrator)
{
    const emg_engine *eng = mj_engine(name);
    void *inst = NULL;
    emg_error err;
    if (eng->create(scene, &inst, &err) != EMG_OK) fail_msg("%s create: %s", name, err.message);
    run on, off;
    run_make(scene, integrator, 0, &on);
    run_make(scene, integrator, 1, &off);
    const double h = scene->dt;
    on.m->opt.timestep = off.m->opt.timestep = h;
    const int nq = on.m->nq, nv = on.m->nv;
    for (long step = 1; step <= STEPS; ++step) {
        if (eng->step(inst, h, &err) != EMG_OK) fail_msg("%s, step %ld: %s", label, step, err.message);
        mj_step(on.m, on.d);
        mj_step(off.m, off.d);
        expect_same_bits(on.d->qpos, off.d->qpos, nq, "qpos", label, step);
        expect_same_bits(on.d->qvel, off.d->qvel, nv, "qvel", label, step);
        expect_same_bits(on.d->qacc, off.d->qacc, nv, "qacc", label, step);
        expect_same_bits(on.d->qfrc_passive, off.d->qfrc_passive, nv, "qfrc_passive", label, step);
        assert_int_equal(off.d->nefc, 0);
        for (int i = 0; i < scene->gyro_count; ++i) {
            emg_state s_engine;
            emg_mujoco_reading r_off;
            assert_int_equal(eng->read(inst, i, &s_engine, &err), EMG_OK);
            assert_int_equal(emg_mujoco_read(off.set, i, &r_off, &err), EMG_OK);
            if (!same_state_bits(&s_engine, &r_off.state))
                fail_msg("%s, step %ld, gyro %d: the engine's state differs from the flags-off model's "
                         "(w_body %.17g %.17g %.17g vs %.17g %.17g %.17g)",
                         label, step, i, s_engine.w_body[0], s_engine.w_body[1], s_engine.w_body[2],
                         r_off.state.w_body[0], r_off.state.w_body[1], r_off.state.w_body[2]);
        }
    }
    assert_int_equal(emg_mujoco_check(off.set, NULL), EMG_OK);
    emg_mujoco_reading r0;
    assert_int_equal(emg_mujoco_read(off.set, 0, &r0, NULL), EMG_OK);
    printf("%-22s %-16s %d steps the same bit for bit; gyro 0 at t = %g s: w_body = (%.6g, %.6g, %.6g) rad/s\n", label,
           name, STEPS, r0.state.t, r0.state.w_body[0], r0.state.w_body[1], r0.state.w_body[2]);
    run_free(&on);
    run_free(&off);
    eng->destroy(inst);
}

static void check_scene(const emg_scene *scene, const char *label)
{
    check_engine(scene, label, "mujoco-euler", mjINT_EULER);
    check_engine(scene, label, "mujoco-implicit", mjINT_IMPLICIT);
    check_engine(scene, label, "mujoco-rk4", mjINT_RK4);
}

static void test_engines_same_bits_without_the_flags(void **state)
{
    (void)state;
    const char *const names[] = {"paper-fig3", "newtonian", "many-gyros"};
    for (int s = 0; s < 3; ++s) {
        emg_scene scene;
        mj_load_scene(names[s], &scene);
        check_scene(&scene, names[s]);
        emg_scene_free(&scene);
    }
    /* different g: the dispatcher adds each gyro's weight, MuJoCo's gravity is zero */
    emg_scene scene;
    mj_load_scene("many-gyros", &scene);
    emg_model_def def = scene.gyros[1].model.def;
    def.gravity = 5.0;
    assert_int_equal(emg_model_init(&scene.gyros[1].model, &def, NULL), EMG_OK);
    check_scene(&scene, "many-gyros, mixed g");
    emg_scene_free(&scene);
    assert_null(mjcb_passive);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_built_model_has_the_flags_and_nothing_they_skip),
        cmocka_unit_test(test_user_model_keeps_its_flags),
        cmocka_unit_test(test_engines_same_bits_without_the_flags),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
