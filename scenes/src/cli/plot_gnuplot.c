/* The plot's drawing: gnuplot started early on a pipe, given the script,
 * waited for within a bound, and its PNG checked before it replaces
 * anything (see plot_env.h). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* syscall (pidfd_open) */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "plot_env.h"
#include "output.h"

extern char **environ;

/* Is `name` an executable on PATH? */
static int on_path(const char *name)
{
    const char *path = getenv("PATH");
    if (!path) return 0;
    char buf[4096];
    while (*path) {
        const char *colon = strchr(path, ':');
        size_t len = colon ? (size_t)(colon - path) : strlen(path);
        if (len > 0 && len + strlen(name) + 2 < sizeof buf) {
            memcpy(buf, path, len);
            buf[len] = '/';
            strcpy(buf + len + 1, name);
            if (access(buf, X_OK) == 0) return 1;
        }
        path += len;
        if (*path == ':') ++path;
    }
    return 0;
}

void plot_job_init(plot_job *job)
{
    memset(job, 0, sizeof *job);
    job->to_gnuplot = -1;
}

/* Write all of text to gnuplot's pipe. A gnuplot that has gone makes the
 * write fail with EPIPE, not kill this process: SIGPIPE is blocked in this
 * thread for the write and the one it raised is taken back. Returns 0 or
 * -1 (errno set). */
static int gnuplot_send(plot_job *job, const char *text)
{
    if (job->to_gnuplot < 0) {
        errno = EPIPE;
        return -1;
    }
    sigset_t pipe_set, old, pending;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
    sigemptyset(&pending);
    sigpending(&pending);
    int was_pending = sigismember(&pending, SIGPIPE) == 1, rc = 0, e = 0;
    for (size_t left = strlen(text); left > 0;) {
        ssize_t w = write(job->to_gnuplot, text, left);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            e = w < 0 ? errno : EIO;
            rc = -1;
            break;
        }
        text += w;
        left -= (size_t)w;
    }
    if (e == EPIPE && !was_pending) {
        const struct timespec none = {0, 0};
        while (sigtimedwait(&pipe_set, NULL, &none) < 0 && errno == EINTR) {
        }
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    errno = e;
    return rc;
}

/* What gnuplot loads before the data comes: the terminal and its fonts,
 * drawn once on a small picture thrown away. */
static const char k_gnuplot_warm_up[] = "set terminal pngcairo size 200,200 enhanced font 'Sans,11'\n"
                                        "set output '/dev/null'\nplot x title 'x'\nset output\n";

int plot_gnuplot_start(plot_job *job)
{
    if (job->started) return job->missing ? 1 : 0;
    job->started = 1;
    if (!on_path("gnuplot")) {
        job->missing = 1;
        return 1;
    }
    int fds[2];
    if (pipe(fds) != 0) {
        job->spawn_error = errno;
        return 0;
    }
    /* only gnuplot's end goes to gnuplot (as its standard input) */
    fcntl(fds[1], F_SETFD, FD_CLOEXEC);
    /* gnuplot in a process group of its own, so that stopping it stops
     * whatever it started too; signals blocked from before it starts until
     * it is registered for the fatal-signal cleanup (cli_cleanup_set_child),
     * so a signal in between cannot leave it running (gnuplot itself
     * starts with the mask as it was) */
    sigset_t all, old_mask;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, &old_mask);
    posix_spawn_file_actions_t actions;
    posix_spawnattr_t attr;
    int e = posix_spawn_file_actions_init(&actions);
    if (e == 0) {
        e = posix_spawnattr_init(&attr);
        if (e == 0) {
            e = posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
            if (e == 0) e = posix_spawnattr_setpgroup(&attr, 0);
            if (e == 0) e = posix_spawnattr_setsigmask(&attr, &old_mask);
            if (e == 0) e = posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
            if (e == 0) e = posix_spawn_file_actions_addclose(&actions, fds[0]);
            char *argv[] = {"gnuplot", NULL};
            if (e == 0) e = posix_spawnp(&job->pid, "gnuplot", &actions, &attr, argv, environ);
            posix_spawnattr_destroy(&attr);
        }
        posix_spawn_file_actions_destroy(&actions);
    }
    if (e == 0) {
        job->running = 1;
        cli_cleanup_set_child(job->pid);
    }
    pthread_sigmask(SIG_SETMASK, &old_mask, NULL);
    close(fds[0]);
    job->spawn_error = e;
    if (e != 0) {
        close(fds[1]);
        return 0;
    }
    job->to_gnuplot = fds[1];
    gnuplot_send(job, k_gnuplot_warm_up); /* a gnuplot gone already is told by plot_render_finish */
    return 0;
}

