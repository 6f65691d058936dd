/* The ODE adapter's any-body path (emgyro/ode.h, docs/ode.md): the engine-known
 * fields of an emg_body_def from an ODE body, attach and detach, and the
 * part of emg_ode_apply that adds each body's loads (emg_body_loads_all). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ode_internal.h"

/* emg_ode_body_def.guard's value. */
#define ODE_BODY_DEF_GUARD 0x656d6732

emg_ode_body_def emg_ode_body_def_default(void)
{
    emg_ode_body_def d;
    memset(&d, 0, sizeof d);
    d.ode_body = NULL;
    d.body = NULL;
    d.guard = ODE_BODY_DEF_GUARD;
    return d;
}

emg_status emg_ode_body_def_from_body(dBodyID body, emg_body_def *def, emg_error *err)
{
    if (!body) return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_body_def_from_body: the body is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_ode_body_def_from_body: the def is NULL");
    if (def->guard != emg_body_def_default().guard)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "emg_ode_body_def_from_body: the def was not made by emg_body_def_default() (start from it)");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    dMass m;
    dBodyGetMass(body, &m);
    if (m.c[0] != 0.0 || m.c[1] != 0.0 || m.c[2] != 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "body.com",
                        "emg_ode_body_def_from_body: the body's dMass has its centre at (%.17g, %.17g, %.17g) m; ODE "
                        "keeps the centre of mass at the body origin (allowed: (0, 0, 0); dMassTranslate the mass "
                        "back and move the body and its geoms instead)",
                        (double)m.c[0], (double)m.c[1], (double)m.c[2]);
    emg_body_def out = *def;
    double tensor[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) tensor[3 * i + j] = (double)m.I[4 * i + j];
    if (emg_body_def_set_inertia(&out, tensor, err) != EMG_OK)
        return emg_error_prefix(err, EMG_ERR_INVALID, "body.", "emg_ode_body_def_from_body: the body's inertia: ");
    out.mass = (double)m.mass;
    memset(out.com_body, 0, sizeof out.com_body);
    memset(out.gravity_world, 0, sizeof out.gravity_world);
    if (dBodyGetGravityMode(body)) {
        dVector3 g;
        dWorldGetGravity(dBodyGetWorld(body), g);
        for (int i = 0; i < 3; ++i) out.gravity_world[i] = (double)g[i];
    }
    out.engine_applies_weight = 1; /* ODE applies m g (mode on), or the body has no weight (mode off) */
    *def = out;
    emg_error_clear(err);
    return EMG_OK;
}

/* |a - b| <= tol max(|a|, |b|, floor), entry by entry over n values. */
static int close_n(const double *a, const double *b, int n, double floor)
{
    double scale = floor;
    for (int i = 0; i < n; ++i) scale = fmax(scale, fmax(fabs(a[i]), fabs(b[i])));
    for (int i = 0; i < n; ++i)
        if (!(fabs(a[i] - b[i]) <= EMG_MASS_REL_TOL * scale)) return 0;
    return 1;
}

