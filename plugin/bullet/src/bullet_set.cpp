// The Bullet adapter's set: defaults, create, destroy, attach, detach,
// validate, and the process-wide table that keeps a body in one set.
#include <cstdio>
#include <mutex>
#include <new>
#include <unordered_map>

#include "bullet_internal.h"
#include "emgyro/rotation.h"

using namespace emg_bullet_detail;

namespace {

// Which set holds each attached body: attach refuses a body another set
// (or this one) holds. Touched only by attach, detach and destroy, under a
// mutex, so sets in different threads stay safe.
struct Registry {
    std::mutex mutex;
    std::unordered_map<const btRigidBody *, const emg_bullet_gyros *> owner;
};

Registry &registry()
{
    static Registry r;
    return r;
}

}  // namespace

namespace emg_bullet_detail {

emg_status registry_claim_as(const btRigidBody *body, const emg_bullet_gyros *set, const char *caller,
                             const char *field, emg_error *err)
{
    Registry &r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    try {
        auto [it, inserted] = r.owner.emplace(body, set);
        if (!inserted)
            return emg_fail(err, EMG_ERR_INVALID, field,
                            "%s: this body is already attached to %s (a body takes its forces "
                            "from one set only; detach it there first)",
                            caller, it->second == set ? "this set" : "another set");
    } catch (const std::bad_alloc &) {
        return emg_fail(err, EMG_ERR_NOMEM, nullptr, "%s: out of memory", caller);
    }
    return EMG_OK;
}

void registry_release(const btRigidBody *body)
{
    Registry &r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.owner.erase(body);
    // The last body out frees the table (an empty map holds no allocation),
    // so a program whose sets are all destroyed keeps nothing.
    if (r.owner.empty()) std::unordered_map<const btRigidBody *, const emg_bullet_gyros *>().swap(r.owner);
}

}  // namespace emg_bullet_detail

namespace {

void pre_tick_cb(btDynamicsWorld *world, btScalar dt)
{
    emg_bullet_pre_tick(static_cast<emg_bullet_gyros *>(world->getWorldUserInfo()), dt);
}

void post_tick_cb(btDynamicsWorld *world, btScalar dt)
{
    emg_bullet_post_tick(static_cast<emg_bullet_gyros *>(world->getWorldUserInfo()), dt);
}

// Restore what attach changed on the body (it must still exist).
void restore_body(const Gyro &g)
{
    if (g.weight == EMG_BULLET_WEIGHT_BODY_GRAVITY) {
        g.body->setFlags(g.saved_flags);
        g.body->setGravity(g.saved_gravity);
    }
    g.body->forceActivationState(g.saved_activation_state);
}

}  // namespace

namespace emg_bullet_detail {

emg_status validate_model(const emg_model *model, const char *caller, emg_error *err)
{
    const emg_status st = emg_model_validate(&model->def, err);
    if (st == EMG_OK) return EMG_OK;
    return emg_error_prefix(err, EMG_ERR_INVALID, "model.", "%s: invalid model: ", caller);
}

emg_status check_cookie(int cookie, const char *caller, const char *default_fn, emg_error *err)
{
    if (cookie == kDefCookie) return EMG_OK;
    return emg_fail(err, EMG_ERR_INVALID, "def",
                    "%s: the def was not made by %s() (cookie = %d); start from it, then set the "
                    "fields you need (a zeroed def would silently pick unsafe values)",
                    caller, default_fn, cookie);
}

emg_status not_attached(const emg_bullet_gyros *set, int index, const char *caller, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "%s: the set is NULL", caller);
    const int slot = index & kSlotMask, generation = index >> kSlotBits;
    if (index >= 0 && slot < static_cast<int>(set->gyros.size())) {
        const Gyro &g = set->gyros[static_cast<size_t>(slot)];
        if (generation < g.generation || (generation == g.generation && !g.attached))
            return emg_fail(err, EMG_ERR_INVALID, "index",
                            "%s: gyros[%d]: index %d was detached (slot %d, generation %d; the slot is now at "
                            "generation %d)",
                            caller, index, index, slot, generation, g.generation);
        return emg_fail(err, EMG_ERR_INVALID, "index",
                        "%s: gyros[%d]: index %d was never issued (slot %d is at generation %d, not %d)", caller, index,
                        index, slot, g.generation, generation);
    }
    return emg_fail(err, EMG_ERR_INVALID, "index",
                    "%s: gyros[%d]: index %d is not attached (out of range: the set has %d slots, %d attached)", caller,
                    index, index, static_cast<int>(set->gyros.size()), set->attached_count);
}

