// Private to the Bullet adapter: the set's layout and the helpers its files
// share (bullet_set.cpp: create, attach, detach, validate; bullet_tick.cpp:
// the substep callbacks and the status; bullet_read.cpp: readings, model
// torque, monitor; bullet_build.cpp: the build check, build and destroy;
// bullet_accurate.cpp: the accurate mode and its private world;
// bullet_accurate_check.cpp: its checks; bullet_accurate_skip.cpp: which
// copies a substep steps).
#ifndef EMGYRO_BULLET_INTERNAL_H
#define EMGYRO_BULLET_INTERNAL_H

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "emgyro/accurate.h"
#include "emgyro/apply.h"
#include "emgyro/body.h"
#include "emgyro/bullet.h"

namespace emg_bullet_detail {

// Set by every emg_bullet_*_def_default(); a def without it is refused.
constexpr int kDefCookie = 0x454d4731;

// A body's pose and velocities (centre of mass, world).
struct Pose {
    btTransform transform = btTransform::getIdentity();
    btVector3 v{0, 0, 0};  // m/s: linear velocity of the centre of mass
    btVector3 w{0, 0, 0};  // rad/s: angular velocity
};

// The accurate mode of one gyro (bullet_accurate.cpp).
struct Accurate {
    bool on = false;
    bool saved = false;  // this substep's pre-tick saved x_n (before) and the forces
    emg_accurate_settings settings{};
    const btTypedConstraint *joint = nullptr;       // the body's point constraint to the static world (fixed gyro)
    btRigidBody *copy = nullptr;                    // the gyro's copy in the set's private world (owned)
    btPoint2PointConstraint *copy_joint = nullptr;  // its point constraint there (owned; NULL for a free gyro)
    Pose before;                                    // x_n
    Pose after;                                     // engine(x_n)
    emg_accurate_load load{};                       // the contacts' load of this substep
    int last_substeps = 0;
    // This substep's evidence that something but the copy's own loads acted on the body (the post-tick):
    bool user_load = false;  // the program's own force or torque was in the accumulators
    bool touched = false;    // a contact manifold with a point involves the body
    bool free_step = false;  // the copy is stepped (else the body takes the core's step with no load)
    bool loaded = false;     // the contacts' load is not zero (the copy is stepped again under it)
    Pose free_pose;          // free(x_n), or free_F(x_n) when loaded
    bool in_world = false;   // the copy (and its point constraint) is in the private world
};

// One attached gyro (a slot; `attached` false when free).
struct Gyro {
    bool attached = false;
    int generation = 0;    // this slot's generation: kept across detach, one more at each (gyro_handle)
    bool fixed = true;     // turns about fixed_point_world (false: a free body)
    bool applied = false;  // this substep's pre-tick saved the accumulators
    bool lorentz = false;  // the Lorentz force is applied
    bool couples = false;  // a Newtonian, dissipative or perturbing couple is applied
    emg_bullet_weight weight = EMG_BULLET_WEIGHT_WORLD_GRAVITY;
    btRigidBody *body = nullptr;
    // emg_apply_world's constants, folded at attach (the weight is Bullet's gravity; the charge's field
    // is zero when `lorentz` is false).
    emg_apply_coeffs coeffs{};
    btVector3 saved_force{0, 0, 0};  // the accumulators as they were before this substep's pre-tick
    btVector3 saved_torque{0, 0, 0};
    // The gyro's loads this substep's pre-tick added (the accurate mode gives its copy the same).
    btVector3 gyro_force{0, 0, 0};   // N, world, at the centre of mass (applied when `lorentz`)
    btVector3 gyro_torque{0, 0, 0};  // N m, world, about the centre of mass (applied when lorentz or couples)
    Accurate acc{};
    emg_model model{};
    btVector3 fixed_point_world{0, 0, 0};
    double inertia_cm[3] = {0, 0, 0};  // kg m^2: (A - m z_G^2, A - m z_G^2, C)
    // What attach changed, restored by detach.
    int saved_activation_state = 0;
    int saved_flags = 0;
    btVector3 saved_gravity{0, 0, 0};
    // The averaged predictor's monitor (emg_bullet_monitor_start).
    bool has_avg = false;
    emg_avg avg{};
};

// One body attached by emg_bullet_attach_body (bullet_body.cpp; `used` false when detached).
struct BodyEntry {
    bool used = false;
    bool applied = false;  // this substep's pre-tick saved the accumulators
    btRigidBody *body = nullptr;
    emg_body model{};
    btVector3 saved_force{0, 0, 0};  // the accumulators as they were before this substep's pre-tick
    btVector3 saved_torque{0, 0, 0};
};

inline btVector3 to_bt(const double v[3]) { return btVector3(v[0], v[1], v[2]); }

inline void from_bt(const btVector3 &v, double out[3])
{
    out[0] = v.x();
    out[1] = v.y();
    out[2] = v.z();
}

// Core quaternion (w, x, y, z) <-> btQuaternion (x, y, z, w).
inline btQuaternion quat_to_bt(const double q[4]) { return btQuaternion(q[1], q[2], q[3], q[0]); }

inline void quat_from_bt(const btQuaternion &q, double out[4])
{
    out[0] = q.w();
    out[1] = q.x();
    out[2] = q.y();
    out[3] = q.z();
}

// 0 for a finite x, NaN for an infinite or NaN one (x - x).
inline double nan_if_not_finite(double x) { return x - x; }

// True if the body's pose (rotation matrix, origin) and velocities are all
// finite: one sum of x - x terms (exact: 0 when every term is finite), no
// branches, no quaternion extraction.
inline bool body_finite(const btRigidBody *body)
{
    const btTransform &tr = body->getCenterOfMassTransform();
    const btMatrix3x3 &R = tr.getBasis();
    const btVector3 &p = tr.getOrigin(), &v = body->getLinearVelocity(), &w = body->getAngularVelocity();
    double s = 0;
    for (int i = 0; i < 3; ++i)
        s += nan_if_not_finite(R[i].x()) + nan_if_not_finite(R[i].y()) + nan_if_not_finite(R[i].z()) +
            nan_if_not_finite(p[i]) + nan_if_not_finite(v[i]) + nan_if_not_finite(w[i]);
    return s == 0;
}

// True if `body` is in `world`'s collision object array (O(1): its own world index).
inline bool body_in_world(const btRigidBody *body, const btDiscreteDynamicsWorld *world)
{
    const int i = body->getWorldArrayIndex();
    return i >= 0 && i < world->getNumCollisionObjects() && world->getCollisionObjectArray()[i] == body;
}

// True if `gravity` is (0, 0, -g) by the EMG_GRAVITY_REL_TOL rule: each component within
// EMG_GRAVITY_REL_TOL max(g, 1e-300).
inline bool gravity_matches(const btVector3 &gravity, double g)
{
    const double tol = EMG_GRAVITY_REL_TOL * std::fmax(g, 1e-300);
    return std::fabs(gravity.x()) <= tol && std::fabs(gravity.y()) <= tol && std::fabs(gravity.z() + g) <= tol;
}

// The body's state in the core's conventions at time t (q from Bullet's
// rotation, w_body = R^T w_world).
emg_state body_state(const btRigidBody *body, double t);

// emg_model_validate of `model` with the field prefixed "model." and the
// caller named in the message.
emg_status validate_model(const emg_model *model, const char *caller, emg_error *err);

// Refuse a def whose cookie says it was not made by `default_fn`.
emg_status check_cookie(int cookie, const char *caller, const char *default_fn, emg_error *err);

// "<caller>: gyros[<index>]: index <index> was detached" (or was never
// issued, or is out of range): EMG_ERR_INVALID, field "index".
emg_status not_attached(const emg_bullet_gyros *set, int index, const char *caller, emg_error *err);

// Compare the body's mass, inertia, flags, damping and factors with what a
// gyro of `model` needs (field prefix `prefix`, e.g. "" or "gyros[3]."). The
// checks attach and emg_bullet_validate share.
emg_status check_body_matches(const btRigidBody *body, const emg_model *model, const char *prefix, const char *caller,
                              emg_error *err);

// The couple (Newtonian, dissipative, perturbation) [N m, world] on gyro g
// at the body's state and time t: the world-frame forms of the core's terms
// (Newtonian N (I_zz - I_xx)(d . z)(d x z); dissipative -I1 w + (I1 - I3)
// (w . z) z + tau3 z; the perturbation rotated by R), z the body axis.

// Install (on the first attached gyro) or remove (when none is left) the
// set's tick callbacks, for a set created with install_callbacks = 1.
emg_status install_callbacks(emg_bullet_gyros *set, emg_error *err);
void remove_callbacks(emg_bullet_gyros *set);

// Claim `body` for `set` in the process-wide table that keeps a body in one
// set (either path); `caller` names the function in the refusal, `field` the
// field. EMG_OK, EMG_ERR_INVALID (held by a set) or EMG_ERR_NOMEM.
emg_status registry_claim_as(const btRigidBody *body, const emg_bullet_gyros *set, const char *caller,
                             const char *field, emg_error *err);
void registry_release(const btRigidBody *body);

// The any-body path's share of the substep (bullet_body.cpp): save the
// accumulators and add each attached body's loads; put them back; release
// every body (destroy).
void bodies_pre_tick(emg_bullet_gyros *set);
void bodies_post_tick(emg_bullet_gyros *set);
void bodies_destroy(emg_bullet_gyros *set);
// emg_bullet_validate's part for the bodies: what attach checked, as Bullet
// has it now (field "bodies[i]." + the attach field, both values).
emg_status bodies_validate(const emg_bullet_gyros *set, emg_error *err);

// Record the set's first problem (later ones are dropped).
void record(emg_bullet_gyros *set, emg_status status, const char *field, const char *message);

// The accurate mode (bullet_accurate.cpp). Leave it for gyro g (its copy
// removed and deleted; the private world too when no copy is left).
void accurate_release(emg_bullet_gyros *set, Gyro &g);
// The post-tick correction of every accurate gyro for a substep of dt [s]
// that started at the set's time.
void accurate_post_tick(emg_bullet_gyros *set, double dt);
// Decide, for every accurate gyro whose pre-tick saved x_n, whether its
// copy is stepped this substep (Accurate::free_step; bullet_accurate_skip.cpp):
// unless nothing but the copy's own loads may have acted on the body (no
// force or torque of the program's own, no contact point, no
// continuous-collision sweep, no action, a plain btDiscreteDynamicsWorld).
// A gyro not stepped gets a zero load. Returns true if some copy is stepped.
bool accurate_choose_free_steps(emg_bullet_gyros *set);
// True if the accumulators the pre-tick saved for accurate gyro g hold
// more than the gravity stepSimulation added (the program's own force or
// torque). Expects the body's accumulators clear and leaves them clear.
bool accurate_user_load(Gyro &g);
// One entry of emg_bullet_gyros::accurate_bodies: an accurate gyro's body
// (a body is attached once, so the keys are unique) and its slot.
using AccurateBody = std::pair<const btCollisionObject *, int>;
// Where `body` is, or would go, in `bodies` (sorted by the body's address).
inline std::vector<AccurateBody>::iterator accurate_body_at(std::vector<AccurateBody> &bodies,
                                                            const btCollisionObject *body)
{
    return std::lower_bound(bodies.begin(), bodies.end(), body, [](const AccurateBody &e, const btCollisionObject *b) {
        return std::less<const btCollisionObject *>()(e.first, b);
    });
}
// emg_bullet_validate's part for an accurate gyro i (field prefix `prefix`;
// bullet_accurate_check.cpp, as the two below).
emg_status accurate_validate(const emg_bullet_gyros *set, const Gyro &g, const char *prefix, emg_error *err);
// emg_bullet_accurate_enable's checks of gyro g (index `index`) and its body:
// what the core's step would drop (fields "gyros[index].body.*",
// "gyros[index].world.solver"), and its point constraint to the static world
// (*p2p_out, NULL for a free gyro) holding O at the fixed point
// ("gyros[index].fixed_point_world"), with its pivots in the body and in the world.
emg_status accurate_check_enable(const emg_bullet_gyros *set, const Gyro &g, int index,
                                 const btTypedConstraint **p2p_out, btVector3 *pivot_body, btVector3 *pivot_world,
                                 emg_error *err);
// True if accurate gyro g (slot i) still has what enable checked (its point
// constraint and nothing else, scanned again when scan_constraints, no
// deactivation, nothing enable refuses on the body); records the problem
// (the body keeps Bullet's step) otherwise.
bool accurate_still_valid(emg_bullet_gyros *set, const Gyro &g, size_t i, bool scan_constraints);

// The private world of the accurate mode: one copy per accurate gyro.
struct PrivateWorld;
struct PrivateWorldDeleter {
    void operator()(PrivateWorld *w) const;
};

}  // namespace emg_bullet_detail

