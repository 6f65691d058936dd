/* The MuJoCo adapter (emgyro/mujoco.h): the sets, the mjcb_passive
 * dispatcher, attach and read (the body checks: check.c; MJCF: build.c). */
#include <float.h>
#include <math.h>
#include <sched.h>
#include <setjmp.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "emgyro/emgyro.h"
#include "emgyro/mujoco.h"
#include "internal.h"

/* The adapter hands MuJoCo's arrays to the core as double: refuse a
 * single-precision MuJoCo at compile time. */
_Static_assert(sizeof(mjtNum) == sizeof(double), "emgyro's MuJoCo adapter needs mjtNum = double (mjUSEDOUBLE)");

/* ---- the dispatcher ------------------------------------------------------ */

/* The list of live sets the dispatcher reads, replaced whole (never
 * changed in place) by create and destroy under the writers' lock and
 * published by an atomic exchange; NULL when no set lives. */
typedef struct set_list {
    int count;
    emg_mujoco_gyros *sets[]; /* count sets, in creation order */
} set_list;

static _Atomic(set_list *) g_list;
/* The dispatcher's readers by parity: an evaluation counts itself in
 * g_readers[g_epoch & 1] before it loads g_list and leaves after its last
 * use of the list; a writer frees a replaced list only after both parities
 * have drained once each (wait_for_readers). */
static atomic_uint g_epoch;
static atomic_long g_readers[2];
static _Atomic(mjfGeneric) g_previous; /* mjcb_passive before the first set */
static int g_installed;                /* 1 while the dispatcher is installed (lock held to change it) */

/* 1 if x is finite (|x| <= DBL_MAX is false for an infinity and a NaN),
 * without a branch: the checks of a state are combined with &. */
static inline int finite1(double x) { return fabs(x) <= DBL_MAX; }

/* The state about O of ball-jointed gyro g from qpos/qvel (quaternion
 * normalized). Returns 0 if not finite. */
static inline int ball_state(const mj_gyro *g, const mjData *d, emg_state *st)
{
    const mjtNum *qp = d->qpos + g->qpos_adr, *qv = d->qvel + g->dof_adr;
    if (!(finite1(qp[0]) & finite1(qp[1]) & finite1(qp[2]) & finite1(qp[3]) & finite1(qv[0]) & finite1(qv[1]) &
          finite1(qv[2])))
        return 0;
    st->t = d->time;
    for (int k = 0; k < 3; ++k) st->w_body[k] = qv[k];
    if (g->body_quat_identity) {
        for (int k = 0; k < 4; ++k) st->q[k] = qp[k];
    } else {
        double q_joint[4] = {qp[0], qp[1], qp[2], qp[3]};
        emg_quat_mul(g->body_quat, q_joint, st->q);
    }
    return emg_quat_normalize(st->q) > 0.0;
}

/* The state about O of gyro g from qpos/qvel (quaternion normalized).
 * Free joint: also the origin's position and velocity. Returns 0 if not finite. */
static int gyro_state(const mj_gyro *g, const mjData *d, emg_state *st, double pos[3], double vel[3])
{
    if (!g->free) return ball_state(g, d, st);
    const mjtNum *qp = d->qpos + g->qpos_adr, *qv = d->qvel + g->dof_adr;
    int ok = 1;
    for (int k = 0; k < 7; ++k) ok &= finite1(qp[k]);
    for (int k = 0; k < 6; ++k) ok &= finite1(qv[k]);
    if (!ok) return 0;
    st->t = d->time;
    for (int k = 0; k < 3; ++k) {
        pos[k] = qp[k];
        vel[k] = qv[k];
        st->w_body[k] = qv[3 + k];
    }
    for (int k = 0; k < 4; ++k) st->q[k] = qp[3 + k];
    return emg_quat_normalize(st->q) > 0.0;
}

/* The generalized force of gyro g at state st (see
 * emg_mujoco_generalized_force): ball 3 values, free 6. */
