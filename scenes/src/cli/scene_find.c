/* Finding a scene by name: a name without a '/' that is not a file in the
 * current folder is looked up in $EMGYRO_SCENES (a ':'-separated list of
 * folders), then in the scenes installed beside the command
 * (<prefix>/share/emgyro/scenes, found from the command's own path), each
 * as NAME and as NAME.json. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

#ifndef EMGYRO_BIN_TO_SCENES
#define EMGYRO_BIN_TO_SCENES "../share/emgyro/scenes"
#endif

static char g_found[PATH_MAX]; /* the path cli_find_scene returned (one scene per command) */

static int is_regular(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* dir/name, then dir/name.json, into g_found when it is a regular file. */
static int try_folder(const char *dir, size_t dir_len, const char *name)
{
    static const char *const suffixes[] = {"", ".json"};
    for (int i = 0; i < 2; ++i) {
        int n = snprintf(g_found, sizeof g_found, "%.*s/%s%s", (int)dir_len, dir, name, suffixes[i]);
        if (n > 0 && (size_t)n < sizeof g_found && is_regular(g_found)) return 1;
    }
    return 0;
}

int cli_installed_scenes_dir(char *out, size_t cap)
{
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return -1;
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash) return -1;
    *slash = '\0';
    int m = snprintf(out, cap, "%s/%s", exe, EMGYRO_BIN_TO_SCENES);
    return m > 0 && (size_t)m < cap ? 0 : -1;
}

const char *cli_find_scene(const char *name)
{
    if (!name || !*name || strchr(name, '/') || access(name, F_OK) == 0) return name;
    const char *list = getenv("EMGYRO_SCENES");
    for (const char *p = list; p && *p;) {
        const char *end = strchr(p, ':');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (len > 0 && try_folder(p, len, name)) return g_found;
        p = end ? end + 1 : p + len;
    }
    char installed[PATH_MAX];
    if (cli_installed_scenes_dir(installed, sizeof installed) == 0 && try_folder(installed, strlen(installed), name))
        return g_found;
    return name;
}
