/* Sets created and destroyed in one thread while another thread steps its
 * own mjData (docs/mujoco.md, "Thread-safety"): the stepping thread's
 * forces and state are, at every step, bit for bit those of the same run
 * alone (a sequence computed first, single-threaded). The main thread
 * creates, fills and destroys sets on other mjData until the stepping
 * thread is done (each step waits for one more of them, so they overlap
 * all along): the loop ends on that event, bounded by counts, never by
 * time. Run under the sanitizer builds too (ThreadSanitizer finds the race
 * of a plain list). */
#include <pthread.h>
#include <stdatomic.h>
#include "mj_fixture.h"

enum { STEPS = 4000 };

/* qfrc_passive (3 dofs) and qvel after each step of the stepping run. */
typedef struct trace {
    double qfrc[STEPS][3];
    double qvel[STEPS][3];
} trace;

typedef struct one {
    mjModel *m;
    mjData *d;
    emg_mujoco_gyros *set;
} one;

static emg_scene g_scene;

static void one_make(one *o)
{
    emg_mujoco_build_gyro bg;
    memset(&bg, 0, sizeof bg);
    bg.model = &g_scene.gyros[0].model;
    bg.state0 = g_scene.gyros[0].state0;
    bg.fixed = 1;
    emg_mujoco_build_def bd = emg_mujoco_build_def_default();
    bd.gyros = &bg;
    bd.gyro_count = 1;
    int body = 0;
    emg_error err;
    if (emg_mujoco_build(&bd, &o->m, &o->d, &body, &err) != EMG_OK) fail_msg("build: %s", err.message);
    assert_int_equal(emg_mujoco_gyros_create(o->m, o->d, &o->set, NULL), EMG_OK);
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &g_scene.gyros[0].model;
    ad.body_id = body;
    assert_int_equal(emg_mujoco_attach(o->set, &ad, NULL, NULL), EMG_OK);
}

static void one_free(one *o)
{
    emg_mujoco_gyros_destroy(o->set);
    mj_deleteData(o->d);
    mj_deleteModel(o->m);
}

/* With `cycles` not NULL, step k waits until the other thread has made k
 * creations or destructions, so that the two overlap all along. */
static void run_steps(one *o, trace *t, atomic_long *cycles)
{
    for (int k = 0; k < STEPS; ++k) {
        while (cycles && atomic_load(cycles) < k) {
        }
        mj_step(o->m, o->d);
        for (int i = 0; i < 3; ++i) {
            t->qfrc[k][i] = o->d->qfrc_passive[i];
            t->qvel[k][i] = o->d->qvel[i];
        }
    }
}

typedef struct stepper {
    one o;
    trace *t;
    atomic_long cycles; /* the main thread's creations and destructions so far */
    atomic_int done;
} stepper;

static void *stepper_main(void *arg)
{
    stepper *s = arg;
    run_steps(&s->o, s->t, &s->cycles);
    atomic_store(&s->done, 1);
    return NULL;
}

static void test_create_destroy_while_stepping(void **state)
{
    (void)state;
    mj_load_scene("lorentz-strong", &g_scene);
    trace *alone = calloc(1, sizeof *alone), *threaded = calloc(1, sizeof *threaded);
    assert_non_null(alone);
    assert_non_null(threaded);
    one o;
    one_make(&o);
    run_steps(&o, alone, NULL);
    one_free(&o);
    assert_null(mjcb_passive);

    /* other pairs for the main thread's sets (built before, never stepped) */
    enum { OTHERS = 4 };
    one others[OTHERS];
    for (int i = 0; i < OTHERS; ++i) {
        one_make(&others[i]);
        emg_mujoco_gyros_destroy(others[i].set);
        others[i].set = NULL;
    }
    stepper s;
    one_make(&s.o);
    s.t = threaded;
    atomic_init(&s.done, 0);
    atomic_init(&s.cycles, 0);
    pthread_t th;
    assert_int_equal(pthread_create(&th, NULL, stepper_main, &s), 0);
    long cycles = 0;
    emg_mujoco_attach_def ad = emg_mujoco_attach_def_default();
    ad.model = &g_scene.gyros[0].model;
    ad.body_id = 1;
    /* until the stepper is done; 1e8 cycles is only a guard against a hang */
    while (!atomic_load(&s.done) && cycles < 100000000L) {
        one *x = &others[cycles % OTHERS];
        if (x->set) {
            emg_mujoco_gyros_destroy(x->set);
            x->set = NULL;
        } else {
            assert_int_equal(emg_mujoco_gyros_create(x->m, x->d, &x->set, NULL), EMG_OK);
            assert_int_equal(emg_mujoco_attach(x->set, &ad, NULL, NULL), EMG_OK);
        }
        ++cycles;
        atomic_store(&s.cycles, cycles);
    }
    assert_int_equal(pthread_join(th, NULL), 0);
    assert_true(atomic_load(&s.done));
    assert_true(cycles >= STEPS - 1);
    printf("%ld creations and destructions while the other thread made %d steps\n", cycles, STEPS);
    int first_bad = -1;
    for (int k = 0; k < STEPS && first_bad < 0; ++k)
        for (int i = 0; i < 3; ++i)
            if (threaded->qfrc[k][i] != alone->qfrc[k][i] || threaded->qvel[k][i] != alone->qvel[k][i]) first_bad = k;
    if (first_bad >= 0)
        fail_msg("step %d: qfrc (%.17g, %.17g, %.17g), alone (%.17g, %.17g, %.17g)", first_bad,
                 threaded->qfrc[first_bad][0], threaded->qfrc[first_bad][1], threaded->qfrc[first_bad][2],
                 alone->qfrc[first_bad][0], alone->qfrc[first_bad][1], alone->qfrc[first_bad][2]);
    /* the forces were there: the Lorentz torque is not zero */
    assert_true(fabs(alone->qfrc[STEPS - 1][0]) + fabs(alone->qfrc[STEPS - 1][1]) > 1e-6);
    assert_int_equal(emg_mujoco_check(s.o.set, NULL), EMG_OK);
    one_free(&s.o);
    for (int i = 0; i < OTHERS; ++i) {
        emg_mujoco_gyros_destroy(others[i].set);
        mj_deleteData(others[i].d);
        mj_deleteModel(others[i].m);
    }
    assert_null(mjcb_passive);
    free(alone);
    free(threaded);
    emg_scene_free(&g_scene);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_destroy_while_stepping),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