static void gyro_force(const mj_gyro *g, const emg_state *st, const double vel[3], unsigned terms, double qfrc[6])
{
    const emg_model *md = &g->model;
    if (!g->weight_force) terms &= ~(unsigned)EMG_TERM_GRAVITY;
    for (int k = 0; k < 6; ++k) qfrc[k] = 0.0;
    if (!g->free) {
        emg_torque_terms(md, st, terms, qfrc);
        return;
    }
    /* free joint: the force on O [world] and the torque about O [body] */
    double *f_world = qfrc, *tau = qfrc + 3;
    emg_torque_terms(md, st, terms & (EMG_TERM_DISSIPATIVE | EMG_TERM_PERTURB), tau);
    if ((terms & EMG_TERM_NEWTONIAN) && md->N != 0.0) {
        double c[3];
        emg_quat_rotate_inv(st->q, md->newtonian_dir_world, c);
        double a = g->newton_coeff * c[2];
        tau[0] += a * c[1];
        tau[1] -= a * c[0];
    }
    if ((terms & EMG_TERM_LORENTZ) && md->def.charge != 0.0) {
        double l = md->def.charge_offset, v_body[3], b_body[3], f_body[3], f_w[3];
        emg_quat_rotate_inv(st->q, vel, v_body);
        emg_quat_rotate_inv(st->q, md->field_world, b_body);
        /* velocity of the charge at (0, 0, l): v_O + w x r */
        double vq[3] = {v_body[0] + st->w_body[1] * l, v_body[1] - st->w_body[0] * l, v_body[2]};
        emg_vec3_cross(vq, b_body, f_body);
        for (int k = 0; k < 3; ++k) f_body[k] *= md->def.charge;
        tau[0] += -l * f_body[1];
        tau[1] += l * f_body[0];
        emg_quat_rotate(st->q, f_body, f_w);
        for (int k = 0; k < 3; ++k) f_world[k] += f_w[k];
    }
    if ((terms & EMG_TERM_GRAVITY) && md->def.gravity != 0.0) {
        double w_world[3] = {0.0, 0.0, -md->def.mass * md->def.gravity}, w_body[3];
        emg_quat_rotate_inv(st->q, w_world, w_body);
        double zg = md->def.com_offset;
        tau[0] += -zg * w_body[1];
        tau[1] += zg * w_body[0];
        f_world[2] += w_world[2];
    }
}

/* Add the forces of every gyro of `set` to d->qfrc_passive (one
 * evaluation). A ball joint's torque goes from the core straight to its
 * three dofs; g->terms already leaves the weight out unless the gyro adds
 * it (attach), so the ball case needs no gyro_force. */
static void set_apply(emg_mujoco_gyros *set, mjData *d)
{
    set->evaluations += 1;
    if (d->time < set->eval_time && isnan(set->reset_time)) set->reset_time = set->eval_time;
    set->eval_time = d->time;
    const mj_gyro *g = set->gyros;
    for (int i = 0; i < set->count; ++i, ++g) {
        if (!g->terms) continue;
        emg_state st;
        double pos[3], vel[3], qfrc[6];
        mjtNum *out = d->qfrc_passive + g->dof_adr;
        if (!g->free && ball_state(g, d, &st)) {
            emg_torque_terms(&g->model, &st, g->terms, qfrc);
            out[0] += qfrc[0];
            out[1] += qfrc[1];
            out[2] += qfrc[2];
        } else if (g->free && gyro_state(g, d, &st, pos, vel)) {
            gyro_force(g, &st, vel, g->terms, qfrc);
            for (int k = 0; k < 6; ++k) out[k] += qfrc[k];
        } else if (set->pending.status == EMG_OK) {
            emg_fail(&set->pending, EMG_ERR_NONFINITE, "gyros",
                     "emgyro MuJoCo dispatcher: gyro %d (body %d) has a non-finite qpos or qvel at t = %.17g s; "
                     "its forces were not added",
                     i, g->body_id, d->time);
        }
    }
    if (set->body_count) mj_priv_bodies_apply(set, d);
}

