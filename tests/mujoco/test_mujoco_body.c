/* The MuJoCo any-body path (emgyro/mujoco_body.h) against MuJoCo's own
 * mj_applyFT fed the loads computed by hand (mj_body_fixture.h): the
 * generalized force the dispatcher adds to qfrc_passive equals J^T f to
 * 1e-12 of its scale, on a limb deep in the humanoid of Debian's
 * libmujoco-samples, a hinge-mounted rotor, a rotor in two gimbal rings and
 * a body welded to it, a slide joint, a body with several joints, and an
 * asymmetric free body with a rotated inertial frame. */
#include <stdio.h>
#include "mj_body_fixture.h"
#include "mj_fixture.h"

#define HUMANOID_XML "/usr/share/mujoco/model/humanoid/humanoid.xml"

/* A hinge-mounted rotor (hinge axis off every world axis, the body origin
 * off the hinge), a slide on a turning arm (on a slide alone the Lorentz
 * force, normal to the velocity, has no generalized force), and a body
 * with hinge + slide + hinge. */
static const char *k_joints_xml =
    "<mujoco><option gravity='0.3 -0.2 -9.81'/><worldbody>"
    "<body name='rotor' pos='0.1 0.2 0.5'><joint name='axle' type='hinge' axis='0.3 0.2 1' pos='0.02 -0.01 0'/>"
    "<inertial pos='0.01 0.02 0.03' mass='1.5' diaginertia='0.02 0.03 0.05'/>"
    "<site name='q_rotor' pos='0.05 0.02 0.1'/></body>"
    "<body name='arm' pos='-0.3 0 0.2'><joint name='turn' type='hinge' axis='0 0.1 1'/>"
    "<inertial pos='0 0 0' mass='0.5' diaginertia='0.01 0.01 0.01'/>"
    "<body name='slider' pos='0.2 0 0'><joint name='rail' type='slide' axis='1 0.5 0'/>"
    "<inertial pos='0 0.1 0' quat='0.9 0.1 0.3 0.2' mass='0.8' diaginertia='0.01 0.02 0.025'/>"
    "<site name='q_slider' pos='0.04 -0.03 0.02'/></body></body>"
    "<body name='multi' pos='0.5 0 0'><joint name='h1' type='hinge' axis='0 0 1'/>"
    "<joint name='s1' type='slide' axis='1 0 0' pos='0 0.1 0'/><joint name='h2' type='hinge' axis='0 1 0.2'/>"
    "<inertial pos='0.05 0 0.02' quat='0.7 0.2 -0.5 0.3' mass='2' diaginertia='0.03 0.04 0.06'/>"
    "<site name='q_multi' pos='0.1 0.05 -0.02'/></body>"
    "</worldbody></mujoco>";

/* A gyroscope: outer ring on a hinge about world z, inner ring on a hinge
 * about its x, the rotor on a hinge about its z, all through (0, 0, 1);
 * the rotor's origin 0.1 m up its axis; a cap welded to the rotor; an
 * asymmetric free body with a rotated inertial frame. */
static const char *k_gimbal_xml =
    "<mujoco><option gravity='0 0 -9.81'/><worldbody>"
    "<body name='outer' pos='0 0 1'><joint name='yaw' type='hinge' axis='0 0 1'/>"
    "<inertial pos='0 0 0' mass='0.2' diaginertia='0.004 0.004 0.006'/>"
    "<body name='inner'><joint name='pitch' type='hinge' axis='1 0 0'/>"
    "<inertial pos='0 0 0' mass='0.1' diaginertia='0.002 0.003 0.002'/>"
    "<body name='rotor' pos='0 0 0.1'><joint name='spin' type='hinge' axis='0 0 1' pos='0 0 -0.1'/>"
    "<inertial pos='0 0 0.02' mass='1' diaginertia='0.01 0.01 0.018'/>"
    "<site name='q_rotor' pos='0.03 0 0.05'/>"
    "<body name='cap' pos='0 0 0.05'><inertial pos='0.01 0 0.01' quat='0.8 0.6 0 0' mass='0.05' "
    "diaginertia='0.0001 0.0002 0.00025'/><site name='q_cap' pos='0 0.02 0.01'/></body>"
    "</body></body></body>"
    "<body name='brick' pos='1 1 1'><freejoint name='loose'/>"
    "<inertial pos='0.1 -0.05 0.02' mass='3' fullinertia='0.05 0.08 0.11 0.01 -0.02 0.015'/>"
    "<site name='q_brick' pos='-0.1 0.2 0.05'/></body>"
    "</worldbody></mujoco>";

/* The generalized force the dispatcher adds for body `body` (charge at
 * `site`) against mjb_truth; returns the truth's scale. */
