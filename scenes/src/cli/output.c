/* The `emgyro` command's output layer: output files (atomic or in place),
 * the same-file check, standard output's final check, the fatal-signal
 * cleanup of temporary files, and progress on stderr (see output.h). */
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

/* ---- fatal-signal cleanup ---------------------------------------------- */

/* Flags of a folder's descriptor: O_PATH needs no read permission. */
#ifdef O_PATH
#define DIR_FD_FLAGS (O_PATH | O_DIRECTORY | O_CLOEXEC)
#else
#define DIR_FD_FLAGS (O_RDONLY | O_DIRECTORY | O_CLOEXEC)
#endif

enum { CLEANUP_SLOTS = 8 };
/* A temporary file to remove on a fatal signal: by its folder's descriptor
 * (the slot's own) and its name there, so a folder renamed meanwhile is
 * still cleaned; `path` is how the command names it (to find the slot). */
typedef struct cleanup_slot {
    volatile sig_atomic_t used;
    int dir_fd;
    char name[256];
    char path[4096];
} cleanup_slot;
/* The registry of temporary files to remove on a fatal signal (output.h). */
static cleanup_slot g_cleanup[CLEANUP_SLOTS];
/* The child process (gnuplot) to stop on a fatal signal, 0 when none. */
static volatile sig_atomic_t g_cleanup_child;

/* The line said on stderr for each fatal signal, made before any signal
 * can come (the handler only writes it); "" for none (SIGPIPE: a command
 * in a pipeline whose reader is gone ends silently, as pipeline tools do). */
static char g_signal_message[NSIG][112];
/* The fatal signals the command handles (installed: 1), for the mask. */
static sigset_t g_fatal_set;

static void cleanup_on_signal(int sig)
{
    cli_cleanup_now();
    /* say why the command stops (write(2) is async-signal-safe) */
    if (sig > 0 && sig < NSIG && g_signal_message[sig][0]) {
        ssize_t written = write(STDERR_FILENO, g_signal_message[sig], strlen(g_signal_message[sig]));
        (void)written;
    }
    /* end by that same signal: its default action, unblocked */
    signal(sig, SIG_DFL);
    sigset_t this_one;
    sigemptyset(&this_one);
    sigaddset(&this_one, sig);
    sigprocmask(SIG_UNBLOCK, &this_one, NULL);
    raise(sig);
    _exit(128 + sig); /* not reached: the default action of each is to end the process */
}

/* The catchable signals whose default action ends the process, with the
 * words of their message. Not the ones a fault of the program raises
 * (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS): those keep
 * their default action (and a sanitizer's report). */
static const struct {
    int sig;
    const char *name, *what;
} k_fatal_signals[] = {
    {SIGHUP, "SIGHUP", "hung up"},
    {SIGINT, "SIGINT", "interrupted"},
    {SIGQUIT, "SIGQUIT", "quit"},
    {SIGTERM, "SIGTERM", "terminated"},
    {SIGPIPE, "SIGPIPE", ""},
    {SIGALRM, "SIGALRM", "alarm clock"},
    {SIGUSR1, "SIGUSR1", "user signal 1"},
    {SIGUSR2, "SIGUSR2", "user signal 2"},
    {SIGXCPU, "SIGXCPU", "CPU time limit exceeded"},
    {SIGXFSZ, "SIGXFSZ", "file size limit exceeded"},
    {SIGVTALRM, "SIGVTALRM", "virtual timer expired"},
    {SIGPROF, "SIGPROF", "profiling timer expired"},
#ifdef SIGPOLL
    {SIGPOLL, "SIGPOLL", "I/O possible"},
#endif
#ifdef SIGPWR
    {SIGPWR, "SIGPWR", "power failure"},
#endif
#ifdef SIGSTKFLT
    {SIGSTKFLT, "SIGSTKFLT", "stack fault"},
#endif
};