/* The one mjcb_passive of the process while a set exists. */
static void dispatch(const mjModel *m, mjData *d)
{
    mjfGeneric previous = atomic_load_explicit(&g_previous, memory_order_acquire);
    if (previous) previous(m, d);
    unsigned parity = atomic_load(&g_epoch) & 1u;
    atomic_fetch_add(&g_readers[parity], 1);
    const set_list *list = atomic_load(&g_list);
    for (int i = 0; list && i < list->count; ++i) {
        emg_mujoco_gyros *s = list->sets[i];
        if (s->d == d && s->m == m) set_apply(s, d);
    }
    atomic_fetch_sub(&g_readers[parity], 1);
}

/* Wait until no evaluation can still hold a list replaced before this call
 * (lock held): flip the parity and wait for the old one to drain, twice, so
 * that a reader which read the parity before an earlier flip is waited for
 * too. Bounded by the evaluations running now, not by new ones. */
static void wait_for_readers(void)
{
    for (int phase = 0; phase < 2; ++phase) {
        unsigned old = atomic_fetch_add(&g_epoch, 1u) & 1u;
        while (atomic_load(&g_readers[old]) != 0) sched_yield();
    }
}

/* Publish `next` as the list (lock held), then free the one it replaces
 * once no evaluation can hold it. */
static void publish(set_list *next)
{
    set_list *old = atomic_exchange(&g_list, next);
    wait_for_readers();
    free(old);
}

/* ---- MuJoCo's messages (emg_mujoco_messages_capture) ------------------- */

static emg_status check_with_message(emg_mujoco_gyros *set, const char *mujoco_message, emg_error *err);

/* This thread's trap while emg_mujoco_step runs mj_step: where MuJoCo's
 * error jumps to, and the warning the step met (for its error message). */
typedef struct mj_trap {
    jmp_buf env;
    char error[512];   /* mju_error's text, when it jumped */
    char warning[512]; /* the last mju_warning's text in the step ("" if none) */
} mj_trap;

static _Thread_local mj_trap *t_trap; /* NULL outside emg_mujoco_step */
static void (*g_previous_warning)(const char *);
static void (*g_previous_error)(const char *);
static void (*g_fatal)(const char *);
static int g_capturing;

/* mju_user_warning: the previous handler first; then into the running
 * step's trap (its error names it), or on stderr outside a step. */
static void capture_warning(const char *message)
{
    if (g_previous_warning) g_previous_warning(message);
    if (t_trap) {
        if (t_trap->warning[0]) fprintf(stderr, "emgyro: MuJoCo warning: %s\n", t_trap->warning);
        snprintf(t_trap->warning, sizeof t_trap->warning, "%s", message);
        return;
    }
    fprintf(stderr, "emgyro: MuJoCo warning: %s\n", message);
}

/* mju_user_error: never returns. In emg_mujoco_step: back to it (the step
 * fails with the message); elsewhere the previous handler, then the
 * program's fatal function (or stderr and exit status 1). */
static void capture_error(const char *message)
{
    mj_trap *trap = t_trap;
    if (trap) {
        t_trap = NULL;
        snprintf(trap->error, sizeof trap->error, "%s", message);
        longjmp(trap->env, 1);
    }
    if (g_previous_error) g_previous_error(message);
    if (g_fatal) g_fatal(message);
    fprintf(stderr, "emgyro: MuJoCo error: %s\n", message);
    exit(1);
}

void emg_mujoco_messages_capture(void (*fatal)(const char *message))
{
    g_fatal = fatal;
    if (g_capturing) return;
    g_previous_warning = mju_user_warning;
    g_previous_error = mju_user_error;
    mju_user_warning = capture_warning;
    mju_user_error = capture_error;
    g_capturing = 1;
}