emg_status check_body_matches(const btRigidBody *body, const emg_model *model, const char *prefix, const char *caller,
                              emg_error *err)
{
    char field[64];
    const double mass = model->def.mass;
    const double zg = model->com_body[2];
    const double a_cm = model->inertia_body[0] - mass * zg * zg;
    const double c_cm = model->inertia_body[2];
    const double inv_mass = body->getInvMass();
    if (!(std::fabs(1.0 / inv_mass - mass) <= EMG_MASS_REL_TOL * mass)) {
        std::snprintf(field, sizeof field, "%sbody.mass", prefix);
        return emg_fail(err, EMG_ERR_INVALID, field, "%s: the body's mass is %.17g kg but the model's is %.17g kg",
                        caller, inv_mass > 0 ? 1.0 / inv_mass : 0.0, mass);
    }
    const btVector3 inv_i = body->getInvInertiaDiagLocal();
    const double want[3] = {a_cm, a_cm, c_cm};
    for (int i = 0; i < 3; ++i)
        if (!(std::fabs(1.0 / inv_i[i] - want[i]) <= EMG_MASS_REL_TOL * want[i])) {
            std::snprintf(field, sizeof field, "%sbody.inertia", prefix);
            return emg_fail(err, EMG_ERR_INVALID, field,
                            "%s: the body's inertia about its centre of mass is (%.17g, %.17g, %.17g) kg m^2 but "
                            "the model needs diag(A - m z_G^2, A - m z_G^2, C) = (%.17g, %.17g, %.17g) kg m^2 "
                            "(body z the symmetry axis)",
                            caller, inv_i[0] > 0 ? 1 / inv_i[0] : 0.0, inv_i[1] > 0 ? 1 / inv_i[1] : 0.0,
                            inv_i[2] > 0 ? 1 / inv_i[2] : 0.0, a_cm, a_cm, c_cm);
        }
    const int flags = body->getFlags();
    if (!(flags &
          (BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_WORLD |
           BT_ENABLE_GYROSCOPIC_FORCE_EXPLICIT))) {
        std::snprintf(field, sizeof field, "%sbody.flags", prefix);
        return emg_fail(err, EMG_ERR_INVALID, field,
                        "%s: the body has no gyroscopic flag (flags = 0x%x); set getFlags() | "
                        "BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY: without it precession goes badly wrong",
                        caller, static_cast<unsigned>(flags));
    }
    if (body->getLinearDamping() != 0 || body->getAngularDamping() != 0) {
        std::snprintf(field, sizeof field, "%sbody.damping", prefix);
        return emg_fail(err, EMG_ERR_INVALID, field,
                        "%s: the body has Bullet damping (linear %g, angular %g); it must be 0: the model's "
                        "damping is I1, I3",
                        caller, body->getLinearDamping(), body->getAngularDamping());
    }
    if (body->getLinearFactor() != btVector3(1, 1, 1)) {
        std::snprintf(field, sizeof field, "%sbody.linear_factor", prefix);
        return emg_fail(err, EMG_ERR_INVALID, field, "%s: the body's linear factor is not (1, 1, 1)", caller);
    }
    if (body->getAngularFactor() != btVector3(1, 1, 1)) {
        std::snprintf(field, sizeof field, "%sbody.angular_factor", prefix);
        return emg_fail(err, EMG_ERR_INVALID, field, "%s: the body's angular factor is not (1, 1, 1)", caller);
    }
    return EMG_OK;
}