int plot_render_start(const char *png_path, plot_desc *d, const plot_env *env, const plot_env *zoom, plot_job *job)
{
    job->png_path = png_path;
    if (plot_gnuplot_start(job) == 1) {
        fprintf(stderr, "emgyro: no plot drawn: gnuplot is not installed (not on PATH); %s was not written\n",
                png_path);
        return 1;
    }
    if (cli_out_open_named(&job->png, png_path) != 0) {
        plot_render_abort(job);
        return -1;
    }
    job->png_open = 1;
    /* a device or FIFO: gnuplot opens it by name; ours stays open until
     * gnuplot is done (cli_out_abort), or a FIFO's reader would take our
     * close for its end of file */
    /* the temporary script goes beside the PNG's target (or here, for a device) */
    const char *near = job->png.tmp_path[0] ? job->png.target : "./plot";
    FILE *f = cli_tmp_create(near, ".gp", job->script_path);
    FILE *data = f ? cli_tmp_create(near, ".bin", job->data_path) : NULL;
    if (!data) {
        if (f) fclose(f);
        plot_render_abort(job);
        return -1;
    }
    d->png_path = job->png.tmp_path[0] ? job->png.tmp_path : png_path;
    d->data_path = job->data_path;
    d->env = env;
    d->zoom = zoom;
    /* the names gnuplot is given (a symlink's target may hold what the
     * path given did not) */
    const char *named[3] = {d->png_path, job->script_path, job->data_path};
    for (int k = 0; k < 3; ++k)
        if (plot_path_refused("emgyro: no plot drawn", "the file", named[k]) != 0) {
            fclose(f);
            fclose(data);
            plot_render_abort(job);
            return -1;
        }
    /* the reason is the first failure's errno: the script's own write, or
     * a close flushing what was buffered */
    errno = 0;
    int e = plot_script_write(f, data, d) != 0 ? (errno ? errno : EIO) : 0;
    long data_bytes = ftell(data);
    errno = 0;
    if (fclose(f) != 0 && !e) e = errno ? errno : EIO;
    errno = 0;
    if (fclose(data) != 0 && !e) e = errno ? errno : EIO;
    if (e) {
        fprintf(stderr, "emgyro: cannot write the gnuplot script %s or its data %s: %s\n", job->script_path,
                job->data_path, strerror(e));
        plot_render_abort(job);
        return -1;
    }
    /* gnuplot reads the script, draws, and ends at the end of its input */
    char load[4200];
    FILE *line = fmemopen(load, sizeof load, "w");
    if (!line) {
        fprintf(stderr, "emgyro: out of memory for the plot\n");
        plot_render_abort(job);
        return -1;
    }
    fputs("load ", line);
    plot_gp_path(line, job->script_path);
    fputs("\n", line);
    fclose(line);
    if (job->running) gnuplot_send(job, load); /* a failure is told by plot_render_finish */
    if (job->to_gnuplot >= 0) close(job->to_gnuplot);
    job->to_gnuplot = -1;
    job->bound_s = job->timeout_s > 0.0 ? job->timeout_s : plot_timeout_default((double)data_bytes / sizeof(double));
    job->deadline_s = cli_now_s() + job->bound_s;
    return 0;
}

