/* The ODE adapter's accurate mode (emgyro/ode.h, docs/accurate-mode.md):
 * defect correction of each world step,
 *     x_{n+1} = engine(x_n) + (core(x_n) - engine_free(x_n)),
 * engine_free being the same ODE stepper on a copy of the gyro (same mass,
 * modes, forces and ball joint, no contacts) in the set's private world, and
 * core the RK4 of emgyro/accurate.h with substeps. A gyro that nothing but
 * its ball joint and emgyro's loads acted on has engine = engine_free: its
 * copy is not stepped and the body takes the core's step. */
#include <stdio.h>
#include <string.h>
#include "ode_internal.h"

static emg_status gyro_fail(emg_error *err, emg_status st, int index, const char *what, const char *fmt, int a)
{
    char field[64];
    snprintf(field, sizeof field, "gyros[%d].%s", index, what);
    return emg_fail(err, st, field, fmt, a);
}

static int is_contact(dJointID j) { return dJointGetType(j) == dJointTypeContact; }

/* What plain ODE does to a lone body besides its integration, which the
 * core's step cannot follow: refuses (EMG_ERR_UNSUPPORTED, field
 * "gyros[index].body.<what>", `fn` named) a kinematic body, linear or
 * angular damping (the body's own or the world's defaults it was created
 * with: dBodyGetLinearDamping reads what ODE applies), a finite largest
 * angular speed, or auto-disable. Damping thresholds act only with damping,
 * so a body without damping has none to refuse. A few reads: enable, every
 * accurate finish and emg_ode_validate call it. */
static emg_status check_body_extras(dBodyID body, int index, const char *fn, emg_error *err)
{
    char field[64];
    if (dBodyIsKinematic(body)) {
        snprintf(field, sizeof field, "gyros[%d].body", index);
        return emg_fail(err, EMG_ERR_UNSUPPORTED, field, "%s: gyro %d's body is kinematic (ODE does not integrate it)",
                        fn, index);
    }
    double linear = (double)dBodyGetLinearDamping(body), angular = (double)dBodyGetAngularDamping(body);
    if (linear != 0.0 || angular != 0.0) {
        int lin = linear != 0.0;
        snprintf(field, sizeof field, "gyros[%d].body.%s", index, lin ? "linear_damping" : "angular_damping");
        return emg_fail(err, EMG_ERR_UNSUPPORTED, field,
                        "%s: %s: %g; the accurate mode needs 0 (its step has no %s damping: "
                        "dBodySetDampingDefaults(body) or dBodySet%sDamping(body, 0))",
                        fn, field, lin ? linear : angular, lin ? "linear" : "angular", lin ? "Linear" : "Angular");
    }
    double max_speed = (double)dBodyGetMaxAngularSpeed(body);
    if (max_speed < dInfinity) {
        snprintf(field, sizeof field, "gyros[%d].body.max_angular_speed", index);
        return emg_fail(err, EMG_ERR_UNSUPPORTED, field,
                        "%s: %s: %g rad/s; the accurate mode needs none (dInfinity: its step does not cap the "
                        "angular speed; dBodySetMaxAngularSpeed(body, dInfinity))",
                        fn, field, max_speed);
    }
    if (dBodyGetAutoDisableFlag(body)) {
        snprintf(field, sizeof field, "gyros[%d].body.auto_disable", index);
        return emg_fail(err, EMG_ERR_UNSUPPORTED, field,
                        "%s: %s: 1; the accurate mode needs 0 (a body ODE disables would still be moved by the "
                        "correction: dBodySetAutoDisableFlag(body, 0))",
                        fn, field);
    }
    return EMG_OK;
}

/* The body's ball joint to the static world (NULL if none); *others counts
 * every joint that is neither that joint nor a contact. */
static dJointID find_ball_joint(dBodyID body, int *others)
{
    dJointID ball = NULL;
    *others = 0;
    int n = dBodyGetNumJoints(body);
    for (int k = 0; k < n; ++k) {
        dJointID j = dBodyGetJoint(body, k);
        if (is_contact(j)) continue;
        dBodyID b0 = dJointGetBody(j, 0), b1 = dJointGetBody(j, 1);
        int to_static = (b0 == body && !b1) || (b1 == body && !b0);
        if (dJointGetType(j) == dJointTypeBall && to_static && !ball) ball = j;
        else *others += 1;
    }
    return ball;
}

