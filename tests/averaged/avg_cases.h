/* Shared test cases of the averaged predictor: a case at a scale f of its
 * small parameter (f = 1 the base, f = 1/2 halves eps), the RK4 truth and
 * the measured errors. Used by the cmocka tests and by avg_accuracy_table. */
#ifndef EMGYRO_TESTS_AVG_CASES_H
#define EMGYRO_TESTS_AVG_CASES_H

#include "emgyro/emgyro.h"

/* One test case at base scale. The scale f multiplies every small quantity
 * (gravity, N, the transverse spin, I1, I3, tau3) and divides the horizon,
 * so eps scales by f exactly; wz0, Q B l^2 and theta0 stay. */
typedef struct avg_case {
    const char *name;
    double A, C, mass, com_offset, gravity;
    double charge, charge_offset, field_z;
    double N;
    double I1, I3, tau3;
    double euler0[3];
    double w_perp0[2]; /* rad/s at f = 1 */
    double wz0;
    double horizon; /* s at f = 1 */
} avg_case;

/* Errors of the predictor against RK4 over [0, horizon / f], maxima over
 * every RK4 step. */
typedef struct avg_errors {
    double eps;        /* the predictor's eps */
    double horizon;    /* s */
    long steps;        /* RK4 steps */
    double psi;        /* rad: max |psi_rk4 - psi_avg| */
    double theta;      /* rad: max |theta_rk4 - theta_avg| */
    double w_norm_rel; /* max ||w|_rk4 - |w|_avg| / |w|_avg */
    double w_perp_rel; /* max |w_perp,rk4 - w_perp,avg| / |wz| */
    double wz_rel;     /* max |wz_rk4 - wz_avg| / |wz_avg| */
} avg_errors;

/* The shipped cases (count in *n). */
const avg_case *avg_cases(int *n);

/* Build model and initial state of case c at scale f. Returns EMG_OK. */
emg_status avg_case_build(const avg_case *c, double f, emg_model *model, emg_state *state0, emg_error *err);

/* Run case c at scale f: build the predictor (horizon / f) and RK4 with
 * steps_per_period steps per fastest period. Returns the predictor's
 * status (EMG_OK on success). */
emg_status avg_case_run(const avg_case *c, double f, int steps_per_period, avg_errors *out, emg_error *err);

#endif
