/* The tops example programs' (scenes/examples/ode_tops.c, mujoco_tops.c)
 * output, as their tests read it: run one with arguments and parse its
 * key=value lines. For the test programs only (cmocka asserts). */
#ifndef EMG_TEST_TOPS_EXAMPLE_H
#define EMG_TEST_TOPS_EXAMPLE_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "emg_test.h"

/* What a run printed: the energy at the start and its largest value [J],
 * each top's spin at the start and the end [rad/s], the top-top contact
 * count (-1 if not printed), the number of "row" lines. */
typedef struct tops_output {
    double energy_initial, energy_max, spin_initial[3], spin_final[3];
    long top_top_contacts;
    int rows;
} tops_output;

/* Run `exe` with `args` through the shell and read what it printed into *o;
 * fails the test if it cannot start or exits non-zero. */
static void tops_example_run(const char *exe, const char *args, tops_output *o)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' %s", exe, args);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    memset(o, 0, sizeof *o);
    o->energy_initial = o->energy_max = NAN;
    o->top_top_contacts = -1;
    char line[1024];
    while (fgets(line, sizeof line, p)) {
        int i;
        double v;
        if (!strncmp(line, "row ", 4)) o->rows++;
        else if (sscanf(line, "energy_initial=%lf", &v) == 1) o->energy_initial = v;
        else if (sscanf(line, "energy_max=%lf", &v) == 1) o->energy_max = v;
        else if (sscanf(line, "spin_initial%d=%lf", &i, &v) == 2 && i >= 0 && i < 3) o->spin_initial[i] = v;
        else if (sscanf(line, "spin_final%d=%lf", &i, &v) == 2 && i >= 0 && i < 3) o->spin_final[i] = v;
        else if (sscanf(line, "top_top_contacts=%ld", &o->top_top_contacts) == 1) {
        }
    }
    int status = pclose(p);
    if (status != 0) fail_msg("%s exited with status %d", cmd, status);
}

#endif