struct emg_bullet_gyros {
    btDiscreteDynamicsWorld *world = nullptr;
    emg_bullet_gyros_def def{};
    bool installed = false;  // the tick callbacks and user info are the set's now
    double t = 0;
    std::vector<emg_bullet_detail::Gyro> gyros;
    std::vector<int> free_slots;  // detached slots, reused last-in first-out (not the retired ones)
    int attached_count = 0;
    std::vector<emg_bullet_detail::BodyEntry> bodies;  // emg_bullet_attach_body's entries, by index
    int body_count = 0;                                // of them attached now
    int accurate_count = 0;                            // gyros in accurate mode
    int accurate_constraints_seen = -1;  // the world's constraint count at the last scan that found them valid
    std::unique_ptr<emg_bullet_detail::PrivateWorld, emg_bullet_detail::PrivateWorldDeleter> private_world;
    // The accurate gyros' bodies and slots, sorted by the body's address (the contact scan's look-up).
    std::vector<emg_bullet_detail::AccurateBody> accurate_bodies;
    bool bad_dt = false;  // this substep's dt was refused (pre-tick), so post-tick skips it
    // Recorded problems.
    emg_error first_error{};
    long cap_count = 0;
    int cap_first_gyro = -1;
    double cap_first_t = 0;
    double cap_max_angle = 0;  // largest |w| h seen past the cap [rad]
    char warning[256] = {0};
};

namespace emg_bullet_detail {

// A gyro's index (handle): its slot in the low kSlotBits bits and the
// slot's generation above them (0 at the slot's first use, one more at each
// detach); a slot whose generation would pass kGenerationMax is retired, so
// no index is issued twice.
constexpr int kSlotBits = 24;
constexpr int kSlotMask = (1 << kSlotBits) - 1;
constexpr int kGenerationMax = 127;

// The index of the gyro in `slot` now.
inline int gyro_handle(const emg_bullet_gyros *set, size_t slot)
{
    return static_cast<int>(slot) | (set->gyros[slot].generation << kSlotBits);
}

// The slot of the attached gyro whose index is `index`, or -1 (out of range,
// a free slot, or a generation that is not the slot's).
inline int gyro_slot(const emg_bullet_gyros *set, int index)
{
    if (!set || index < 0) return -1;
    const int slot = index & kSlotMask;
    if (slot >= static_cast<int>(set->gyros.size())) return -1;
    const Gyro &g = set->gyros[static_cast<size_t>(slot)];
    return g.attached && g.generation == index >> kSlotBits ? slot : -1;
}

}  // namespace emg_bullet_detail

#endif
