/* emgyro/body.h, the EM effects on any rigid body, against independent truth: every term worked out by hand for
 * an asymmetric body whose principal axes are turned in its body frame; the Lorentz force does no work; the
 * loads do not depend on the body frame the same body is written in; moving the loads to another point keeps
 * their moment about every point; every refusal names its field and value. The symmetric top: test_body_top.c. */
#include "body_cases.h"

/* The user perturbation of the hand case: adds (t, 0, 0). */
static void add_t_along_x(const emg_body *body, const emg_body_pose *pose, double couple_world[3], void *ctx)
{
    (void)body;
    (void)ctx;
    couple_world[0] += pose->t;
}

static void test_each_term_by_hand(void **unused)
{
    (void)unused;
    emg_body_def d = hand_def();
    d.newtonian_centre_world[0] = 3.0; /* G + (2, 0, 2): G = (1, 2, 3.5) */
    d.newtonian_centre_world[1] = 2.0;
    d.newtonian_centre_world[2] = 5.5;
    d.perturb = add_t_along_x;
    const emg_body b = make(&d);
    const emg_body_pose p = hand_pose();
    const double tol = 1e-15;
    /* Lorentz: r_Q = (0, 1, 0), w x r_Q = (-2, 0, 1), v_Q = (-1, 0, 1), v_Q x B = (0, 0.5, 0), F = (0, 1.5, 0);
     * from G (at (0, 0, 0.5) from the origin) the charge is at (0, 1, -0.5): moment (0.75, 0, 0). */
    emg_body_loads l = loads_of(&b, &p, EMG_TERM_LORENTZ);
    const double g_hand[3] = {1.0, 2.0, 3.5}, f_l[3] = {0.0, 1.5, 0.0}, m_l[3] = {0.75, 0.0, 0.0};
    assert_vec_near(l.com_world, g_hand, tol);
    assert_vec_near(l.force_world, f_l, tol);
    assert_vec_near(l.couple_world, m_l, tol);
    /* Newtonian: d = (2, 0, 2) world, (0, -2, 2) body, R^2 = 8. Its principal components (-1.6, -1.2, 2)
     * times the moments: I d = -1.6 e1 - 2.4 e2 + 5 e3 = (0.96, -2.72, 5); d x I d = (-4.56, 1.92, 1.92)
     * (body), (-1.92, -4.56, 1.92) (world); times 3 lambda / R^5 = 12 / (64 sqrt 8) = 3 / (32 sqrt 2). */
    l = loads_of(&b, &p, EMG_TERM_NEWTONIAN);
    const double k_n = 3.0 / (32.0 * sqrt(2.0)), zero[3] = {0.0, 0.0, 0.0};
    const double m_n[3] = {-1.92 * k_n, -4.56 * k_n, 1.92 * k_n};
    assert_vec_near(l.force_world, zero, 0.0);
    assert_vec_near(l.couple_world, m_n, tol);
    /* dissipative: w = (0, -1, 2) body, principal components (-0.8, -0.6, 2); -c_i of them: (0.08, 0.12, -0.6);
     * 0.08 e1 + 0.12 e2 - 0.6 e3 = (-0.048, 0.136, -0.6) body, (-0.136, -0.048, -0.6) world. Constant couple
     * 0.01 e1 + 0.02 e2 + 0.03 e3 = (-0.01, 0.02, 0.03) body, (-0.02, -0.01, 0.03) world. */
    l = loads_of(&b, &p, EMG_TERM_DISSIPATIVE);
    const double m_d[3] = {-0.136 - 0.02, -0.048 - 0.01, -0.6 + 0.03};
    assert_vec_near(l.couple_world, m_d, tol);
    /* weight m g = (0, -20, 0) at G, no couple */
    l = loads_of(&b, &p, EMG_TERM_GRAVITY);
    const double f_w[3] = {0.0, -20.0, 0.0};
    assert_vec_near(l.force_world, f_w, 0.0);
    assert_vec_near(l.couple_world, zero, 0.0);
    /* the user perturbation: (t, 0, 0) */
    l = loads_of(&b, &p, EMG_TERM_PERTURB);
    const double m_p[3] = {0.5, 0.0, 0.0};
    assert_vec_near(l.couple_world, m_p, 0.0);
    /* all of them, and moved to the body origin: (G - origin) x F = (0, 0, 0.5) x (0, -18.5, 0) = (9.25, 0, 0) */
    emg_error err;
    assert_int_equal(emg_body_loads_all(&b, &p, &l, &err), EMG_OK);
    const double f_all[3] = {0.0, -18.5, 0.0};
    double m_all[3], at_origin[3], m_origin[3];
    for (int i = 0; i < 3; ++i) m_all[i] = m_l[i] + m_n[i] + m_d[i] + m_p[i];
    assert_vec_near(l.force_world, f_all, tol);
    assert_vec_near(l.couple_world, m_all, 4 * tol);
    emg_body_couple_at(l.force_world, l.couple_world, l.com_world, p.origin_world, at_origin);
    for (int i = 0; i < 3; ++i) m_origin[i] = m_all[i] + (i == 0 ? 9.25 : 0.0);
    assert_vec_near(at_origin, m_origin, 1e-14);
}

