/* The MuJoCo adapter's sets and its one mjcb_passive dispatcher:
 * - many gyros in one model evolve as each alone (many-gyros, the three
 *   integrators);
 * - two models, and two mjData of one model, with their own sets at once
 *   do not see each other's forces;
 * - a callback installed before is chained (called on every evaluation,
 *   its forces kept) and put back when the last set goes, not before;
 * - evaluations per step: 1 (Euler, implicit), 4 (RK4);
 * - bad input refused with the field named; a non-finite state reported.
 */
#include "mj_fixture.h"
#include "emgyro/mujoco.h"

/* ---- helpers -------------------------------------------------------------- */

/* Build the scene's gyros into one model and attach them all. */
typedef struct built {
    mjModel *m;
    mjData *d;
    emg_mujoco_gyros *set;
    int n;
} built;

static void build_scene(const emg_scene_gyro *gyros, int n, mjtIntegrator integrator, double h, built *b)
{
    emg_mujoco_build_gyro bg[8];
    int body[8];
    assert_true(n <= 8);
    for (int i = 0; i < n; ++i) {
        memset(&bg[i], 0, sizeof bg[i]);
        bg[i].model = &gyros[i].model;
        bg[i].state0 = gyros[i].state0;
        for (int k = 0; k < 3; ++k) bg[i].fixed_point_world[k] = gyros[i].fixed_point[k];
        bg[i].fixed = 1;
    }
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = bg;
    bd.gyro_count = n;
    bd.integrator = integrator;
    bd.timestep = h;
    emg_error err;
    if (emg_mujoco_build(&bd, &b->m, &b->d, body, &err) != EMG_OK) fail_msg("build: %s", err.message);
    assert_int_equal(emg_mujoco_gyros_create(b->m, b->d, &b->set, NULL), EMG_OK);
    for (int i = 0; i < n; ++i) {
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = &gyros[i].model;
        ad.body_id = body[i];
        if (emg_mujoco_attach(b->set, &ad, NULL, &err) != EMG_OK) fail_msg("attach: %s", err.message);
    }
    b->n = n;
}

static void built_free(built *b)
{
    emg_mujoco_gyros_destroy(b->set);
    mj_deleteData(b->d);
    mj_deleteModel(b->m);
}

static emg_state read_state(const built *b, int i)
{
    emg_mujoco_reading r;
    emg_error err;
    if (emg_mujoco_read(b->set, i, &r, &err) != EMG_OK) fail_msg("read: %s", err.message);
    return r.state;
}

static double state_diff(const emg_state *a, const emg_state *b)
{
    double d = 0.0, sign = a->q[0] * b->q[0] + a->q[1] * b->q[1] + a->q[2] * b->q[2] + a->q[3] * b->q[3] >= 0 ? 1 : -1;
    for (int k = 0; k < 4; ++k) d = fmax(d, fabs(a->q[k] - sign * b->q[k]));
    for (int k = 0; k < 3; ++k) d = fmax(d, fabs(a->w_body[k] - b->w_body[k]) / 100.0);
    return d;
}

/* ---- many gyros, many models ---------------------------------------------- */

static void test_many_gyros_evolve_as_each_alone(void **state)
{
    (void)state;
    emg_scene scene;
    mj_load_scene("many-gyros", &scene);
    const mjtIntegrator ints[3] = {mjINT_EULER, mjINT_IMPLICIT, mjINT_RK4};
    for (int in = 0; in < 3; ++in) {
        built all, alone[4];
        build_scene(scene.gyros, scene.gyro_count, ints[in], 1e-3, &all);
        assert_int_equal(scene.gyro_count, 4);
        for (int i = 0; i < 4; ++i) build_scene(scene.gyros + i, 1, ints[in], 1e-3, &alone[i]);
        for (int k = 0; k < 500; ++k) {
            mj_step(all.m, all.d);
            for (int i = 0; i < 4; ++i) mj_step(alone[i].m, alone[i].d);
        }
        double worst = 0.0, moved = 0.0;
        for (int i = 0; i < 4; ++i) {
            emg_state a = read_state(&all, i), b = read_state(&alone[i], 0);
            worst = fmax(worst, state_diff(&a, &b));
            moved = fmax(moved, state_diff(&a, &scene.gyros[i].state0));
            assert_int_equal(emg_mujoco_check(all.set, NULL), EMG_OK);
        }
        printf("integrator %s: many gyros vs each alone after 500 steps: %.3g (moved %.3g)\n",
               emg_mujoco_integrator_name(ints[in]), worst, moved);
        EMG_ASSERT_IN(worst, 0.0, 1e-13);
        assert_true(moved > 0.1);
        for (int i = 0; i < 4; ++i) built_free(&alone[i]);
        built_free(&all);
    }
    assert_null(mjcb_passive);
    emg_scene_free(&scene);
}