static double anchor_distance(dJointID j, const double o[3])
{
    dVector3 a1, a2;
    dJointGetBallAnchor(j, a1);
    dJointGetBallAnchor2(j, a2);
    double d1 = 0.0, d2 = 0.0;
    for (int i = 0; i < 3; ++i) {
        d1 += ((double)a1[i] - o[i]) * ((double)a1[i] - o[i]);
        d2 += ((double)a2[i] - o[i]) * ((double)a2[i] - o[i]);
    }
    return sqrt(fmin(d1, d2));
}

/* Copy what ODE's update of a lone body depends on from `body` to `clone`. */
static void copy_body_params(dBodyID body, dBodyID clone)
{
    dMass m;
    dBodyGetMass(body, &m);
    dBodySetMass(clone, &m);
    dBodySetGyroscopicMode(clone, dBodyGetGyroscopicMode(body));
    dBodySetGravityMode(clone, dBodyGetGravityMode(body));
    dBodySetFiniteRotationMode(clone, dBodyGetFiniteRotationMode(body));
    dVector3 axis;
    dBodyGetFiniteRotationAxis(body, axis);
    dBodySetFiniteRotationAxis(clone, axis[0], axis[1], axis[2]);
    dBodySetLinearDamping(clone, dBodyGetLinearDamping(body));
    dBodySetAngularDamping(clone, dBodyGetAngularDamping(body));
    dBodySetLinearDampingThreshold(clone, dBodyGetLinearDampingThreshold(body));
    dBodySetAngularDampingThreshold(clone, dBodyGetAngularDampingThreshold(body));
    dBodySetMaxAngularSpeed(clone, dBodyGetMaxAngularSpeed(body));
    dBodySetAutoDisableFlag(clone, 0);
}

emg_status emg_ode_accurate_enable(emg_ode_gyros *set, int index, const emg_accurate_settings *settings, emg_error *err)
{
    ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_accurate_enable", err);
    emg_accurate_settings s = settings ? *settings : emg_accurate_settings_default();
    emg_status st = emg_accurate_settings_validate(&s, err);
    if (st != EMG_OK) return st;
    st = check_body_extras(g->body, index, "emg_ode_accurate_enable", err);
    if (st != EMG_OK) return st;
    int others = 0;
    dJointID ball = find_ball_joint(g->body, &others);
    if (!g->fixed && ball) others += 1;
    if (others > 0)
        return gyro_fail(err, EMG_ERR_UNSUPPORTED, index, "body.joints",
                         g->fixed ? "emg_ode_accurate_enable: gyro %d's body has a joint other than its ball joint to "
                                    "the static world and contacts; the accurate mode cannot replay it in the free step"
                                  : "emg_ode_accurate_enable: gyro %d is free but its body has a joint other than "
                                    "contacts; the accurate mode cannot replay it in the free step",
                         index);
    if (g->fixed && !ball)
        return gyro_fail(err, EMG_ERR_UNSUPPORTED, index, "body.joints",
                         "emg_ode_accurate_enable: gyro %d is fixed but its body has no ball joint to the static world "
                         "(emg_ode_build_gyro makes one)",
                         index);
    if (g->fixed &&
        !(anchor_distance(ball, g->fixed_point_world) <=
          EMG_POSITION_REL_TOL * (1.0 + emg_vec3_norm(g->fixed_point_world))))
        return gyro_fail(err, EMG_ERR_INVALID, index, "fixed_point_world",
                         "emg_ode_accurate_enable: gyro %d's ball joint is not anchored at its fixed point O", index);
    if (!g->acc.on) {
        if (!set->clone_world) {
            set->clone_world = dWorldCreate();
            if (!set->clone_world)
                return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_accurate_enable: ODE could not create a world");
        }
        dBodyID clone = dBodyCreate(set->clone_world);
        emg_accurate_pose pose;
        ode_priv_pose_get(g->body, &pose);
        ode_priv_pose_set(clone, &pose);
        copy_body_params(g->body, clone);
        dJointID cj = NULL;
        if (g->fixed) {
            cj = dJointCreateBall(set->clone_world, 0);
            dJointAttach(cj, clone, 0);
            dVector3 a2;
            dJointGetBallAnchor2(ball, a2);
            dJointSetBallAnchor(cj, a2[0], a2[1], a2[2]);
        }
        g->acc.clone = clone;
        g->acc.clone_joint = cj;
        set->accurate_count += 1;
    }
    g->acc.joint = ball;
    g->acc.settings = s;
    g->acc.on = 1;
    set->lorentz_dirty = 1;
    g->acc.last_substeps = 0;
    return EMG_OK;
}