emg_status install_callbacks(emg_bullet_gyros *set, emg_error *err)
{
    if (!set->def.install_callbacks || set->installed) return EMG_OK;
    void *info = set->world->getWorldUserInfo();
    if (info != nullptr && info != set)
        return emg_fail(err, EMG_ERR_INVALID, "world.user_info",
                        "emg_bullet_attach: the world's user info is set (%p) by someone else; the set needs it "
                        "for its tick callbacks. Create the set with install_callbacks = 0 and call "
                        "emg_bullet_pre_tick / emg_bullet_post_tick from your own callbacks",
                        info);
    set->world->setInternalTickCallback(pre_tick_cb, set, true);
    set->world->setInternalTickCallback(post_tick_cb, set, false);
    set->installed = true;
    return EMG_OK;
}

void remove_callbacks(emg_bullet_gyros *set)
{
    if (!set->installed) return;
    set->world->setInternalTickCallback(nullptr, nullptr, true);
    set->world->setInternalTickCallback(nullptr, nullptr, false);
    set->installed = false;
}

}  // namespace emg_bullet_detail

namespace {

// emg_bullet_attach's checks of `def` and its body against the set: every
// refusal attach makes before it changes anything.
emg_status check_attach(const emg_bullet_gyros *set, const emg_bullet_attach_def *def, emg_error *err)
{
    const char *fn = "emg_bullet_attach";
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_attach: set is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_bullet_attach: def is NULL");
    emg_status st = check_cookie(def->cookie, fn, "emg_bullet_attach_def_default", err);
    if (st != EMG_OK) return st;
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_bullet_attach: def->model is NULL");
    if (!def->body) return emg_fail(err, EMG_ERR_INVALID, "body", "emg_bullet_attach: def->body is NULL");
    if ((st = validate_model(def->model, fn, err)) != EMG_OK) return st;
    const emg_model &m = *def->model;
    const btRigidBody *body = def->body;
    if (body->isStaticOrKinematicObject() || body->getInvMass() == 0)
        return emg_fail(err, EMG_ERR_INVALID, "body",
                        "emg_bullet_attach: the body is static or kinematic; a gyro must be a dynamic body");
    if (!body_in_world(body, set->world))
        return emg_fail(err, EMG_ERR_INVALID, "body.world",
                        "emg_bullet_attach: the body is not in the set's world (addRigidBody it first)");
    if (def->fixed != 0 && def->fixed != 1)
        return emg_fail(err, EMG_ERR_INVALID, "fixed",
                        "emg_bullet_attach: fixed = %d must be 0 (free body) or 1 (fixed point)", def->fixed);
    for (int i = 0; def->fixed && i < 3; ++i)
        if (!std::isfinite(def->fixed_point_world[i]))
            return emg_fail(err, EMG_ERR_INVALID, "fixed_point_world",
                            "emg_bullet_attach: fixed_point_world[%d] = %g is not finite", i,
                            def->fixed_point_world[i]);
    if (def->weight != EMG_BULLET_WEIGHT_WORLD_GRAVITY && def->weight != EMG_BULLET_WEIGHT_BODY_GRAVITY)
        return emg_fail(err, EMG_ERR_INVALID, "weight",
                        "emg_bullet_attach: weight = %d is not EMG_BULLET_WEIGHT_WORLD_GRAVITY (0) or "
                        "EMG_BULLET_WEIGHT_BODY_GRAVITY (1)",
                        static_cast<int>(def->weight));
    if (!body_finite(body))
        return emg_fail(err, EMG_ERR_NONFINITE, "body", "emg_bullet_attach: the body's pose or velocity is not finite");
    if ((st = check_body_matches(body, &m, "", fn, err)) != EMG_OK) return st;
    const double zg = m.com_body[2];
    const btTransform &tr = body->getCenterOfMassTransform();
    if (def->fixed) {
        const btVector3 o_world = to_bt(def->fixed_point_world);
        const btVector3 com_want = o_world + tr.getBasis() * btVector3(0, 0, zg);
        const double com_off = (tr.getOrigin() - com_want).length();
        if (com_off > EMG_POSITION_REL_TOL * (1 + std::fabs(zg)))
            return emg_fail(err, EMG_ERR_INVALID, "body.com",
                            "emg_bullet_attach: the body's centre of mass is %.17g m from O + R (0,0,z_G) "
                            "(z_G = %.17g m); Bullet's body origin must be the centre of mass",
                            com_off, zg);
    }
    if (def->weight == EMG_BULLET_WEIGHT_WORLD_GRAVITY && !gravity_matches(body->getGravity(), m.def.gravity)) {
        const btVector3 g = body->getGravity();
        return emg_fail(err, EMG_ERR_INVALID, "body.gravity",
                        "emg_bullet_attach: the body's gravity is (%.17g, %.17g, %.17g) m/s^2 but the "
                        "model needs (0, 0, %.17g) (world Z up); set the world's gravity or use "
                        "EMG_BULLET_WEIGHT_BODY_GRAVITY",
                        g.x(), g.y(), g.z(), -m.def.gravity);
    }
    return EMG_OK;
}

// Room for one more gyro in `set` (so nothing changes on a later failure).
// Both vectors grow geometrically (amortised O(1)); free_slots always has
// room for every slot, so detach's push_back never allocates.
emg_status reserve_slot(emg_bullet_gyros *set, emg_error *err)
{
    if (set->free_slots.empty() && set->gyros.size() > static_cast<size_t>(kSlotMask))
        return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_attach: a set holds at most %d gyro slots",
                        kSlotMask + 1);
    if (set->free_slots.empty() && set->gyros.size() == set->gyros.capacity()) {
        try {
            const size_t cap = set->gyros.capacity() < 8 ? 16 : 2 * set->gyros.capacity();
            set->gyros.reserve(cap);
            set->free_slots.reserve(cap);
        } catch (const std::bad_alloc &) {
            return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_attach: out of memory");
        }
    }
    return EMG_OK;
}

