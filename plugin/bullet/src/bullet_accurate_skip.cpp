// The Bullet adapter's accurate mode, the choice of each substep (see
// bullet_accurate.cpp): which accurate gyros' copies the private world
// steps. A copy is stepped when something but its own loads may have acted
// on the body over the substep: the program's own force or torque, a
// contact, a continuous-collision sweep, an action or a soft body. Else the
// engine's step and the copy's are the same map, the correction is zero
// and the body takes the core's step.
#include "bullet_internal.h"

using namespace emg_bullet_detail;

namespace {

// The world's action list (protected in btDiscreteDynamicsWorld), named
// through a derived class: a pointer to member valid on any such world.
struct WorldActions : btDiscreteDynamicsWorld {
    static int count(const btDiscreteDynamicsWorld *world) { return (world->*(&WorldActions::m_actions)).size(); }
};

// True if the world may move a body by other means than contacts and
// constraints within the substep: an action (a vehicle's wheels push what
// they touch) or a world other than a plain btDiscreteDynamicsWorld (a
// soft body's contacts and anchors).
bool world_acts_beyond_contacts(const btDiscreteDynamicsWorld *world)
{
    return world->getWorldType() != BT_DISCRETE_DYNAMICS_WORLD || WorldActions::count(world) > 0;
}

// Mark the accurate gyro whose body is `body`, if any.
void mark_touched(emg_bullet_gyros *set, const btCollisionObject *body)
{
    auto &bodies = set->accurate_bodies;
    const auto it = accurate_body_at(bodies, body);
    if (it != bodies.end() && it->first == body) set->gyros[static_cast<size_t>(it->second)].acc.touched = true;
}

}  // namespace

namespace emg_bullet_detail {

bool accurate_choose_free_steps(emg_bullet_gyros *set)
{
    btDiscreteDynamicsWorld *world = set->world;
    const bool world_extra = world_acts_beyond_contacts(world);
    const bool ccd = world->getDispatchInfo().m_useContinuous;
    // The solver makes a contact row of every point of a manifold within its
    // processing threshold (BT_LARGE_FLOAT unless set), and the speculative
    // restitution uses every point of a predictive manifold (those are in the
    // dispatcher's list too): any manifold of the body with a point counts.
    for (Gyro &g : set->gyros) g.acc.touched = false;
    btDispatcher *dispatcher = world->getDispatcher();
    const int n_manifolds = dispatcher->getNumManifolds();
    btPersistentManifold *const *manifolds = n_manifolds > 0 ? dispatcher->getInternalManifoldPointer() : nullptr;
    for (int k = 0; k < n_manifolds; ++k) {
        const btPersistentManifold *m = manifolds[k];
        if (m->getNumContacts() == 0) continue;
        mark_touched(set, m->getBody0());
        mark_touched(set, m->getBody1());
    }
    bool any = false;
    for (Gyro &g : set->gyros) {
        if (!g.attached || !g.acc.on || !g.acc.saved) continue;
        // a body with continuous collision may have its motion clipped by a sweep
        const bool clipped = ccd && g.body->getCcdSquareMotionThreshold() != 0;
        g.acc.free_step = world_extra || g.acc.user_load || g.acc.touched || clipped;
        g.acc.loaded = false;
        if (!g.acc.free_step) g.acc.load = emg_accurate_load{};
        any |= g.acc.free_step;
    }
    return any;
}

bool accurate_user_load(Gyro &g)
{
    const btVector3 &tau = g.saved_torque, &f = g.saved_force;
    if (tau.x() != 0 || tau.y() != 0 || tau.z() != 0) return true;
    g.body->applyGravity();  // what stepSimulation's applyGravity added, bit for bit
    const btVector3 gravity_force = g.body->getTotalForce();
    g.body->clearForces();
    return f.x() != gravity_force.x() || f.y() != gravity_force.y() || f.z() != gravity_force.z();
}

}  // namespace emg_bullet_detail