static double check_body(const mjModel *m, const char *body, int point_type, const char *point)
{
    int b = mj_name2id(m, mjOBJ_BODY, body);
    mjb_point s = {point_type, mj_name2id(m, point_type, point)};
    assert_true(b > 0 && s.id >= 0);
    mjData *d = mj_makeData(m);
    mjb_set_state(m, d);
    mj_forward(m, d);
    mjtNum *base = calloc((size_t)m->nv, sizeof *base), *truth = calloc((size_t)m->nv, sizeof *truth);
    assert_true(base && truth);
    for (int i = 0; i < m->nv; ++i) base[i] = d->qfrc_passive[i];
    mjb_user u = mjb_user_default();
    emg_body_def def = mjb_def(m, b, s, &u);
    emg_mujoco_gyros *set = NULL;
    emg_error err;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    emg_mujoco_body_def bd = emg_mujoco_body_def_default();
    bd.body_name = body;
    bd.body = &def;
    int index = -1;
    if (emg_mujoco_attach_body(set, &bd, &index, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
    assert_int_equal(index, 0);
    mj_forward(m, d);
    mjb_truth(m, d, b, s, &u, truth);
    double scale = 0.0, base_scale = 0.0, worst = 0.0;
    for (int i = 0; i < m->nv; ++i) {
        scale = fmax(scale, fabs(truth[i]));
        base_scale = fmax(base_scale, fabs(base[i]));
        worst = fmax(worst, fabs(d->qfrc_passive[i] - base[i] - truth[i]));
    }
    printf("%-10s nv %2d: max |qfrc - J^T f| = %.3g, J^T f scale %.3g, MuJoCo's own passive %.3g\n", body, m->nv, worst,
           scale, base_scale);
    assert_true(scale > 1e-3);
    assert_true(worst <= 1e-12 * (scale + base_scale));
    emg_mujoco_gyros_destroy(set);
    free(base);
    free(truth);
    mj_deleteData(d);
    return scale;
}

static void test_joints(void **state)
{
    (void)state;
    mjModel *m = mj_load_mjcf(k_joints_xml);
    check_body(m, "rotor", mjOBJ_SITE, "q_rotor");
    check_body(m, "slider", mjOBJ_SITE, "q_slider");
    check_body(m, "multi", mjOBJ_SITE, "q_multi");
    mj_deleteModel(m);
}

static void test_gimbal_welded_and_free(void **state)
{
    (void)state;
    mjModel *m = mj_load_mjcf(k_gimbal_xml);
    check_body(m, "rotor", mjOBJ_SITE, "q_rotor");
    check_body(m, "cap", mjOBJ_SITE, "q_cap");
    check_body(m, "brick", mjOBJ_SITE, "q_brick");
    mj_deleteModel(m);
}

/* A sample model nobody here wrote: the humanoid's foot (free torso, four
 * bodies of hinges below, with the model's damping, stiffness and armature)
 * and its hand (welded to the lower arm). A site is added at the charge. */
static void test_humanoid_limbs(void **state)
{
    (void)state;
    FILE *f = fopen(HUMANOID_XML, "rb");
    if (!f) {
        printf("SKIPPED part: %s is absent (Debian's libmujoco-samples, scripts/install-deps.sh)\n", HUMANOID_XML);
        skip();
    }
    fclose(f);
    char msg[300] = "";
    mjModel *m = mj_loadXML(HUMANOID_XML, NULL, msg, (int)sizeof msg);
    if (!m) fail_msg("%s: %s", HUMANOID_XML, msg);
    check_body(m, "left_foot", mjOBJ_GEOM, "left_left_foot");
    check_body(m, "left_hand", mjOBJ_GEOM, "left_hand");
    mj_deleteModel(m);
}

/* MuJoCo's gravity disabled (mjDSBL_GRAVITY): a def with engine_applies_weight = 0 gets its own weight m g at
 * G from the dispatcher, J^T (m g) of mj_applyFT at xipos; with MuJoCo's gravity on the def is refused. */
static void test_weight_by_the_dispatcher(void **state)
{
    (void)state;
    mjModel *m = mj_load_mjcf(k_gimbal_xml);
    m->opt.disableflags |= mjDSBL_GRAVITY;
    mjData *d = mj_makeData(m);
    mjb_set_state(m, d);
    int b = mj_name2id(m, mjOBJ_BODY, "rotor");
    emg_body_def def = emg_body_def_default();
    emg_error err;
    assert_int_equal(emg_mujoco_body_def_from_body(m, b, &def, &err), EMG_OK);
    assert_true(def.gravity_world[2] == 0.0 && def.engine_applies_weight == 1);
    double g[3] = {0.5, -1.0, -9.5}, weight[3];
    for (int k = 0; k < 3; ++k) {
        def.gravity_world[k] = g[k];
        weight[k] = m->body_mass[b] * g[k];
    }
    def.engine_applies_weight = 0;
    emg_mujoco_gyros *set = NULL;
    assert_int_equal(emg_mujoco_gyros_create(m, d, &set, &err), EMG_OK);
    emg_mujoco_body_def bd = emg_mujoco_body_def_default();
    bd.body_id = b;
    bd.body = &def;
    if (emg_mujoco_attach_body(set, &bd, NULL, &err) != EMG_OK) fail_msg("%s: %s", err.field, err.message);
    mj_forward(m, d);
    mjtNum *truth = calloc((size_t)m->nv, sizeof *truth);
    assert_non_null(truth);
    mj_applyFT(m, d, weight, NULL, d->xipos + 3 * b, b, truth);
    double scale = 0.0, worst = 0.0;
    for (int i = 0; i < m->nv; ++i) {
        scale = fmax(scale, fabs(truth[i]));
        worst = fmax(worst, fabs(d->qfrc_passive[i] - truth[i]));
    }
    printf("weight by the dispatcher: max |qfrc - J^T m g| = %.3g, scale %.3g\n", worst, scale);
    assert_true(scale > 0.1 && worst <= 1e-12 * scale);
    emg_mujoco_gyros_destroy(set);
    free(truth);
    mj_deleteData(d);
    mj_deleteModel(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_joints),
        cmocka_unit_test(test_gimbal_welded_and_free),
        cmocka_unit_test(test_humanoid_limbs),
        cmocka_unit_test(test_weight_by_the_dispatcher),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
