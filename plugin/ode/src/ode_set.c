/* The ODE adapter's sets: defaults, create and destroy, attach and detach
 * (O(1) amortised: a free-slot stack and the process-wide body table of
 * ode_registry.c), and the checks attach and emg_ode_validate share. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ode_internal.h"

emg_ode_attach_def emg_ode_attach_def_default(void)
{
    emg_ode_attach_def d;
    memset(&d, 0, sizeof d);
    d.model = NULL;
    d.body = NULL;
    d.fixed = 1;
    d.weight = EMG_ODE_WEIGHT_WORLD_GRAVITY;
    d.cookie = ODE_DEF_COOKIE;
    return d;
}

emg_ode_build_def emg_ode_build_def_default(void)
{
    emg_ode_build_def d;
    memset(&d, 0, sizeof d);
    d.model = NULL;
    d.state0.q[0] = 1.0;
    d.fixed = 1;
    d.joint_erp = 0.2;
    d.joint_cfm = 1e-10;
    d.cookie = ODE_DEF_COOKIE;
    return d;
}

emg_status emg_ode_check_build(emg_error *err)
{
    if (!dCheckConfiguration("ODE_double_precision"))
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "ode",
                        "the linked ODE is not built in double precision (its configuration is \"%s\"); "
                        "emgyro needs ODE_double_precision",
                        dGetConfiguration());
    return EMG_OK;
}

emg_status emg_ode_gyros_create(dWorldID world, emg_ode_gyros **set_out, emg_error *err)
{
    if (!set_out) return emg_fail(err, EMG_ERR_INVALID, "set_out", "emg_ode_gyros_create: set_out is NULL");
    *set_out = NULL;
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_ode_gyros_create: the world is NULL");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    emg_ode_gyros *set = calloc(1, sizeof *set);
    if (!set) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_gyros_create: out of memory");
    set->world = world;
    set->lorentz_rate_gyro = -1;
    *set_out = set;
    return EMG_OK;
}

void emg_ode_gyros_destroy(emg_ode_gyros *set)
{
    if (!set) return;
    /* touches no ODE object of the caller's (the header's first lines): only
     * the set's own memory, its entries in the body table, and its private
     * world when it has accurate gyros */
    ode_priv_registry_remove_set(set);
    ode_priv_bodies_destroy(set);
    ode_priv_accurate_destroy(set);
    free(set->gyros);
    free(set->hot);
    free(set->loads);
    free(set->free_slots);
    free(set);
}

/* emg_model_validate of `model`, with the field prefixed "model." and the caller named. */
emg_status ode_priv_validate_model(const emg_model *model, const char *caller, emg_error *err)
{
    if (emg_model_validate(&model->def, err) == EMG_OK) return EMG_OK;
    return emg_error_prefix(err, EMG_ERR_INVALID, "model.", "%s: invalid model: ", caller);
}

/* EMG_OK if the world's gravity `grav` (read by the caller) is (0, 0, -g) to EMG_GRAVITY_REL_TOL. */
emg_status ode_priv_check_world_gravity(const dVector3 grav, double g, emg_error *err)
{
    double want[3] = {0.0, 0.0, -g};
    for (int i = 0; i < 3; ++i) {
        double tol = EMG_GRAVITY_REL_TOL * fmax(g, 1e-300);
        if (!(fabs((double)grav[i] - want[i]) <= tol))
            return emg_fail(err, EMG_ERR_INVALID, "world.gravity",
                            "the world's gravity is (%.17g, %.17g, %.17g) m/s^2 but the gyro's weight needs "
                            "(0, 0, %.17g) (model gravity g = %.17g); set dWorldSetGravity(world, 0, 0, -g) or "
                            "attach with weight = EMG_ODE_WEIGHT_FORCE",
                            (double)grav[0], (double)grav[1], (double)grav[2], -g, g);
    }
    return EMG_OK;
}

