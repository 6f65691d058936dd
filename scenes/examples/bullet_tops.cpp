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
#include <cmath>
#include <cstdio>
#include <cstring>

#include "emgyro/bullet.h"
#include "emgyro/emgyro.h"
#include "example_tops.h"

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

constexpr double kG = 9.81;  // m/s^2

// The command line: the common options and --accurate.
struct Args {
    example_tops_args common = example_tops_args_default();
    bool accurate = false;
};

// Reads the command line into *args: true, or false after printing the bad argument.
bool parse_args(int argc, char **argv, Args *args)
{
    for (int i = 1; i < argc; ++i) {
        if (example_tops_common_arg(argc, argv, &i, &args->common)) continue;
        if (!std::strcmp(argv[i], "--accurate")) {
            args->accurate = true;
            continue;
        }
        std::fprintf(stderr,
                     "bullet_tops: bad argument '%s' (allowed: --steps N with 1 <= N <= 1e7, --h "
                     "SECONDS with 0 < h <= 0.01, --no-emgyro, --accurate)\n",
                     argv[i]);
        return false;
    }
    return true;
}

// The box's construction: 1 kg, 0.2 m wide, resting on the floor at x = -1.
btRigidBody::btRigidBodyConstructionInfo box_info(btBoxShape *shape)
{
    btVector3 inertia(0, 0, 0);
    shape->calculateLocalInertia(1.0, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(1.0, nullptr, shape, inertia);
    info.m_startWorldTransform.setOrigin(btVector3(-1, 0, 0.1));
    info.m_friction = 0.5;
    return info;
}

// ---- an existing Bullet scene: a floor and a box ---- with, below, the gyros' bodies and emgyro's set; the
// destructor takes them all off the world (the set first: emgyro: before the world and bodies go).
struct Scene {
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher{&config};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
    btStaticPlaneShape floor_shape{btVector3(0, 0, 1), 0};
    btRigidBody floor_body{btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &floor_shape)};
    btBoxShape box_shape{btVector3(0.1, 0.1, 0.1)};
    btRigidBody box{box_info(&box_shape)};
    emg_bullet_built pivoted{}, top{};
    emg_bullet_gyros *gyros = nullptr;

    Scene()
    {
        world.setGravity(btVector3(0, 0, -kG));
        floor_body.setFriction(0.5);
        world.addRigidBody(&floor_body);
        world.addRigidBody(&box);
    }
    ~Scene()
    {
        emg_bullet_gyros_destroy(gyros);
        emg_bullet_destroy_gyro(&world, &top);
        emg_bullet_destroy_gyro(&world, &pivoted);
        world.removeRigidBody(&box);
        world.removeRigidBody(&floor_body);
    }
    Scene(const Scene &) = delete;
    Scene &operator=(const Scene &) = delete;
};

// The two gyros' models: the paper's Lagrange top, and a charged disc standing on its base. 0, or 1 with *err.
int make_models(emg_model *pivoted_model, emg_model *top_model, emg_error *err)
{
    // The pivoted gyro: the paper's Lagrange top about O = (1, 0, 1.5), tilted 0.5 rad, 20 rad/s.
    emg_model_def d = emg_model_def_default();
    d.A = 1.0;
    d.C = 1.3;
    d.mass = 1.0;
    d.com_offset = 0.4;
    d.gravity = kG;
    if (emg_model_init(pivoted_model, &d, err) != EMG_OK) return 1;
    // The free top: a disc 0.2 m in radius standing on its base (O at the base's centre), charged.
    d = emg_model_def_default();
    d.mass = 1.0;
    d.C = 0.02;                // m r^2 / 2 with r = 0.2 m
    d.com_offset = 0.05;       // half its 0.1 m height
    d.A = 0.13 / 12 + 0.0025;  // m (3 r^2 + L^2) / 12 + m z_G^2, L = 0.1 m
    d.gravity = kG;
    d.charge = 0.5;          // C
    d.charge_offset = 0.1;   // m: on the axis at the top face
    d.field_world[2] = 1.0;  // T, vertical
    return emg_model_init(top_model, &d, err) != EMG_OK;
}

