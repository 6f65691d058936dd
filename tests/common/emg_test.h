/* Shared helpers for emgyro's cmocka tests (header-only). */
#ifndef EMG_TEST_H
#define EMG_TEST_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

/* Assert |actual - expected| <= tol with a message that prints both with %.17g. */
#define EMG_ASSERT_NEAR(actual, expected, tol)                                                                         \
    do {                                                                                                               \
        double emg_a_ = (actual), emg_e_ = (expected), emg_t_ = (tol);                                                 \
        if (!(fabs(emg_a_ - emg_e_) <= emg_t_))                                                                        \
            fail_msg("%s = %.17g, expected %.17g within %.3g (off by %.3g)", #actual, emg_a_, emg_e_, emg_t_,          \
                     fabs(emg_a_ - emg_e_));                                                                           \
    } while (0)

/* Assert lo <= value <= hi, printing the value. */
#define EMG_ASSERT_IN(value, lo, hi)                                                                                   \
    do {                                                                                                               \
        double emg_v_ = (value);                                                                                       \
        if (!(emg_v_ >= (lo) && emg_v_ <= (hi)))                                                                       \
            fail_msg("%s = %.17g, expected within [%.17g, %.17g]", #value, emg_v_, (double)(lo), (double)(hi));        \
    } while (0)

#endif