void ode_priv_accurate_release(emg_ode_gyros *set, ode_gyro *g)
{
    if (!g->acc.on) return;
    if (g->acc.clone_joint) dJointDestroy(g->acc.clone_joint);
    dBodyDestroy(g->acc.clone);
    memset(&g->acc, 0, sizeof g->acc);
    set->accurate_count -= 1;
    set->lorentz_dirty = 1;
    if (set->accurate_count == 0) {
        dWorldDestroy(set->clone_world);
        set->clone_world = NULL;
    }
}

void ode_priv_accurate_destroy(emg_ode_gyros *set)
{
    if (set->clone_world) dWorldDestroy(set->clone_world);
    set->clone_world = NULL;
    set->accurate_count = 0;
}

emg_status emg_ode_accurate_disable(emg_ode_gyros *set, int index, emg_error *err)
{
    ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_accurate_disable", err);
    ode_priv_accurate_release(set, g);
    return EMG_OK;
}

int emg_ode_accurate_substeps(const emg_ode_gyros *set, int index)
{
    const ode_gyro *g = ode_priv_gyro_at(set, index);
    return g && g->acc.on ? g->acc.last_substeps : 0;
}

emg_status ode_priv_accurate_validate(const emg_ode_gyros *set, const ode_gyro *g, emg_error *err)
{
    if (!g->acc.on) return EMG_OK;
    int index = ode_priv_handle(set, (int)(g - set->gyros));
    emg_status st = check_body_extras(g->body, index, "emg_ode_validate", err);
    if (st != EMG_OK) return st;
    int others = 0;
    dJointID ball = find_ball_joint(g->body, &others);
    if (ball != g->acc.joint || others > 0)
        return gyro_fail(err, EMG_ERR_UNSUPPORTED, index, "body.joints",
                         "emg_ode_validate: accurate gyro %d's body has joints other than its ball joint and "
                         "contacts, or lost its ball joint",
                         index);
    dMass a, b;
    dBodyGetMass(g->body, &a);
    dBodyGetMass(g->acc.clone, &b);
    /* NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the clone's mass must be the body's bit for bit */
    if (memcmp(&a, &b, sizeof a) != 0 ||
        dBodyGetFiniteRotationMode(g->body) != dBodyGetFiniteRotationMode(g->acc.clone))
        return gyro_fail(err, EMG_ERR_INVALID, index, "body",
                         "emg_ode_validate: accurate gyro %d's body changed its mass or finite-rotation mode after "
                         "emg_ode_accurate_enable (call it again)",
                         index);
    return EMG_OK;
}

static int world_step(dWorldID world, double h, emg_ode_stepper stepper)
{
    return stepper == EMG_ODE_STEPPER_QUICK ? dWorldQuickStep(world, h) : dWorldStep(world, h);
}

/* The joint check of every accurate gyro (all or nothing), and which of
 * them the copy must replay: a gyro with a contact joint, or with a force or
 * torque of the user's on its body when emg_ode_apply ran (apply saved the
 * accumulators as they were before it added). Any other gyro was moved by
 * the world's step exactly as its copy would be (the same stepper on the
 * same body, loads and ball joint: the same map), so the correction is the
 * core's step and the copy is not stepped. The copies of the others are
 * disabled for the private world's step. Returns the number to replay in
 * *replay_count. */
