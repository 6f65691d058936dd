/* output.h: the `emgyro` command's output layer (internal to the command,
 * not a public API): output files written atomically or in place, the
 * check that no output overwrites an input or another output, standard
 * output's final flush, the cleanup of temporary files on a fatal signal,
 * and the progress report on stderr. */
#ifndef EMGYRO_CLI_OUTPUT_H
#define EMGYRO_CLI_OUTPUT_H

#include <stdio.h>
#include <sys/types.h>

/* ---- output files ------------------------------------------------------ */

/* An output being written. Three kinds:
 *  - standard output ("-" or no path);
 *  - in place: an existing character device or FIFO (/dev/null, /dev/stdout
 *    on a terminal or pipe, a named pipe), opened and written as it is;
 *  - atomic: a regular file or a new name. It is written to a temporary
 *    file in the same folder (made with O_TMPFILE, without a name, by
 *    cli_out_open where the file system allows; otherwise, and always for
 *    cli_out_open_named, a short unique name <name>.tmp-XXXXXX that always
 *    fits the folder's name limit) and renamed over the final path when
 *    complete, so no partial file is ever left under the final name. The
 *    folder is held by a descriptor from open to commit or abort: the file
 *    is made, linked, renamed and removed there (openat, linkat, renameat,
 *    unlinkat), so a folder renamed meanwhile gets the output where it was
 *    opened. A symbolic link is followed: its final target is replaced and
 *    the link kept. */
typedef struct cli_out {
    FILE *f;                /* where to write */
    int is_stdout;          /* 1 when f is stdout */
    int in_place;           /* 1 for a character device or FIFO written in place */
    int keep_mode;          /* 1: give the new file existing_mode, owner and group (it replaces a file) */
    unsigned existing_mode; /* permission bits of the file being replaced */
    uid_t existing_uid;     /* owner of the file being replaced */
    gid_t existing_gid;     /* group of the file being replaced */
    char path[4096];        /* the path as given ("" for stdout) */
    char target[4096];      /* the file actually replaced (path, or a symlink's final target) */
    char tmp_path[4096];    /* temporary path ("" unless atomic and named: opened by name, or being committed) */
    char tmp_name[256];     /* its last name, in the folder dir_fd */
    int has_dir;            /* 1: dir_fd is open (an atomic output) */
    int dir_fd;             /* the target's folder, held from open to commit or abort */
    int anon;               /* 1: the file has no name yet (O_TMPFILE), linked at commit */
    int write_errno;        /* errno of the first failed write (cli_out_write_failed), 0 if none */
} cli_out;

/* Open `path` (NULL or "-": standard output). For an atomic output the
 * temporary file is created now, so an unwritable destination fails before
 * any work (and a temporary name of a killed earlier run beside it is
 * named on stderr as one the user may remove); a folder, a socket or a block device is refused, and so is a
 * FIFO with no reader (instead of waiting for one). Returns 0, or -1 after
 * printing "emgyro: cannot write <path>: <reason>". */
int cli_out_open(cli_out *out, const char *path);

/* Flush and close; for an atomic output rename the temporary file over the
 * target. A replaced file's permission bits are kept, and its owner and
 * group where the process may give them (fchown: root keeps both, as
 * `cp --preserve` does; an ordinary user keeps the group when a member of
 * it; otherwise the new file is the user's). Returns 0, or -1 after printing "emgyro: cannot write <path>:
 * <errno text>" (the temporary file is removed, the target is untouched). */
int cli_out_commit(cli_out *out);

/* Record that a write to out->f failed with errno `e` (the first one is
 * kept): cli_out_commit then fails with that reason, and for standard
 * output cli_streams_finish does not report it a second time. */
void cli_out_write_failed(cli_out *out, int e);

/* The name to blame in a message: the path, or "standard output". */
const char *cli_out_name(const cli_out *out);

/* Discard: close, and remove the temporary file. Safe after commit or on a
 * zeroed cli_out. On standard output after cli_out_write_failed, the
 * caller has reported the failure: cli_streams_finish stays silent. */
