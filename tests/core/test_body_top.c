/* emgyro/body.h's symmetric top: the loads of a symmetric body equal today's model's (emg_apply_world and the
 * torque.h vector forms, each its own code) through emg_body_to_model_def, in a Z-up and a Y-up world; the
 * predicate and the conversion by hand; every refusal names what the model lacks. */
#include "body_cases.h"

static emg_body_top top_of(const emg_body *b, const emg_body_pose *p)
{
    emg_body_top top;
    emg_error err;
    if (emg_body_to_model_def(b, p, &top, &err) != EMG_OK) fail_msg("top: %s", err.message);
    return top;
}

/* Z up, so the model's world is the engine's: the body's loads (force at G, couple about G) equal
 * emg_apply_world's on the converted model, to 1e-15 of the loads' size, with and without the pivot. */
static void test_symmetric_top_equals_apply_world(void **unused)
{
    (void)unused;
    srand(2024);
    const double g[3] = {0.0, 0.0, -9.81};
    for (int n = 0; n < 2000; ++n) {
        double rot[4];
        random_quat(rot);
        const int pivot = n % 2;
        const emg_body_def d = symmetric_def(rot, pivot, g);
        const emg_body b = make(&d);
        const emg_body_pose p = random_pose();
        const emg_body_top top = top_of(&b, &p);
        emg_model m;
        assert_int_equal(emg_model_init(&m, &top.model_def, NULL), EMG_OK);
        emg_apply_coeffs c;
        emg_apply_coeffs_init(&c, &m, pivot, 1);
        double R[9], z_body[3], z[3], r_g[3], wxr[3], v_g[3], f[3], t[3];
        emg_mat_from_quat(p.q, R);
        for (int i = 0; i < 3; ++i) z_body[i] = top.body_from_model[3 * i + 2];
        emg_quat_rotate(p.q, z_body, z);
        emg_quat_rotate(p.q, d.com_body, r_g);
        emg_vec3_cross(p.w_world, r_g, wxr);
        for (int i = 0; i < 3; ++i) v_g[i] = p.v_origin_world[i] + wxr[i];
        emg_apply_world(&c, z, p.w_world, v_g, f, t);
        const emg_body_loads l = loads_of(&b, &p, EMG_TERM_ALL);
        const double scale = loads_scale(&b, &p);
        assert_vec_near(l.force_world, f, 1e-15 * scale);
        assert_vec_near(l.couple_world, t, 1e-15 * scale);
    }
}

/* Y up (Bullet's HelloWorld, |g| = 10), pivot at rest: the moment of the body's loads about the pivot equals the
 * torque.h vector forms of the converted model at the converted state (body axes about O), turned to the
 * engine's world: world_from_model R_model (sum of the forms). */
static void test_symmetric_top_equals_torque_forms(void **unused)
{
    (void)unused;
    srand(99);
    const double g[3] = {0.0, -10.0, 0.0};
    void (*const forms[])(const emg_model *, const emg_state *, double *) = {
        emg_torque_gravity, emg_torque_newtonian, emg_torque_lorentz, emg_torque_dissipative};
    for (int n = 0; n < 2000; ++n) {
        double rot[4], r_p[3], wxr[3];
        random_quat(rot);
        const emg_body_def d = symmetric_def(rot, 1, g);
        const emg_body b = make(&d);
        emg_body_pose p = random_pose();
        emg_quat_rotate(p.q, d.pivot_body, r_p);
        emg_vec3_cross(p.w_world, r_p, wxr);
        for (int i = 0; i < 3; ++i) p.v_origin_world[i] = -wxr[i]; /* the pivot at rest */
        const emg_body_top top = top_of(&b, &p);
        assert_true(fabs(top.world_from_model[5] - 1.0) < 1e-15); /* model Z is world Y */
        emg_model m;
        emg_state s;
        assert_int_equal(emg_model_init(&m, &top.model_def, NULL), EMG_OK);
        emg_body_top_state(&top, &p, &s);
        double sum_body[3] = {0.0, 0.0, 0.0}, sum_model[3], truth[3], scale = 0.0;
        for (int k = 0; k < 4; ++k) {
            double t[3];
            forms[k](&m, &s, t);
            for (int i = 0; i < 3; ++i) sum_body[i] += t[i];
            scale += norm3(t);
        }
        emg_quat_rotate(s.q, sum_body, sum_model);
        for (int i = 0; i < 3; ++i)
            truth[i] = top.world_from_model[3 * i] * sum_model[0] + top.world_from_model[3 * i + 1] * sum_model[1] +
                top.world_from_model[3 * i + 2] * sum_model[2];
        const emg_body_loads l = loads_of(&b, &p, EMG_TERM_ALL);
        double pivot_world[3], about_pivot[3];
        for (int i = 0; i < 3; ++i) pivot_world[i] = p.origin_world[i] + r_p[i];
        emg_body_couple_at(l.force_world, l.couple_world, l.com_world, pivot_world, about_pivot);
        scale += loads_scale(&b, &p) + norm3(l.force_world) * (norm3(d.pivot_body) + norm3(d.com_body));
        assert_vec_near(about_pivot, truth, 1e-15 * scale);
    }
}

