/* The `emgyro` command's output layer: output files (atomic or in place),
 * the same-file check, standard output's final check, the fatal-signal
 * cleanup of temporary files, and progress on stderr (see output.h). */
#define _XOPEN_SOURCE 700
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

/* ---- fatal-signal cleanup ---------------------------------------------- */

enum { CLEANUP_SLOTS = 8 };
typedef struct cleanup_slot {
    volatile sig_atomic_t used;
    char path[4096];
} cleanup_slot;
/* The registry of temporary files to remove on a fatal signal (output.h). */
static cleanup_slot g_cleanup[CLEANUP_SLOTS];
/* The child process (gnuplot) to stop on a fatal signal, 0 when none. */
static volatile sig_atomic_t g_cleanup_child;

static void cleanup_on_signal(int sig)
{
    /* the child first, and waited for: it can no longer create a file
     * after the names below are removed */
    pid_t child = (pid_t)g_cleanup_child;
    if (child > 0) {
        kill(child, SIGKILL);
        while (waitpid(child, NULL, 0) < 0 && errno == EINTR) {
        }
    }
    for (int i = 0; i < CLEANUP_SLOTS; ++i)
        if (g_cleanup[i].used) unlink(g_cleanup[i].path);
    /* say why the command stops (write(2) is async-signal-safe) */
    const char *msg = sig == SIGINT ? "emgyro: interrupted (SIGINT): stopped, no partial output file left\n"
        : sig == SIGTERM            ? "emgyro: terminated (SIGTERM): stopped, no partial output file left\n"
                                    : "emgyro: hung up (SIGHUP): stopped, no partial output file left\n";
    ssize_t written = write(STDERR_FILENO, msg, strlen(msg));
    (void)written;
    signal(sig, SIG_DFL);
    raise(sig);
}