// The gyros' bodies, made by emg_bullet_build_gyro: 0, or 1 with *err.
int build_gyros(Scene &s, const emg_model *pivoted_model, const emg_model *top_model, emg_error *err)
{
    emg_bullet_build_def bd = emg_bullet_build_def_default();
    bd.model = pivoted_model;
    const double euler[3] = {0, 0.5, 0}, w[3] = {0, 0, 20};
    if (emg_state_from_euler(&bd.state0, 0, euler, w, err) != EMG_OK) return 1;
    bd.fixed_point_world[0] = 1.0;
    bd.fixed_point_world[2] = 1.5;
    if (emg_bullet_build_gyro(&s.world, &bd, &s.pivoted, err) != EMG_OK) return 1;
    bd = emg_bullet_build_def_default();
    bd.model = top_model;
    const double euler_top[3] = {0, 0.02, 0}, w_top[3] = {0, 0, 60};
    if (emg_state_from_euler(&bd.state0, 0, euler_top, w_top, err) != EMG_OK) return 1;
    bd.fixed = 0;
    bd.fixed_point_world[2] = 0.002;  // the base's centre, just above the floor
    bd.collision_group = btBroadphaseProxy::DefaultFilter;
    bd.collision_mask = btBroadphaseProxy::AllFilter;  // it stands on the floor
    if (emg_bullet_build_gyro(&s.world, &bd, &s.top, err) != EMG_OK) return 1;
    s.top.body->setLinearVelocity(btVector3(0, 0, 0));
    s.top.body->setFriction(0.2);
    return 0;
}

// emgyro: a set for the world, one attach per gyro (and, with `accurate`, the accurate mode): 0, or 1 with *err.
int add_emgyro(Scene &s, const emg_model *pivoted_model, const emg_model *top_model, bool accurate, emg_error *err)
{
    if (emg_bullet_gyros_create(&s.world, nullptr, &s.gyros, err) != EMG_OK) return 1;
    emg_bullet_attach_def ad = emg_bullet_attach_def_default();
    ad.model = pivoted_model;
    ad.body = s.pivoted.body;
    ad.fixed_point_world[0] = 1.0;
    ad.fixed_point_world[2] = 1.5;
    if (emg_bullet_attach(s.gyros, &ad, nullptr, err) != EMG_OK) return 1;
    ad = emg_bullet_attach_def_default();
    ad.model = top_model;
    ad.body = s.top.body;
    ad.fixed = 0;  // free: it spins on the floor
    if (emg_bullet_attach(s.gyros, &ad, nullptr, err) != EMG_OK) return 1;
    // emgyro (optional): the core's RK4 in every substep, contacts kept
    for (int i = 0; accurate && i < 2; ++i)
        if (emg_bullet_accurate_enable(s.gyros, i, nullptr, err) != EMG_OK) return 1;
    return 0;
}

// ---- the ordinary simulation loop ---- with its output; 0, 1 after a failure of emgyro's (in *err), or 2 after
// printing that the energy is not finite.
int simulate(Scene &s, const example_tops_args &args, emg_error *err)
{
    const double h = args.h;
    const double e0 = total_energy(s.world, kG);
    double e_max = e0;
    std::printf("bodies=%d h=%.17g steps=%ld emgyro=%d\n", s.world.getNumCollisionObjects(), h, args.steps,
                args.use_emgyro ? 1 : 0);
    std::printf("energy_initial=%.17g\n", e0);
    std::printf("spin_initial0=%.17g\nspin_initial1=%.17g\n", spin(s.pivoted.body), spin(s.top.body));
    for (long k = 0; k < args.steps; ++k) {
        s.world.stepSimulation(h, 1, h);
        if (args.use_emgyro && emg_bullet_status(s.gyros, err) != EMG_OK) return 1;  // emgyro: after each step
        const double e = total_energy(s.world, kG);
        if (!std::isfinite(e)) {
            std::fprintf(stderr, "bullet_tops: the energy is not finite after step %ld\n", k + 1);
            return 2;
        }
        if (e > e_max) e_max = e;
        if ((k + 1) % 100 == 0)
            std::printf("row t=%.17g energy=%.17g spin0=%.17g spin1=%.17g\n", (k + 1) * h, e, spin(s.pivoted.body),
                        spin(s.top.body));
    }
    const btVector3 p = s.top.body->getCenterOfMassPosition();
    std::printf("energy_max=%.17g\n", e_max);
    std::printf("spin_final0=%.17g\nspin_final1=%.17g\n", spin(s.pivoted.body), spin(s.top.body));
    std::printf("top_final=%.17g,%.17g,%.17g\n", p.x(), p.y(), p.z());
    std::printf("box_final_z=%.17g\n", s.box.getCenterOfMassPosition().z());
    return 0;
}

}  // namespace

int main(int argc, char **argv)
{
    Args args;
    if (!parse_args(argc, argv, &args)) return 1;
    Scene s;
    emg_error err;
    emg_error_clear(&err);
    emg_model pivoted_model, top_model;
    int result = make_models(&pivoted_model, &top_model, &err) || build_gyros(s, &pivoted_model, &top_model, &err);
    if (!result && args.common.use_emgyro) result = add_emgyro(s, &pivoted_model, &top_model, args.accurate, &err);
    if (!result) result = simulate(s, args.common, &err);
    if (result == 1) std::fprintf(stderr, "bullet_tops: %s: %s\n", err.field, err.message);
    return result ? 1 : 0;
}