emg_status emg_mujoco_step(emg_mujoco_gyros *set, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_mujoco_step: the set is NULL");
    if (set->broken)
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "mujoco",
                        "emg_mujoco_step: an earlier MuJoCo error left this set's mjData unusable");
    /* static: its address stays valid across the jump; one per thread */
    static _Thread_local mj_trap trap;
    trap.error[0] = '\0';
    trap.warning[0] = '\0';
    if (setjmp(trap.env) != 0) {
        t_trap = NULL;
        set->broken = 1;
        return emg_fail(err, EMG_ERR_UNSUPPORTED, "mujoco",
                        "MuJoCo error in mj_step at t = %.17g s: %s (the mjData is unusable)", set->d->time,
                        trap.error);
    }
    double t0 = set->d->time;
    t_trap = &trap;
    mj_step(set->m, set->d);
    t_trap = NULL;
    const mjWarningStat *w = set->d->warning;
    if (isnan(set->reset_time) && (w[mjWARN_BADQACC].number || w[mjWARN_BADQVEL].number || w[mjWARN_BADQPOS].number))
        set->reset_time = t0;
    emg_status st = check_with_message(set, trap.warning, err);
    if (st == EMG_OK && trap.warning[0]) fprintf(stderr, "emgyro: MuJoCo warning: %s\n", trap.warning);
    return st;
}

/* ---- sets ---------------------------------------------------------------- */

emg_mujoco_attach_def emg_mujoco_attach_def_default(void)
{
    emg_mujoco_attach_def def;
    memset(&def, 0, sizeof def);
    def.body_id = -1;
    def.weight = EMG_MUJOCO_WEIGHT_MODEL_GRAVITY;
    return def;
}

emg_status emg_mujoco_check_build(emg_error *err)
{
    if (mj_version() != mjVERSION_HEADER)
        return emg_fail(
            err, EMG_ERR_UNSUPPORTED, "mujoco",
            "emgyro MuJoCo adapter: the MuJoCo library is version %d but its header is %d (they must match)",
            mj_version(), mjVERSION_HEADER);
    return EMG_OK;
}

emg_status emg_mujoco_gyros_create(const mjModel *m, mjData *d, emg_mujoco_gyros **set_out, emg_error *err)
{
    if (set_out) *set_out = NULL;
    if (!m) return emg_fail(err, EMG_ERR_INVALID, "m", "emg_mujoco_gyros_create: the mjModel is NULL");
    if (!d) return emg_fail(err, EMG_ERR_INVALID, "d", "emg_mujoco_gyros_create: the mjData is NULL");
    if (!set_out) return emg_fail(err, EMG_ERR_INVALID, "set_out", "emg_mujoco_gyros_create: set_out is NULL");
    emg_status st = emg_mujoco_check_build(err);
    if (st != EMG_OK) return st;
    emg_mujoco_gyros *set = calloc(1, sizeof *set);
    if (!set) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_mujoco_gyros_create: out of memory");
    set->m = m;
    set->d = d;
    set->eval_time = d->time;
    set->reset_time = NAN;
    set->fastest = -1;
    mj_priv_lock();
    const set_list *list = atomic_load(&g_list);
    int count = list ? list->count : 0;
    set_list *next = malloc(sizeof *next + (size_t)(count + 1) * sizeof(emg_mujoco_gyros *));
    if (!next) {
        mj_priv_unlock();
        free(set);
        return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_mujoco_gyros_create: out of memory for the list of %d sets",
                        count + 1);
    }
    next->count = count + 1;
    for (int i = 0; i < count; ++i) next->sets[i] = list->sets[i];
    next->sets[count] = set;
    if (!g_installed) {
        atomic_store_explicit(&g_previous, mjcb_passive, memory_order_release);
        mjcb_passive = dispatch;
        g_installed = 1;
    }
    publish(next);
    mj_priv_unlock();
    *set_out = set;
    return EMG_OK;
}

