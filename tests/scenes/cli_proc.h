/* cli_proc.h: run the emgyro executable as a subprocess and capture its
 * exit status, stdout and stderr; a scratch folder per test program.
 * Header-only, for tests/scenes. */
#ifndef EMG_CLI_PROC_H
#define EMG_CLI_PROC_H

#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* Output of one run. Free with proc_free. */
typedef struct proc_result {
    int exit_status; /* exit code, or 128 + signal */
    char *out;       /* stdout, NUL-terminated */
    char *err;       /* stderr, NUL-terminated */
} proc_result;

static char *proc_slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return calloc(1, 1);
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    size_t got;
    while ((got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (cap - n - 1 == 0) {
            cap *= 2;
            buf = realloc(buf, cap);
        }
    }
    buf[n] = '\0';
    fclose(f);
    return buf;
}

/* Run EMGYRO_CLI_EXE with args (NULL-terminated, without argv[0]) in folder
 * `cwd` (NULL: the current one), with PATH set to `path_env` (NULL: as is).
 * stdout and stderr go through files in `scratch`. With `left` not NULL the
 * command runs in a process group of its own, and after it ended *left is 1
 * when a process of that group (one it started) is still there (then
 * killed). Returns 0 or -1. */
static inline int proc_run_group(proc_result *r, const char *scratch, const char *cwd, const char *path_env,
                                 const char *const *args, int *left)
{
    memset(r, 0, sizeof *r);
    char out_path[4096], err_path[4096];
    snprintf(out_path, sizeof out_path, "%s/.proc-stdout", scratch);
    snprintf(err_path, sizeof err_path, "%s/.proc-stderr", scratch);
    const char *argv[64];
    int n = 0;
    argv[n++] = EMGYRO_CLI_EXE;
    for (int i = 0; args[i] && n < 63; ++i) argv[n++] = args[i];
    argv[n] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        if (left) setpgid(0, 0);
        int fo = open(out_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        int fe = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        int fi = open("/dev/null", O_RDONLY);
        if (fo < 0 || fe < 0 || fi < 0) _exit(126);
        dup2(fi, 0);
        dup2(fo, 1);
        dup2(fe, 2);
        if (cwd && chdir(cwd) != 0) _exit(126);
        if (path_env) setenv("PATH", path_env, 1);
        execv(EMGYRO_CLI_EXE, (char *const *)argv);
        _exit(127);
    }
    if (left) setpgid(pid, pid); /* also here: the group exists before either goes on */
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return -1;
    if (left) {
        /* the command is gone: anything still in its group is a process it left */
        *left = kill(-pid, 0) == 0 || errno != ESRCH;
        if (*left) kill(-pid, SIGKILL);
    }
    r->exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r->out = proc_slurp(out_path);
    r->err = proc_slurp(err_path);
    remove(out_path);
    remove(err_path);
    return 0;
}

/* proc_run_group in the caller's process group. */
static inline int proc_run(proc_result *r, const char *scratch, const char *cwd, const char *path_env,
                           const char *const *args)
{
    return proc_run_group(r, scratch, cwd, path_env, args, NULL);
}

static void proc_free(proc_result *r)
{
    free(r->out);
    free(r->err);
    memset(r, 0, sizeof *r);
}

/* Remove a folder and everything in it (one level of subfolders deep is
 * enough for these tests, but recurse anyway). */
static void scratch_remove(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        char p[4096];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat sb;
        if (lstat(p, &sb) == 0 && S_ISDIR(sb.st_mode)) scratch_remove(p);
        else remove(p);
    }
    closedir(d);
    rmdir(dir);
}

/* Number of entries of `dir` whose name contains `needle`. */
static inline int dir_count_matching(const char *dir, const char *needle)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, needle)) ++n;
    closedir(d);
    return n;
}

static inline int file_exists(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0;
}

/* Write `text` to `path`; returns 0 or -1. */
static inline int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    size_t n = strlen(text);
    int bad = fwrite(text, 1, n, f) != n;
    bad |= fclose(f) != 0;
    return bad ? -1 : 0;
}

#endif