/* The same body turning about a pivot at the body origin (1, 2, 3): the Newtonian couple with the inertia about
 * the pivot, I_P = I_G + m (|d|^2 1 - d d^T), d = (0, 0, 0.5): I_G + diag(0.5, 0.5, 0); the centre at
 * (3, 2, 5) is at (2, 0, 2) from the pivot, as before. I_P d = (0.96, -2.72 - 1, 5), d x I_P d =
 * (-4.56 + 2, 1.92, 1.92) (body), (-1.92, -2.56, 1.92) (world), times 3 / (32 sqrt 2). */
static void test_newtonian_about_the_pivot_by_hand(void **unused)
{
    (void)unused;
    emg_body_def d = hand_def();
    d.has_pivot = 1;
    d.newtonian_centre_world[0] = 3.0;
    d.newtonian_centre_world[1] = 2.0;
    d.newtonian_centre_world[2] = 5.0;
    const emg_body b = make(&d);
    const emg_body_pose p = hand_pose();
    const emg_body_loads l = loads_of(&b, &p, EMG_TERM_NEWTONIAN);
    const double k_n = 3.0 / (32.0 * sqrt(2.0)), m_n[3] = {-1.92 * k_n, -2.56 * k_n, 1.92 * k_n};
    assert_vec_near(l.couple_world, m_n, 1e-15);
}

/* F . v_Q = 0 with v_Q computed here from the pose, and the power of the Lorentz loads on the rigid body,
 * F . v_G + M_G . w, is that too: 0 within round-off (1e-14 of |F| |v_Q|). */
static void test_lorentz_force_does_no_work(void **unused)
{
    (void)unused;
    srand(5);
    for (int n = 0; n < 2000; ++n) {
        const emg_body_def d = random_def();
        const emg_body b = make(&d);
        const emg_body_pose p = random_pose();
        const emg_body_loads l = loads_of(&b, &p, EMG_TERM_LORENTZ);
        double r_q[3], r_g[3], wxr[3], v_q[3], v_g[3];
        emg_quat_rotate(p.q, d.charge_body, r_q);
        emg_quat_rotate(p.q, d.com_body, r_g);
        emg_vec3_cross(p.w_world, r_q, wxr);
        for (int i = 0; i < 3; ++i) v_q[i] = p.v_origin_world[i] + wxr[i];
        emg_vec3_cross(p.w_world, r_g, wxr);
        for (int i = 0; i < 3; ++i) v_g[i] = p.v_origin_world[i] + wxr[i];
        const double scale = norm3(l.force_world) * (norm3(v_q) + norm3(v_g)) +
            norm3(l.couple_world) * norm3(p.w_world);
        assert_true(norm3(l.force_world) > 0.0);
        EMG_ASSERT_NEAR(emg_vec3_dot(l.force_world, v_q), 0.0, 1e-14 * scale);
        EMG_ASSERT_NEAR(emg_vec3_dot(l.force_world, v_g) + emg_vec3_dot(l.couple_world, p.w_world), 0.0, 1e-14 * scale);
    }
}

