/* libFuzzer target: the `emgyro` command line, the whole command in
 * process (scenes/src/cli/ compiled with -Dmain=emgyro_cli_main).
 *
 * Input: tokens separated by '\n' (at most 24, each at most 80 bytes), given
 * to the command as argv[1..]. A token "@" is replaced by a small valid
 * scene (10 steps), "@0" ... "@9" by copies of the shipped scenes. Inputs
 * with no token (the default command: a 300 s comparison) or a token with
 * '/' (a path outside the working folder) or ".tmp-" (the command's own
 * temporary names, which the check below looks for) are skipped.
 *
 * Time is bounded through the command's own check: the run layer is built
 * here with a small EMG_RUN_MAX_WORK (gyro-steps of every engine and every
 * reference level a command may take, checked before any work), so a long
 * run is refused through the command's own error path. The engines are the
 * library's own registry (engines.c).
 *
 * Checked on every input, besides the sanitizers: the exit status is 0, 1
 * or 2; no temporary or partial output file ("*.tmp-*") is left in the
 * working folder when the command returns. The working folder is emptied
 * (but for the scenes) after each input. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "emgyro/run.h"

#ifndef EMGYRO_SCENES_DIR
#error "EMGYRO_SCENES_DIR: the folder of the shipped scenes"
#endif

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int emgyro_cli_main(int argc, char **argv);

/* ---- the working folder ---- */

static char g_work[512];
static char *g_scene_names[11]; /* "small.json", then the shipped scenes */
static int g_scene_count;

static void require(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_cli: contract broken: %s\n", what);
        abort();
    }
}

static int copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb");
    if (!in) return -1;
    FILE *out = fopen(to, "wb");
    if (!out) {
        fclose(in);
        return -1;
    }
    char buf[8192];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0) fwrite(buf, 1, n, out);
    fclose(in);
    return fclose(out) == 0 ? 0 : -1;
}

static int is_scene_name(const char *name)
{
    for (int i = 0; i < g_scene_count; ++i)
        if (strcmp(name, g_scene_names[i]) == 0) return 1;
    return 0;
}

/* Remove everything but the scenes; return how many names matched `needle`. */
static int clean_work(const char *needle)
{
    DIR *d = opendir(".");
    require(d != NULL, "the working folder can be read");
    int matched = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") || is_scene_name(e->d_name)) continue;
        if (!needle || strstr(e->d_name, needle)) ++matched;
        struct stat sb;
        if (lstat(e->d_name, &sb) == 0 && S_ISDIR(sb.st_mode)) {
            rmdir(e->d_name);
        } else {
            unlink(e->d_name);
        }
    }
    closedir(d);
    return matched;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    const char *base = getenv("TMPDIR");
    snprintf(g_work, sizeof g_work, "%s/emgyro-fuzz-cli-XXXXXX", base && base[0] ? base : "/tmp");
    require(mkdtemp(g_work) != NULL, "a temp folder");
    /* libFuzzer still reads its corpus folders relative to the starting
     * folder: go to the working folder only around each input */
    int home = open(".", O_RDONLY | O_DIRECTORY);
    require(home >= 0 && chdir(g_work) == 0, "chdir to the temp folder");
    FILE *f = fopen("small.json", "w");
    require(f != NULL, "small.json written");
    fputs(
        "{\"name\": \"small\", \"dt\": 1e-3, \"t_end\": 0.01, \"output_every\": 2, \"magnetic_field\": [0, 0, 0.05],\n"
        " \"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1, \"com_offset\": 0.1, \"charge\": 1, \"charge_offset\": 0.1,\n"
        "  \"euler\": [0, 0.5, 0], \"w_body\": [0.5, 0, 50], \"damping\": {\"I1\": 1e-3}}]}\n",
        f);
    require(fclose(f) == 0, "small.json closed");
    g_scene_names[g_scene_count++] = "small.json";
    DIR *d = opendir(EMGYRO_SCENES_DIR);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d)) != NULL && g_scene_count < 11) {
            size_t n = strlen(e->d_name);
            if (n < 6 || strcmp(e->d_name + n - 5, ".json") != 0) continue;
            char from[1024];
            snprintf(from, sizeof from, "%s/%s", EMGYRO_SCENES_DIR, e->d_name);
            if (copy_file(from, e->d_name) == 0) g_scene_names[g_scene_count++] = strdup(e->d_name);
        }
        closedir(d);
    }
    require(fchdir(home) == 0, "back to the starting folder");
    close(home);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    enum { MAX_TOKENS = 24, MAX_TOKEN = 80 };
    char tokens[MAX_TOKENS][MAX_TOKEN + 1];
    char *argv[MAX_TOKENS + 2];
    int argc = 0;
    argv[argc++] = "emgyro";
    size_t i = 0;
    while (i < size) {
        size_t j = i;
        while (j < size && data[j] != '\n') ++j;
        size_t n = j - i;
        if (argc > MAX_TOKENS || n > MAX_TOKEN) return 0;
        if (memchr(data + i, '\0', n) || memchr(data + i, '/', n)) return 0;
        char *t = tokens[argc - 1];
        memcpy(t, data + i, n);
        t[n] = '\0';
        if (strstr(t, ".tmp-")) return 0; /* the command's temporary names: kept apart from the user's */
        if (strcmp(t, "@") == 0) {
            snprintf(t, MAX_TOKEN + 1, "%s", g_scene_names[0]);
        } else if (t[0] == '@' && t[1] >= '0' && t[1] <= '9' && t[2] == '\0') {
            int k = 1 + (t[1] - '0');
            snprintf(t, MAX_TOKEN + 1, "%s", g_scene_names[k < g_scene_count ? k : 0]);
        }
        argv[argc++] = t;
        i = j + 1;
    }
    if (argc < 2) return 0; /* the default command: minutes of work */
    argv[argc] = NULL;
    int home = open(".", O_RDONLY | O_DIRECTORY);
    require(home >= 0 && chdir(g_work) == 0, "chdir to the working folder");
    int rc = emgyro_cli_main(argc, argv);
    fflush(stdout);
    fflush(stderr);
    require(rc == 0 || rc == 1 || rc == 2, "exit status 0, 1 or 2");
    int temps = clean_work(".tmp-");
    require(temps == 0, "no temporary output file left behind");
    (void)clean_work(NULL);
    require(fchdir(home) == 0, "back to the starting folder");
    close(home);
    return 0;
}