// Gyro g from `def` (checked by check_attach): every field set here (no
// whole-record reset: it is 768 bytes), then what attach changes on the body.
void fill_gyro(Gyro &g, const emg_bullet_attach_def *def)
{
    const emg_model &m = *def->model;
    btRigidBody *body = def->body;
    const double zg = m.com_body[2];
    g.attached = true;
    g.applied = false;
    g.has_avg = false;
    g.acc = Accurate{};
    g.fixed = def->fixed != 0;
    g.model = m;
    g.body = body;
    g.fixed_point_world = g.fixed ? to_bt(def->fixed_point_world) : btVector3(0, 0, 0);
    g.weight = def->weight;
    g.inertia_cm[0] = g.inertia_cm[1] = m.inertia_body[0] - m.def.mass * zg * zg;
    g.inertia_cm[2] = m.inertia_body[2];
    emg_apply_coeffs_init(&g.coeffs, &g.model, g.fixed ? 1 : 0, 0);
    // A fixed gyro's charge at O (l = 0) has no moment about O; a free body's
    // charge pushes the centre of mass wherever it sits.
    const bool field = m.field_world[0] != 0 || m.field_world[1] != 0 || m.field_world[2] != 0;
    g.lorentz = m.def.charge != 0 && field && (!g.fixed || m.lorentz_coeff != 0);
    if (!g.lorentz)
        g.coeffs.charge_field_world[0] = g.coeffs.charge_field_world[1] = g.coeffs.charge_field_world[2] = 0;
    g.couples = g.coeffs.newton_coeff != 0 || m.def.I1 != 0 || m.def.I3 != 0 || m.def.tau3 != 0 || m.def.perturb;
    g.saved_activation_state = body->getActivationState();
    g.saved_flags = body->getFlags();
    g.saved_gravity = body->getGravity();
    body->forceActivationState(DISABLE_DEACTIVATION);
    if (def->weight == EMG_BULLET_WEIGHT_BODY_GRAVITY) {
        body->setFlags(g.saved_flags | BT_DISABLE_WORLD_GRAVITY);
        body->setGravity(btVector3(0, 0, -m.def.gravity));
    }
}

}  // namespace