/* The same body written in another body frame, turned by S and shifted by o (frame' = frame S + o): every
 * body-frame point p becomes S^T (p - o), the principal axes S^T E, and the pose origin + R o, q S. The loads
 * are the same to round-off (1e-14 of their size). */
static void test_loads_do_not_depend_on_the_body_frame(void **unused)
{
    (void)unused;
    srand(31);
    for (int n = 0; n < 2000; ++n) {
        const emg_body_def d = random_def();
        const emg_body_pose p = random_pose();
        double s_quat[4], S[9], o[3], Ro[3];
        random_quat(s_quat);
        emg_mat_from_quat(s_quat, S);
        for (int i = 0; i < 3; ++i) o[i] = uniform(-1.0, 1.0);
        emg_body_def d2 = d;
        double *points[3] = {d2.com_body, d2.charge_body, d2.pivot_body};
        for (int k = 0; k < 3; ++k) {
            double rel[3];
            for (int i = 0; i < 3; ++i) rel[i] = points[k][i] - o[i];
            emg_quat_rotate_inv(s_quat, rel, points[k]);
        }
        for (int c = 0; c < 3; ++c) {
            const double e[3] = {d.principal_axes_body[c], d.principal_axes_body[3 + c], d.principal_axes_body[6 + c]};
            double e2[3];
            emg_quat_rotate_inv(s_quat, e, e2);
            for (int i = 0; i < 3; ++i) d2.principal_axes_body[3 * i + c] = e2[i];
        }
        emg_body_pose p2 = p;
        emg_quat_rotate(p.q, o, Ro);
        for (int i = 0; i < 3; ++i) p2.origin_world[i] += Ro[i];
        emg_quat_mul(p.q, s_quat, p2.q);
        double wxo[3]; /* the new origin's velocity */
        emg_vec3_cross(p.w_world, Ro, wxo);
        for (int i = 0; i < 3; ++i) p2.v_origin_world[i] += wxo[i];
        const emg_body b = make(&d), b2 = make(&d2);
        const emg_body_loads l = loads_of(&b, &p, EMG_TERM_ALL), l2 = loads_of(&b2, &p2, EMG_TERM_ALL);
        const double scale = loads_scale(&b, &p) + loads_scale(&b2, &p2);
        assert_vec_near(l2.com_world, l.com_world, 1e-14 * (1.0 + norm3(l.com_world)));
        assert_vec_near(l2.force_world, l.force_world, 1e-14 * scale);
        assert_vec_near(l2.couple_world, l.couple_world, 1e-14 * scale);
    }
}

/* Moving the loads to P and back gives the couple again; about any point Y both give the same moment. */
static void test_moving_the_loads_keeps_their_moment(void **unused)
{
    (void)unused;
    srand(8);
    for (int n = 0; n < 1000; ++n) {
        double f[3], m[3], g[3], pt[3], y[3], at_p[3], back[3], about_y_from_g[3], about_y_from_p[3];
        for (int i = 0; i < 3; ++i) {
            f[i] = uniform(-10.0, 10.0);
            m[i] = uniform(-10.0, 10.0);
            g[i] = uniform(-3.0, 3.0);
            pt[i] = uniform(-3.0, 3.0);
            y[i] = uniform(-3.0, 3.0);
        }
        emg_body_couple_at(f, m, g, pt, at_p);
        emg_body_couple_at(f, at_p, pt, g, back);
        const double scale = norm3(m) + 12.0 * norm3(f);
        assert_vec_near(back, m, 1e-15 * scale);
        emg_body_couple_at(f, m, g, y, about_y_from_g);
        emg_body_couple_at(f, at_p, pt, y, about_y_from_p);
        assert_vec_near(about_y_from_p, about_y_from_g, 1e-15 * scale);
    }
    /* by hand: F = (0, 0, 2) at (1, 0, 0), moved to the origin: (1, 0, 0) x (0, 0, 2) = (0, -2, 0) */
    const double f1[3] = {0, 0, 2}, m1[3] = {0, 0, 0}, from[3] = {1, 0, 0}, origin[3] = {0, 0, 0};
    const double hand[3] = {0, -2, 0};
    double out[3];
    emg_body_couple_at(f1, m1, from, origin, out);
    assert_vec_near(out, hand, 0.0);
}