void cli_out_abort(cli_out *out);

/* Reserve a temporary name for a file another program writes by name (the
 * PNG gnuplot draws): like cli_out_open for an atomic output but the file
 * is closed at once (out->f NULL; write out->tmp_path, then
 * cli_out_commit). In-place outputs keep f open as cli_out_open does.
 * Returns 0 or -1 after printing the error. */
int cli_out_open_named(cli_out *out, const char *path);

/* Check before any work that `path` can be written, as cli_out_open would
 * (the same refusals and message), without writing or keeping anything: an
 * atomic output's temporary file is created and removed; a character
 * device or FIFO is not opened (a FIFO's reader would take the close for
 * its end of file) but checked with access(W_OK), so a FIFO with no reader
 * is found only by the real open. Returns 0 or -1 after printing. */
int cli_out_probe(const char *path);

/* Create a temporary file beside `near_path` (same folder, short unique
 * name ending in `suffix`, e.g. ".gp"), registered for removal on a fatal
 * signal; writes its name to tmp_out (size >= 4096) and returns the open
 * stream, or NULL after printing the error. Remove it with
 * cli_tmp_remove. */
FILE *cli_tmp_create(const char *near_path, const char *suffix, char *tmp_out);

/* Remove a file made by cli_tmp_create and unregister it. */
void cli_tmp_remove(const char *tmp_path);

/* Refuse, before any work, an existing regular file (a symlink's target)
 * the process may not write (faccessat W_OK with the effective ids: an
 * ordinary user's own 0444 file; root may write any), as `cp` refuses it,
 * rather than replacing it by rename; and an output that is the same file
 * as an input or as another output of the same command: inputs[n_in] and outputs[n_out]
 * are paths (NULL entries and "-" are skipped; outputs may not exist yet:
 * a new name is compared by its folder and name, a symlink by its final
 * target). Character devices and FIFOs (written in place) may repeat.
 * Returns 0, or -1 after printing "emgyro <cmd>: <output> is the same file
 * as the input/output <other>" or "emgyro <cmd>: cannot replace <output>:
 * ... not writable by you" (the caller exits 2). */
int cli_out_check_distinct(const char *cmd, const char *const *inputs, int n_in, const char *const *outputs, int n_out);

/* Refuse, before any work, an output `path` that is the same regular file
 * as standard output (same st_dev and st_ino: `--csv out > out`, or a
 * symlink to /dev/stdout while standard output is a file), which the two
 * would overwrite. A name of standard output (/dev/stdout, /dev/fd/1) for
 * an output written on the command's stream (--csv, --json) is standard
 * output itself and passes; with `by_name` 1 (a file another program
 * writes by its name: the PNG) it is refused too. Devices and pipes pass.
 * NULL and "-" pass. cli_out_check_distinct calls it (by_name 0) for each
 * output. Returns 0, or -1 after printing "emgyro <cmd>: the output <path>
 * is the same file as standard output ..." (the caller exits 2). */
int cli_out_check_stdout(const char *cmd, const char *path, int by_name);

/* ---- standard streams -------------------------------------------------- */

/* Call first in main: install the fatal-signal cleanup (below), register
 * the check of standard output's fclose at exit (see cli_streams_finish), and make
 * sure descriptors 0, 1 and 2 are open (a closed one is opened read-only
 * on /dev/null, so an output file can never land on descriptor 1 and a
 * write to a closed stdout fails with EBADF instead of vanishing). */
void cli_streams_init(void);

/* Call last in main with the command's exit status: flush standard output
 * and check it was written (fflush, ferror). Returns `rc`, or
 * CLI_EXIT_FAILURE (1) after printing "emgyro: cannot write to standard
 * output: <errno text>" when rc was 0. (The final fclose is checked at
 * exit: cli_streams_init registers it with atexit, and a failure there
 * exits 1 with the same message.) */
int cli_streams_finish(int rc);

