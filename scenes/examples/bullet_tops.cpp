// bullet_tops: an ordinary Bullet program (a static floor, a box resting on
// it, stepped with stepSimulation at a fixed internal substep) to which
// emgyro adds two gyros in a handful of lines, marked "emgyro:" below: a
// pivoted gyro (a point constraint at its fixed point O, above the floor)
// and a free charged top spinning on the floor in a vertical magnetic field
// (attached with fixed = 0: weight by Bullet's gravity, the Lorentz force at
// its charge). The bodies are made by emg_bullet_build_gyro, which gives
// Bullet the centre of mass, inertia and flags the adapter needs.
//
// Usage: emgyro_bullet_tops [--steps N] [--h SECONDS] [--no-emgyro] [--accurate]
// (--accurate: both gyros in the adapter's accurate mode, one more call each.)
// Prints key=value lines (full precision), one `row` per 100 steps and a
// summary: the total mechanical energy at the start and its largest value,
// the spins at the start and the end, the free top's final position, the
// box's final height. Exit status 0, or 1 with a message on stderr for a
// bad argument or a failure.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "emgyro/bullet.h"
#include "emgyro/emgyro.h"

namespace {

// Total mechanical energy [J] of every dynamic body: translation, rotation
// (principal moments in body axes) and m g z.
double total_energy(btDiscreteDynamicsWorld &world, double g)
{
    double e = 0;
    for (int i = 0; i < world.getNumCollisionObjects(); ++i) {
        const btRigidBody *b = btRigidBody::upcast(world.getCollisionObjectArray()[i]);
        if (!b || b->getInvMass() == 0) continue;
        const double m = 1.0 / b->getInvMass();
        const btMatrix3x3 &R = b->getCenterOfMassTransform().getBasis();
        const btVector3 wb = R.transpose() * b->getAngularVelocity();
        const btVector3 inv_i = b->getInvInertiaDiagLocal();
        e += 0.5 * m * b->getLinearVelocity().length2();
        for (int k = 0; k < 3; ++k) e += 0.5 * wb[k] * wb[k] / inv_i[k];
        e += m * g * b->getCenterOfMassPosition().z();
    }
    return e;
}

// Spin about the body's own z axis [rad/s].
double spin(const btRigidBody *b)
{
    return (b->getCenterOfMassTransform().getBasis().transpose() * b->getAngularVelocity()).z();
}

bool parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    const double v = std::strtod(s, &end);
    if (errno || end == s || *end) return false;
    *out = v;
    return true;
}

}  // namespace

