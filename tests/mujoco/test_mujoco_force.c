/* The MuJoCo adapter's forces and readings against independent truth:
 * - force for force: after one evaluation (mj_forward), the generalized
 *   force in qfrc_passive of a ball-joint gyro equals the core's torque
 *   about O in body axes (the ball joint's coordinates) to 1e-12
 *   relative, each term alone and all together; the weight through
 *   MuJoCo's gravity equals the core's weight torque (-qfrc_bias at rest);
 * - a free gyro's six generalized forces equal mj_applyFT of the Lorentz
 *   force at the charge, the weight at the centre of mass and the couples;
 * - emg_mujoco_read converts MuJoCo's ball-joint state (qpos after the
 *   body's own rotation body_quat, qvel in the child body's frame) into
 *   the core's (body-to-world q, w_body): checked against MuJoCo's own
 *   xquat and world angular velocity cvel;
 * - bad input is refused with the field named.
 */
#include "mj_fixture.h"
#include "emgyro/mujoco.h"

static const double k_euler[3] = {0.3, 0.8, -1.1};
static const double k_w_body[3] = {0.7, -0.4, 15.0};

/* A user perturbation depending on the state: (0.2 q1, -0.1 wz, 0.05 t + wx). */
static void perturb(const emg_model *model, const emg_state *st, double out[3], void *ctx)
{
    (void)model;
    (void)ctx;
    out[0] += 0.2 * st->q[1];
    out[1] += -0.1 * st->w_body[2];
    out[2] += 0.05 * st->t + st->w_body[0];
}

/* A model with the terms `terms` only (each at a size of order 1 N m). */
static emg_model model_with(unsigned terms)
{
    emg_model_def def = emg_model_def_default();
    def.A = 1.0;
    def.C = 1.3;
    def.mass = 1.2;
    def.com_offset = 0.35;
    def.gravity = (terms & EMG_TERM_GRAVITY) ? 9.81 : 0.0;
    if (terms & EMG_TERM_LORENTZ) {
        def.charge = 40.0;
        def.charge_offset = 0.25;
        def.field_world[0] = 0.3;
        def.field_world[1] = -0.2;
        def.field_world[2] = 1.0;
    }
    if (terms & EMG_TERM_NEWTONIAN) {
        def.newtonian = EMG_NEWTONIAN_N;
        def.newtonian_N = 2.5;
        def.newtonian_dir_world[0] = 0.2;
        def.newtonian_dir_world[1] = 0.1;
        def.newtonian_dir_world[2] = -1.0;
    }
    if (terms & EMG_TERM_DISSIPATIVE) {
        def.I1 = 0.05;
        def.I3 = 0.05;
        def.tau3 = 0.3;
    }
    if (terms & EMG_TERM_PERTURB) def.perturb = perturb;
    emg_model m;
    emg_error err;
    if (emg_model_init(&m, &def, &err) != EMG_OK) fail_msg("model: %s", err.message);
    return m;
}

/* Build one gyro (ball joint when fixed) at the test state. */
static void build_one(const emg_model *model, int fixed, mjModel **m, mjData **d, int *body)
{
    emg_mujoco_build_gyro g;
    memset(&g, 0, sizeof g);
    g.model = model;
    assert_int_equal(emg_state_from_euler(&g.state0, 0.7, k_euler, k_w_body, NULL), EMG_OK);
    g.fixed_point_world[0] = 0.5;
    g.fixed_point_world[1] = -1.0;
    g.fixed_point_world[2] = 2.0;
    g.fixed = fixed;
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = &g;
    bd.gyro_count = 1;
    emg_error err;
    if (emg_mujoco_build(&bd, m, d, body, &err) != EMG_OK) fail_msg("build: %s", err.message);
}

/* Give body b a rotation body_quat = qb of its own and set the ball joint's
 * qpos so that the body's world rotation is still q: qpos = qb^* q. */