/* Say (once per command, with the reason `e`, 0 for errno) that standard
 * output could not be written: "emgyro: cannot write to standard output:
 * <errno text>". cli_streams_finish says it too if nobody did. */
void cli_stdout_report(int e);

/* Was standard output written without error so far (flushes it)? 1 yes, 0
 * no (errno set). */
int cli_stdout_ok(void);

/* ---- fatal-signal cleanup ---------------------------------------------- */

/* Remove the temporary files registered below when the command gets a
 * catchable signal whose default action ends the process (SIGHUP, SIGINT,
 * SIGQUIT, SIGTERM, SIGPIPE, SIGALRM, SIGUSR1/2, SIGXCPU, SIGXFSZ,
 * SIGVTALRM, SIGPROF, SIGPOLL, SIGPWR, SIGSTKFLT, the real-time signals;
 * not the ones a fault raises: SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT,
 * SIGTRAP, SIGSYS), stopping the child first, say why on stderr (nothing
 * for SIGPIPE), then die of that same signal (default action, unblocked,
 * raised), so an interrupted run leaves no partial file under any name. A
 * signal ignored when this is called stays ignored (nohup), and one another
 * handler already handles (a program embedding the command: libFuzzer's
 * SIGALRM timeout) keeps that handler. The handler
 * calls only async-signal-safe functions. Called by cli_streams_init. The
 * registry is the one piece of process-wide state of the command: a
 * signal handler has no context pointer. */
void cli_cleanup_install(void);

/* Register / unregister a temporary file for removal on a fatal signal
 * (at most 8 at a time: returns -1 when full or its folder cannot be
 * opened, 0 otherwise). The entry holds a descriptor of the file's folder
 * and the file's last name: the file is removed there even if the folder
 * is renamed. Register before creating the file (a name not yet made is
 * harmless to remove), or a signal in between leaves it behind: prefer
 * cli_out_open / cli_tmp_create, which do that. */
int cli_cleanup_add(const char *path);
void cli_cleanup_remove(const char *path);

/* Stop the child (as a fatal signal does) and remove every registered
 * temporary file now, for a fatal error that ends the command without a
 * signal (a MuJoCo error). */
void cli_cleanup_now(void);

/* The one child process (gnuplot) that a fatal signal stops (SIGKILL, with
 * the process group it leads: what it started) and waits for before the
 * files are removed, so it cannot write one after; 0 for none. Set it
 * right after the child starts, clear it after waiting for the child. */
void cli_cleanup_set_child(pid_t pid);

/* ---- progress ---------------------------------------------------------- */

/* Progress of a long piece of work on stderr: on a terminal a bar redrawn
 * at most 10 times a second once the work has run for more than a second;
 * otherwise (a file, a pipe, a CI log) one line
 * "emgyro: <label>: 42% done, 12.3 s" after the first 2 s and then every
 * 5 s. Nothing at all after cli_progress_set_quiet(1) (`--quiet`). */
typedef struct cli_progress {
    int mode;           /* 0 off, 1 bar (tty), 2 lines (not a tty) */
    int drawn;          /* a bar is on the line */
    double start_s;     /* monotonic start time */
    double last_draw_s; /* last redraw or line */
    char label[64];
} cli_progress;

/* Turn every progress report of the command off (1) or on (0, default). */
void cli_progress_set_quiet(int quiet);

/* Is the progress report on (not --quiet)? */
int cli_progress_is_on(void);

/* Start reporting the work `label`. */
void cli_progress_start(cli_progress *p, const char *label);

/* Report `fraction` in [0, 1] done (cheap: call it as often as you like;
 * it reads the clock and draws only when due). p may be NULL. */
void cli_progress_update(cli_progress *p, double fraction);

/* Erase the bar (if drawn). p may be NULL. */
void cli_progress_end(cli_progress *p);

/* Monotonic wall clock [s]: emg_run_now_s, the run layer's clock (the profile's and the wall times'). */
double cli_now_s(void);

#endif