/* Compare the body's mass with the model's (m, CM at origin, diag(A_cm, A_cm, C)). */
emg_status ode_priv_check_body_mass(dBodyID body, const emg_model *model, emg_error *err)
{
    dMass m;
    dBodyGetMass(body, &m);
    double mass = model->def.mass;
    double zg = model->def.com_offset;
    double a_cm = model->def.A - mass * zg * zg;
    double c_cm = model->def.C;
    if (!rel_close((double)m.mass, mass, EMG_MASS_REL_TOL))
        return emg_fail(err, EMG_ERR_INVALID, "body.mass",
                        "the body's mass %.17g kg differs from the model's mass %.17g kg", (double)m.mass, mass);
    double cnorm = sqrt((double)(m.c[0] * m.c[0] + m.c[1] * m.c[1] + m.c[2] * m.c[2]));
    if (cnorm > 0.0)
        return emg_fail(err, EMG_ERR_INVALID, "body.com",
                        "the body's centre of mass is at (%.17g, %.17g, %.17g) m in body axes; it must be at the "
                        "body origin",
                        (double)m.c[0], (double)m.c[1], (double)m.c[2]);
    double want[3] = {a_cm, a_cm, c_cm};
    double scale = fmax(a_cm, c_cm);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double have = (double)m.I[4 * i + j];
            double expect = i == j ? want[i] : 0.0;
            if (!(fabs(have - expect) <= EMG_MASS_REL_TOL * scale))
                return emg_fail(err, EMG_ERR_INVALID, "body.inertia",
                                "the body's inertia about its centre of mass has I[%d][%d] = %.17g kg m^2 but the "
                                "model needs diag(A - m z_G^2, A - m z_G^2, C) = diag(%.17g, %.17g, %.17g) in body "
                                "axes (symmetry axis = body z)",
                                i, j, have, a_cm, a_cm, c_cm);
        }
    return EMG_OK;
}

ode_gyro *ode_priv_gyro_at(const emg_ode_gyros *set, int index)
{
    const int slot = index & ODE_SLOT_MASK;
    if (!set || index < 0 || slot >= set->capacity) return NULL;
    ode_gyro *g = &set->gyros[slot];
    return g->used && g->generation == index >> ODE_SLOT_BITS ? g : NULL;
}

emg_status ode_priv_bad_index(const emg_ode_gyros *set, int index, const char *fn, emg_error *err)
{
    const int slot = index & ODE_SLOT_MASK, generation = index >> ODE_SLOT_BITS;
    if (set && index >= 0 && slot < set->capacity) {
        const ode_gyro *g = &set->gyros[slot];
        if (generation < g->generation || (generation == g->generation && !g->used))
            return emg_fail(err, EMG_ERR_INVALID, "index",
                            "%s: gyros[%d]: index %d was detached (slot %d, generation %d; the slot is now at "
                            "generation %d)",
                            fn, index, index, slot, generation, g->generation);
        return emg_fail(err, EMG_ERR_INVALID, "index",
                        "%s: gyros[%d]: index %d was never issued (slot %d is at generation %d, not %d)", fn, index,
                        index, slot, g->generation, generation);
    }
    return emg_fail(err, EMG_ERR_INVALID, "index",
                    "%s: gyros[%d]: index %d is not attached (out of range: the set has %d slots, %d attached)", fn,
                    index, index, set ? set->capacity : 0, set ? set->count : 0);
}

/* Double the slots; the new ones go on the free stack, lowest index on top. */
static emg_status grow_slots(emg_ode_gyros *set, emg_error *err)
{
    if (set->capacity > ODE_SLOT_MASK / 2)
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach: a set holds at most %d gyro slots (%d used)",
                        ODE_SLOT_MASK + 1, set->capacity);
    int cap = set->capacity ? 2 * set->capacity : 8;
    ode_gyro *grown = realloc(set->gyros, (size_t)cap * sizeof *grown);
    if (!grown) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach: out of memory for %d gyros", cap);
    set->gyros = grown;
    memset(grown + set->capacity, 0, (size_t)(cap - set->capacity) * sizeof *grown);
    ode_hot *hot = realloc(set->hot, (size_t)cap * sizeof *hot);
    if (!hot) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach: out of memory for %d gyros", cap);
    set->hot = hot;
    memset(hot + set->capacity, 0, (size_t)(cap - set->capacity) * sizeof *hot);
    double(*loads)[6] = realloc(set->loads, (size_t)cap * sizeof *loads);
    if (!loads) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach: out of memory for %d gyros", cap);
    set->loads = loads;
    int *stack = realloc(set->free_slots, (size_t)cap * sizeof *stack);
    if (!stack) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_ode_attach: out of memory for %d gyros", cap);
    set->free_slots = stack;
    for (int i = cap - 1; i >= set->capacity; --i) set->free_slots[set->free_count++] = i;
    set->capacity = cap;
    return EMG_OK;
}