void emg_mujoco_gyros_destroy(emg_mujoco_gyros *set)
{
    if (!set) return;
    mj_priv_lock();
    const set_list *list = atomic_load(&g_list);
    int count = list ? list->count : 0, kept = 0;
    /* a list one shorter (NULL when it empties); without memory for it the
     * set stays listed with no gyros (nothing to add) and its record is
     * kept: a small leak rather than an evaluation reading freed memory */
    set_list *next = count > 1 ? malloc(sizeof *next + (size_t)(count - 1) * sizeof(emg_mujoco_gyros *)) : NULL;
    for (int i = 0; i < set->count; ++i) mj_priv_registry_remove(set->d, set->gyros[i].body_id);
    for (int i = 0; i < set->body_count; ++i) mj_priv_registry_remove(set->d, set->bodies[i].body_id);
    if (count > 1 && !next) {
        set->count = 0;
        set->body_count = 0;
        mj_priv_unlock();
        return;
    }
    for (int i = 0; next && i < count; ++i)
        if (list->sets[i] != set) next->sets[kept++] = list->sets[i];
    if (next) next->count = kept;
    publish(next);
    if (!next && g_installed) {
        if (mjcb_passive == dispatch) mjcb_passive = atomic_load(&g_previous);
        atomic_store(&g_previous, NULL);
        g_installed = 0;
    }
    mj_priv_unlock();
    free(set->gyros);
    free(set->bodies);
    free(set);
}

int emg_mujoco_gyro_count(const emg_mujoco_gyros *set) { return set ? set->count : 0; }

int emg_mujoco_body(const emg_mujoco_gyros *set, int index)
{
    return set && index >= 0 && index < set->count ? set->gyros[index].body_id : -1;
}

long emg_mujoco_evaluations(const emg_mujoco_gyros *set) { return set ? set->evaluations : 0; }

/* MuJoCo's checks that reset an mjData (mj_checkPos, mj_checkVel,
 * mj_checkAcc), with the name the check's error gives each. */
static const struct {
    int warning;
    const char *what;
} k_resets[] = {{mjWARN_BADQACC, "qacc"}, {mjWARN_BADQVEL, "qvel"}, {mjWARN_BADQPOS, "qpos"}};

/* Above this step-size ratio h Q B l^2 / A [rad per step] the Lorentz
 * term turns w_body too far in one step for MuJoCo's integrators, which
 * take the passive force as constant over the step: Euler and implicit
 * multiply the transverse |w| by about sqrt(1 + (h rate)^2) a step (12 % at
 * 0.5), RK4 is unstable above 2.8 and far from its order well before. */
#define LORENTZ_STEP_RATIO_MAX 0.5

/* Note the step-size ratio of the set's fastest Lorentz term at the
 * model's current opt.timestep (emg_mujoco_warning). */
static void note_step_ratio(emg_mujoco_gyros *set)
{
    if (set->fastest < 0) return;
    double h = set->m->opt.timestep, rate = set->gyros[set->fastest].lorentz_rate, ratio = h * rate;
    if (!(ratio > LORENTZ_STEP_RATIO_MAX) || !(ratio > set->worst_ratio)) return;
    set->worst_ratio = ratio;
    snprintf(set->warning, sizeof set->warning,
             "mujoco: gyro %d's Lorentz term turns its body-frame angular velocity at Q B l^2 / A = %.3g rad/s: "
             "%.3g rad per step of h = %.3g s, more than %g, where MuJoCo's integrators are unstable (a blow-up or "
             "a reset by MuJoCo may follow); use h < %.3g s",
             set->fastest, rate, ratio, h, LORENTZ_STEP_RATIO_MAX, LORENTZ_STEP_RATIO_MAX / rate);
}

const char *emg_mujoco_warning(const emg_mujoco_gyros *set) { return set && set->warning[0] ? set->warning : NULL; }

