/* The MuJoCo engines build a scene as models of at most 16 gyros (MuJoCo
 * 2.2.2's compiler costs O(n^2) for n gyros in one model; docs/mujoco.md,
 * "Cost"), so their set-up is linear:
 * - setup_work is 3 x 16 N gyro-steps (48000 at N = 1000), none for RK4
 *   and ODE;
 * - 40 gyros make three models, of 16, 16 and 8 gyros (the evaluations of
 *   a step, seen by a chained mjcb_passive);
 * - 40 gyros (models of 16, 16 and 8) through each engine give, bit for
 *   bit at every one of 300 steps, the states of one emg_mujoco_build
 *   model of all 40 stepped by mj_step, with one g for all (MuJoCo's
 *   gravity) and with two values of g (the weight as a force).
 */
#include "mj_fixture.h"

enum { GYROS = 40, STEPS = 300 };

static void test_setup_work_declared(void **state)
{
    (void)state;
    emg_scene scene;
    memset(&scene, 0, sizeof scene);
    scene.gyro_count = 1000;
    const char *mujoco[] = {"mujoco-euler", "mujoco-implicit", "mujoco-rk4"};
    for (int i = 0; i < 3; ++i) {
        const emg_engine *e = mj_engine(mujoco[i]);
        assert_non_null(e->setup_work);
        EMG_ASSERT_NEAR(e->setup_work(&scene), 48000.0, 0.0);
    }
    assert_null(mj_engine("rk4")->setup_work);
    const emg_engine *ode = emg_engine_find("ode");
    if (ode) assert_null(ode->setup_work);
}

/* Engine `name` on `scene` against one model of all its gyros. */
static void compare_with_one_model(const char *name, mjtIntegrator integrator, const emg_scene *scene, int same_g)
{
    const emg_engine *eng = mj_engine(name);
    void *inst = NULL;
    emg_error err;
    if (eng->create(scene, &inst, &err) != EMG_OK) fail_msg("%s: %s", name, err.message);
    emg_mujoco_build_gyro bg[GYROS];
    int body[GYROS];
    for (int i = 0; i < GYROS; ++i) {
        memset(&bg[i], 0, sizeof bg[i]);
        bg[i].model = &scene->gyros[i].model;
        bg[i].state0 = scene->gyros[i].state0;
        for (int k = 0; k < 3; ++k) bg[i].fixed_point_world[k] = scene->gyros[i].fixed_point[k];
        bg[i].fixed = 1;
    }
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = bg;
    bd.gyro_count = GYROS;
    bd.integrator = integrator;
    bd.timestep = scene->dt;
    mjModel *m = NULL;
    mjData *d = NULL;
    if (emg_mujoco_build(&bd, &m, &d, body, &err) != EMG_OK) fail_msg("build: %s", err.message);
    emg_mujoco_gyros *set = NULL;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
    int index[GYROS];
    for (int i = 0; i < GYROS; ++i) {
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = &scene->gyros[i].model;
        ad.body_id = body[i];
        ad.weight = same_g ? EMG_MUJOCO_WEIGHT_MODEL_GRAVITY : EMG_MUJOCO_WEIGHT_FORCE;
        if (emg_mujoco_attach(set, &ad, &index[i], &err) != EMG_OK) fail_msg("attach: %s", err.message);
    }
    double moved = 0.0;
    for (int k = 0; k < STEPS; ++k) {
        if (eng->step(inst, scene->dt, &err) != EMG_OK) fail_msg("%s step %d: %s", name, k, err.message);
        if (emg_mujoco_step(set, &err) != EMG_OK) fail_msg("one model, step %d: %s", k, err.message);
        for (int i = 0; i < GYROS; ++i) {
            emg_state a;
            emg_mujoco_reading b;
            assert_int_equal(eng->read(inst, i, &a, NULL), EMG_OK);
            assert_int_equal(emg_mujoco_read(set, index[i], &b, NULL), EMG_OK);
            int same = a.t == b.state.t;
            for (int j = 0; j < 4; ++j) same &= a.q[j] == b.state.q[j];
            for (int j = 0; j < 3; ++j) same &= a.w_body[j] == b.state.w_body[j];
            if (!same)
                fail_msg("%s, step %d, gyro %d: w_body (%.17g, %.17g, %.17g), one model (%.17g, %.17g, %.17g)", name, k,
                         i, a.w_body[0], a.w_body[1], a.w_body[2], b.state.w_body[0], b.state.w_body[1],
                         b.state.w_body[2]);
            moved = fmax(moved, fabs(a.w_body[0] - scene->gyros[i].state0.w_body[0]));
        }
    }
    assert_true(moved > 1e-3); /* the gyros did move */
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
    eng->destroy(inst);
}

