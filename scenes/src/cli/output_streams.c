/* The `emgyro` command's standard streams (opened when closed at start,
 * standard output's final check) and its progress report on stderr (see
 * output.h). */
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

/* ---- standard streams -------------------------------------------------- */

/* Set once standard output's failure has been reported. */
static int g_stdout_reported;

static void close_stdout_at_exit(void);

void cli_stdout_mark_reported(void) { g_stdout_reported = 1; }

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

double cli_now_s(void) { return emg_run_now_s(); /* the run layer's one monotonic clock */ }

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