static emg_status check_with_message(emg_mujoco_gyros *set, const char *mujoco_message, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_mujoco_check: the set is NULL");
    note_step_ratio(set);
    mjData *d = set->d;
    for (size_t i = 0; i < sizeof k_resets / sizeof k_resets[0]; ++i) {
        mjWarningStat *w = &d->warning[k_resets[i].warning];
        if (!w->number) continue;
        char when[64];
        if (isnan(set->reset_time)) snprintf(when, sizeof when, "before t = %.17g s", d->time);
        else snprintf(when, sizeof when, "at t = %.17g s", set->reset_time);
        int dof = w->lastinfo;
        /* consumed: the next reset counts (and MuJoCo warns) again */
        for (size_t k = 0; k < sizeof k_resets / sizeof k_resets[0]; ++k) d->warning[k_resets[k].warning].number = 0;
        set->reset_time = NAN;
        emg_error_clear(&set->pending);
        return emg_fail(err, EMG_ERR_NONFINITE, "mujoco",
                        "MuJoCo reset the simulation (bad %s at DOF %d %s; the step is too large or a force too "
                        "stiff)%s%s",
                        k_resets[i].what, dof, when, mujoco_message && mujoco_message[0] ? ": MuJoCo: " : "",
                        mujoco_message ? mujoco_message : "");
    }
    set->reset_time = NAN; /* time went back without a reset by MuJoCo: the program's own mj_resetData */
    if (set->pending.status == EMG_OK) return EMG_OK;
    if (err) *err = set->pending;
    emg_status st = set->pending.status;
    emg_error_clear(&set->pending);
    return st;
}

emg_status emg_mujoco_check(emg_mujoco_gyros *set, emg_error *err) { return check_with_message(set, NULL, err); }

emg_status emg_mujoco_attach(emg_mujoco_gyros *set, const emg_mujoco_attach_def *def, int *index_out, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "emg_mujoco_attach: the set is NULL");
    if (!def) return emg_fail(err, EMG_ERR_INVALID, "def", "emg_mujoco_attach: the attach definition is NULL");
    if (!def->model) return emg_fail(err, EMG_ERR_INVALID, "model", "emg_mujoco_attach: the model is NULL");
    emg_status st = emg_mujoco_validate_model(def->model, "emg_mujoco_attach", "model.", err);
    if (st != EMG_OK) return st;
    const mjModel *m = set->m;
    int b = def->body_id;
    if (b < 1 || b >= m->nbody)
        return emg_fail(err, EMG_ERR_INVALID, "body_id", "emg_mujoco_attach: body_id = %d is out of range [1, %d)", b,
                        m->nbody);
    mj_priv_lock();
    st = mj_priv_body_taken(set, b, "emg_mujoco_attach", err);
    mj_priv_unlock();
    if (st != EMG_OK) return st;
    st = mj_priv_check_body(m, b, def->model, def->weight, err);
    if (st != EMG_OK) return st;
    if (set->count == set->capacity) {
        int cap = set->capacity ? 2 * set->capacity : 4;
        mj_gyro *grown = realloc(set->gyros, (size_t)cap * sizeof *grown);
        if (!grown) return emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_mujoco_attach: out of memory for %d gyros", cap);
        set->gyros = grown;
        set->capacity = cap;
    }
    mj_priv_lock();
    st = mj_priv_body_taken(set, b, "emg_mujoco_attach", err);
    if (st == EMG_OK && !mj_priv_registry_insert(set->d, b, set, set->count))
        st = emg_fail(err, EMG_ERR_NOMEM, NULL, "emg_mujoco_attach: out of memory for the table of attached bodies");
    mj_priv_unlock();
    if (st != EMG_OK) return st;
    mj_gyro *g = &set->gyros[set->count];
    memset(g, 0, sizeof *g);
    g->model = *def->model;
    g->body_id = b;
    int j = m->body_jntadr[b];
    g->free = m->jnt_type[j] == mjJNT_FREE;
    g->qpos_adr = m->jnt_qposadr[j];
    g->dof_adr = m->jnt_dofadr[j];
    const mjtNum *bq = m->body_quat + 4 * b;
    for (int k = 0; k < 4; ++k) g->body_quat[k] = bq[k];
    emg_quat_normalize(g->body_quat);
    g->body_quat_identity = g->body_quat[0] == 1.0 && g->body_quat[1] == 0.0 && g->body_quat[2] == 0.0 &&
        g->body_quat[3] == 0.0;
    for (int k = 0; k < 3; ++k) g->point_o_world[k] = m->body_pos[3 * b + k];
    g->weight_force = def->weight == EMG_MUJOCO_WEIGHT_FORCE;
    const emg_model *md = &g->model;
    double a_cm = md->def.A - md->def.mass * md->def.com_offset * md->def.com_offset;
    g->newton_coeff = md->N * (md->def.C - a_cm);
    unsigned terms = 0;
    if (md->N != 0.0) terms |= EMG_TERM_NEWTONIAN;
    if (md->def.charge != 0.0) terms |= EMG_TERM_LORENTZ;
    if (md->def.I1 != 0.0 || md->def.I3 != 0.0 || md->def.tau3 != 0.0) terms |= EMG_TERM_DISSIPATIVE;
    if (md->def.perturb) terms |= EMG_TERM_PERTURB;
    if (g->weight_force && md->def.gravity != 0.0 && md->def.mass != 0.0) terms |= EMG_TERM_GRAVITY;
    g->terms = terms;
    double b_norm = sqrt(md->field_world[0] * md->field_world[0] + md->field_world[1] * md->field_world[1] +
                         md->field_world[2] * md->field_world[2]);
    double l = md->def.charge_offset, inertia = g->free ? a_cm : md->def.A;
    g->lorentz_rate = fabs(md->def.charge) * b_norm * l * l / inertia;
    if (set->fastest < 0 || g->lorentz_rate > set->gyros[set->fastest].lorentz_rate) set->fastest = set->count;
    if (index_out) *index_out = set->count;
    set->count += 1;
    return EMG_OK;
}

