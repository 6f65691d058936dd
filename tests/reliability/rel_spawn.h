/* rel_spawn.h: run the emgyro binary as a child process with a time limit,
 * capturing its stdout and stderr into files (POSIX). Header-only. */
#ifndef REL_SPAWN_H
#define REL_SPAWN_H

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* Outcome of one child run. */
typedef struct rel_result {
    int exited; /* 1: exited normally (exit_status valid) */
    int exit_status;
    int signaled; /* 1: killed by a signal (term_signal valid) */
    int term_signal;
    int timed_out; /* 1: the time limit was hit and the child was killed */
    char *out;     /* captured stdout, malloc'd, NUL-terminated */
    char *err;     /* captured stderr, malloc'd, NUL-terminated */
} rel_result;

/* out = "a/b"; aborts if it does not fit (test paths are short). */
static inline void rel_join(char *out, size_t size, const char *a, const char *b)
{
    int n = snprintf(out, size, "%s/%s", a, b);
    if (n < 0 || (size_t)n >= size) abort();
}

static inline void rel_sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static inline char *rel_slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return calloc(1, 1);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    if (n < 0) n = 0;
    char *s = malloc((size_t)n + 1);
    if (!s) abort();
    size_t got = fread(s, 1, (size_t)n, f);
    s[got] = '\0';
    fclose(f);
    return s;
}

/* The child, started by rel_start: argv[0] is the program. `cwd` is its
 * working folder; its stdout/stderr go to `cap_dir`/out and /err. */
static inline pid_t rel_start(char *const argv[], const char *cwd, const char *cap_dir)
{
    char out_path[4200], err_path[4200];
    rel_join(out_path, sizeof out_path, cap_dir, "out");
    rel_join(err_path, sizeof err_path, cap_dir, "err");
    fflush(NULL);
    pid_t pid = fork();
    if (pid != 0) return pid;
    int fo = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int fe = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int fi = open("/dev/null", O_RDONLY);
    if (fo < 0 || fe < 0 || fi < 0 || dup2(fo, 1) < 0 || dup2(fe, 2) < 0 || dup2(fi, 0) < 0) _exit(126);
    if (cwd && chdir(cwd) != 0) _exit(126);
    execv(argv[0], argv);
    _exit(127);
}

/* Wait for `pid` up to `limit_s` seconds (then SIGKILL) and collect. */
static inline rel_result rel_wait(pid_t pid, double limit_s, const char *cap_dir)
{
    rel_result r;
    memset(&r, 0, sizeof r);
    int status = 0;
    long waited_ms = 0;
    for (;;) {
        pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) break;
        if (w < 0 && errno != EINTR) break;
        if (waited_ms > (long)(limit_s * 1000.0)) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            r.timed_out = 1;
            break;
        }
        rel_sleep_ms(5);
        waited_ms += 5;
    }
    if (!r.timed_out && WIFEXITED(status)) {
        r.exited = 1;
        r.exit_status = WEXITSTATUS(status);
    } else if (!r.timed_out && WIFSIGNALED(status)) {
        r.signaled = 1;
        r.term_signal = WTERMSIG(status);
    }
    char p[4200];
    rel_join(p, sizeof p, cap_dir, "out");
    r.out = rel_slurp(p);
    unlink(p);
    rel_join(p, sizeof p, cap_dir, "err");
    r.err = rel_slurp(p);
    unlink(p);
    return r;
}

static inline void rel_result_free(rel_result *r)
{
    free(r->out);
    free(r->err);
    r->out = r->err = NULL;
}

/* Make sanitizer failures of the child recognisable by exit status (the
 * default, 1, is also the command's "run failed" status). */
static inline void rel_sanitizer_exit_codes(void)
{
    static const struct {
        const char *var;
        const char *add;
    } opts[] = {{"ASAN_OPTIONS", "exitcode=86"}, {"UBSAN_OPTIONS", "exitcode=87"}, {"LSAN_OPTIONS", "exitcode=88"}};
    for (size_t i = 0; i < sizeof opts / sizeof opts[0]; ++i) {
        const char *old = getenv(opts[i].var);
        char v[1024];
        snprintf(v, sizeof v, "%s%s%s", old && old[0] ? old : "", old && old[0] ? ":" : "", opts[i].add);
        setenv(opts[i].var, v, 1);
    }
}

/* 1 when the child's stderr shows a sanitizer report. */
static inline int rel_sanitizer_report(const char *err)
{
    return strstr(err, "Sanitizer") != NULL || strstr(err, "runtime error:") != NULL;
}

#endif