/* The apply slot of a gyro whose model, body, fixed flag and weight mode are set. */
static void fill_hot(ode_hot *h, const ode_gyro *g)
{
    memset(h, 0, sizeof *h);
    h->body = g->body;
    h->R = dBodyGetRotation(g->body);
    h->pos = dBodyGetPosition(g->body);
    h->lvel = dBodyGetLinearVel(g->body);
    h->avel = dBodyGetAngularVel(g->body);
    h->facc = dBodyGetForce(g->body);
    h->tacc = dBodyGetTorque(g->body);
    emg_apply_coeffs_init(&h->coeffs, &g->model, g->fixed, g->weight == EMG_ODE_WEIGHT_FORCE);
    h->g = g->model.def.gravity;
    h->world_gravity = g->weight == EMG_ODE_WEIGHT_WORLD_GRAVITY;
    h->perturb = g->model.def.perturb != NULL;
}

emg_status emg_ode_attach(emg_ode_gyros *set, const emg_ode_attach_def *def, int *index_out, emg_error *err)
{
    if (index_out) *index_out = -1;
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_attach: the set is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_ode_attach: the attach definition is NULL");
    if (def->cookie != ODE_DEF_COOKIE)
        return emg_fail(err, EMG_ERR_INVALID, "def",
                        "emg_ode_attach: the definition was not made by "
                        "emg_ode_attach_def_default() (start from it, then change the fields you need)");
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_ode_attach: the model is NULL");
    if (!def->body) return emg_fail(err, EMG_ERR_INVALID, "body", "emg_ode_attach: the body is NULL");
    emg_status st = emg_ode_check_build(err);
    if (st != EMG_OK) return st;
    st = ode_priv_validate_model(def->model, "emg_ode_attach", err);
    if (st != EMG_OK) return st;
    if (dBodyGetWorld(def->body) != set->world)
        return emg_fail(err, EMG_ERR_INVALID, "body",
                        "emg_ode_attach: the body belongs to another world than the set's");
    if (def->fixed != 0 && def->fixed != 1)
        return emg_fail(err, EMG_ERR_INVALID, "fixed", "emg_ode_attach: fixed = %d must be 0 (free) or 1 (fixed point)",
                        def->fixed);
    if (def->fixed && !vec3_finite(def->fixed_point_world))
        return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world",
                        "emg_ode_attach: fixed_point_world = (%g, %g, %g) m is not finite", def->fixed_point_world[0],
                        def->fixed_point_world[1], def->fixed_point_world[2]);
    if (def->weight != EMG_ODE_WEIGHT_WORLD_GRAVITY && def->weight != EMG_ODE_WEIGHT_FORCE)
        return emg_fail(
            err, EMG_ERR_INVALID, "weight",
            "emg_ode_attach: weight = %d is not EMG_ODE_WEIGHT_WORLD_GRAVITY (0) or EMG_ODE_WEIGHT_FORCE (1)",
            (int)def->weight);
    st = ode_priv_check_body_mass(def->body, def->model, err);
    if (st != EMG_OK) return st;
    if (!dBodyGetGyroscopicMode(def->body))
        return emg_fail(err, EMG_ERR_INVALID, "body.gyroscopic_mode",
                        "emg_ode_attach: the body's gyroscopic mode is off; a spinning top needs it on "
                        "(dBodySetGyroscopicMode(body, 1)), or its precession is wrong");
    if (def->weight == EMG_ODE_WEIGHT_WORLD_GRAVITY) {
        dVector3 grav;
        dWorldGetGravity(set->world, grav);
        st = ode_priv_check_world_gravity(grav, def->model->def.gravity, err);
        if (st != EMG_OK) return st;
        if (!dBodyGetGravityMode(def->body))
            return emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                            "emg_ode_attach: the body's gravity mode is off, so the world's gravity would not "
                            "apply its weight; turn it on or attach with weight = EMG_ODE_WEIGHT_FORCE");
    }
    if (set->free_count == 0) {
        st = grow_slots(set, err);
        if (st != EMG_OK) return st;
    }
    int slot = set->free_slots[set->free_count - 1];
    /* refuses a body already in this set or in another one */
    st = ode_priv_registry_insert(def->body, set, ode_priv_handle(set, slot), "emg_ode_attach", "body", err);
    if (st != EMG_OK) return st;
    set->free_count -= 1;
    ode_gyro *g = &set->gyros[slot];
    const int generation = g->generation;
    memset(g, 0, sizeof *g);
    g->generation = generation;
    g->used = 1;
    g->body = def->body;
    g->model = *def->model;
    g->fixed = def->fixed;
    if (def->fixed) memcpy(g->fixed_point_world, def->fixed_point_world, sizeof g->fixed_point_world);
    g->weight = def->weight;
    g->saved_gravity_mode = dBodyGetGravityMode(def->body);
    double zg = g->model.def.com_offset;
    g->inertia_cm[0] = g->inertia_cm[1] = g->model.def.A - g->model.def.mass * zg * zg;
    g->inertia_cm[2] = g->model.def.C;
    g->lorentz_rate = ode_priv_lorentz_rate(g);
    fill_hot(&set->hot[slot], g);
    if (g->weight == EMG_ODE_WEIGHT_FORCE) dBodySetGravityMode(g->body, 0);
    set->count += 1;
    set->lorentz_dirty = 1;
    if (index_out) *index_out = ode_priv_handle(set, slot);
    return EMG_OK;
}