void cli_cleanup_install(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = cleanup_on_signal;
    sigemptyset(&sa.sa_mask);
    /* one fatal signal at a time: a second one waits for the first's cleanup */
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sigaddset(&sa.sa_mask, SIGHUP);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

/* The name is written before the slot is marked used and the slot is
 * released before the name changes, so the handler only ever sees whole
 * names. */
int cli_cleanup_add(const char *path)
{
    for (int i = 0; i < CLEANUP_SLOTS; ++i)
        if (!g_cleanup[i].used) {
            snprintf(g_cleanup[i].path, sizeof g_cleanup[i].path, "%s", path);
            g_cleanup[i].used = 1;
            return 0;
        }
    return -1;
}

void cli_cleanup_now(void)
{
    pid_t child = (pid_t)g_cleanup_child;
    if (child > 0) {
        kill(child, SIGKILL);
        while (waitpid(child, NULL, 0) < 0 && errno == EINTR) {
        }
    }
    for (int i = 0; i < CLEANUP_SLOTS; ++i)
        if (g_cleanup[i].used) unlink(g_cleanup[i].path);
}

void cli_cleanup_set_child(pid_t pid) { g_cleanup_child = pid > 0 ? (sig_atomic_t)pid : 0; }

void cli_cleanup_remove(const char *path)
{
    for (int i = 0; i < CLEANUP_SLOTS; ++i)
        if (g_cleanup[i].used && strcmp(g_cleanup[i].path, path) == 0) g_cleanup[i].used = 0;
}

/* ---- temporary names --------------------------------------------------- */

/* Split `path` into its folder (dir_out, "." when none) and last name. */
static void split_path(const char *path, char *dir_out, size_t dir_size, const char **base_out)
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

/* Create a new file beside `near` named <its name, cut to fit>.tmp-XXXXXX
 * <suffix>, registered for cleanup BEFORE it exists (so a fatal signal at
 * any moment leaves nothing: removing a name not yet created is harmless,
 * and the name is unique). Returns the descriptor (name in tmp_out) or -1
 * with errno set. */
static int tmp_create_fd(const char *near, const char *suffix, char *tmp_out, size_t size)
{
    char dir[4096];
    const char *base;
    split_path(near, dir, sizeof dir, &base);
    long name_max = pathconf(dir, _PC_NAME_MAX);
    if (name_max <= 0 || name_max > 255) name_max = 255;
    size_t extra = strlen(".tmp-XXXXXX") + strlen(suffix);
    size_t keep = strlen(base);
    if (keep + extra > (size_t)name_max) keep = (size_t)name_max > extra ? (size_t)name_max - extra : 0;
    static unsigned long counter;
    static const char digits[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    for (int attempt = 0; attempt < 100; ++attempt) {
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
        int n = snprintf(tmp_out, size, "%.*s%.*s.tmp-%s%s", (int)(base - near), near, (int)keep, base, tag, suffix);
        if (n < 0 || (size_t)n >= size) {
            errno = ENAMETOOLONG;
            return -1;
        }
        if (cli_cleanup_add(tmp_out) != 0) {
            errno = EMFILE;
            return -1;
        }
        int fd = open(tmp_out, O_WRONLY | O_CREAT | O_EXCL | O_NOCTTY, 0600);
        if (fd >= 0) return fd;
        int e = errno;
        cli_cleanup_remove(tmp_out);
        if (e != EEXIST) {
            errno = e;
            return -1;
        }
    }
    errno = EEXIST;
    return -1;
}

FILE *cli_tmp_create(const char *near_path, const char *suffix, char *tmp_out)
{
    int fd = tmp_create_fd(near_path, suffix, tmp_out, 4096);
    if (fd < 0) {
        fprintf(stderr, "emgyro: cannot create a temporary file beside %s: %s\n", near_path, strerror(errno));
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
    unlink(tmp_path);
    cli_cleanup_remove(tmp_path);
}

/* ---- output files ------------------------------------------------------ */

/* Follow the symbolic link `path` to its final target, which may not exist
 * (a dangling link: the output creates it). Returns 0 or -1 (errno). */
static int link_target(const char *path, char *out, size_t size)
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
            split_path(cur, dir, sizeof dir, &base);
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

/* Is `path` a symbolic link naming this process's standard output
 * (/dev/stdout, /dev/fd/1, /proc/self/fd/1)? */
static int names_stdout(const char *path)
{
    struct stat l, s, o;
    return lstat(path, &l) == 0 && S_ISLNK(l.st_mode) && stat(path, &s) == 0 && fstat(STDOUT_FILENO, &o) == 0 &&
        s.st_dev == o.st_dev && s.st_ino == o.st_ino;
}

static int out_fail(cli_out *out, const char *path, const char *reason)
{
    fprintf(stderr, "emgyro: cannot write %s: %s\n", path, reason);
    if (out->f) fclose(out->f);
    out->f = NULL;
    cli_tmp_remove(out->tmp_path);
    out->tmp_path[0] = '\0';
    return -1;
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
    if (!path || strcmp(path, "-") == 0 || names_stdout(path)) {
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
    /* a regular file or a new name: written beside its final target */
    if (link_target(path, out->target, sizeof out->target) != 0) return out_fail(out, path, strerror(errno));
    int fd = tmp_create_fd(out->target, "", out->tmp_path, sizeof out->tmp_path);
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

/* Flush and close a stream; 0, or the errno of the first failure. */
static int stream_close(FILE *f, int sync)
{
    int e = 0;
    if (fflush(f) != 0) e = errno ? errno : EIO;
    if (!e && ferror(f)) e = errno ? errno : EIO;
    if (!e && sync && fsync(fileno(f)) != 0 && errno != EINVAL && errno != EROFS) e = errno;
    if (fclose(f) != 0 && !e) e = errno ? errno : EIO;
    return e;
}

/* Set once standard output's failure has been reported. */
static int g_stdout_reported;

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
    if (out->f && !out->in_place) give_owner_and_mode(out, fileno(out->f));
    int opened = out->f != NULL;
    if (out->f) {
        errno = 0;
        int e = stream_close(out->f, !out->in_place);
        out->f = NULL;
        if (out->write_errno) e = out->write_errno;
        if (e) return out_fail(out, out->path, strerror(e));
    } else if (!out->tmp_path[0]) {
        return -1;
    }
    if (out->in_place) return 0;
    if (!opened) {
        /* written by another program (the PNG): by its name */
        int fd = open(out->tmp_path, O_RDONLY | O_NOCTTY | O_NOFOLLOW);
        if (fd < 0) return out_fail(out, out->path, strerror(errno));
        give_owner_and_mode(out, fd);
        close(fd);
    }
    /* rename first, unregister after: a signal in between removes a name
     * that no longer exists, and the complete file stays */
    if (rename(out->tmp_path, out->target) != 0) return out_fail(out, out->path, strerror(errno));
    cli_cleanup_remove(out->tmp_path);
    out->tmp_path[0] = '\0';
    return 0;
}

void cli_out_abort(cli_out *out)
{
    if (out->is_stdout) {
        fflush(stdout);
        out->f = NULL;
        /* the caller said why the output failed: not a second message at exit */
        if (out->write_errno) g_stdout_reported = 1;
        return;
    }
    if (out->f) fclose(out->f);
    out->f = NULL;
    cli_tmp_remove(out->tmp_path);
    out->tmp_path[0] = '\0';
}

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
    if (link_target(path, target, sizeof target) == 0) fits = 1;
    else fits = (size_t)snprintf(target, sizeof target, "%s", path) < sizeof target;
    split_path(target, dir, sizeof dir, &base);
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
    if (!by_name && names_stdout(path)) return 0;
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
        if (names_stdout(outputs[o])) continue;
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

/* ---- standard streams -------------------------------------------------- */

static void close_stdout_at_exit(void);

void cli_streams_init(void)
{
    for (int fd = 0; fd <= 2; ++fd) {
        if (fcntl(fd, F_GETFD) >= 0 || errno != EBADF) continue;
        /* read-only: a write to this stream fails (EBADF), as it should */
        int got = open("/dev/null", O_RDONLY);
        if (got >= 0 && got != fd) {
            dup2(got, fd);
            close(got);
        }
    }
    cli_cleanup_install();
    static int at_exit_registered;
    if (!at_exit_registered) at_exit_registered = atexit(close_stdout_at_exit) == 0;
}

int cli_stdout_ok(void)
{
    errno = 0;
    if (fflush(stdout) != 0 || ferror(stdout)) {
        if (!errno) errno = EIO;
        return 0;
    }
    return 1;
}

void cli_stdout_report(int e)
{
    if (!e) e = errno ? errno : EIO;
    if (!g_stdout_reported) fprintf(stderr, "emgyro: cannot write to standard output: %s\n", strerror(e));
    g_stdout_reported = 1;
}

int cli_streams_finish(int rc)
{
    int e = 0;
    if (!cli_stdout_ok()) e = errno;
    if (e) cli_stdout_report(e);
    if (e && rc == CLI_EXIT_OK) rc = CLI_EXIT_FAILURE;
    return rc;
}

/* At exit: close standard output (a close can still fail, e.g. on a network
 * file system) and exit 1 if it does. An atexit handler rather than a
 * fclose in cli_streams_finish, so the command can also run in process
 * many times (the fuzz target calls main in a loop). */
static void close_stdout_at_exit(void)
{
    errno = 0;
    if (fclose(stdout) != 0 && !g_stdout_reported) {
        cli_stdout_report(errno);
        _exit(CLI_EXIT_FAILURE);
    }
}

/* ---- progress ---------------------------------------------------------- */

static int g_progress_quiet;

void cli_progress_set_quiet(int quiet) { g_progress_quiet = quiet != 0; }

int cli_progress_is_on(void) { return !g_progress_quiet; }

double cli_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void cli_progress_start(cli_progress *p, const char *label)
{
    memset(p, 0, sizeof *p);
    p->mode = g_progress_quiet ? 0 : isatty(STDERR_FILENO) ? 1 : 2;
    p->start_s = cli_now_s();
    p->last_draw_s = p->start_s;
    snprintf(p->label, sizeof p->label, "%s", label);
}

/* Seconds of work before the first line, and between lines, off a tty. */
#define PROGRESS_LINE_FIRST_S 2.0
#define PROGRESS_LINE_EVERY_S 5.0

void cli_progress_update(cli_progress *p, double fraction)
{
    if (!p || !p->mode) return;
    double now = cli_now_s();
    if (fraction < 0.0) fraction = 0.0;
    if (fraction > 1.0) fraction = 1.0;
    if (p->mode == 2) {
        double wait = p->last_draw_s == p->start_s ? PROGRESS_LINE_FIRST_S : PROGRESS_LINE_EVERY_S;
        if (now - p->last_draw_s < wait) return;
        p->last_draw_s = now;
        fprintf(stderr, "emgyro: %s: %d%% done, %.1f s\n", p->label, (int)(100.0 * fraction), now - p->start_s);
        fflush(stderr);
        return;
    }
    if (now - p->start_s < 1.0 || now - p->last_draw_s < 0.1) return;
    p->last_draw_s = now;
    enum { WIDTH = 30 };
    char bar[WIDTH + 1];
    int filled = (int)(fraction * WIDTH);
    for (int i = 0; i < WIDTH; ++i) bar[i] = i < filled ? '#' : '.';
    bar[WIDTH] = '\0';
    fprintf(stderr, "\r%-24.24s [%s] %3d%% %6.1fs", p->label, bar, (int)(100.0 * fraction), now - p->start_s);
    fflush(stderr);
    p->drawn = 1;
}

void cli_progress_end(cli_progress *p)
{
    if (!p || !p->drawn) return;
    fprintf(stderr, "\r%*s\r", 70, "");
    fflush(stderr);
    p->drawn = 0;
}