/* A Y-up world (g = (0, -10, 0)), the body frame's x axis the symmetry axis (e1 = y, e2 = z, e3 = x, moments
 * (2, 2, 3)), m = 2, G at (0.5, 0, 0), a pivot at the origin, Q = 3 at (1.5, 0, 0), B = (0, 0.5, 0.1),
 * lambda = 8 at 2 m above the pivot, damping (0.1, 0.1, 0.3), constant couple (0, 0, 0.05). The model's world is
 * (X, -Z, Y) (columns, in the engine's world), so B there is (0, -0.1, 0.5) and the centre is along model Z;
 * A = 2 + m 0.5^2 = 2.5, C = 3, z_G = 0.5, l = 1.5, g = 10, R = 2, I1 = 0.1, I3 = 0.3, tau3 = 0.05. At the
 * identity pose the axis (world X) is horizontal: theta = pi/2, and gamma = (1, 0, 0) gives phi = pi/2. */
static void test_model_def_by_hand(void **unused)
{
    (void)unused;
    emg_body_def d = emg_body_def_default();
    const double E[9] = {0, 0, 1, 1, 0, 0, 0, 1, 0};
    memcpy(d.principal_axes_body, E, sizeof E);
    d.mass = 2.0;
    d.principal_moments[0] = d.principal_moments[1] = 2.0;
    d.principal_moments[2] = 3.0;
    d.com_body[0] = 0.5;
    d.has_pivot = 1;
    d.charge = 3.0;
    d.charge_body[0] = 1.5;
    d.field_world[1] = 0.5;
    d.field_world[2] = 0.1;
    d.newtonian_lambda = 8.0;
    const double centre[3] = {1.0, 4.0, 3.0};
    memcpy(d.newtonian_centre_world, centre, sizeof centre);
    d.damping[0] = d.damping[1] = 0.1;
    d.damping[2] = 0.3;
    d.torque_principal[2] = 0.05;
    d.gravity_world[1] = -10.0;
    d.gravity_world[2] = 0.0;
    const emg_body b = make(&d);
    assert_int_equal(emg_body_is_symmetric_top(&b, NULL), 1);
    const emg_body_pose p = {.origin_world = {1.0, 2.0, 3.0}, .q = {1, 0, 0, 0}, .w_world = {0.0, 4.0, 0.0}};
    const emg_body_top top = top_of(&b, &p);
    const emg_model_def *m = &top.model_def;
    const double tol = 1e-15;
    EMG_ASSERT_NEAR(m->A, 2.5, tol);
    EMG_ASSERT_NEAR(m->C, 3.0, tol);
    EMG_ASSERT_NEAR(m->mass, 2.0, 0.0);
    EMG_ASSERT_NEAR(m->com_offset, 0.5, tol);
    EMG_ASSERT_NEAR(m->charge_offset, 1.5, tol);
    EMG_ASSERT_NEAR(m->gravity, 10.0, tol);
    const double b_model[3] = {0.0, -0.1, 0.5}, up[3] = {0.0, 0.0, 1.0}, origin[3] = {0.0, 0.0, 0.0};
    assert_vec_near(m->field_world, b_model, tol);
    assert_int_equal(m->newtonian, EMG_NEWTONIAN_LAMBDA);
    EMG_ASSERT_NEAR(m->newtonian_lambda, 8.0, 0.0);
    EMG_ASSERT_NEAR(m->newtonian_distance, 2.0, tol);
    assert_vec_near(m->newtonian_dir_world, up, tol);
    EMG_ASSERT_NEAR(m->I1, 0.1, tol);
    EMG_ASSERT_NEAR(m->I3, 0.3, tol);
    EMG_ASSERT_NEAR(m->tau3, 0.05, tol);
    assert_vec_near(top.origin_body, origin, 0.0);
    emg_state s;
    emg_body_top_state(&top, &p, &s);
    double euler[3];
    emg_euler_from_quat(s.q, euler);
    EMG_ASSERT_NEAR(euler[1], 0.5 * EMG_PI, 1e-15);
    EMG_ASSERT_NEAR(euler[2], 0.5 * EMG_PI, 1e-15);
    /* w = 4 about world Y (up): in the model's body frame P^T w = (4, 0, 0) */
    const double w_model[3] = {4.0, 0.0, 0.0};
    assert_vec_near(s.w_body, w_model, 1e-15);
}