static emg_status check_joints(emg_ode_gyros *set, int *replay_count, emg_error *err)
{
    int count = 0;
    for (int i = 0; i < set->capacity; ++i) {
        ode_gyro *g = &set->gyros[i];
        if (!g->used || !g->acc.on) continue;
        emg_status st = check_body_extras(g->body, ode_priv_handle(set, i), "emg_ode_accurate_finish", err);
        if (st != EMG_OK) return st;
        /* a disabled body: the world's step left it where it was, and so does the finish */
        g->acc.replay = 0;
        if (!dBodyIsEnabled(g->body)) continue;
        int n = dBodyGetNumJoints(g->body), contacts = 0;
        for (int k = 0; k < n; ++k) {
            dJointID j = dBodyGetJoint(g->body, k);
            if (j == g->acc.joint) continue;
            if (!is_contact(j))
                return gyro_fail(err, EMG_ERR_UNSUPPORTED, ode_priv_handle(set, i), "body.joints",
                                 "emg_ode_accurate_finish: accurate gyro %d's body has a joint other than its ball "
                                 "joint and contacts (disable the accurate mode before adding one)",
                                 ode_priv_handle(set, i));
            contacts = 1;
        }
        const double *user = set->loads[i];
        int user_load = 0;
        for (int k = 0; k < 6; ++k) user_load |= user[k] != 0.0;
        g->acc.replay = contacts || user_load;
        count += g->acc.replay;
    }
    if (count > 0)
        for (int i = 0; i < set->capacity; ++i) {
            const ode_gyro *g = &set->gyros[i];
            if (!g->used || !g->acc.on) continue;
            if (g->acc.replay) dBodyEnable(g->acc.clone);
            else dBodyDisable(g->acc.clone);
        }
    *replay_count = count;
    return EMG_OK;
}

/* Every replayed accurate gyro's copy at x_n with the forces of x_n and,
 * when with_load, its contacts' load held over the step. */
static void load_clones(emg_ode_gyros *set, int with_load)
{
    dVector3 grav;
    dWorldGetGravity(set->world, grav);
    dWorldSetGravity(set->clone_world, grav[0], grav[1], grav[2]);
    dWorldSetERP(set->clone_world, dWorldGetERP(set->world));
    dWorldSetCFM(set->clone_world, dWorldGetCFM(set->world));
    dWorldSetQuickStepNumIterations(set->clone_world, dWorldGetQuickStepNumIterations(set->world));
    dWorldSetQuickStepW(set->clone_world, dWorldGetQuickStepW(set->world));
    for (int i = 0; i < set->capacity; ++i) {
        const ode_gyro *g = &set->gyros[i];
        if (!g->used || !g->acc.on || !g->acc.replay) continue;
        if (g->acc.clone_joint) {
            dJointSetBallParam(g->acc.clone_joint, dParamERP, dJointGetBallParam(g->acc.joint, dParamERP));
            dJointSetBallParam(g->acc.clone_joint, dParamCFM, dJointGetBallParam(g->acc.joint, dParamCFM));
        }
        dBodySetGravityMode(g->acc.clone, dBodyGetGravityMode(g->body));
        ode_priv_pose_set(g->acc.clone, &g->acc.before);
        ode_priv_apply_one(set, i, g->acc.clone, set->applied_t);
        if (with_load) {
            const emg_accurate_load *l = &g->acc.load;
            if (!g->fixed) dBodyAddForce(g->acc.clone, l->force_world[0], l->force_world[1], l->force_world[2]);
            dBodyAddTorque(g->acc.clone, l->torque_world[0], l->torque_world[1], l->torque_world[2]);
        }
    }
}

/* Body g from the engine's step, its copy's free step and the core's step
 * from x_n (emgyro/accurate.h: emg_accurate_step, emg_accurate_correct). */
static emg_status correct_one(ode_gyro *g, int index, double t, double h, emg_error *err)
{
    emg_accurate_pose core, out;
    if (!g->acc.replay) memset(&g->acc.load, 0, sizeof g->acc.load);
    emg_status st = emg_accurate_step(&g->model, &g->acc.settings, NULL, g->fixed ? g->fixed_point_world : NULL,
                                      &g->acc.before, t, h, &g->acc.load, &core, &g->acc.last_substeps, err);
    if (st != EMG_OK) {
        char prefix[32];
        snprintf(prefix, sizeof prefix, "gyros[%d].", index);
        return emg_error_prefix(err, st, prefix, "emg_ode_accurate_finish: gyro %d: ", index);
    }
    int finite;
    if (g->acc.replay) {
        emg_accurate_pose fr;
        ode_priv_pose_get(g->acc.clone, &fr);
        finite = emg_accurate_correct(NULL, &g->acc.after, &fr, &core, &out);
    } else {
        finite = emg_accurate_correct(NULL, NULL, NULL, &core, &out);
    }
    if (!finite)
        return gyro_fail(err, EMG_ERR_NONFINITE, index, "state",
                         "emg_ode_accurate_finish: gyro %d's corrected state is not finite (the engine's step blew up)",
                         index);
    ode_priv_pose_set(g->body, &out);
    return EMG_OK;
}