double plot_timeout_default(double numbers) { return 30.0 + 30.0 * fmax(numbers, 0.0) / 1e6; }

/* Wait for the child `pid` until the monotonic time deadline_s (cli_now_s):
 * returns 0 when it ended (reaped, its status in *status), 1 when it is
 * still running at the deadline (not reaped). Woken by the child's end
 * (a pidfd), without one by polling every 10 ms. */
static int wait_until(pid_t pid, double deadline_s, int *status)
{
    int pidfd = (int)syscall(SYS_pidfd_open, pid, 0);
    for (;;) {
        pid_t got = waitpid(pid, status, WNOHANG);
        if (got == pid || (got < 0 && errno != EINTR)) break;
        double left = deadline_s - cli_now_s();
        if (left <= 0.0) {
            if (pidfd >= 0) close(pidfd);
            return 1;
        }
        if (pidfd >= 0) {
            struct pollfd p = {pidfd, POLLIN, 0};
            poll(&p, 1, left > 3600.0 ? 3600000 : (int)ceil(left * 1e3));
        } else {
            struct timespec tick = {0, 10000000};
            nanosleep(&tick, NULL);
        }
    }
    if (pidfd >= 0) close(pidfd);
    return 0;
}

/* Is the file at `path` a complete PNG: the 8-byte signature, then chunks
 * (a 4-byte big-endian length, a type, the data, a CRC) up to IEND, which
 * ends exactly at the file's end? Returns 1; or 0 with what is wrong in
 * why[size] and the file's size in *bytes. */
static int png_complete(const char *path, long long *bytes, char *why, size_t size)
{
    *bytes = 0;
    int fd = open(path, O_RDONLY | O_NOCTTY);
    struct stat sb;
    if (fd < 0 || fstat(fd, &sb) != 0) {
        snprintf(why, size, "cannot read it back: %s", strerror(errno));
        if (fd >= 0) close(fd);
        return 0;
    }
    *bytes = (long long)sb.st_size;
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char head[8];
    int ok = 0;
    if (pread(fd, head, 8, 0) != 8 || memcmp(head, signature, 8) != 0) {
        snprintf(why, size, "no PNG signature");
    } else {
        long long at = 8;
        for (;;) {
            if (pread(fd, head, 8, (off_t)at) != 8) {
                snprintf(why, size, "no IEND chunk");
                break;
            }
            long long len = ((long long)head[0] << 24) | ((long long)head[1] << 16) | ((long long)head[2] << 8) |
                (long long)head[3];
            at += 12 + len; /* length, type, data, CRC */
            if (at > *bytes) {
                snprintf(why, size, "no IEND chunk");
                break;
            }
            if (memcmp(head + 4, "IEND", 4) == 0) {
                if (at == *bytes) ok = 1;
                else snprintf(why, size, "%lld bytes after its IEND chunk", *bytes - at);
                break;
            }
        }
    }
    close(fd);
    return ok;
}

/* Why gnuplot's PNG at `path` (`bytes` long) stopped short, as far as can
 * be told after the fact (gnuplot, through cairo, exits 0 on a failed
 * write): the file size limit when the file reached it; otherwise the
 * error of a write of 64 KiB more to the same file (the disk still full:
 * ENOSPC's text; the file is thrown away after); or that nothing says
 * why. */
static void png_short_reason(const char *path, long long bytes, char *why, size_t size)
{
    enum { PROBE = 65536 };
    struct rlimit lim;
    if (getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY &&
        (unsigned long long)bytes + PROBE >= (unsigned long long)lim.rlim_cur) {
        snprintf(why, size, "%s (the file size limit, ulimit -f, is %llu bytes)", strerror(EFBIG),
                 (unsigned long long)lim.rlim_cur);
        return;
    }
    int fd = open(path, O_WRONLY | O_APPEND | O_NOCTTY);
    int e = fd < 0 ? errno : 0;
    static const char zeros[4096];
    for (size_t done = 0; !e && done < PROBE;) {
        ssize_t w = write(fd, zeros, sizeof zeros);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) e = w < 0 ? errno : EIO;
        else done += (size_t)w;
    }
    if (!e && fsync(fd) != 0 && errno != EINVAL && errno != EROFS) e = errno;
    if (fd >= 0 && close(fd) != 0 && !e) e = errno;
    if (e) snprintf(why, size, "%s", strerror(e));
    else
        snprintf(
            why, size,
            "a write to it succeeds now, so the cause is not known (a disk full then, or a limit of gnuplot's own)");
}

