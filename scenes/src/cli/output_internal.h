/* output_internal.h: what the output layer's files (output.c, output_cleanup.c,
 * output_check.c, output_streams.c) share; not used elsewhere. */
#ifndef EMGYRO_CLI_OUTPUT_INTERNAL_H
#define EMGYRO_CLI_OUTPUT_INTERNAL_H

#include <signal.h>
#include <stddef.h>

/* Flags of a folder's descriptor: O_PATH needs no read permission (with
 * _GNU_SOURCE defined before the includes). */
#ifdef O_PATH
#define DIR_FD_FLAGS (O_PATH | O_DIRECTORY | O_CLOEXEC)
#else
#define DIR_FD_FLAGS (O_RDONLY | O_DIRECTORY | O_CLOEXEC)
#endif

/* Block the fatal signals (the old mask in *old) around a change of the
 * cleanup registry that must look whole to the handler. */
void cli_fatal_block(sigset_t *old);

/* Restore the signal mask *old saved by cli_fatal_block. */
void cli_fatal_restore(const sigset_t *old);

/* Register the file `name` in the folder `dir_fd` (the slot takes a
 * duplicate of the descriptor), known to the command as `path`, for
 * removal on a fatal signal. The slot is filled before it is marked used,
 * so the handler only sees whole entries. Returns 0, or -1 (errno) when the
 * registry is full or out of descriptors. Call with the fatal signals
 * blocked. */
int cli_cleanup_add_at(int dir_fd, const char *name, const char *path);

/* Release the registry's slot of `path` (its name not removed); with
 * `remove_file`, remove the file first, by the slot's folder. Returns 1 if
 * there was a slot, else 0. Call with the fatal signals blocked. */
int cli_cleanup_release(const char *path, int remove_file);

/* Split `path` into its folder (dir_out, "." when none) and a pointer into
 * `path` at its last name (*base_out). */
void cli_split_path(const char *path, char *dir_out, size_t dir_size, const char **base_out);

/* Follow the symbolic link `path` to its final target into out (`size`
 * bytes), which may not exist (a dangling link: the output creates it).
 * Returns 0 or -1 (errno). */
int cli_link_target(const char *path, char *out, size_t size);

/* 1 when `path` is a symbolic link naming this process's standard output
 * (/dev/stdout, /dev/fd/1, /proc/self/fd/1), else 0. */
int cli_names_stdout(const char *path);

/* Note that standard output's failure has been reported (no second
 * message at exit). */
void cli_stdout_mark_reported(void);

#endif