emg_status emg_ode_detach(emg_ode_gyros *set, int index, emg_error *err)
{
    ode_gyro *g = ode_priv_gyro_at(set, index);
    if (!g) return ode_priv_bad_index(set, index, "emg_ode_detach", err);
    ode_priv_accurate_release(set, g);
    if (g->weight == EMG_ODE_WEIGHT_FORCE) dBodySetGravityMode(g->body, g->saved_gravity_mode);
    ode_priv_registry_remove(g->body);
    const int slot = index & ODE_SLOT_MASK;
    g->used = 0;
    set->hot[slot].body = NULL;
    /* the next gyro in this slot gets the next generation, so this index is never valid again; a slot
     * out of generations is retired (never on the free stack again) */
    if (g->generation < ODE_GENERATION_MAX) {
        g->generation += 1;
        set->free_slots[set->free_count++] = slot;
    } else {
        g->generation = ODE_GENERATION_MAX + 1;
    }
    set->count -= 1;
    set->lorentz_dirty = 1;
    return EMG_OK;
}

double ode_priv_lorentz_rate(const ode_gyro *g)
{
    const emg_model_def *d = &g->model.def;
    if (g->fixed) return fabs(g->model.lorentz_coeff) / d->A;
    const double qb = fabs(d->charge) * emg_vec3_norm(d->field_world), r = d->charge_offset - d->com_offset;
    return qb * (r * r / g->inertia_cm[0] + 1.0 / d->mass);
}

/* The largest Lorentz rate of the gyros ODE integrates (not in accurate mode: the core's substeps follow it). */
static void find_lorentz_rate_max(emg_ode_gyros *set)
{
    set->lorentz_rate_max = 0.0;
    set->lorentz_rate_gyro = -1;
    for (int i = 0; i < set->capacity; ++i) {
        const ode_gyro *g = &set->gyros[i];
        if (g->used && !g->acc.on && g->lorentz_rate > set->lorentz_rate_max) {
            set->lorentz_rate_max = g->lorentz_rate;
            set->lorentz_rate_gyro = ode_priv_handle(set, i);
        }
    }
    set->lorentz_dirty = 0;
}

void ode_priv_note_step(emg_ode_gyros *set, double t, double h)
{
    if (set->lorentz_dirty) find_lorentz_rate_max(set);
    const double ratio = h * set->lorentz_rate_max;
    if (!(ratio > EMG_ODE_LORENTZ_STEP_RATIO_WARN)) return;
    if (set->lorentz_warn_steps == 0) {
        set->lorentz_warn_gyro = set->lorentz_rate_gyro;
        set->lorentz_warn_t = t;
        set->lorentz_warn_h = h;
    }
    set->lorentz_warn_steps += 1;
    set->lorentz_warn_ratio = fmax(set->lorentz_warn_ratio, ratio);
    /* formatted at every such step (a step that already has the warning): under 256 characters, the run
     * layer's warning field */
    snprintf(set->warning, sizeof set->warning,
             "ode: %ld step(s) too large for a Lorentz term: h |Q B l^2| / A up to %.3g > %g (first: gyro %d, "
             "t = %.6g s, h = %.6g s); ODE's first-order step blows up near 2: use h < %.3g s or the accurate mode",
             set->lorentz_warn_steps, set->lorentz_warn_ratio, EMG_ODE_LORENTZ_STEP_RATIO_WARN, set->lorentz_warn_gyro,
             set->lorentz_warn_t, set->lorentz_warn_h, EMG_ODE_LORENTZ_STEP_RATIO_WARN / set->lorentz_rate_max);
}