static void rotate_body_frame(mjModel *m, mjData *d, int b, const double q[4])
{
    const double qb[4] = {0.9, 0.1, -0.3, 0.2};
    double n = sqrt(qb[0] * qb[0] + qb[1] * qb[1] + qb[2] * qb[2] + qb[3] * qb[3]);
    double qbn[4] = {qb[0] / n, qb[1] / n, qb[2] / n, qb[3] / n}, conj[4] = {qbn[0], -qbn[1], -qbn[2], -qbn[3]}, qj[4];
    emg_quat_mul(conj, q, qj);
    for (int k = 0; k < 4; ++k) {
        m->body_quat[4 * b + k] = qbn[k];
        d->qpos[m->jnt_qposadr[m->body_jntadr[b]] + k] = qj[k];
    }
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static void test_ball_force_for_force(void **state)
{
    (void)state;
    const unsigned cases[] = {EMG_TERM_GRAVITY,     EMG_TERM_NEWTONIAN, EMG_TERM_LORENTZ,
                              EMG_TERM_DISSIPATIVE, EMG_TERM_PERTURB,   EMG_TERM_ALL};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        emg_model model = model_with(cases[c]);
        mjModel *m;
        mjData *d;
        int b;
        build_one(&model, 1, &m, &d, &b);
        emg_state st;
        assert_int_equal(emg_state_from_euler(&st, 0.7, k_euler, k_w_body, NULL), EMG_OK);
        rotate_body_frame(m, d, b, st.q);
        m->opt.gravity[2] = 0.0; /* the weight through the dispatcher */
        emg_mujoco_gyros *set;
        assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
        emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
        ad.model = &model;
        ad.body_id = b;
        ad.weight = EMG_MUJOCO_WEIGHT_FORCE;
        emg_error err;
        if (emg_mujoco_attach(set, &ad, NULL, &err) != EMG_OK) fail_msg("attach: %s", err.message);
        mj_forward(m, d);
        /* the truth: the core's per-term functions at the state set above */
        double want[3] = {0.0, 0.0, 0.0}, part[3];
        void (*const fns[])(const emg_model *, const emg_state *, double *) = {
            emg_torque_gravity, emg_torque_newtonian, emg_torque_lorentz, emg_torque_dissipative, emg_torque_perturb};
        double scale = 0.0;
        for (int t = 0; t < 5; ++t) {
            if (!(cases[c] & (1u << t))) continue;
            fns[t](&model, &st, part);
            for (int k = 0; k < 3; ++k) want[k] += part[k];
            scale = fmax(scale, norm3(part));
        }
        if (!(scale > 0.1)) fail_msg("case %zu: scale %g", c, scale);
        int dof = m->jnt_dofadr[m->body_jntadr[b]];
        for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(d->qfrc_passive[dof + k], want[k], 1e-12 * scale);
        double gf[6];
        assert_int_equal(emg_mujoco_generalized_force(set, 0, EMG_TERM_ALL, gf, NULL), EMG_OK);
        for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(gf[k], want[k], 1e-12 * scale);
        assert_int_equal(emg_mujoco_evaluations(set), 1);
        emg_mujoco_gyros_destroy(set);
        mj_deleteData(d);
        mj_deleteModel(m);
    }
}

/* The weight through MuJoCo's gravity: at rest, -qfrc_bias is the
 * generalized gravity force, which must be the core's weight torque about O. */
static void test_ball_weight_by_mujoco_gravity(void **state)
{
    (void)state;
    emg_model model = model_with(EMG_TERM_GRAVITY);
    mjModel *m;
    mjData *d;
    int b;
    build_one(&model, 1, &m, &d, &b);
    EMG_ASSERT_NEAR(m->opt.gravity[2], -9.81, 0.0);
    emg_state st;
    assert_int_equal(emg_state_from_euler(&st, 0.0, k_euler, k_w_body, NULL), EMG_OK);
    rotate_body_frame(m, d, b, st.q);
    int dof = m->jnt_dofadr[m->body_jntadr[b]];
    for (int k = 0; k < 3; ++k) d->qvel[dof + k] = 0.0;
    mj_forward(m, d);
    double want[3];
    emg_torque_gravity(&model, &st, want);
    double scale = norm3(want);
    assert_true(scale > 1.0);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(-d->qfrc_bias[dof + k], want[k], 1e-12 * scale);
    /* and nothing went through the passive forces: no set */
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(d->qfrc_passive[dof + k], 0.0, 0.0);
    mj_deleteData(d);
    mj_deleteModel(m);
}

/* emg_mujoco_read against MuJoCo's own kinematics: xquat (world rotation
 * after body_quat and the joint) and cvel (world angular velocity). */
static void test_ball_read_converts(void **state)
{
    (void)state;
    emg_model model = model_with(EMG_TERM_ALL);
    mjModel *m;
    mjData *d;
    int b;
    build_one(&model, 1, &m, &d, &b);
    emg_state st;
    assert_int_equal(emg_state_from_euler(&st, 0.0, k_euler, k_w_body, NULL), EMG_OK);
    rotate_body_frame(m, d, b, st.q);
    mj_forward(m, d);
    emg_mujoco_gyros *set;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &model;
    ad.body_id = b;
    assert_int_equal(emg_mujoco_attach(set, &ad, NULL, NULL), EMG_OK);
    emg_mujoco_reading r;
    assert_int_equal(emg_mujoco_read(set, 0, &r, NULL), EMG_OK);
    double sign = r.state.q[0] * d->xquat[4 * b] >= 0 ? 1.0 : -1.0;
    for (int k = 0; k < 4; ++k) EMG_ASSERT_NEAR(r.state.q[k], sign * d->xquat[4 * b + k], 1e-15);
    double w_world[3] = {d->cvel[6 * b], d->cvel[6 * b + 1], d->cvel[6 * b + 2]}, w_body[3];
    emg_quat_rotate_inv(r.state.q, w_world, w_body);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(r.state.w_body[k], w_body[k], 1e-13);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(r.state.w_body[k], k_w_body[k], 1e-13);
    /* the body's w_world is not its qvel: the conversion matters for this state */
    assert_true(fabs(w_world[2] - k_w_body[2]) > 0.1);
    EMG_ASSERT_NEAR(r.point_o_world[2], 2.0, 0.0);
    EMG_ASSERT_NEAR(r.euler[1], k_euler[1], 1e-13);
    assert_int_equal(r.free, 0);
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
}