/* Two models (lorentz-strong, damped) and their sets stepped in turn give
 * what each gives alone, bit for bit; an mjData of the same model without a
 * set gets no emgyro forces. */
static void test_two_models_do_not_see_each_other(void **state)
{
    (void)state;
    emg_scene sa, sb;
    mj_load_scene("lorentz-strong", &sa);
    mj_load_scene("damped", &sb);
    built a, b;
    build_scene(sa.gyros, 1, mjINT_RK4, 1e-3, &a);
    build_scene(sb.gyros, 1, mjINT_RK4, 1e-3, &b);
    mjData *bare = mj_makeData(a.m); /* a's model, no set on this data */
    mj_copyData(bare, a.m, a.d);
    for (int k = 0; k < 300; ++k) {
        mj_step(a.m, a.d);
        mj_step(b.m, b.d);
    }
    emg_state a_both = read_state(&a, 0), b_both = read_state(&b, 0);
    mj_forward(a.m, bare);
    for (int k = 0; k < a.m->nv; ++k) EMG_ASSERT_NEAR(bare->qfrc_passive[k], 0.0, 0.0);
    mj_deleteData(bare);
    built_free(&b);
    built_free(&a);
    build_scene(sa.gyros, 1, mjINT_RK4, 1e-3, &a);
    for (int k = 0; k < 300; ++k) mj_step(a.m, a.d);
    emg_state a_alone = read_state(&a, 0);
    built_free(&a);
    build_scene(sb.gyros, 1, mjINT_RK4, 1e-3, &b);
    for (int k = 0; k < 300; ++k) mj_step(b.m, b.d);
    emg_state b_alone = read_state(&b, 0);
    built_free(&b);
    EMG_ASSERT_NEAR(state_diff(&a_both, &a_alone), 0.0, 0.0);
    EMG_ASSERT_NEAR(state_diff(&b_both, &b_alone), 0.0, 0.0);
    /* and the two runs differ from each other (the forces matter) */
    assert_true(state_diff(&a_both, &b_both) > 1e-3);
    emg_scene_free(&sa);
    emg_scene_free(&sb);
}

/* ---- the hook -------------------------------------------------------------- */

static long g_user_calls;
static void user_passive(const mjModel *m, mjData *d)
{
    (void)m;
    g_user_calls += 1;
    d->qfrc_passive[0] += 0.125;
}
static void other_passive(const mjModel *m, mjData *d)
{
    (void)m;
    (void)d;
}

static void test_previous_callback_chained_and_restored(void **state)
{
    (void)state;
    emg_scene scene;
    mj_load_scene("lorentz-strong", &scene);
    assert_null(mjcb_passive);
    mjcb_passive = user_passive;
    g_user_calls = 0;
    built a, b;
    build_scene(scene.gyros, 1, mjINT_RK4, 1e-3, &a); /* its mj_forward calls the user's callback once */
    build_scene(scene.gyros, 1, mjINT_EULER, 1e-3, &b);
    assert_true(mjcb_passive != user_passive);
    g_user_calls = 0;
    mj_forward(a.m, a.d);
    assert_int_equal(g_user_calls, 1);
    double gf[6];
    assert_int_equal(emg_mujoco_generalized_force(a.set, 0, EMG_TERM_ALL, gf, NULL), EMG_OK);
    EMG_ASSERT_NEAR(a.d->qfrc_passive[0], 0.125 + gf[0], 1e-15 * (1 + fabs(gf[0])));
    EMG_ASSERT_NEAR(a.d->qfrc_passive[1], gf[1], 0.0);
    /* evaluations: 4 per RK4 step, 1 per Euler step (plus the mj_forward calls) */
    long ea = emg_mujoco_evaluations(a.set), eb = emg_mujoco_evaluations(b.set);
    g_user_calls = 0;
    for (int k = 0; k < 10; ++k) {
        mj_step(a.m, a.d);
        mj_step(b.m, b.d);
    }
    assert_int_equal(emg_mujoco_evaluations(a.set) - ea, 40);
    assert_int_equal(emg_mujoco_evaluations(b.set) - eb, 10);
    assert_int_equal(g_user_calls, 50);
    built_free(&a);
    assert_true(mjcb_passive != user_passive); /* b still needs the dispatcher */
    built_free(&b);
    assert_true(mjcb_passive == user_passive);
    /* a callback installed over the dispatcher is left alone when the last set goes */
    build_scene(scene.gyros, 1, mjINT_EULER, 1e-3, &a);
    mjcb_passive = other_passive;
    built_free(&a);
    assert_true(mjcb_passive == other_passive);
    mjcb_passive = NULL;
    emg_scene_free(&scene);
}