/* load_clones(set, with_load), then the private world's step of h. */
static emg_status step_clones(emg_ode_gyros *set, int with_load, double h, emg_ode_stepper stepper, emg_error *err)
{
    load_clones(set, with_load);
    if (!world_step(set->clone_world, h, stepper))
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_accurate_finish: ODE could not allocate its step memory");
    return EMG_OK;
}

emg_status emg_ode_accurate_finish(emg_ode_gyros *set, double h, emg_ode_stepper stepper, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_accurate_finish: the set is NULL");
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "emg_ode_accurate_finish: h = %g s must be finite and > 0", h);
    if (stepper != EMG_ODE_STEPPER_WORLD && stepper != EMG_ODE_STEPPER_QUICK)
        return emg_fail(err, EMG_ERR_INVALID, "stepper",
                        "emg_ode_accurate_finish: stepper = %d is not EMG_ODE_STEPPER_WORLD (0) or _QUICK (1)",
                        (int)stepper);
    if (!set->applied)
        return emg_fail(err, EMG_ERR_INVALID, "apply",
                        "emg_ode_accurate_finish: no emg_ode_apply since the last finish (call emg_ode_apply, step "
                        "the world, then finish)");
    set->applied = 0;
    if (set->accurate_count == 0) return EMG_OK;
    int replay_count = 0;
    emg_status st = check_joints(set, &replay_count, err);
    if (st != EMG_OK) return st;
    int loaded = 0;
    if (replay_count > 0) {
        st = step_clones(set, 0, h, stepper, err);
        if (st != EMG_OK) return st;
        /* the contacts' load; where there is one, the free step again under it */
        for (int i = 0; i < set->capacity; ++i) {
            ode_gyro *g = &set->gyros[i];
            if (!g->used || !g->acc.on || !g->acc.replay) continue;
            emg_accurate_pose fr;
            ode_priv_pose_get(g->body, &g->acc.after);
            ode_priv_pose_get(g->acc.clone, &fr);
            loaded |= emg_accurate_contact_load(&g->model, g->fixed, NULL, &g->acc.before, &g->acc.after, &fr, h,
                                                &g->acc.load);
        }
    }
    if (loaded) {
        st = step_clones(set, 1, h, stepper, err);
        if (st != EMG_OK) return st;
    }
    for (int i = 0; i < set->capacity; ++i) {
        ode_gyro *g = &set->gyros[i];
        if (!g->used || !g->acc.on || !dBodyIsEnabled(g->body)) continue;
        st = correct_one(g, ode_priv_handle(set, i), set->applied_t, h, err);
        if (st != EMG_OK) return st;
    }
    return EMG_OK;
}

emg_status emg_ode_step(emg_ode_gyros *set, double t, double h, emg_ode_stepper stepper, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_step: the set is NULL");
    if (!(h > 0.0) || !isfinite(h))
        return emg_fail(err, EMG_ERR_INVALID, "h", "emg_ode_step: h = %g s must be finite and > 0", h);
    if (stepper != EMG_ODE_STEPPER_WORLD && stepper != EMG_ODE_STEPPER_QUICK)
        return emg_fail(err, EMG_ERR_INVALID, "stepper",
                        "emg_ode_step: stepper = %d is not EMG_ODE_STEPPER_WORLD (0) or _QUICK (1)", (int)stepper);
    emg_status st = emg_ode_apply(set, t, err);
    if (st != EMG_OK) return st;
    ode_priv_note_step(set, t, h);
    if (!world_step(set->world, h, stepper)) {
        set->applied = 0;
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_step: ODE could not allocate its step memory at t = %.17g s",
                        t);
    }
    return emg_ode_accurate_finish(set, h, stepper, err);
}
