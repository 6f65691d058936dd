/* The `emgyro` command's output files, atomic (a temporary file renamed
 * over the target at commit) or in place (a device or FIFO), and their
 * temporary names (see output.h). */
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

/* ---- temporary names --------------------------------------------------- */

void cli_split_path(const char *path, char *dir_out, size_t dir_size, const char **base_out)
{
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(dir_out, dir_size, ".");
        *base_out = path;
    } else if (slash == path) {
        snprintf(dir_out, dir_size, "/");
        *base_out = slash + 1;
    } else {
        snprintf(dir_out, dir_size, "%.*s", (int)(slash - path), path);
        *base_out = slash + 1;
    }
}

/* The part of `base` a temporary name keeps (cut so that the name, with
 * ".tmp-XXXXXX" and `suffix`, fits the folder's name limit). */
static size_t tmp_keep(const char *dir, const char *base, const char *suffix)
{
    long name_max = pathconf(dir, _PC_NAME_MAX);
    if (name_max <= 0 || name_max > 255) name_max = 255;
    size_t extra = strlen(".tmp-XXXXXX") + strlen(suffix);
    size_t keep = strlen(base);
    if (keep + extra > (size_t)name_max) keep = (size_t)name_max > extra ? (size_t)name_max - extra : 0;
    return keep;
}

/* A new temporary name <base cut to keep>.tmp-<6 random characters><suffix>
 * into name (size >= 256). */