/* GYROS gyros: the shipped many-gyros scene's four, cycled, each with its
 * own spin; with same_g 0 every other one has g = 5 m/s^2. */
static void make_scene(emg_scene *scene, emg_scene *source, int same_g)
{
    mj_load_scene("many-gyros", source);
    *scene = *source;
    scene->gyros = calloc(GYROS, sizeof *scene->gyros);
    assert_non_null(scene->gyros);
    scene->gyro_count = GYROS;
    for (int i = 0; i < GYROS; ++i) {
        scene->gyros[i] = source->gyros[i % source->gyro_count];
        scene->gyros[i].state0.w_body[2] += 0.5 * i;
        scene->gyros[i].fixed_point[0] = (double)i;
        if (!same_g && i % 2) {
            emg_model_def def = scene->gyros[i].model.def;
            def.gravity = 5.0;
            assert_int_equal(emg_model_init(&scene->gyros[i].model, &def, NULL), EMG_OK);
        }
    }
}

/* The models the evaluations of one step see (a mjcb_passive chained
 * before the dispatcher): how many, and the most gyros (bodies - 1) in one. */
static const mjModel *g_seen[64];
static int g_seen_count, g_most_gyros;

static void count_models(const mjModel *m, mjData *d)
{
    (void)d;
    int known = 0;
    for (int i = 0; i < g_seen_count; ++i) known |= g_seen[i] == m;
    if (!known && g_seen_count < 64) g_seen[g_seen_count++] = m;
    if (m->nbody - 1 > g_most_gyros) g_most_gyros = m->nbody - 1;
}

/* What is compiled: 40 gyros make three models of 16, 16 and 8 (one of 40
 * before), for each engine. */
static void test_models_of_at_most_16(void **state)
{
    (void)state;
    emg_scene source, scene;
    make_scene(&scene, &source, 1);
    const char *names[] = {"mujoco-euler", "mujoco-implicit", "mujoco-rk4"};
    for (int e = 0; e < 3; ++e) {
        mjcb_passive = count_models;
        g_seen_count = 0;
        g_most_gyros = 0;
        const emg_engine *eng = mj_engine(names[e]);
        void *inst = NULL;
        emg_error err;
        if (eng->create(&scene, &inst, &err) != EMG_OK) fail_msg("%s: %s", names[e], err.message);
        g_seen_count = 0; /* the builds' mj_forward ran before the dispatcher */
        g_most_gyros = 0;
        if (eng->step(inst, scene.dt, &err) != EMG_OK) fail_msg("%s step: %s", names[e], err.message);
        assert_int_equal(g_seen_count, 3);
        assert_int_equal(g_most_gyros, 16);
        eng->destroy(inst);
        assert_ptr_equal(mjcb_passive, count_models);
        mjcb_passive = NULL;
    }
    free(scene.gyros);
    emg_scene_free(&source);
}

static void test_models_of_16_same_as_one(void **state)
{
    (void)state;
    for (int same_g = 1; same_g >= 0; --same_g) {
        emg_scene source, scene;
        make_scene(&scene, &source, same_g);
        compare_with_one_model("mujoco-euler", mjINT_EULER, &scene, same_g);
        compare_with_one_model("mujoco-implicit", mjINT_IMPLICIT, &scene, same_g);
        compare_with_one_model("mujoco-rk4", mjINT_RK4, &scene, same_g);
        free(scene.gyros);
        emg_scene_free(&source);
    }
    assert_null(mjcb_passive);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_setup_work_declared),
        cmocka_unit_test(test_models_of_at_most_16),
        cmocka_unit_test(test_models_of_16_same_as_one),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
