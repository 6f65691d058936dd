// Engine "bullet": every gyro of the scene as a btRigidBody held at its
// fixed point by a btPoint2PointConstraint in one btDiscreteDynamicsWorld
// (double precision), with the core's forces applied once per internal
// substep by the Bullet adapter (emgyro/bullet.h). One stepSimulation of
// exactly one internal substep h per engine step.
// "bullet-accurate": the same with every gyro in the adapter's accurate mode
// (emg_bullet_accurate_enable with the default settings; the post-tick
// callback corrects each substep; docs/accurate-mode.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <new>
#include <vector>

#include "emgyro/bullet.h"
#include "emgyro/engine.h"

namespace {

struct BulletInstance {
    std::unique_ptr<btDefaultCollisionConfiguration> config;
    std::unique_ptr<btCollisionDispatcher> dispatcher;
    std::unique_ptr<btDbvtBroadphase> broadphase;
    std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
    std::unique_ptr<btDiscreteDynamicsWorld> world;
    emg_bullet_gyros *gyros = nullptr;
    std::vector<emg_bullet_built> built;
    std::vector<int> index;
    emg_engine_stats stats{};

    ~BulletInstance()
    {
        emg_bullet_gyros_destroy(gyros);
        for (emg_bullet_built &b : built) emg_bullet_destroy_gyro(world.get(), &b);
    }
};

void bullet_destroy(void *instance) { delete static_cast<BulletInstance *>(instance); }

emg_status create_common(const emg_scene *scene, bool accurate, void **instance_out, emg_error *err)
{
    *instance_out = nullptr;
    if (!scene || scene->gyro_count < 1 || !scene->gyros)
        return emg_fail(err, EMG_ERR_INVALID, "gyros", "%s: the scene has no gyros (need at least 1)",
                        accurate ? "bullet-accurate" : "bullet");
    BulletInstance *self = new (std::nothrow) BulletInstance;
    if (!self) return emg_fail(err, EMG_ERR_NOMEM, nullptr, "bullet: out of memory");
    try {
        self->config = std::make_unique<btDefaultCollisionConfiguration>();
        self->dispatcher = std::make_unique<btCollisionDispatcher>(self->config.get());
        self->broadphase = std::make_unique<btDbvtBroadphase>();
        self->solver = std::make_unique<btSequentialImpulseConstraintSolver>();
        self->world = std::make_unique<btDiscreteDynamicsWorld>(self->dispatcher.get(), self->broadphase.get(),
                                                                self->solver.get(), self->config.get());
        self->built.reserve(static_cast<size_t>(scene->gyro_count));
        self->index.reserve(static_cast<size_t>(scene->gyro_count));
    } catch (const std::bad_alloc &) {
        bullet_destroy(self);
        return emg_fail(err, EMG_ERR_NOMEM, nullptr, "bullet: out of memory for %d gyros", scene->gyro_count);
    }
    // Bullet's default solver settings (10 iterations, ERP 0.2 for joints
    // that do not set their own): on the scenes' gyros 50 iterations change
    // the error against RK4 only at the 1e-12 level.
    // The world's gravity is gyro 0's; a gyro with another g gets its own.
    const double g0 = scene->gyros[0].model.def.gravity;
    self->world->setGravity(btVector3(0, 0, -g0));

    emg_status st = emg_bullet_gyros_create(self->world.get(), nullptr, &self->gyros, err);
    if (st != EMG_OK) {
        bullet_destroy(self);
        return st;
    }
    for (int i = 0; i < scene->gyro_count; ++i) {
        const emg_scene_gyro &sg = scene->gyros[i];
        emg_bullet_build_def bd = emg_bullet_build_def_default();
        bd.model = &sg.model;
        bd.state0 = sg.state0;
        for (int k = 0; k < 3; ++k) bd.fixed_point_world[k] = sg.fixed_point[k];
        emg_bullet_built built{};
        st = emg_bullet_build_gyro(self->world.get(), &bd, &built, err);
        if (st != EMG_OK) {
            emg_error_prefix(err, st, nullptr, "bullet: gyro %d: ", i);
            bullet_destroy(self);
            return st;
        }
        self->built.push_back(built);
        emg_bullet_attach_def ad = emg_bullet_attach_def_default();
        ad.model = &sg.model;
        ad.body = built.body;
        for (int k = 0; k < 3; ++k) ad.fixed_point_world[k] = sg.fixed_point[k];
        ad.weight = sg.model.def.gravity == g0 ? EMG_BULLET_WEIGHT_WORLD_GRAVITY : EMG_BULLET_WEIGHT_BODY_GRAVITY;
        int index = -1;
        st = emg_bullet_attach(self->gyros, &ad, &index, err);
        if (st == EMG_OK && accurate) st = emg_bullet_accurate_enable(self->gyros, index, nullptr, err);
        if (st != EMG_OK) {
            emg_error_prefix(err, st, nullptr, "bullet: gyro %d: ", i);
            bullet_destroy(self);
            return st;
        }
        self->index.push_back(index);
    }
    *instance_out = self;
    return EMG_OK;
}

emg_status bullet_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return create_common(scene, false, instance_out, err);
}

