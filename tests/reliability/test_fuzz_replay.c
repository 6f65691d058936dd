/* Replays committed inputs through a libFuzzer target compiled as an
 * ordinary program (any compiler, no libFuzzer): every file of the seed
 * folder (REL_SEED_DIR) and of the regression folder (REL_REGRESSION_DIR,
 * the inputs that once crashed or broke the target's contract) is passed to
 * LLVMFuzzerTestOneInput once, from an exactly sized heap copy so an
 * over-read shows under the sanitizer build and valgrind. The target aborts
 * on a broken contract, so a passing run means every input was handled. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "emg_test.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
/* Optional in a target; called once before the first input when present. */
int LLVMFuzzerInitialize(int *argc, char ***argv) __attribute__((weak));

/* Run every regular file of `dir` (one level, names not starting with '.').
 * Returns the number of files run; -1 if the folder cannot be read. */
static int replay_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int count = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        struct stat sb;
        if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode)) continue;
        FILE *f = fopen(path, "rb");
        assert_non_null(f);
        size_t len = (size_t)sb.st_size;
        uint8_t *buf = malloc(len ? len : 1);
        assert_non_null(buf);
        assert_int_equal(fread(buf, 1, len, f), len);
        fclose(f);
        LLVMFuzzerTestOneInput(buf, len);
        free(buf);
        ++count;
    }
    closedir(d);
    return count;
}

static void test_seeds_replay(void **unused)
{
    (void)unused;
    int n = replay_dir(REL_SEED_DIR);
    print_message("%d seed inputs from %s\n", n, REL_SEED_DIR);
    assert_true(n >= REL_MIN_SEEDS);
}

static void test_regressions_replay(void **unused)
{
    (void)unused;
    int n = replay_dir(REL_REGRESSION_DIR);
    print_message("%d regression inputs from %s\n", n, REL_REGRESSION_DIR);
    assert_true(n >= 1);
}

int main(int argc, char **argv)
{
    if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_seeds_replay),
        cmocka_unit_test(test_regressions_replay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