static void test_implicit_one_evaluation_per_step(void **state)
{
    (void)state;
    emg_scene scene;
    mj_load_scene("damped", &scene);
    built a;
    build_scene(scene.gyros, 1, mjINT_IMPLICIT, 1e-3, &a);
    long e0 = emg_mujoco_evaluations(a.set);
    for (int k = 0; k < 7; ++k) mj_step(a.m, a.d);
    assert_int_equal(emg_mujoco_evaluations(a.set) - e0, 7);
    built_free(&a);
    emg_scene_free(&scene);
}

/* ---- bad input -------------------------------------------------------------- */

/* Attach the default-like gyro (A 1, C 1.3, m 1, z_G 0.4, g 9.81) to body 1
 * of `xml` and expect the field `field`. */
static void expect_refused(const char *xml, const emg_model *model, emg_mujoco_weight weight, int body,
                           const char *field)
{
    mjModel *m = mj_load_mjcf(xml);
    mjData *d = mj_makeData(m);
    emg_mujoco_gyros *set;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = model;
    ad.body_id = body;
    ad.weight = weight;
    emg_error err;
    emg_error_clear(&err);
    emg_status st = emg_mujoco_attach(set, &ad, NULL, &err);
    if (st != EMG_ERR_INVALID || strcmp(err.field, field) != 0)
        fail_msg("expected EMG_ERR_INVALID on %s, got %s on '%s': %s", field, emg_status_name(st), err.field,
                 err.message);
    printf("refused (%s): %s\n", field, err.message);
    assert_int_equal(emg_mujoco_gyro_count(set), 0);
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
}

#define HEAD "<mujoco><option gravity=\"0 0 -9.81\"/><worldbody>"
#define TAIL "</worldbody></mujoco>"
#define INERTIAL "<inertial pos=\"0 0 0.4\" mass=\"1\" diaginertia=\"0.84 0.84 1.3\"/>"