/* Install the handler for `sig` where the signal has its default action
 * (or already this handler: main called again in one process). A signal
 * the command was started with ignored (nohup, a background job's SIGINT)
 * stays ignored, as shells and make leave it; one a program embedding the
 * command handles (libFuzzer's SIGALRM timeout, its SIGINT) keeps its
 * handler. */
static void install_one(int sig, const struct sigaction *sa)
{
    struct sigaction old;
    if (sigaction(sig, NULL, &old) != 0) return;
    int ours = !(old.sa_flags & SA_SIGINFO) && old.sa_handler == cleanup_on_signal;
    int dfl = !(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_DFL;
    if (ours || dfl) sigaction(sig, sa, NULL);
}

void cli_cleanup_install(void)
{
    size_t n = sizeof k_fatal_signals / sizeof k_fatal_signals[0];
    sigemptyset(&g_fatal_set);
    for (size_t i = 0; i < n; ++i) {
        int sig = k_fatal_signals[i].sig;
        sigaddset(&g_fatal_set, sig);
        if (k_fatal_signals[i].what[0])
            snprintf(g_signal_message[sig], sizeof g_signal_message[sig],
                     "emgyro: %s (%s): stopped, no partial output file left\n", k_fatal_signals[i].what,
                     k_fatal_signals[i].name);
    }
    for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig) {
        sigaddset(&g_fatal_set, sig);
        snprintf(g_signal_message[sig], sizeof g_signal_message[sig],
                 "emgyro: real-time signal %d (SIGRTMIN+%d): stopped, no partial output file left\n", sig,
                 sig - SIGRTMIN);
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = cleanup_on_signal;
    /* one fatal signal at a time: a second one waits for the first's cleanup */
    sa.sa_mask = g_fatal_set;
    for (size_t i = 0; i < n; ++i) install_one(k_fatal_signals[i].sig, &sa);
    for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig) install_one(sig, &sa);
}

/* Block the fatal signals (old mask in *old) around a change of the
 * registry that must look whole to the handler. */
static void fatal_block(sigset_t *old) { sigprocmask(SIG_BLOCK, &g_fatal_set, old); }
static void fatal_restore(const sigset_t *old) { sigprocmask(SIG_SETMASK, old, NULL); }

/* Register the file `name` in the folder `dir_fd` (the slot takes a
 * duplicate of the descriptor), known to the command as `path`. The slot
 * is filled before it is marked used, so the handler only sees whole
 * entries. Returns 0, or -1 (errno) when full or out of descriptors. */
static int cleanup_add_at(int dir_fd, const char *name, const char *path)
{
    for (int i = 0; i < CLEANUP_SLOTS; ++i)
        if (!g_cleanup[i].used) {
            int fd = fcntl(dir_fd, F_DUPFD_CLOEXEC, 3);
            if (fd < 0) return -1;
            g_cleanup[i].dir_fd = fd;
            snprintf(g_cleanup[i].name, sizeof g_cleanup[i].name, "%s", name);
            snprintf(g_cleanup[i].path, sizeof g_cleanup[i].path, "%s", path);
            g_cleanup[i].used = 1;
            return 0;
        }
    errno = EMFILE;
    return -1;
}

/* Release the slot of `path` (its name not removed); 1 if there was one.
 * With `remove_file`, remove the file first, by the slot's folder. */
static int cleanup_release(const char *path, int remove_file)
{
    for (int i = 0; i < CLEANUP_SLOTS; ++i)
        if (g_cleanup[i].used && strcmp(g_cleanup[i].path, path) == 0) {
            if (remove_file) unlinkat(g_cleanup[i].dir_fd, g_cleanup[i].name, 0);
            g_cleanup[i].used = 0;
            close(g_cleanup[i].dir_fd);
            return 1;
        }
    return 0;
}