static emg_status bad_index(const emg_mujoco_gyros *set, int index, const char *fn, emg_error *err)
{
    if (!set) return emg_fail(err, EMG_ERR_INVALID, "set", "%s: the set is NULL", fn);
    return emg_fail(err, EMG_ERR_INVALID, "index", "%s: gyro index %d is out of range [0, %d)", fn, index, set->count);
}

emg_status emg_mujoco_read(const emg_mujoco_gyros *set, int index, emg_mujoco_reading *out, emg_error *err)
{
    if (!set || index < 0 || index >= set->count) return bad_index(set, index, "emg_mujoco_read", err);
    if (!out) return emg_fail(err, EMG_ERR_INVALID, "out", "emg_mujoco_read: out is NULL");
    const mj_gyro *g = &set->gyros[index];
    emg_state st;
    double pos[3], vel[3];
    if (!gyro_state(g, set->d, &st, pos, vel))
        return emg_fail(err, EMG_ERR_NONFINITE, "gyros",
                        "emg_mujoco_read: gyro %d (body %d) has a non-finite qpos or "
                        "qvel at t = %.17g s",
                        index, g->body_id, set->d->time);
    out->state = st;
    emg_euler_from_quat(st.q, out->euler);
    emg_invariants_eval(&g->model, &st, &out->invariants);
    for (int k = 0; k < 3; ++k) out->point_o_world[k] = g->free ? pos[k] : g->point_o_world[k];
    out->free = g->free;
    return EMG_OK;
}

emg_status emg_mujoco_generalized_force(const emg_mujoco_gyros *set, int index, unsigned terms, double qfrc[6],
                                        emg_error *err)
{
    if (!set || index < 0 || index >= set->count) return bad_index(set, index, "emg_mujoco_generalized_force", err);
    const mj_gyro *g = &set->gyros[index];
    emg_state st;
    double pos[3], vel[3] = {0.0, 0.0, 0.0};
    if (!gyro_state(g, set->d, &st, pos, vel))
        return emg_fail(err, EMG_ERR_NONFINITE, "gyros",
                        "emg_mujoco_generalized_force: gyro %d has a non-finite qpos "
                        "or qvel at t = %.17g s",
                        index, set->d->time);
    gyro_force(g, &st, vel, terms, qfrc);
    return EMG_OK;
}