static void expect_not_a_top(const emg_body_def *d, const char *field, const char *in_message)
{
    const emg_body b = make(d);
    emg_error why, err;
    const emg_body_pose p = {.q = {1, 0, 0, 0}, .origin_world = {0, 0, 5}};
    assert_int_equal(emg_body_is_symmetric_top(&b, &why), 0);
    assert_int_equal(why.status, EMG_ERR_REFUSED);
    emg_body_top top;
    assert_int_equal(emg_body_to_model_def(&b, &p, &top, &err), EMG_ERR_REFUSED);
    if (strcmp(why.field, field) != 0 || strcmp(err.field, field) != 0 || !strstr(err.message, in_message))
        fail_msg("field '%s' / '%s', message '%s' (want field '%s' and '%s')", why.field, err.field, err.message, field,
                 in_message);
}

/* A user perturbation that adds nothing. */
static void no_couple(const emg_body *body, const emg_body_pose *pose, double couple_world[3], void *ctx)
{
    (void)body;
    (void)pose;
    (void)couple_world;
    (void)ctx;
}

/* A symmetric top whose conversion the model refuses: `status`, `field`, `in_message`. */
static void expect_not_a_top_model(const emg_body_def *d, emg_status status, const char *field, const char *in_message)
{
    const emg_body b = make(d);
    assert_int_equal(emg_body_is_symmetric_top(&b, NULL), 1);
    emg_error err;
    emg_body_top top;
    const emg_body_pose p = {.q = {1, 0, 0, 0}, .origin_world = {0, 0, 5}};
    const emg_status st = emg_body_to_model_def(&b, &p, &top, &err);
    if (st != status || strcmp(err.field, field) != 0 || !strstr(err.message, in_message))
        fail_msg("status %d, field '%s', message '%s' (want %d, '%s', '%s')", (int)st, err.field, err.message,
                 (int)status, field, in_message);
}