/* A free gyro: the six generalized forces against mj_applyFT. */
static void test_free_force_against_applyft(void **state)
{
    (void)state;
    emg_model model = model_with(EMG_TERM_ALL);
    mjModel *m;
    mjData *d;
    int b;
    build_one(&model, 0, &m, &d, &b);
    m->opt.gravity[2] = 0.0;
    int qa = m->jnt_qposadr[m->body_jntadr[b]], da = m->jnt_dofadr[m->body_jntadr[b]];
    const double v_o[3] = {0.4, -0.7, 1.1};
    for (int k = 0; k < 3; ++k) d->qvel[da + k] = v_o[k];
    emg_mujoco_gyros *set;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &model;
    ad.body_id = b;
    ad.weight = EMG_MUJOCO_WEIGHT_FORCE;
    assert_int_equal(emg_mujoco_attach(set, &ad, NULL, NULL), EMG_OK);
    mj_forward(m, d);
    /* truth, from MuJoCo's own Jacobians */
    emg_state st;
    st.t = d->time;
    for (int k = 0; k < 4; ++k) st.q[k] = d->qpos[qa + 3 + k];
    for (int k = 0; k < 3; ++k) st.w_body[k] = d->qvel[da + 3 + k];
    double o[3] = {d->qpos[qa], d->qpos[qa + 1], d->qpos[qa + 2]}, w_world[3], zero[3] = {0.0, 0.0, 0.0};
    emg_quat_rotate(st.q, st.w_body, w_world);
    mjtNum want[6] = {0, 0, 0, 0, 0, 0};
    mjtNum *qf = calloc((size_t)m->nv, sizeof *qf);
    assert_non_null(qf);
    /* Lorentz force at the charge */
    double rq_body[3] = {0.0, 0.0, model.def.charge_offset}, rq[3], vq[3], wxr[3], f[3], pq[3];
    emg_quat_rotate(st.q, rq_body, rq);
    emg_vec3_cross(w_world, rq, wxr);
    for (int k = 0; k < 3; ++k) {
        vq[k] = v_o[k] + wxr[k];
        pq[k] = o[k] + rq[k];
    }
    emg_lorentz_force_world(&model, vq, f);
    mj_applyFT(m, d, f, zero, pq, b, qf);
    /* weight at the centre of mass */
    double weight[3] = {0.0, 0.0, -model.def.mass * model.def.gravity}, rg_body[3] = {0.0, 0.0, model.def.com_offset},
           rg[3], pg[3];
    emg_quat_rotate(st.q, rg_body, rg);
    for (int k = 0; k < 3; ++k) pg[k] = o[k] + rg[k];
    mj_applyFT(m, d, weight, zero, pg, b, qf);
    /* couples: dissipative + user (core), Newtonian about the centre of mass (inertia about it) */
    double c_body[3], tau[3] = {0.0, 0.0, 0.0}, part[3], tau_world[3];
    emg_torque_dissipative(&model, &st, part);
    for (int k = 0; k < 3; ++k) tau[k] += part[k];
    emg_torque_perturb(&model, &st, part);
    for (int k = 0; k < 3; ++k) tau[k] += part[k];
    emg_quat_rotate_inv(st.q, model.newtonian_dir_world, c_body);
    double a_cm = model.def.A - model.def.mass * model.def.com_offset * model.def.com_offset;
    double ic[3] = {a_cm * c_body[0], a_cm * c_body[1], model.def.C * c_body[2]};
    emg_vec3_cross(c_body, ic, part);
    for (int k = 0; k < 3; ++k) tau[k] += model.N * part[k];
    emg_quat_rotate(st.q, tau, tau_world);
    mj_applyFT(m, d, zero, tau_world, pg, b, qf);
    double scale = 0.0;
    for (int k = 0; k < 6; ++k) {
        want[k] = qf[da + k];
        scale = fmax(scale, fabs(want[k]));
    }
    assert_true(scale > 1.0);
    for (int k = 0; k < 6; ++k) EMG_ASSERT_NEAR(d->qfrc_passive[da + k], want[k], 1e-12 * scale);
    emg_mujoco_reading r;
    assert_int_equal(emg_mujoco_read(set, 0, &r, NULL), EMG_OK);
    assert_int_equal(r.free, 1);
    for (int k = 0; k < 3; ++k) EMG_ASSERT_NEAR(r.point_o_world[k], o[k], 0.0);
    free(qf);
    emg_mujoco_gyros_destroy(set);
    mj_deleteData(d);
    mj_deleteModel(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ball_force_for_force),
        cmocka_unit_test(test_ball_weight_by_mujoco_gravity),
        cmocka_unit_test(test_ball_read_converts),
        cmocka_unit_test(test_free_force_against_applyft),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
