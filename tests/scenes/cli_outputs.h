/* cli_outputs.h: what the tests of the command's outputs share (test_cli_outputs.c,
 * test_cli_outputs_refused.c): a scratch folder holding a copy of lagrange-top.json, made by the cmocka
 * setup and removed by the teardown, a short run writing its CSV to a path, and the checks on what it
 * leaves. Header-only; include it first (it sets the feature macros the tests need). */
#ifndef EMG_CLI_OUTPUTS_H
#define EMG_CLI_OUTPUTS_H

#define _XOPEN_SOURCE 700 /* mknod */
#define _DEFAULT_SOURCE   /* setgroups */
#include "cli_proc.h"

#include <errno.h>
#include <grp.h>
#include <poll.h>
#include <signal.h>
#include <sys/sysmacros.h>

#include "emg_test.h"

static char g_scratch[256]; /* per-program scratch folder (test fixture state) */
static char g_scene[1024];  /* a copy of lagrange-top.json in the scratch folder */

#define CSV_HEADER "t,gyro,wx,wy,wz,psi,theta,phi,energy,axial_momentum,p_psi\n"

static inline void scratch_file(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s", g_scratch, name);
}

static inline int setup(void **state)
{
    (void)state;
    snprintf(g_scratch, sizeof g_scratch, "/tmp/emgyro-out-test-XXXXXX");
    if (!mkdtemp(g_scratch)) return -1;
    char src[1024];
    snprintf(src, sizeof src, "%s/lagrange-top.json", EMGYRO_SCENES_DIR);
    char *text = proc_slurp(src);
    scratch_file(g_scene, sizeof g_scene, "scene.json");
    int rc = text[0] && write_text(g_scene, text) == 0 ? 0 : -1;
    free(text);
    return rc;
}

static inline int teardown(void **state)
{
    (void)state;
    scratch_remove(g_scratch);
    return 0;
}

/* Lines of `text`. */
static inline int count_lines(const char *text)
{
    int n = 0;
    for (; *text; ++text) n += *text == '\n';
    return n;
}

/* `emgyro run SCENE --t-end 0.05 --csv PATH`: 6 rows (steps 0 to 5 of the
 * scene's dt = 0.01 s) and the header. */
static inline void run_csv(proc_result *r, const char *csv_path)
{
    assert_int_equal(proc_run(r, g_scratch, NULL, NULL,
                              (const char *[]){"run", g_scene, "--t-end", "0.05", "--csv", csv_path, NULL}),
                     0);
}

/* No temporary file of any output left in the scratch folder. */
static inline void assert_no_tmp_left(void) { assert_int_equal(dir_count_matching(g_scratch, ".tmp-"), 0); }

#endif