/* What is not a symmetric top, and what the model lacks, each refused by field. */
static void test_what_the_model_lacks_is_refused(void **unused)
{
    (void)unused;
    emg_body_def d = emg_body_def_default();
    d.principal_moments[0] = 1.0;
    d.principal_moments[1] = 1.5;
    d.principal_moments[2] = 2.0;
    expect_not_a_top(&d, "principal_moments", "principal_moments = (1, 1.5, 2) kg m^2: no two are equal");
    d.principal_moments[1] = 1.0 + 0.5 * EMG_BODY_SYMMETRY_TOL * 2.0; /* within the tolerance of max = 2 */
    emg_body b = make(&d);
    assert_int_equal(emg_body_is_symmetric_top(&b, NULL), 1);
    d.principal_moments[1] = 1.0 + 2.0 * EMG_BODY_SYMMETRY_TOL * 2.0;
    expect_not_a_top(&d, "principal_moments", "no two are equal");
    d.principal_moments[1] = 1.0;
    d.charge = 1.0;
    d.charge_body[0] = 0.3; /* the axis is body z */
    expect_not_a_top(&d, "charge_body", "charge_body = (0.3, 0, 0) m is 0.3 m off the symmetry axis");
    d.charge = 0.0; /* no charge: its point does not matter */
    b = make(&d);
    assert_int_equal(emg_body_is_symmetric_top(&b, NULL), 1);
    d.has_pivot = 1;
    d.pivot_body[1] = -0.2;
    expect_not_a_top(&d, "pivot_body", "0.2 m off the symmetry axis");
    d.pivot_body[1] = 0.0;
    d.pivot_body[2] = -0.2;
    emg_body_def lacks = d;
    lacks.damping[0] = 0.1;
    lacks.damping[1] = 0.2;
    expect_not_a_top_model(&lacks, EMG_ERR_REFUSED, "damping", "about the transverse axes it is 0.1 and 0.2");
    lacks = d;
    lacks.torque_principal[1] = 0.1;
    expect_not_a_top_model(&lacks, EMG_ERR_REFUSED, "torque_principal", "has a transverse part (0, 0.1) N m");
    lacks = d;
    lacks.perturb = no_couple;
    expect_not_a_top_model(&lacks, EMG_ERR_REFUSED, "perturb", "set the model's perturb instead");
    lacks = d;
    lacks.newtonian_lambda = 1.0;
    lacks.newtonian_centre_world[2] = 5.0 - 0.2; /* the pivot's world position at the pose */
    expect_not_a_top_model(&lacks, EMG_ERR_SINGULAR, "newtonian_centre_world", "R must be > 0");
    /* a flat disc past C = 2A by a round-off the body allows (1e-6) and the model does not (1e-12) */
    emg_body_def flat = emg_body_def_default();
    flat.principal_moments[2] = 2.0 * (1.0 + 5e-7);
    expect_not_a_top_model(&flat, EMG_ERR_INVALID, "model_def.C", "the symmetric top's model: C = 2.000001");
}

/* Three equal moments: the symmetry axis is the one through G and the charge. Without gravity the model's Z
 * is the world's. */
static void test_sphere_takes_the_axis_through_the_charge(void **unused)
{
    (void)unused;
    emg_body_def d = emg_body_def_default();
    d.charge = 2.0;
    d.charge_body[0] = 0.6;
    d.charge_body[1] = 0.8;
    const emg_body b = make(&d);
    const emg_body_pose p = {.q = {1, 0, 0, 0}};
    const emg_body_top top = top_of(&b, &p);
    const double z[3] = {top.body_from_model[2], top.body_from_model[5], top.body_from_model[8]};
    const double axis[3] = {0.6, 0.8, 0.0};
    assert_vec_near(z, axis, 1e-15);
    EMG_ASSERT_NEAR(top.model_def.charge_offset, 1.0, 1e-15);
    EMG_ASSERT_NEAR(top.model_def.A, 1.0, 1e-15);
    EMG_ASSERT_NEAR(top.model_def.C, 1.0, 1e-15);
    EMG_ASSERT_NEAR(top.model_def.gravity, 9.81, 0.0);
    /* g = 0: up is the world's +Z, the model's world the engine's */
    emg_body_def weightless = d;
    weightless.gravity_world[2] = 0.0;
    const emg_body bw = make(&weightless);
    const emg_body_top tw = top_of(&bw, &p);
    const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int i = 0; i < 9; ++i) EMG_ASSERT_NEAR(tw.world_from_model[i], identity[i], 0.0);
    EMG_ASSERT_NEAR(tw.model_def.gravity, 0.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_symmetric_top_equals_apply_world),
        cmocka_unit_test(test_symmetric_top_equals_torque_forms),
        cmocka_unit_test(test_model_def_by_hand),
        cmocka_unit_test(test_what_the_model_lacks_is_refused),
        cmocka_unit_test(test_sphere_takes_the_axis_through_the_charge),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
