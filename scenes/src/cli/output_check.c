/* The `emgyro` command's same-file check: an output may not overwrite an
 * input, another output or, by name, standard output (see output.h). */
#define _GNU_SOURCE /* O_TMPFILE, O_PATH, AT_EMPTY_PATH (Linux) */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "output_internal.h"

/* ---- same-file check --------------------------------------------------- */

typedef struct file_id {
    int exists;     /* stat succeeded */
    int repeatable; /* a character device or FIFO */
    int unnamed;    /* a new name too long to resolve: same as nothing (its open reports why) */
    dev_t dev;
    ino_t ino;
    char name[PATH_MAX]; /* for a new name: its folder's real path + "/" + name */
} file_id;

static void file_id_of(const char *path, file_id *id)
{
    memset(id, 0, sizeof *id);
    struct stat sb;
    if (stat(path, &sb) == 0) {
        id->exists = 1;
        id->repeatable = S_ISCHR(sb.st_mode) || S_ISFIFO(sb.st_mode);
        id->dev = sb.st_dev;
        id->ino = sb.st_ino;
        return;
    }
    char target[PATH_MAX], dir[PATH_MAX], real_dir[PATH_MAX];
    const char *base;
    int fits;
    if (cli_link_target(path, target, sizeof target) == 0) fits = 1;
    else fits = (size_t)snprintf(target, sizeof target, "%s", path) < sizeof target;
    cli_split_path(target, dir, sizeof dir, &base);
    if (fits && realpath(dir, real_dir))
        fits = (size_t)snprintf(id->name, sizeof id->name, "%s/%s", real_dir, base) < sizeof id->name;
    else if (fits) fits = (size_t)snprintf(id->name, sizeof id->name, "%s", target) < sizeof id->name;
    /* a cut name could equal another cut name: no name at all instead */
    id->unnamed = !fits;
}

static int same_file(const file_id *a, const file_id *b)
{
    if (a->exists != b->exists) return 0;
    if (a->exists) return !a->repeatable && a->dev == b->dev && a->ino == b->ino;
    if (a->unnamed || b->unnamed) return 0;
    return strcmp(a->name, b->name) == 0;
}

static int skip_path(const char *p) { return !p || !p[0] || strcmp(p, "-") == 0; }

int cli_out_check_stdout(const char *cmd, const char *path, int by_name)
{
    if (skip_path(path)) return 0;
    struct stat o, s;
    if (fstat(STDOUT_FILENO, &o) != 0 || !S_ISREG(o.st_mode) || stat(path, &s) != 0 || !S_ISREG(s.st_mode) ||
        s.st_dev != o.st_dev || s.st_ino != o.st_ino)
        return 0;
    /* a name of standard output (/dev/stdout) for an output written on our
     * stream is standard output itself; a file another program writes by
     * that name (the PNG) would overwrite what the command prints */
    if (!by_name && cli_names_stdout(path)) return 0;
    fprintf(stderr,
            "emgyro %s: the output %s is the same file as standard output (refused: the two would overwrite "
            "each other; redirect standard output elsewhere or choose another output name)\n",
            cmd, path);
    return -1;
}

int cli_out_check_distinct(const char *cmd, const char *const *inputs, int n_in, const char *const *outputs, int n_out)
{
    for (int o = 0; o < n_out; ++o) {
        if (skip_path(outputs[o])) continue;
        if (cli_out_check_stdout(cmd, outputs[o], 0) != 0) return -1;
        if (cli_names_stdout(outputs[o])) continue;
        struct stat sb;
        if (stat(outputs[o], &sb) == 0 && S_ISREG(sb.st_mode) &&
            faccessat(AT_FDCWD, outputs[o], W_OK, AT_EACCESS) != 0 && (errno == EACCES || errno == EPERM)) {
            fprintf(stderr,
                    "emgyro %s: cannot replace %s: the file is not writable by you (mode %04o, owner uid %u; "
                    "refused, as cp refuses it: change its permissions or choose another output name)\n",
                    cmd, outputs[o], (unsigned)(sb.st_mode & 07777), (unsigned)sb.st_uid);
            return -1;
        }
        file_id out_id, other;
        file_id_of(outputs[o], &out_id);
        for (int i = 0; i < n_in; ++i) {
            if (skip_path(inputs[i])) continue;
            file_id_of(inputs[i], &other);
            if (same_file(&out_id, &other)) {
                fprintf(stderr,
                        "emgyro %s: the output %s is the same file as the input %s (refused: writing it "
                        "would destroy the input; choose another output name)\n",
                        cmd, outputs[o], inputs[i]);
                return -1;
            }
        }
        for (int j = 0; j < o; ++j) {
            if (skip_path(outputs[j])) continue;
            file_id_of(outputs[j], &other);
            if (same_file(&out_id, &other)) {
                fprintf(stderr,
                        "emgyro %s: the outputs %s and %s are the same file (refused: one would overwrite "
                        "the other; choose two names)\n",
                        cmd, outputs[j], outputs[o]);
                return -1;
            }
        }
    }
    return 0;
}