static void tmp_name_make(const char *base, size_t keep, const char *suffix, char *name)
{
    static unsigned long counter;
    static const char digits[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t x = (uint64_t)getpid() * 0x9E3779B97F4A7C15ull ^ (uint64_t)ts.tv_nsec * 0xBF58476D1CE4E5B9ull ^
        (uint64_t)(++counter) * 0x94D049BB133111EBull;
    char tag[7];
    for (int i = 0; i < 6; ++i) {
        tag[i] = digits[x % 62];
        x /= 62;
    }
    tag[6] = '\0';
    snprintf(name, 256, "%.*s.tmp-%s%s", (int)keep, base, tag, suffix);
}

/* The path the command names a file `name` of the folder of `near` by:
 * near's folder part + name. Returns 0 or -1 (ENAMETOOLONG). */
static int tmp_path_of(const char *near, const char *base, const char *name, char *out, size_t size)
{
    int n = snprintf(out, size, "%.*s%s", (int)(base - near), near, name);
    if (n < 0 || (size_t)n >= size) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return 0;
}

/* Create a new file in the folder `dir_fd` of `near` (named in it by
 * near's last name `base`) named <base>.tmp-XXXXXX<suffix>, registered for
 * cleanup BEFORE it exists (so a fatal signal at any moment leaves
 * nothing: removing a name not yet created is harmless, and the name is
 * unique). Returns the descriptor (its path in tmp_out, its name in
 * name_out[256]) or -1 with errno set. */
static int tmp_create_at(int dir_fd, const char *dir, const char *near, const char *base, const char *suffix,
                         char *tmp_out, size_t size, char *name_out)
{
    size_t keep = tmp_keep(dir, base, suffix);
    for (int attempt = 0; attempt < 100; ++attempt) {
        tmp_name_make(base, keep, suffix, name_out);
        if (tmp_path_of(near, base, name_out, tmp_out, size) != 0) return -1;
        sigset_t old;
        cli_fatal_block(&old);
        int fd = -1, e = 0;
        if (cli_cleanup_add_at(dir_fd, name_out, tmp_out) != 0) {
            e = errno;
        } else {
            fd = openat(dir_fd, name_out, O_WRONLY | O_CREAT | O_EXCL | O_NOCTTY | O_CLOEXEC, 0600);
            e = errno;
            if (fd < 0) cli_cleanup_release(tmp_out, 0);
        }
        cli_fatal_restore(&old);
        if (fd >= 0) return fd;
        if (e != EEXIST) {
            errno = e;
            return -1;
        }
    }
    errno = EEXIST;
    return -1;
}

/* Open the folder of `near` (its descriptor, or -1 with errno); its path in
 * dir (size >= 4096) and near's last name in *base. */
static int dir_open_of(const char *near, char *dir, const char **base)
{
    cli_split_path(near, dir, 4096, base);
    return open(dir, DIR_FD_FLAGS);
}

FILE *cli_tmp_create(const char *near_path, const char *suffix, char *tmp_out)
{
    char dir[4096], name[256];
    const char *base;
    int dir_fd = dir_open_of(near_path, dir, &base);
    int fd = dir_fd < 0 ? -1 : tmp_create_at(dir_fd, dir, near_path, base, suffix, tmp_out, 4096, name);
    int e = errno;
    if (dir_fd >= 0) close(dir_fd); /* the registry keeps its own */
    if (fd < 0) {
        fprintf(stderr, "emgyro: cannot create a temporary file beside %s: %s\n", near_path, strerror(e));
        tmp_out[0] = '\0';
        return NULL;
    }
    FILE *f = fdopen(fd, "w");
    if (!f) {
        fprintf(stderr, "emgyro: cannot create a temporary file beside %s: %s\n", near_path, strerror(errno));
        close(fd);
        cli_tmp_remove(tmp_out);
        return NULL;
    }
    return f;
}

void cli_tmp_remove(const char *tmp_path)
{
    if (!tmp_path[0]) return;
    sigset_t old;
    cli_fatal_block(&old);
    /* by the folder's descriptor: the file where it was made, if its folder moved */
    if (!cli_cleanup_release(tmp_path, 1)) unlink(tmp_path);
    cli_fatal_restore(&old);
}

/* ---- output files ------------------------------------------------------ */

int cli_link_target(const char *path, char *out, size_t size)
{
    char cur[4096];
    if ((size_t)snprintf(cur, sizeof cur, "%s", path) >= sizeof cur) {
        errno = ENAMETOOLONG;
        return -1;
    }
    for (int hops = 0; hops < 40; ++hops) {
        struct stat sb;
        if (lstat(cur, &sb) != 0 || !S_ISLNK(sb.st_mode)) {
            if ((size_t)snprintf(out, size, "%s", cur) >= size) {
                errno = ENAMETOOLONG;
                return -1;
            }
            return 0;
        }
        char link[4096];
        ssize_t n = readlink(cur, link, sizeof link - 1);
        if (n < 0) return -1;
        link[n] = '\0';
        char next[4096];
        if (link[0] == '/') {
            memcpy(next, link, (size_t)n + 1);
        } else {
            char dir[4096];
            const char *base;
            cli_split_path(cur, dir, sizeof dir, &base);
            if ((size_t)snprintf(next, sizeof next, "%s/%s", dir, link) >= sizeof next) {
                errno = ENAMETOOLONG;
                return -1;
            }
        }
        memcpy(cur, next, sizeof cur);
    }
    errno = ELOOP;
    return -1;
}

int cli_names_stdout(const char *path)
{
    struct stat l, s, o;
    return lstat(path, &l) == 0 && S_ISLNK(l.st_mode) && stat(path, &s) == 0 && fstat(STDOUT_FILENO, &o) == 0 &&
        s.st_dev == o.st_dev && s.st_ino == o.st_ino;
}

/* Let go of what an output holds: its stream, its temporary file, its
 * folder's descriptor. */
static void out_release(cli_out *out)
{
    if (out->f && !out->is_stdout) fclose(out->f);
    out->f = NULL;
    cli_tmp_remove(out->tmp_path);
    out->tmp_path[0] = '\0';
    if (out->has_dir) close(out->dir_fd);
    out->has_dir = 0;
}

static int out_fail(cli_out *out, const char *path, const char *reason)
{
    fprintf(stderr, "emgyro: cannot write %s: %s\n", path, reason);
    out_release(out);
    return -1;
}

/* Can a file made with O_TMPFILE get a name at commit (linkat through
 * /proc/self/fd)? Checked once. */
static int anon_files_linkable(void)
{
    static int known, linkable;
    if (!known) {
        linkable = access("/proc/self/fd", X_OK) == 0;
        known = 1;
    }
    return linkable;
}

/* Say, once per output, that the folder holds what looks like the
 * temporary file of an earlier run that was killed (SIGKILL cannot be
 * caught: see docs/cli.md): <name cut as ours>.tmp-XXXXXX[suffix]. */
static void note_leftovers(const char *dir, const char *base, const char *path)
{
    char prefix[300];
    snprintf(prefix, sizeof prefix, "%.*s.tmp-", (int)tmp_keep(dir, base, ""), base);
    size_t n = strlen(prefix);
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strncmp(e->d_name, prefix, n) != 0 || strlen(e->d_name) < n + 6) continue;
        fprintf(stderr,
                "emgyro: note: %s%s%s looks like the temporary file of an emgyro run that was killed; you may "
                "remove it if no emgyro run is writing %s\n",
                strcmp(dir, ".") == 0 ? "" : dir, strcmp(dir, ".") == 0 || strcmp(dir, "/") == 0 ? "" : "/", e->d_name,
                path);
    }
    closedir(d);
}