int plot_render_finish(plot_job *job)
{
    int status = 0;
    if (job->to_gnuplot >= 0) close(job->to_gnuplot);
    job->to_gnuplot = -1;
    int timed_out = 0;
    if (job->running) {
        timed_out = wait_until(job->pid, job->deadline_s, &status);
        if (timed_out) {
            /* gnuplot and all it started, then reaped */
            kill(-job->pid, SIGKILL);
            while (waitpid(job->pid, &status, 0) < 0 && errno == EINTR) {
            }
        }
        job->running = 0;
        cli_cleanup_set_child(0);
    }
    struct stat sb;
    int rc = -1;
    char why[4600] = "";
    if (timed_out) {
        snprintf(why, sizeof why, "it did not finish within %.3g s: stopped; --plot-timeout sets the bound",
                 job->bound_s);
    } else if (job->spawn_error != 0) {
        snprintf(why, sizeof why, "%s", strerror(job->spawn_error));
    } else if (WIFSIGNALED(status)) {
        snprintf(why, sizeof why, "killed by signal %d", WTERMSIG(status));
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        snprintf(why, sizeof why, "non-zero exit status %d", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    } else if (job->png.tmp_path[0] && (stat(job->png.tmp_path, &sb) != 0 || sb.st_size == 0)) {
        snprintf(why, sizeof why, "it ended without writing the picture");
    } else if (job->png.tmp_path[0]) {
        /* gnuplot exits 0 after a failed write (a full disk): what it
         * wrote must be a whole PNG before it replaces anything */
        long long bytes;
        char wrong[96], reason[256];
        if (!png_complete(job->png.tmp_path, &bytes, wrong, sizeof wrong)) {
            png_short_reason(job->png.tmp_path, bytes, reason, sizeof reason);
            snprintf(why, sizeof why, "its PNG is incomplete: %s in its %lld bytes: %s; %s is left as it was", wrong,
                     bytes, reason, job->png_path);
        }
    }
    if (why[0]) {
        fprintf(stderr, "emgyro: gnuplot failed to draw %s (%s)\n", job->png_path, why);
    } else {
        rc = job->png.tmp_path[0] ? (cli_out_commit(&job->png) == 0 ? 0 : -1) : 0;
    }
    plot_render_abort(job);
    return rc;
}

void plot_render_abort(plot_job *job)
{
    if (job->to_gnuplot >= 0) close(job->to_gnuplot);
    job->to_gnuplot = -1;
    if (job->running) {
        /* the gnuplot this job started (its process group), and only it */
        kill(-job->pid, SIGKILL);
        while (waitpid(job->pid, NULL, 0) < 0 && errno == EINTR) {
        }
        job->running = 0;
        cli_cleanup_set_child(0);
    }
    if (job->script_path[0]) cli_tmp_remove(job->script_path);
    job->script_path[0] = '\0';
    if (job->data_path[0]) cli_tmp_remove(job->data_path);
    job->data_path[0] = '\0';
    if (job->png_open) cli_out_abort(&job->png);
    job->png_open = 0;
}

int plot_render(const char *png_path, plot_desc *d, const plot_env *env, const plot_env *zoom, double timeout_s)
{
    plot_job job;
    plot_job_init(&job);
    job.timeout_s = timeout_s;
    int rc = plot_render_start(png_path, d, env, zoom, &job);
    return rc != 0 ? rc : plot_render_finish(&job);
}