int main(int argc, char **argv)
{
    long steps = 3000;
    double h = 1e-3;
    bool use_emgyro = true, accurate = false;
    for (int i = 1; i < argc; ++i) {
        double v;
        if (!std::strcmp(argv[i], "--steps") && i + 1 < argc && parse_double(argv[i + 1], &v) && v >= 1 && v <= 1e7 &&
            v == std::floor(v)) {
            steps = static_cast<long>(v);
            ++i;
        } else if (!std::strcmp(argv[i], "--h") && i + 1 < argc && parse_double(argv[i + 1], &v) && v > 0 &&
                   v <= 0.01) {
            h = v;
            ++i;
        } else if (!std::strcmp(argv[i], "--no-emgyro")) {
            use_emgyro = false;
        } else if (!std::strcmp(argv[i], "--accurate")) {
            accurate = true;
        } else {
            std::fprintf(stderr,
                         "bullet_tops: bad argument '%s' (allowed: --steps N with 1 <= N <= 1e7, --h "
                         "SECONDS with 0 < h <= 0.01, --no-emgyro, --accurate)\n",
                         argv[i]);
            return 1;
        }
    }
    const double g = 9.81;

    // ---- an existing Bullet scene: a floor and a box ----
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
    world.setGravity(btVector3(0, 0, -g));
    btStaticPlaneShape floor_shape(btVector3(0, 0, 1), 0);
    btRigidBody floor_body(btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &floor_shape));
    floor_body.setFriction(0.5);
    world.addRigidBody(&floor_body);
    btBoxShape box_shape(btVector3(0.1, 0.1, 0.1));
    btVector3 box_inertia(0, 0, 0);
    box_shape.calculateLocalInertia(1.0, box_inertia);
    btRigidBody::btRigidBodyConstructionInfo box_info(1.0, nullptr, &box_shape, box_inertia);
    box_info.m_startWorldTransform.setOrigin(btVector3(-1, 0, 0.1));
    box_info.m_friction = 0.5;
    btRigidBody box(box_info);
    world.addRigidBody(&box);

    // ---- emgyro: two gyros ----
    emg_error err;
    emg_error_clear(&err);
    emg_bullet_gyros *gyros = nullptr;
    emg_bullet_built pivoted{}, top{};
    emg_model pivoted_model, top_model;
    {
        // The pivoted gyro: the paper's Lagrange top about O = (1, 0, 1.5), tilted 0.5 rad, 20 rad/s.
        emg_model_def d = emg_model_def_default();
        d.A = 1.0;
        d.C = 1.3;
        d.mass = 1.0;
        d.com_offset = 0.4;
        d.gravity = g;
        if (emg_model_init(&pivoted_model, &d, &err) != EMG_OK) goto fail;
        // The free top: a disc 0.2 m in radius standing on its base (O at the base's centre), charged.
        d = emg_model_def_default();
        d.mass = 1.0;
        d.C = 0.02;                // m r^2 / 2 with r = 0.2 m
        d.com_offset = 0.05;       // half its 0.1 m height
        d.A = 0.13 / 12 + 0.0025;  // m (3 r^2 + L^2) / 12 + m z_G^2, L = 0.1 m
        d.gravity = g;
        d.charge = 0.5;          // C
        d.charge_offset = 0.1;   // m: on the axis at the top face
        d.field_world[2] = 1.0;  // T, vertical
        if (emg_model_init(&top_model, &d, &err) != EMG_OK) goto fail;
    }
    {
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &pivoted_model;
        const double euler[3] = {0, 0.5, 0}, w[3] = {0, 0, 20};
        if (emg_state_from_euler(&bd.state0, 0, euler, w, &err) != EMG_OK) goto fail;
        bd.fixed_point_world[0] = 1.0;
        bd.fixed_point_world[2] = 1.5;
        if (emg_bullet_build_gyro(&world, &bd, &pivoted, &err) != EMG_OK) goto fail;
        bd = emg_bullet_build_def_default();
        bd.model = &top_model;
        const double euler_top[3] = {0, 0.02, 0}, w_top[3] = {0, 0, 60};
        if (emg_state_from_euler(&bd.state0, 0, euler_top, w_top, &err) != EMG_OK) goto fail;
        bd.fixed = 0;
        bd.fixed_point_world[2] = 0.002;  // the base's centre, just above the floor
        bd.collision_group = btBroadphaseProxy::DefaultFilter;
        bd.collision_mask = btBroadphaseProxy::AllFilter;  // it stands on the floor
        if (emg_bullet_build_gyro(&world, &bd, &top, &err) != EMG_OK) goto fail;
        top.body->setLinearVelocity(btVector3(0, 0, 0));
        top.body->setFriction(0.2);
    }
    if (use_emgyro) {  // emgyro: a set for the world, one attach per gyro
        if (emg_bullet_gyros_create(&world, nullptr, &gyros, &err) != EMG_OK) goto fail;
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &pivoted_model;
        ad.body = pivoted.body;
        ad.fixed_point_world[0] = 1.0;
        ad.fixed_point_world[2] = 1.5;
        if (emg_bullet_attach(gyros, &ad, nullptr, &err) != EMG_OK) goto fail;
        ad = emg_bullet_attach_def_default();
        ad.model = &top_model;
        ad.body = top.body;
        ad.fixed = 0;  // free: it spins on the floor
        if (emg_bullet_attach(gyros, &ad, nullptr, &err) != EMG_OK) goto fail;
        // emgyro (optional): the core's RK4 in every substep, contacts kept
        for (int i = 0; accurate && i < 2; ++i)
            if (emg_bullet_accurate_enable(gyros, i, nullptr, &err) != EMG_OK) goto fail;
    }

    // ---- the ordinary simulation loop ----
    {
        const double e0 = total_energy(world, g);
        double e_max = e0;
        std::printf("bodies=%d h=%.17g steps=%ld emgyro=%d\n", world.getNumCollisionObjects(), h, steps,
                    use_emgyro ? 1 : 0);
        std::printf("energy_initial=%.17g\n", e0);
        std::printf("spin_initial0=%.17g\nspin_initial1=%.17g\n", spin(pivoted.body), spin(top.body));
        for (long k = 0; k < steps; ++k) {
            world.stepSimulation(h, 1, h);
            if (use_emgyro && emg_bullet_status(gyros, &err) != EMG_OK) goto fail;  // emgyro: after each step
            const double e = total_energy(world, g);
            if (!std::isfinite(e)) {
                std::fprintf(stderr, "bullet_tops: the energy is not finite after step %ld\n", k + 1);
                return 1;
            }
            if (e > e_max) e_max = e;
            if ((k + 1) % 100 == 0)
                std::printf("row t=%.17g energy=%.17g spin0=%.17g spin1=%.17g\n", (k + 1) * h, e, spin(pivoted.body),
                            spin(top.body));
        }
        const btVector3 p = top.body->getCenterOfMassPosition();
        std::printf("energy_max=%.17g\n", e_max);
        std::printf("spin_final0=%.17g\nspin_final1=%.17g\n", spin(pivoted.body), spin(top.body));
        std::printf("top_final=%.17g,%.17g,%.17g\n", p.x(), p.y(), p.z());
        std::printf("box_final_z=%.17g\n", box.getCenterOfMassPosition().z());
    }
    emg_bullet_gyros_destroy(gyros);  // emgyro: before the world and bodies go
    emg_bullet_destroy_gyro(&world, &top);
    emg_bullet_destroy_gyro(&world, &pivoted);
    world.removeRigidBody(&box);
    world.removeRigidBody(&floor_body);
    return 0;
fail:
    std::fprintf(stderr, "bullet_tops: %s: %s\n", err.field, err.message);
    emg_bullet_gyros_destroy(gyros);
    emg_bullet_destroy_gyro(&world, &top);
    emg_bullet_destroy_gyro(&world, &pivoted);
    world.removeRigidBody(&box);
    world.removeRigidBody(&floor_body);
    return 1;
}