/* The engine-known fields of `user` against the engine's (`engine`), both values in the message. */
static emg_status check_engine_fields(const emg_body_def *user, const emg_body_def *engine, const char *fn,
                                      emg_error *err)
{
    if (!rel_close(user->mass, engine->mass, EMG_MASS_REL_TOL))
        return emg_fail(err, EMG_ERR_INVALID, "body.mass",
                        "%s: body.mass = %.17g kg but the ODE body's mass is %.17g kg", fn, user->mass, engine->mass);
    double tu[9], te[9];
    emg_body_def_inertia_tensor(user, tu);
    emg_body_def_inertia_tensor(engine, te);
    if (!close_n(tu, te, 9, 0.0))
        return emg_fail(
            err, EMG_ERR_INVALID, "body.principal_moments",
            "%s: the def's inertia E diag(I) E^T = [%.17g %.17g %.17g; %.17g %.17g %.17g; %.17g %.17g %.17g] "
            "kg m^2 but the ODE body's is [%.17g %.17g %.17g; %.17g %.17g %.17g; %.17g %.17g %.17g] (body "
            "frame, about G; fill both from emg_ode_body_def_from_body)",
            fn, tu[0], tu[1], tu[2], tu[3], tu[4], tu[5], tu[6], tu[7], tu[8], te[0], te[1], te[2], te[3], te[4], te[5],
            te[6], te[7], te[8]);
    const double length = sqrt(
        fmax(engine->principal_moments[0], fmax(engine->principal_moments[1], engine->principal_moments[2])) /
        engine->mass);
    if (!close_n(user->com_body, engine->com_body, 3, length))
        return emg_fail(
            err, EMG_ERR_INVALID, "body.com_body",
            "%s: body.com_body = (%.17g, %.17g, %.17g) m but the ODE body's centre of mass is at its origin, "
            "(0, 0, 0)",
            fn, user->com_body[0], user->com_body[1], user->com_body[2]);
    if (!close_n(user->gravity_world, engine->gravity_world, 3, 0.0))
        return emg_fail(err, EMG_ERR_INVALID, "body.gravity_world",
                        "%s: body.gravity_world = (%.17g, %.17g, %.17g) m/s^2 but the ODE body's gravity is "
                        "(%.17g, %.17g, %.17g) (the world's gravity with the body's gravity mode on, 0 with it off)",
                        fn, user->gravity_world[0], user->gravity_world[1], user->gravity_world[2],
                        engine->gravity_world[0], engine->gravity_world[1], engine->gravity_world[2]);
    if (user->engine_applies_weight != engine->engine_applies_weight)
        return emg_fail(err, EMG_ERR_INVALID, "body.engine_applies_weight",
                        "%s: body.engine_applies_weight = %d but ODE's is %d (ODE applies the weight of a body with "
                        "gravity mode on; a body with it off has none)",
                        fn, user->engine_applies_weight, engine->engine_applies_weight);
    return EMG_OK;
}

/* The checks of attach that touch nothing: the def, the body, the engine-known fields. */
static emg_status check_attach(const emg_ode_gyros *set, const emg_ode_body_def *def, emg_error *err)
{
    static const char *fn = "emg_ode_attach_body";
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "%s: the definition is NULL", fn);
    if (def->guard != ODE_BODY_DEF_GUARD)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "%s: the definition was not made by emg_ode_body_def_default() (start from it, then set "
                        "ode_body and body)",
                        fn);
    if (!def->ode_body) return emg_fail(err, EMG_ERR_INVALID, "ode_body", "%s: ode_body (the dBodyID) is NULL", fn);
    if (!def->body) return emg_fail(err, EMG_ERR_INVALID, "body", "%s: body (the emg_body_def) is NULL", fn);
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    if (dBodyGetWorld(def->ode_body) != set->world)
        return emg_fail(err, EMG_ERR_INVALID, "ode_body", "%s: the body belongs to another world than the set's", fn);
    if (dBodyIsKinematic(def->ode_body))
        return emg_fail(err, EMG_ERR_INVALID, "ode_body",
                        "%s: the body is kinematic (dBodySetKinematic): ODE moves it by its velocity alone and a "
                        "force does nothing (allowed: a dynamic body, dBodySetDynamic)",
                        fn);
    if (!dBodyGetGyroscopicMode(def->ode_body))
        return emg_fail(err, EMG_ERR_INVALID, "ode_body.gyroscopic_mode",
                        "%s: the body's gyroscopic mode is off (ODE then drops w x I w; allowed: on, "
                        "dBodySetGyroscopicMode(body, 1))",
                        fn);
    st = emg_body_validate(def->body, err);
    if (st != EMG_OK) return emg_error_prefix(err, st, "body.", "%s: ", fn);
    emg_body_def engine = emg_body_def_default();
    st = emg_ode_body_def_from_body(def->ode_body, &engine, err);
    if (st != EMG_OK) return st;
    return check_engine_fields(def->body, &engine, fn, err);
}