/* Open `path` in place (character device or FIFO). */
static int open_in_place(cli_out *out, const char *path, int is_fifo)
{
    /* a FIFO with no reader: refuse instead of waiting for one forever */
    int fd = open(path, O_WRONLY | O_NOCTTY | (is_fifo ? O_NONBLOCK : 0));
    if (fd < 0) return out_fail(out, path, errno == ENXIO ? "a named pipe (FIFO) with no reader" : strerror(errno));
    if (is_fifo) {
        int fl = fcntl(fd, F_GETFL);
        if (fl >= 0) fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    }
    out->f = fdopen(fd, "w");
    if (!out->f) {
        int e = errno;
        close(fd);
        return out_fail(out, path, strerror(e));
    }
    out->in_place = 1;
    return 0;
}

/* What out_open does with the file it checks. */
enum { OPEN_NAMED, OPEN_STREAM, OPEN_PROBE };

static int out_open(cli_out *out, const char *path, int how)
{
    memset(out, 0, sizeof *out);
    if (!path || strcmp(path, "-") == 0 || cli_names_stdout(path)) {
        out->f = stdout;
        out->is_stdout = 1;
        return 0;
    }
    if (strlen(path) == 0 || strlen(path) >= sizeof out->path) {
        fprintf(stderr, "emgyro: cannot write \"%s\": empty or too long a path\n", path);
        return -1;
    }
    snprintf(out->path, sizeof out->path, "%s", path);
    struct stat sb;
    if (stat(path, &sb) == 0) {
        if (S_ISDIR(sb.st_mode)) return out_fail(out, path, "Is a directory (give a file name)");
        if ((S_ISCHR(sb.st_mode) || S_ISFIFO(sb.st_mode)) && how == OPEN_PROBE) {
            /* not opened: a FIFO's reader would see the close as its end of file */
            if (access(path, W_OK) != 0) return out_fail(out, path, strerror(errno));
            out->in_place = 1;
            return 0;
        }
        if (S_ISCHR(sb.st_mode) || S_ISFIFO(sb.st_mode)) return open_in_place(out, path, S_ISFIFO(sb.st_mode));
        if (!S_ISREG(sb.st_mode))
            return out_fail(out, path, "not a regular file, a character device or a FIFO (refused)");
        out->keep_mode = 1;
        out->existing_mode = (unsigned)(sb.st_mode & 07777);
        out->existing_uid = sb.st_uid;
        out->existing_gid = sb.st_gid;
    } else if (errno != ENOENT) {
        return out_fail(out, path, strerror(errno));
    }
    /* a regular file or a new name: written beside its final target, in
     * its folder held by a descriptor (made, named, renamed and removed
     * there, whatever happens to the folder's name meanwhile) */
    if (cli_link_target(path, out->target, sizeof out->target) != 0) return out_fail(out, path, strerror(errno));
    char dir[4096];
    const char *base;
    out->dir_fd = dir_open_of(out->target, dir, &base);
    if (out->dir_fd < 0) return out_fail(out, path, strerror(errno));
    out->has_dir = 1;
    if (how != OPEN_PROBE) note_leftovers(dir, base, path);
    int fd = -1;
    if (how == OPEN_STREAM && anon_files_linkable()) {
        /* no name at all until complete: a killed run leaves nothing */
        fd = openat(out->dir_fd, ".", O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
        out->anon = fd >= 0;
    }
    if (fd < 0)
        fd = tmp_create_at(out->dir_fd, dir, out->target, base, "", out->tmp_path, sizeof out->tmp_path, out->tmp_name);
    if (fd < 0) {
        int e = errno;
        out->tmp_path[0] = '\0';
        return out_fail(out, path, strerror(e));
    }
    if (how != OPEN_STREAM) {
        close(fd);
        return 0;
    }
    out->f = fdopen(fd, "w");
    if (!out->f) {
        int e = errno;
        close(fd);
        return out_fail(out, path, strerror(e));
    }
    return 0;
}

int cli_out_open(cli_out *out, const char *path) { return out_open(out, path, OPEN_STREAM); }

int cli_out_open_named(cli_out *out, const char *path) { return out_open(out, path, OPEN_NAMED); }

int cli_out_probe(const char *path)
{
    cli_out probe;
    int rc = out_open(&probe, path, OPEN_PROBE);
    cli_out_abort(&probe);
    return rc;
}

/* Flush a stream and check it (with `sync`, to the disk); 0, or the errno
 * of the first failure. */
static int stream_flush(FILE *f, int sync)
{
    int e = 0;
    if (fflush(f) != 0) e = errno ? errno : EIO;
    if (!e && ferror(f)) e = errno ? errno : EIO;
    if (!e && sync && fsync(fileno(f)) != 0 && errno != EINVAL && errno != EROFS) e = errno;
    return e;
}

void cli_out_write_failed(cli_out *out, int e)
{
    if (!out->write_errno) out->write_errno = e ? e : EIO;
}

const char *cli_out_name(const cli_out *out) { return out->is_stdout ? "standard output" : out->path; }

/* Give the temporary file `fd` the replaced file's owner, group and
 * permission bits (a new file: 0666 less the umask). The owner first: a
 * chown clears the set-user-ID bits the chmod then restores. Not being
 * allowed to give the owner (an ordinary user) is not an error. */
static void give_owner_and_mode(const cli_out *out, int fd)
{
    if (out->keep_mode) {
        if ((out->existing_uid != geteuid() || out->existing_gid != getegid()) &&
            fchown(fd, out->existing_uid, out->existing_gid) != 0 && out->existing_gid != getegid() &&
            fchown(fd, (uid_t)-1, out->existing_gid) != 0) {
            /* not ours to give: the new file stays the user's */
        }
        fchmod(fd, (mode_t)out->existing_mode);
        return;
    }
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
}

/* Give the file made with O_TMPFILE (descriptor fd) a temporary name in
 * its folder, registered for cleanup first. Returns 0 or -1 (errno). */
static int anon_link(cli_out *out, int fd)
{
    char dir[4096], proc_path[64];
    const char *base;
    cli_split_path(out->target, dir, sizeof dir, &base);
    size_t keep = tmp_keep(dir, base, "");
    snprintf(proc_path, sizeof proc_path, "/proc/self/fd/%d", fd);
    for (int attempt = 0; attempt < 100; ++attempt) {
        tmp_name_make(base, keep, "", out->tmp_name);
        if (tmp_path_of(out->target, base, out->tmp_name, out->tmp_path, sizeof out->tmp_path) != 0) return -1;
        sigset_t old;
        cli_fatal_block(&old);
        int rc = cli_cleanup_add_at(out->dir_fd, out->tmp_name, out->tmp_path);
        int e = errno;
        if (rc == 0) {
            rc = linkat(AT_FDCWD, proc_path, out->dir_fd, out->tmp_name, AT_SYMLINK_FOLLOW);
            if (rc != 0 && errno != EEXIST) rc = linkat(fd, "", out->dir_fd, out->tmp_name, AT_EMPTY_PATH);
            e = errno;
            if (rc != 0) cli_cleanup_release(out->tmp_path, 0);
        }
        cli_fatal_restore(&old);
        if (rc == 0) return 0;
        out->tmp_path[0] = '\0';
        if (e != EEXIST) {
            errno = e;
            return -1;
        }
    }
    errno = EEXIST;
    return -1;
}

int cli_out_commit(cli_out *out)
{
    if (out->is_stdout) {
        out->f = NULL;
        int e = out->write_errno;
        if (!cli_stdout_ok() && !e) e = errno;
        if (e) {
            cli_stdout_report(e);
            return -1;
        }
        return 0;
    }
    if (out->in_place) {
        int e = 0;
        if (out->f) {
            errno = 0;
            e = stream_flush(out->f, 0);
            if (fclose(out->f) != 0 && !e) e = errno ? errno : EIO;
            out->f = NULL;
        }
        if (out->write_errno) e = out->write_errno;
        if (e) return out_fail(out, out->path, strerror(e));
        out_release(out);
        return 0;
    }
    if (!out->has_dir || (!out->f && !out->tmp_path[0])) return -1;
    if (out->f) {
        int fd = fileno(out->f);
        give_owner_and_mode(out, fd);
        errno = 0;
        int e = stream_flush(out->f, 1);
        if (out->write_errno) e = out->write_errno;
        if (!e && out->anon && anon_link(out, fd) != 0) e = errno;
        if (fclose(out->f) != 0 && !e) e = errno ? errno : EIO;
        out->f = NULL;
        if (e) return out_fail(out, out->path, strerror(e));
    } else {
        /* written by another program (the PNG): by its name in the folder */
        int fd = openat(out->dir_fd, out->tmp_name, O_RDONLY | O_NOCTTY | O_NOFOLLOW | O_CLOEXEC);
        if (fd < 0) return out_fail(out, out->path, strerror(errno));
        give_owner_and_mode(out, fd);
        close(fd);
    }
    char dir[4096];
    const char *base;
    cli_split_path(out->target, dir, sizeof dir, &base);
    /* rename first, unregister after: a signal in between removes a name
     * that no longer exists, and the complete file stays */
    if (renameat(out->dir_fd, out->tmp_name, out->dir_fd, base) != 0) return out_fail(out, out->path, strerror(errno));
    cli_cleanup_remove(out->tmp_path);
    out->tmp_path[0] = '\0';
    out_release(out);
    return 0;
}

void cli_out_abort(cli_out *out)
{
    if (out->is_stdout) {
        fflush(stdout);
        out->f = NULL;
        /* the caller said why the output failed: not a second message at exit */
        if (out->write_errno) cli_stdout_mark_reported();
        return;
    }
    out_release(out);
}
