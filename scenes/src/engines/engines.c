/* The registry of built-in engines. */
#include <string.h>
#include "emgyro/engine.h"

static const emg_engine *const k_engines[] = {
    &emg_engine_rk4,          &emg_engine_averaged,
#ifdef EMGYRO_HAVE_ODE
    &emg_engine_ode,          &emg_engine_ode_quick,       &emg_engine_ode_accurate, &emg_engine_ode_quick_accurate,
#endif
#ifdef EMGYRO_HAVE_BULLET
    &emg_engine_bullet,       &emg_engine_bullet_accurate,
#endif
#ifdef EMGYRO_HAVE_MUJOCO
    &emg_engine_mujoco_euler, &emg_engine_mujoco_implicit, &emg_engine_mujoco_rk4,
#endif
};

int emg_engine_count(void) { return (int)(sizeof k_engines / sizeof k_engines[0]); }

const emg_engine *emg_engine_at(int i)
{
    if (i < 0 || i >= emg_engine_count()) return NULL;
    return k_engines[i];
}

const emg_engine *emg_engine_find(const char *name)
{
    if (!name) return NULL;
    for (int i = 0; i < emg_engine_count(); ++i)
        if (strcmp(k_engines[i]->name, name) == 0) return k_engines[i];
    return NULL;
}