static void test_bad_input(void **state)
{
    (void)state;
    emg_model model;
    mj_reference_model(&model);
    /* the reference body is accepted */
    mjModel *m = mj_load_mjcf(HEAD "<body><joint type=\"ball\"/>" INERTIAL "</body>" TAIL);
    mjData *d = mj_makeData(m);
    emg_mujoco_gyros *set;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &model;
    ad.body_id = 1;
    int index = -1;
    assert_int_equal(emg_mujoco_attach(set, &ad, &index, NULL), EMG_OK);
    assert_int_equal(index, 0);
    emg_error err;
    assert_int_equal(emg_mujoco_attach(set, &ad, NULL, &err), EMG_ERR_INVALID); /* twice */
    assert_string_equal(err.field, "body_id");
    ad.body_id = 2;
    assert_int_equal(emg_mujoco_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body_id");
    ad.body_id = 1;
    emg_model bad = model;
    bad.def.C = 2.5; /* C > 2A */
    ad.model = &bad;
    assert_int_equal(emg_mujoco_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "model.C");
    ad.model = NULL;
    assert_int_equal(emg_mujoco_attach(set, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "model");
    assert_int_equal(emg_mujoco_gyro_count(set), 1);
    /* a non-finite state: reported by check after the evaluation, and by read */
    d->qvel[0] = NAN;
    mj_forward(m, d);
    assert_int_equal(emg_mujoco_check(set, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "gyros");
    assert_int_equal(emg_mujoco_check(set, &err), EMG_OK); /* cleared */
    emg_mujoco_reading r;
    assert_int_equal(emg_mujoco_read(set, 0, &r, &err), EMG_ERR_NONFINITE);
    assert_int_equal(emg_mujoco_read(set, 1, &r, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "index");
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
    assert_int_equal(emg_mujoco_gyros_create(NULL, NULL, &set, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "m");
    assert_null(mjcb_passive);

    expect_refused(HEAD "<body><joint type=\"hinge\"/>" INERTIAL "</body>" TAIL, &model,
                   EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "jnt_type");
    expect_refused(HEAD "<body><joint type=\"slide\"/>" INERTIAL "</body>" TAIL, &model,
                   EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "jnt_type");
    expect_refused(HEAD "<body>" INERTIAL "</body>" TAIL, &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "body_jntnum");
    expect_refused(HEAD "<body><joint type=\"slide\"/><joint type=\"ball\"/>" INERTIAL "</body>" TAIL, &model,
                   EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "body_jntnum");
    expect_refused(HEAD "<body><joint type=\"ball\"/>" INERTIAL "<body><joint type=\"ball\"/>" INERTIAL
                        "</body></body>" TAIL,
                   &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 2, "body_parentid");
    expect_refused(HEAD "<body><joint type=\"ball\" pos=\"0 0 0.1\"/>" INERTIAL "</body>" TAIL, &model,
                   EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "jnt_pos");
    expect_refused(HEAD "<body><joint type=\"ball\" damping=\"0.1\"/>" INERTIAL "</body>" TAIL, &model,
                   EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "dof_damping");
    expect_refused(HEAD "<body><joint type=\"ball\" armature=\"0.1\"/>" INERTIAL "</body>" TAIL, &model,
                   EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "dof_armature");
    expect_refused(HEAD "<body><joint type=\"ball\"/><inertial pos=\"0 0 0.4\" mass=\"1.1\" "
                        "diaginertia=\"0.84 0.84 1.3\"/></body>" TAIL,
                   &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "body_mass");
    expect_refused(HEAD "<body><joint type=\"ball\"/><inertial pos=\"0 0 0.4\" mass=\"1\" "
                        "diaginertia=\"1 1 1.3\"/></body>" TAIL,
                   &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "body_inertia");
    expect_refused(HEAD "<body><joint type=\"ball\"/><inertial pos=\"0 0 0.3\" mass=\"1\" "
                        "diaginertia=\"0.84 0.84 1.3\"/></body>" TAIL,
                   &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "body_ipos");
    expect_refused(HEAD "<body><joint type=\"ball\"/><inertial pos=\"0 0 0.4\" quat=\"0.9 0.1 0 0\" mass=\"1\" "
                        "diaginertia=\"0.84 0.84 1.3\"/></body>" TAIL,
                   &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "body_iquat");
    expect_refused("<mujoco><option gravity=\"0 0 -9.8\"/><worldbody><body><joint type=\"ball\"/>" INERTIAL
                   "</body>" TAIL,
                   &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "opt.gravity");
    expect_refused(HEAD "<body><joint type=\"ball\"/>" INERTIAL "</body>" TAIL, &model, EMG_MUJOCO_WEIGHT_FORCE, 1,
                   "opt.gravity");
    expect_refused(HEAD "<body><joint type=\"ball\"/>" INERTIAL "</body>" TAIL, &model, (emg_mujoco_weight)7, 1,
                   "weight");
    expect_refused("<mujoco><option gravity=\"0 0 -9.81\"><flag passive=\"disable\"/></option><worldbody><body>"
                   "<joint type=\"ball\"/>" INERTIAL "</body>" TAIL,
                   &model, EMG_MUJOCO_WEIGHT_MODEL_GRAVITY, 1, "opt.disableflags");
    /* mjtNum: the adapter refuses a single-precision MuJoCo at compile time; the run-time check passes */
    assert_int_equal((int)sizeof(mjtNum), (int)sizeof(double));
    assert_int_equal(emg_mujoco_check_build(NULL), EMG_OK);

    /* the builder */
    emg_mujoco_build_gyro g;
    memset(&g, 0, sizeof g);
    g.model = &model;
    g.state0.q[0] = 1.0;
    g.fixed = 1;
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = &g;
    bd.gyro_count = 1;
    mjModel *bm;
    mjData *bdd;
    bd.integrator = (mjtIntegrator)9;
    assert_int_equal(emg_mujoco_build(&bd, &bm, &bdd, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "integrator");
    assert_null(bm);
    bd.integrator = mjINT_RK4;
    bd.timestep = 0.0;
    assert_int_equal(emg_mujoco_build(&bd, &bm, &bdd, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "timestep");
    bd.timestep = 1e-3;
    bd.gyro_count = 0;
    assert_int_equal(emg_mujoco_build(&bd, &bm, &bdd, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyro_count");
    bd.gyro_count = 1;
    g.state0.q[0] = 0.0;
    assert_int_equal(emg_mujoco_build(&bd, &bm, &bdd, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].state0.q");
    g.state0.q[0] = 1.0;
    g.fixed = 2;
    assert_int_equal(emg_mujoco_build(&bd, &bm, &bdd, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].fixed");
    g.fixed = 1;
    g.model = &bad;
    assert_int_equal(emg_mujoco_build(&bd, &bm, &bdd, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "gyros[0].model.C");
    g.model = &model;
    assert_int_equal(emg_mujoco_build(&bd, &bm, &bdd, NULL, &err), EMG_OK);
    EMG_ASSERT_NEAR(bm->body_inertia[3], 1.0 - 0.16, 0.0);
    assert_int_equal(bm->opt.integrator, mjINT_RK4);
    mj_deleteData(bdd);
    mj_deleteModel(bm);
}

/* A body of one mjData in two sets would get its forces twice: the second
 * attach is refused, naming the body and the other set, and the force is
 * the one set's, computed by hand: reference gyro at q = identity with
 * w_body = (1, 2, 3) rad/s, charge 1 C at l = 0.2 m, B = 1 T along Z:
 * v_Q = w x (0, 0, l) = (0.4, -0.2, 0), F = Q v_Q x B = (-0.2, -0.4, 0) N,
 * torque (0, 0, l) x F = (0.08, -0.04, 0) N m (the weight is MuJoCo's). The
 * same body of another mjData may be in a set; after the first set goes the
 * body is free again. */
static void test_body_in_two_sets_refused(void **state)
{
    (void)state;
    emg_model model;
    mj_reference_model(&model);
    mjModel *m = mj_load_mjcf(HEAD "<body name=\"top\"><joint type=\"ball\"/>" INERTIAL "</body>" TAIL);
    mjData *d = mj_makeData(m), *d_other = mj_makeData(m);
    emg_mujoco_gyros *first, *second, *other;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &first, NULL), EMG_OK);
    assert_int_equal(emg_mujoco_gyros_create(m, d, &second, NULL), EMG_OK);
    assert_int_equal(emg_mujoco_gyros_create(m, d_other, &other, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &model;
    ad.body_id = 1;
    assert_int_equal(emg_mujoco_attach(first, &ad, NULL, NULL), EMG_OK);
    emg_error err;
    assert_int_equal(emg_mujoco_attach(second, &ad, NULL, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "body_id");
    if (!strstr(err.message, "body 1 (\"top\")") || !strstr(err.message, "gyro 0 of another set"))
        fail_msg("%s", err.message);
    assert_int_equal(emg_mujoco_gyro_count(second), 0);
    assert_int_equal(emg_mujoco_attach(other, &ad, NULL, &err), EMG_OK); /* another mjData */
    d->qvel[0] = 1.0;
    d->qvel[1] = 2.0;
    d->qvel[2] = 3.0;
    mj_forward(m, d);
    EMG_ASSERT_NEAR(d->qfrc_passive[0], 0.08, 1e-15);
    EMG_ASSERT_NEAR(d->qfrc_passive[1], -0.04, 1e-15);
    EMG_ASSERT_NEAR(d->qfrc_passive[2], 0.0, 1e-15);
    emg_mujoco_gyros_destroy(first);
    assert_int_equal(emg_mujoco_attach(second, &ad, NULL, &err), EMG_OK);
    mj_forward(m, d);
    EMG_ASSERT_NEAR(d->qfrc_passive[0], 0.08, 1e-15);
    emg_mujoco_gyros_destroy(second);
    emg_mujoco_gyros_destroy(other);
    mj_deleteData(d_other);
    mj_deleteData(d);
    mj_deleteModel(m);
    assert_null(mjcb_passive);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_many_gyros_evolve_as_each_alone),
        cmocka_unit_test(test_two_models_do_not_see_each_other),
        cmocka_unit_test(test_previous_callback_chained_and_restored),
        cmocka_unit_test(test_implicit_one_evaluation_per_step),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_body_in_two_sets_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