/* Room for one more body entry. */
static emg_status grow_bodies(emg_ode_gyros *set, emg_error *err)
{
    if (set->body_slots < set->body_capacity) return EMG_OK;
    if (set->body_capacity > ODE_SLOT_MASK / 2)
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach_body: a set holds at most %d body entries",
                        ODE_SLOT_MASK + 1);
    const int cap = set->body_capacity ? 2 * set->body_capacity : 8;
    ode_body_entry *grown = realloc(set->bodies, (size_t)cap * sizeof *grown);
    if (!grown) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach_body: out of memory for %d bodies", cap);
    set->bodies = grown;
    set->body_capacity = cap;
    return EMG_OK;
}

emg_status emg_ode_attach_body(emg_ode_gyros *set, const emg_ode_body_def *def, int *index_out, emg_error *err)
{
    if (index_out) *index_out = -1;
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_attach_body: the set is NULL");
    emg_status st = check_attach(set, def, err);
    if (st != EMG_OK) return st;
    emg_body model;
    st = emg_body_init(&model, def->body, err);
    if (st != EMG_OK) return emg_error_prefix(err, st, "body.", "emg_ode_attach_body: ");
    st = grow_bodies(set, err);
    if (st != EMG_OK) return st;
    const int slot = set->body_slots;
    st = ode_priv_registry_insert(def->ode_body, set, -(slot + 1), "emg_ode_attach_body", "ode_body", err);
    if (st != EMG_OK) return st;
    ode_body_entry *e = &set->bodies[slot];
    memset(e, 0, sizeof *e);
    e->used = 1;
    e->body = def->ode_body;
    e->model = model;
    set->body_slots += 1;
    set->body_count += 1;
    if (index_out) *index_out = slot;
    emg_error_clear(err);
    return EMG_OK;
}

/* EMG_ERR_INVALID ("index") naming `fn` unless `index` is an attached body entry of `set`. */
static emg_status check_index(const emg_ode_gyros *set, int index, const char *fn, emg_error *err)
{
    if (!set || index < 0 || index >= set->body_slots || !set->bodies[index].used)
        return emg_fail(err, EMG_ERR_INVALID, "index",
                        "%s: bodies[%d]: index %d is not attached (the set has issued %d body indices, %d attached "
                        "now)",
                        fn, index, index, set ? set->body_slots : 0, set ? set->body_count : 0);
    return EMG_OK;
}

emg_status emg_ode_detach_body(emg_ode_gyros *set, int index, emg_error *err)
{
    const emg_status st = check_index(set, index, "emg_ode_detach_body", err);
    if (st != EMG_OK) return st;
    ode_body_entry *e = &set->bodies[index];
    ode_priv_registry_remove(e->body);
    e->used = 0;
    set->body_count -= 1;
    emg_error_clear(err);
    return EMG_OK;
}

int emg_ode_body_count(const emg_ode_gyros *set) { return set ? set->body_count : 0; }

void ode_priv_bodies_destroy(emg_ode_gyros *set)
{
    for (int i = 0; i < set->body_slots; ++i)
        if (set->bodies[i].used) ode_priv_registry_remove(set->bodies[i].body);
    free(set->bodies);
    set->bodies = NULL;
    set->body_capacity = set->body_slots = set->body_count = 0;
}

/* Put back the accumulators of body entries [0, end). */
static void restore_bodies(emg_ode_gyros *set, int end)
{
    for (int i = 0; i < end; ++i) {
        const ode_body_entry *e = &set->bodies[i];
        if (!e->used) continue;
        dBodySetForce(e->body, e->saved[0], e->saved[1], e->saved[2]);
        dBodySetTorque(e->body, e->saved[3], e->saved[4], e->saved[5]);
    }
}

/* The pose of an ODE body as emg_body_loads reads it. */
static void body_pose(dBodyID body, double t, emg_body_pose *pose)
{
    const dReal *p = dBodyGetPosition(body), *q = dBodyGetQuaternion(body);
    const dReal *v = dBodyGetLinearVel(body), *w = dBodyGetAngularVel(body);
    pose->t = t;
    for (int k = 0; k < 3; ++k) {
        pose->origin_world[k] = (double)p[k];
        pose->v_origin_world[k] = (double)v[k];
        pose->w_world[k] = (double)w[k];
    }
    for (int k = 0; k < 4; ++k) pose->q[k] = (double)q[k];
}

