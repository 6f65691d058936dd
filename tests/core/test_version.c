/* The version macros of emgyro/version.h against the library and the
 * build: EMGYRO_VERSION is what emg_version() returns, it is
 * "MAJOR.MINOR.PATCH" of the three numeric macros, and it is the version
 * CMake's project() declares (passed in as EMG_TEST_PROJECT_VERSION). */
#include <stdio.h>
#include <string.h>
#include "emg_test.h"
#include "emgyro/emgyro.h"
#include "emgyro/version.h"

static void test_library_matches_headers(void **state)
{
    (void)state;
    assert_string_equal(emg_version(), EMGYRO_VERSION);
}

static void test_string_matches_numbers(void **state)
{
    (void)state;
    char text[32];
    snprintf(text, sizeof text, "%d.%d.%d", EMGYRO_VERSION_MAJOR, EMGYRO_VERSION_MINOR, EMGYRO_VERSION_PATCH);
    assert_string_equal(text, EMGYRO_VERSION);
    assert_int_equal(EMGYRO_VERSION_NUMBER,
                     EMGYRO_VERSION_MAJOR * 10000 + EMGYRO_VERSION_MINOR * 100 + EMGYRO_VERSION_PATCH);
    assert_true(EMGYRO_VERSION_MINOR < 100 && EMGYRO_VERSION_PATCH < 100);
}

static void test_matches_project_version(void **state)
{
    (void)state;
    assert_string_equal(EMGYRO_VERSION, EMG_TEST_PROJECT_VERSION);
    assert_string_equal(emg_version(), EMG_TEST_PROJECT_VERSION);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_library_matches_headers),
        cmocka_unit_test(test_string_matches_numbers),
        cmocka_unit_test(test_matches_project_version),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