const char *emg_ode_warning(const emg_ode_gyros *set)
{
    return set && set->lorentz_warn_steps > 0 ? set->warning : NULL;
}

void emg_ode_clear_warning(emg_ode_gyros *set)
{
    if (!set) return;
    set->lorentz_warn_steps = 0;
    set->lorentz_warn_ratio = 0.0;
    set->warning[0] = '\0';
}

double emg_ode_lorentz_step_ratio(const emg_ode_gyros *set, double h, int *index_out)
{
    if (index_out) *index_out = -1;
    if (!set) return 0.0;
    double rate = 0.0;
    for (int i = 0; i < set->capacity; ++i) {
        const ode_gyro *g = &set->gyros[i];
        if (g->used && !g->acc.on && g->lorentz_rate > rate) {
            rate = g->lorentz_rate;
            if (index_out) *index_out = ode_priv_handle(set, i);
        }
    }
    return h * rate;
}

int emg_ode_gyro_count(const emg_ode_gyros *set) { return set ? set->count : 0; }

dBodyID emg_ode_body(const emg_ode_gyros *set, int index)
{
    ode_gyro *g = ode_priv_gyro_at(set, index);
    return g ? g->body : NULL;
}

/* Prefix err's field with "gyros[i]." (checks below report body fields). */
static emg_status prefix_gyro(emg_status st, int i, emg_error *err)
{
    char prefix[32];
    snprintf(prefix, sizeof prefix, "gyros[%d].", i);
    return emg_error_prefix(err, st, prefix, NULL);
}

emg_status emg_ode_validate(const emg_ode_gyros *set, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_ode_validate: the set is NULL");
    dVector3 grav;
    dWorldGetGravity(set->world, grav);
    for (int i = 0; i < set->capacity; ++i) {
        const ode_gyro *g = &set->gyros[i];
        if (!g->used) continue;
        const int index = ode_priv_handle(set, i); /* what the caller holds, in the messages */
        if (dBodyGetWorld(g->body) != set->world)
            return prefix_gyro(emg_fail(err, EMG_ERR_INVALID, "body",
                                        "emg_ode_validate: gyro %d's body belongs "
                                        "to another world than the set's",
                                        index),
                               index, err);
        emg_status st = ode_priv_check_body_mass(g->body, &g->model, err);
        if (st != EMG_OK) {
            char prefix[32];
            snprintf(prefix, sizeof prefix, "gyros[%d].", index);
            return emg_error_prefix(err, st, prefix,
                                    "emg_ode_validate: gyro %d (dBodySetMass after attach? detach "
                                    "and attach again with the new model): ",
                                    index);
        }
        if (!dBodyGetGyroscopicMode(g->body))
            return prefix_gyro(emg_fail(err, EMG_ERR_INVALID, "body.gyroscopic_mode",
                                        "emg_ode_validate: gyro %d's body has its gyroscopic mode off", index),
                               index, err);
        if (g->weight == EMG_ODE_WEIGHT_FORCE && dBodyGetGravityMode(g->body))
            return prefix_gyro(
                emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                         "emg_ode_validate: gyro %d (weight EMG_ODE_WEIGHT_FORCE) has its body's gravity "
                         "mode on again, so its weight would be applied twice",
                         index),
                index, err);
        if (g->weight == EMG_ODE_WEIGHT_WORLD_GRAVITY) {
            st = ode_priv_check_world_gravity(grav, g->model.def.gravity, err);
            if (st != EMG_OK) return st;
            if (!dBodyGetGravityMode(g->body))
                return prefix_gyro(emg_fail(err, EMG_ERR_INVALID, "body.gravity_mode",
                                            "emg_ode_validate: gyro %d's body has its gravity mode off, so its weight "
                                            "would be lost",
                                            index),
                                   index, err);
        }
        st = ode_priv_accurate_validate(set, g, err);
        if (st != EMG_OK) return st;
    }
    return ode_priv_bodies_validate(set, err); /* the any-body path (ode_body.c) */
}