emg_status emg_ode_body_loads(const emg_ode_gyros *set, int index, double t, emg_body_loads *loads_out, emg_error *err)
{
    emg_status st = check_index(set, index, "emg_ode_body_loads", err);
    if (st != EMG_OK) return st;
    const ode_body_entry *e = &set->bodies[index];
    emg_body_pose pose;
    body_pose(e->body, t, &pose);
    st = emg_body_loads_all(&e->model, &pose, loads_out, err);
    if (st == EMG_OK) return EMG_OK;
    char prefix[32];
    snprintf(prefix, sizeof prefix, "bodies[%d].", index);
    return emg_error_prefix(err, st, prefix, "emg_ode_body_loads: body %d at t = %.17g s: ", index, t);
}

emg_status ode_priv_bodies_apply(emg_ode_gyros *set, double t, emg_error *err)
{
    for (int i = 0; i < set->body_slots; ++i) {
        ode_body_entry *e = &set->bodies[i];
        if (!e->used) continue;
        const dReal *f = dBodyGetForce(e->body), *tq = dBodyGetTorque(e->body);
        for (int k = 0; k < 3; ++k) {
            e->saved[k] = (double)f[k];
            e->saved[3 + k] = (double)tq[k];
        }
        /* as a gyro's: ODE does not step a disabled body, and a load added now would act when it wakes */
        if (!dBodyIsEnabled(e->body)) continue;
        emg_body_pose pose;
        body_pose(e->body, t, &pose);
        emg_body_loads loads;
        const emg_status st = emg_body_loads_all(&e->model, &pose, &loads, err);
        if (st != EMG_OK) {
            restore_bodies(set, i);
            char prefix[32];
            snprintf(prefix, sizeof prefix, "bodies[%d].", i);
            return emg_error_prefix(err, st, prefix, "emg_ode_apply: body %d at t = %.17g s: ", i, t);
        }
        /* G is the body origin (com_body = 0, checked at attach): the force there and the couple about it */
        dBodyAddForce(e->body, loads.force_world[0], loads.force_world[1], loads.force_world[2]);
        dBodyAddTorque(e->body, loads.couple_world[0], loads.couple_world[1], loads.couple_world[2]);
    }
    return EMG_OK;
}

/* One attached body against what attach checked (its world, kinematic and gyroscopic modes, the engine-known
 * fields as ODE has them now). */
static emg_status validate_one(const emg_ode_gyros *set, const ode_body_entry *e, emg_error *err)
{
    static const char *fn = "emg_ode_validate";
    if (dBodyGetWorld(e->body) != set->world)
        return emg_fail(err, EMG_ERR_INVALID, "ode_body", "%s: the body belongs to another world than the set's", fn);
    if (dBodyIsKinematic(e->body))
        return emg_fail(err, EMG_ERR_INVALID, "ode_body",
                        "%s: the body became kinematic (dBodySetKinematic after attach): a force does nothing", fn);
    if (!dBodyGetGyroscopicMode(e->body))
        return emg_fail(err, EMG_ERR_INVALID, "ode_body.gyroscopic_mode", "%s: the body's gyroscopic mode is off", fn);
    emg_body_def engine = emg_body_def_default();
    const emg_status st = emg_ode_body_def_from_body(e->body, &engine, err);
    if (st != EMG_OK) return st;
    return check_engine_fields(&e->model.def, &engine, fn, err);
}

emg_status ode_priv_bodies_validate(const emg_ode_gyros *set, emg_error *err)
{
    for (int i = 0; i < set->body_slots; ++i) {
        const ode_body_entry *e = &set->bodies[i];
        if (!e->used) continue;
        const emg_status st = validate_one(set, e, err);
        if (st != EMG_OK) {
            char prefix[32];
            snprintf(prefix, sizeof prefix, "bodies[%d].", i);
            return emg_error_prefix(err, st, prefix,
                                    "body %d (dBodySetMass or dWorldSetGravity after attach? detach and attach "
                                    "again with a new def): ",
                                    i);
        }
    }
    return EMG_OK;
}