/* One bad field per row: the field init names and a piece of the message (the value, the range). */
typedef struct bad_def_row {
    const char *what;
    void (*spoil)(emg_body_def *d);
    const char *field;
    const char *in_message;
} bad_def_row;

static void spoil_guard(emg_body_def *d) { d->guard = 0; }
static void spoil_mass(emg_body_def *d) { d->mass = -2.0; }
static void spoil_mass_nan(emg_body_def *d) { d->mass = NAN; }
static void spoil_moment(emg_body_def *d) { d->principal_moments[1] = 0.0; }
static void spoil_triangle(emg_body_def *d) { d->principal_moments[2] = 3.5; }
static void spoil_axes_scale(emg_body_def *d) { d->principal_axes_body[4] = 1.1; }
static void spoil_axes_reflect(emg_body_def *d) { d->principal_axes_body[8] = -1.0; }
static void spoil_charge_point(emg_body_def *d) { d->charge_body[1] = INFINITY; }
static void spoil_field(emg_body_def *d) { d->field_world[2] = NAN; }
static void spoil_lambda(emg_body_def *d) { d->newtonian_lambda = INFINITY; }
static void spoil_damping(emg_body_def *d) { d->damping[2] = -0.1; }
static void spoil_gravity(emg_body_def *d) { d->gravity_world[0] = NAN; }
static void spoil_pivot_flag(emg_body_def *d) { d->has_pivot = 2; }
static void spoil_weight_flag(emg_body_def *d) { d->engine_applies_weight = -1; }

static void test_bad_defs_are_refused(void **unused)
{
    (void)unused;
    static const bad_def_row rows[] = {
        {"zeroed def", spoil_guard, "def", "emg_body_def_default"},
        {"negative mass", spoil_mass, "mass", "mass = -2 kg must be > 0"},
        {"NaN mass", spoil_mass_nan, "mass", "not a finite number"},
        {"zero moment", spoil_moment, "principal_moments", "principal_moments[1] = 0 kg m^2 must be > 0"},
        {"triangle", spoil_triangle, "principal_moments", "principal_moments[2] = 3.5 kg m^2 exceeds"},
        {"axes not orthonormal", spoil_axes_scale, "principal_axes_body", "columns 0 and 1 have dot product 0.4"},
        {"axes a reflection", spoil_axes_reflect, "principal_axes_body", "determinant -1"},
        {"infinite charge point", spoil_charge_point, "charge_body[1]", "charge_body[1] = inf"},
        {"NaN field", spoil_field, "field_world[2]", "field_world[2] = nan"},
        {"infinite lambda", spoil_lambda, "newtonian_lambda", "newtonian_lambda = inf"},
        {"negative damping", spoil_damping, "damping", "damping[2] = -0.1 N m s must be >= 0"},
        {"NaN gravity", spoil_gravity, "gravity_world[0]", "gravity_world[0] = nan"},
        {"pivot flag", spoil_pivot_flag, "has_pivot", "has_pivot = 2 must be 0 or 1"},
        {"weight flag", spoil_weight_flag, "engine_applies_weight", "engine_applies_weight = -1 must be 0 or 1"},
    };
    for (size_t r = 0; r < sizeof rows / sizeof rows[0]; ++r) {
        emg_body_def d = hand_def();
        assert_int_equal(emg_body_validate(&d, NULL), EMG_OK);
        rows[r].spoil(&d);
        emg_body b;
        b.def.mass = -123.0; /* a refused init leaves its output untouched */
        b.torque_body[2] = -456.0;
        emg_error err;
        const emg_status st = emg_body_init(&b, &d, &err);
        if (st != EMG_ERR_INVALID || strcmp(err.field, rows[r].field) != 0 ||
            !strstr(err.message, rows[r].in_message) || b.def.mass != -123.0 || b.torque_body[2] != -456.0)
            fail_msg("%s: status %d, field '%s', message '%s' (want field '%s', message with '%s', body untouched)",
                     rows[r].what, (int)st, err.field, err.message, rows[r].field, rows[r].in_message);
    }
    /* the round-off the triangle inequality allows, and no more */
    emg_body_def d = emg_body_def_default();
    d.principal_moments[0] = d.principal_moments[1] = 1.0;
    d.principal_moments[2] = 2.0 * (1.0 + 0.5 * EMG_BODY_ROUNDOFF);
    assert_int_equal(emg_body_validate(&d, NULL), EMG_OK);
    d.principal_moments[2] = 2.0 * (1.0 + 2.0 * EMG_BODY_ROUNDOFF);
    assert_int_equal(emg_body_validate(&d, NULL), EMG_ERR_INVALID);
}

