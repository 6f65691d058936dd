/* example_tops.h: what the spinning-tops examples (ode_tops.c, mujoco_tops.c, bullet_tops.cpp) share and that is
 * not about emgyro: their common command-line options and their key=value output. C and C++; every function is
 * static inline, so a program uses what it needs. Not installed. */
#ifndef EMGYRO_EXAMPLE_TOPS_H
#define EMGYRO_EXAMPLE_TOPS_H

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The options every tops example takes: --steps N (1 <= N <= 1e7, whole), --h SECONDS (0 < h <= 0.01),
 * --no-emgyro. */
typedef struct example_tops_args {
    long steps;     /* steps to take (default 3000) */
    double h;       /* the step [s] (default 1e-3) */
    int use_emgyro; /* 0 after --no-emgyro (default 1) */
} example_tops_args;

/* The defaults of example_tops_args. */
static inline example_tops_args example_tops_args_default(void)
{
    example_tops_args args;
    args.steps = 3000;
    args.h = 1e-3;
    args.use_emgyro = 1;
    return args;
}

/* The number in s (all of it); 1 and *out set, or 0 when s is not one number. */
static inline int example_parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end) return 0;
    *out = v;
    return 1;
}

/* Reads argv[*i] when it is one of the common options with a valid value (that value is argv[*i + 1], and *i then
 * moves past it): returns 1 and sets its field of *args; returns 0 for anything else (an example's own option, or
 * a bad argument, which the caller reports). */
static inline int example_tops_common_arg(int argc, char **argv, int *i, example_tops_args *args)
{
    double v;
    const char *a = argv[*i];
    const char *val = *i + 1 < argc ? argv[*i + 1] : NULL;
    if (!strcmp(a, "--steps") && val && example_parse_double(val, &v) && v >= 1 && v <= 1e7 && v == floor(v)) {
        args->steps = (long)v;
        ++*i;
        return 1;
    }
    if (!strcmp(a, "--h") && val && example_parse_double(val, &v) && v > 0 && v <= 0.01) {
        args->h = v;
        ++*i;
        return 1;
    }
    if (!strcmp(a, "--no-emgyro")) {
        args->use_emgyro = 0;
        return 1;
    }
    return 0;
}

/* The largest and smallest total mechanical energy seen [J]. */
typedef struct example_energy_range {
    double max, min;
} example_energy_range;

/* Widens *range to e. */
static inline void example_energy_seen(example_energy_range *range, double e)
{
    range->max = fmax(range->max, e);
    range->min = fmin(range->min, e);
}

/* One `row` line of three tops at time t [s]: the energy e [J], each top's spin [rad/s] and the contact points
 * between two tops so far. */
static inline void example_tops_row(double t, double e, const double spin[3], long top_top_contacts)
{
    printf("row t=%.17g energy=%.17g spin0=%.17g spin1=%.17g spin2=%.17g top_top_contacts=%ld\n", t, e, spin[0],
           spin[1], spin[2], top_top_contacts);
}

/* The closing lines of three tops: the energy range [J], each top's initial and final spin [rad/s], the contact
 * points between two tops over the run. */
static inline void example_tops_summary(const example_energy_range *range, const double spin_initial[3],
                                        const double spin_final[3], long top_top_contacts)
{
    printf("energy_max=%.17g\nenergy_min=%.17g\n", range->max, range->min);
    for (int i = 0; i < 3; ++i)
        printf("spin_initial%d=%.17g\nspin_final%d=%.17g\n", i, spin_initial[i], i, spin_final[i]);
    printf("top_top_contacts=%ld\n", top_top_contacts);
}

#endif