extern "C" {

emg_bullet_gyros_def emg_bullet_gyros_def_default(void)
{
    emg_bullet_gyros_def def{};
    def.install_callbacks = 1;
    def.cap_policy = EMG_BULLET_CAP_WARN;
    def.t0 = 0;
    def.cookie = kDefCookie;
    return def;
}

emg_bullet_attach_def emg_bullet_attach_def_default(void)
{
    emg_bullet_attach_def def{};
    def.fixed = 1;
    def.weight = EMG_BULLET_WEIGHT_WORLD_GRAVITY;
    def.cookie = kDefCookie;
    return def;
}

emg_status emg_bullet_gyros_create(btDiscreteDynamicsWorld *world, const emg_bullet_gyros_def *def,
                                   emg_bullet_gyros **set_out, emg_error *err)
{
    if (!set_out) return emg_fail(err, EMG_ERR_INVALID, "set_out", "emg_bullet_gyros_create: set_out is NULL");
    *set_out = nullptr;
    if (!world) return emg_fail(err, EMG_ERR_INVALID, "world", "emg_bullet_gyros_create: world is NULL");
    emg_status st = emg_bullet_check_build(err);
    if (st != EMG_OK) return st;
    const emg_bullet_gyros_def d = def ? *def : emg_bullet_gyros_def_default();
    st = check_cookie(d.cookie, "emg_bullet_gyros_create", "emg_bullet_gyros_def_default", err);
    if (st != EMG_OK) return st;
    if (!std::isfinite(d.t0))
        return emg_fail(err, EMG_ERR_INVALID, "t0", "emg_bullet_gyros_create: t0 = %g is not finite", d.t0);
    if (d.install_callbacks != 0 && d.install_callbacks != 1)
        return emg_fail(err, EMG_ERR_INVALID, "install_callbacks",
                        "emg_bullet_gyros_create: install_callbacks = %d must be 0 or 1", d.install_callbacks);
    if (d.cap_policy != EMG_BULLET_CAP_WARN && d.cap_policy != EMG_BULLET_CAP_ERROR)
        return emg_fail(err, EMG_ERR_INVALID, "cap_policy",
                        "emg_bullet_gyros_create: cap_policy = %d is not EMG_BULLET_CAP_WARN (0) or "
                        "EMG_BULLET_CAP_ERROR (1)",
                        static_cast<int>(d.cap_policy));
    if (d.install_callbacks && world->getWorldUserInfo() != nullptr)
        return emg_fail(err, EMG_ERR_INVALID, "world.user_info",
                        "emg_bullet_gyros_create: the world's user info is already set (%p); the set "
                        "needs it for its tick callbacks. Create the set with install_callbacks = 0 and "
                        "call emg_bullet_pre_tick / emg_bullet_post_tick from your own callbacks",
                        world->getWorldUserInfo());
    emg_bullet_gyros *set = new (std::nothrow) emg_bullet_gyros;
    if (!set) return emg_fail(err, EMG_ERR_NOMEM, nullptr, "emg_bullet_gyros_create: out of memory");
    set->world = world;
    set->def = d;
    set->t = d.t0;
    *set_out = set;
    emg_error_clear(err);
    return EMG_OK;
}

void emg_bullet_gyros_destroy(emg_bullet_gyros *set)
{
    if (!set) return;
    for (Gyro &g : set->gyros)
        if (g.attached) {
            accurate_release(set, g);
            restore_body(g);
            registry_release(g.body);
        }
    bodies_destroy(set);
    remove_callbacks(set);  // installed only while a gyro or a body is attached
    delete set;
}

emg_status emg_bullet_attach(emg_bullet_gyros *set, const emg_bullet_attach_def *def, int *index_out, emg_error *err)
{
    emg_status st = check_attach(set, def, err);
    if (st != EMG_OK) return st;
    // Room first (so nothing changes on failure), then the claim, then the callbacks.
    if ((st = reserve_slot(set, err)) != EMG_OK) return st;
    btRigidBody *body = def->body;
    if ((st = registry_claim_as(body, set, "emg_bullet_attach", "body", err)) != EMG_OK) return st;
    if (set->attached_count + set->body_count == 0 && (st = install_callbacks(set, err)) != EMG_OK) {
        registry_release(body);
        return st;
    }
    size_t slot;
    if (!set->free_slots.empty()) {
        slot = static_cast<size_t>(set->free_slots.back());
        set->free_slots.pop_back();
    } else {
        slot = set->gyros.size();
        set->gyros.emplace_back();  // capacity reserved above: no throw
    }
    fill_gyro(set->gyros[slot], def);
    set->attached_count += 1;
    if (index_out) *index_out = gyro_handle(set, slot);
    emg_error_clear(err);
    return EMG_OK;
}

emg_status emg_bullet_detach(emg_bullet_gyros *set, int index, emg_error *err)
{
    const int slot = gyro_slot(set, index);
    if (slot < 0) return not_attached(set, index, "emg_bullet_detach", err);
    Gyro &g = set->gyros[static_cast<size_t>(slot)];
    accurate_release(set, g);
    restore_body(g);
    registry_release(g.body);
    g.attached = false;
    g.applied = false;
    g.has_avg = false;
    g.body = nullptr;
    // the slot's next gyro gets the next generation, so this index is never valid again; a slot out of
    // generations is retired (never on the free list again)
    if (g.generation < kGenerationMax) {
        g.generation += 1;
        set->free_slots.push_back(slot);  // capacity reserved at attach: no throw
    } else {
        g.generation = kGenerationMax + 1;
    }
    set->attached_count -= 1;
    if (set->attached_count + set->body_count == 0) remove_callbacks(set);
    emg_error_clear(err);
    return EMG_OK;
}

int emg_bullet_gyro_count(const emg_bullet_gyros *set) { return set ? set->attached_count : 0; }

emg_status emg_bullet_validate(const emg_bullet_gyros *set, emg_error *err)
{
    const char *fn = "emg_bullet_validate";
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_bullet_validate: set is NULL");
    char prefix[32], field[64];
    for (size_t i = 0; i < set->gyros.size(); ++i) {
        const Gyro &g = set->gyros[i];
        if (!g.attached) continue;
        std::snprintf(prefix, sizeof prefix, "gyros[%d].", gyro_handle(set, i));
        if (!body_in_world(g.body, set->world)) {
            std::snprintf(field, sizeof field, "%sbody.world", prefix);
            return emg_fail(err, EMG_ERR_INVALID, field,
                            "%s: gyro %d's body is no longer in the set's world (removed while attached)", fn,
                            gyro_handle(set, i));
        }
        if (!body_finite(g.body)) {
            std::snprintf(field, sizeof field, "gyros[%d]", gyro_handle(set, i));
            return emg_fail(err, EMG_ERR_NONFINITE, field, "%s: gyro %d's pose or velocity is not finite", fn,
                            gyro_handle(set, i));
        }
        emg_status st = check_body_matches(g.body, &g.model, prefix, fn, err);
        if (st != EMG_OK) return st;
        const bool own_gravity = (g.body->getFlags() & BT_DISABLE_WORLD_GRAVITY) != 0;
        if (!gravity_matches(g.body->getGravity(), g.model.def.gravity) ||
            (g.weight == EMG_BULLET_WEIGHT_BODY_GRAVITY && !own_gravity)) {
            std::snprintf(field, sizeof field, "%sbody.gravity", prefix);
            const btVector3 gr = g.body->getGravity();
            return emg_fail(err, EMG_ERR_INVALID, field,
                            "%s: gyro %d's body gravity is (%.17g, %.17g, %.17g) m/s^2%s; the model needs "
                            "(0, 0, %.17g)",
                            fn, gyro_handle(set, i), gr.x(), gr.y(), gr.z(),
                            own_gravity ? "" : " (BT_DISABLE_WORLD_GRAVITY was cleared)", -g.model.def.gravity);
        }
        if ((st = accurate_validate(set, g, prefix, err)) != EMG_OK) return st;
    }
    const emg_status bodies_status = bodies_validate(set, err);  // emgyro/bullet_body.h's bodies
    if (bodies_status != EMG_OK) return bodies_status;
    emg_error_clear(err);
    return EMG_OK;
}

}  // extern "C"