/* Poses the loads refuse: non-finite, a quaternion off unit length, the Newtonian centre at G; loads that
 * overflow. */
static void test_bad_poses_are_refused(void **unused)
{
    (void)unused;
    emg_body_def d = hand_def();
    d.newtonian_centre_world[0] = 1.0; /* at G = (1, 2, 3.5) */
    d.newtonian_centre_world[1] = 2.0;
    d.newtonian_centre_world[2] = 3.5;
    const emg_body b = make(&d);
    emg_body_loads l;
    memset(&l, 0x5a, sizeof l);
    const emg_body_loads untouched = l;
    emg_error err;
    emg_body_pose p = hand_pose();
    assert_int_equal(emg_body_loads_all(&b, &p, &l, &err), EMG_ERR_SINGULAR);
    assert_string_equal(err.field, "newtonian_centre_world");
    assert_int_equal(emg_body_loads_terms(&b, &p, EMG_TERM_LORENTZ, &l, &err), EMG_OK); /* the other terms work */
    l = untouched;
    p.w_world[1] = NAN;
    assert_int_equal(emg_body_loads_all(&b, &p, &l, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "pose.w_world");
    assert_non_null(strstr(err.message, "pose.w_world[1] = nan"));
    p = hand_pose();
    p.q[0] *= 2.0;
    assert_int_equal(emg_body_loads_all(&b, &p, &l, &err), EMG_ERR_INVALID);
    assert_string_equal(err.field, "pose.q");
    assert_non_null(strstr(err.message, "norm 1.58"));
    assert_memory_equal(&l, &untouched, sizeof l);
    /* finite input, loads that overflow: Q (v_Q x B) with |v| = 1e300, |B| = 1e300 */
    emg_body_def huge = hand_def();
    huge.field_world[2] = 1e300;
    const emg_body bh = make(&huge);
    p = hand_pose();
    p.v_origin_world[0] = 1e300;
    assert_int_equal(emg_body_loads_terms(&bh, &p, EMG_TERM_LORENTZ, &l, &err), EMG_ERR_NONFINITE);
    assert_string_equal(err.field, "loads");
    assert_memory_equal(&l, &untouched, sizeof l);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_each_term_by_hand),
        cmocka_unit_test(test_newtonian_about_the_pivot_by_hand),
        cmocka_unit_test(test_lorentz_force_does_no_work),
        cmocka_unit_test(test_loads_do_not_depend_on_the_body_frame),
        cmocka_unit_test(test_moving_the_loads_keeps_their_moment),
        cmocka_unit_test(test_bad_defs_are_refused),
        cmocka_unit_test(test_bad_poses_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