int cli_cleanup_add(const char *path)
{
    /* the folder by descriptor, as the command's own files */
    char dir[4096];
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(dir, sizeof dir, ".");
    else if (slash == path) snprintf(dir, sizeof dir, "/");
    else snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    int dir_fd = open(dir, DIR_FD_FLAGS);
    if (dir_fd < 0) return -1;
    int rc = cleanup_add_at(dir_fd, slash ? slash + 1 : path, path);
    close(dir_fd);
    return rc;
}

void cli_cleanup_now(void)
{
    /* the child first, and waited for: it can no longer create a file
     * after the names below are removed (async-signal-safe: the handler
     * calls this) */
    pid_t child = (pid_t)g_cleanup_child;
    if (child > 0) {
        kill(-child, SIGKILL); /* gnuplot leads a process group of its own: it and all it started */
        kill(child, SIGKILL);
        while (waitpid(child, NULL, 0) < 0 && errno == EINTR) {
        }
    }
    for (int i = 0; i < CLEANUP_SLOTS; ++i)
        if (g_cleanup[i].used) unlinkat(g_cleanup[i].dir_fd, g_cleanup[i].name, 0);
}

void cli_cleanup_set_child(pid_t pid) { g_cleanup_child = pid > 0 ? (sig_atomic_t)pid : 0; }

void cli_cleanup_remove(const char *path)
{
    sigset_t old;
    fatal_block(&old);
    cleanup_release(path, 0);
    fatal_restore(&old);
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
        fatal_block(&old);
        int fd = -1, e = 0;
        if (cleanup_add_at(dir_fd, name_out, tmp_out) != 0) {
            e = errno;
        } else {
            fd = openat(dir_fd, name_out, O_WRONLY | O_CREAT | O_EXCL | O_NOCTTY | O_CLOEXEC, 0600);
            e = errno;
            if (fd < 0) cleanup_release(tmp_out, 0);
        }
        fatal_restore(&old);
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
    split_path(near, dir, 4096, base);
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
    fatal_block(&old);
    /* by the folder's descriptor: the file where it was made, if its folder moved */
    if (!cleanup_release(tmp_path, 1)) unlink(tmp_path);
    fatal_restore(&old);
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
    /* a regular file or a new name: written beside its final target, in
     * its folder held by a descriptor (made, named, renamed and removed
     * there, whatever happens to the folder's name meanwhile) */
    if (link_target(path, out->target, sizeof out->target) != 0) return out_fail(out, path, strerror(errno));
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

/* Give the file made with O_TMPFILE (descriptor fd) a temporary name in
 * its folder, registered for cleanup first. Returns 0 or -1 (errno). */
static int anon_link(cli_out *out, int fd)
{
    char dir[4096], proc_path[64];
    const char *base;
    split_path(out->target, dir, sizeof dir, &base);
    size_t keep = tmp_keep(dir, base, "");
    snprintf(proc_path, sizeof proc_path, "/proc/self/fd/%d", fd);
    for (int attempt = 0; attempt < 100; ++attempt) {
        tmp_name_make(base, keep, "", out->tmp_name);
        if (tmp_path_of(out->target, base, out->tmp_name, out->tmp_path, sizeof out->tmp_path) != 0) return -1;
        sigset_t old;
        fatal_block(&old);
        int rc = cleanup_add_at(out->dir_fd, out->tmp_name, out->tmp_path);
        int e = errno;
        if (rc == 0) {
            rc = linkat(AT_FDCWD, proc_path, out->dir_fd, out->tmp_name, AT_SYMLINK_FOLLOW);
            if (rc != 0 && errno != EEXIST) rc = linkat(fd, "", out->dir_fd, out->tmp_name, AT_EMPTY_PATH);
            e = errno;
            if (rc != 0) cleanup_release(out->tmp_path, 0);
        }
        fatal_restore(&old);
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
    split_path(out->target, dir, sizeof dir, &base);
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
        if (out->write_errno) g_stdout_reported = 1;
        return;
    }
    out_release(out);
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
