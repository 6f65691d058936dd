/* The `emgyro` command's fatal-signal cleanup: the registry of temporary
 * files (and the gnuplot child) a fatal signal removes, and its handler
 * (see output.h). */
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

/* ---- fatal-signal cleanup ---------------------------------------------- */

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

void cli_fatal_block(sigset_t *old) { sigprocmask(SIG_BLOCK, &g_fatal_set, old); }

void cli_fatal_restore(const sigset_t *old) { sigprocmask(SIG_SETMASK, old, NULL); }

int cli_cleanup_add_at(int dir_fd, const char *name, const char *path)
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

int cli_cleanup_release(const char *path, int remove_file)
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
    int rc = cli_cleanup_add_at(dir_fd, slash ? slash + 1 : path, path);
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
    cli_fatal_block(&old);
    cli_cleanup_release(path, 0);
    cli_fatal_restore(&old);
}