emg_status bullet_accurate_create(const emg_scene *scene, void **instance_out, emg_error *err)
{
    return create_common(scene, true, instance_out, err);
}

emg_status bullet_step(void *instance, double h, emg_error *err)
{
    BulletInstance *self = static_cast<BulletInstance *>(instance);
    if (!(h > 0) || !std::isfinite(h) || h < 1e-12)
        return emg_fail(err, EMG_ERR_INVALID, "h", "bullet: step h = %g s must be finite and >= 1e-12 s", h);
    // One internal substep of exactly h (fixed step h, at most one substep).
    const int substeps = self->world->stepSimulation(h, 1, h);
    if (substeps != 1)
        return emg_fail(err, EMG_ERR_INVALID, "h", "bullet: stepSimulation(%.17g, 1, %.17g) took %d substeps, not 1", h,
                        h, substeps);
    self->stats.steps += 1;
    self->stats.torque_evals += static_cast<long>(self->index.size());
    return emg_bullet_status(self->gyros, err);
}

emg_status bullet_read(void *instance, int gyro, emg_state *state_out, emg_error *err)
{
    BulletInstance *self = static_cast<BulletInstance *>(instance);
    if (gyro < 0 || gyro >= static_cast<int>(self->index.size()))
        return emg_fail(err, EMG_ERR_INVALID, "gyro", "bullet: gyro index %d is out of range [0, %d)", gyro,
                        static_cast<int>(self->index.size()));
    emg_bullet_reading r;
    emg_status st = emg_bullet_read(self->gyros, self->index[static_cast<size_t>(gyro)], &r, err);
    if (st != EMG_OK) return st;
    *state_out = r.state;
    return EMG_OK;
}

void bullet_stats(void *instance, emg_engine_stats *stats_out)
{
    *stats_out = static_cast<BulletInstance *>(instance)->stats;
}

const char *bullet_warning(void *instance)
{
    return emg_bullet_warning(static_cast<BulletInstance *>(instance)->gyros);
}

/* A Bullet engine's descriptor, field by field (C++17 has no designated
 * initializers): its name, description, create and relative cost, the
 * rest shared. constexpr, so the descriptors are constant-initialized. */
constexpr emg_engine bullet_engine(const char *name, const char *description,
                                   emg_status (*create)(const emg_scene *, void **, emg_error *),
                                   double relative_cost) noexcept
{
    emg_engine engine{};
    engine.name = name;
    engine.description = description;
    engine.create = create;
    engine.step = bullet_step;
    engine.read = bullet_read;
    engine.stats = bullet_stats;
    engine.warning = bullet_warning;
    engine.destroy = bullet_destroy;
    engine.thread_begin = nullptr;
    engine.thread_end = nullptr;
    engine.one_at_a_time = 0;
    engine.relative_cost = relative_cost;
    engine.setup_work = nullptr;
    return engine;
}

}  // namespace

extern "C" const emg_engine emg_engine_bullet = bullet_engine(
    "bullet", "Bullet 3 btDiscreteDynamicsWorld (double), point constraint at O, implicit gyroscopic term, first order",
    bullet_create, 15.0);

extern "C" const emg_engine emg_engine_bullet_accurate = bullet_engine(
    "bullet-accurate",
    "Bullet 3 with emgyro's accurate mode: each internal substep corrected to the core's RK4 with substeps",
    bullet_accurate_create, 19.1);
