/* emgyro/status.h: status codes and the error record every fallible call fills. */
#ifndef EMGYRO_STATUS_H
#define EMGYRO_STATUS_H

#include "emgyro/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes of every fallible emgyro call. EMG_OK is zero; every other
 * value is a runtime failure whose reason is written to an emg_error. */
typedef enum emg_status {
    EMG_OK = 0,             /* success */
    EMG_ERR_INVALID = 1,    /* an argument or model field is out of its allowed range */
    EMG_ERR_SINGULAR = 2,   /* the requested form is singular here (e.g. Euler angles at sin(theta) = 0) */
    EMG_ERR_NONFINITE = 3,  /* a state or result became NaN or infinite, or blew up */
    EMG_ERR_REFUSED = 4,    /* a predictor's assumptions do not hold for this input */
    EMG_ERR_NOMEM = 5,      /* an allocation failed or a stated size limit was exceeded */
    EMG_ERR_IO = 6,         /* a file could not be read or written */
    EMG_ERR_PARSE = 7,      /* a file is not well-formed (JSON syntax, wrong type, unknown key) */
    EMG_ERR_UNSUPPORTED = 8 /* the engine or build lacks a needed feature */
} emg_status;

/* Error record: `status` repeats the return code, `field` names the
 * offending field or argument (e.g. "C", "gyros[0].A"; empty if none),
 * `message` is a full sentence naming the value and what is allowed.
 * Owned by the caller (usually on the stack); every function that takes an
 * `emg_error *` accepts NULL when the caller does not want the text.
 * The rule for every core function that takes an `emg_error *`: on EMG_OK
 * it leaves the record cleared (status EMG_OK, empty field and message),
 * so a record never carries an earlier call's failure past a success; on
 * failure it holds that failure's reason. */
typedef struct emg_error {
    emg_status status;
    char field[64];
    char message[512];
} emg_error;

/* Short constant name of a status ("EMG_OK", "EMG_ERR_INVALID", ...).
 * Returns a static string; never NULL. */
EMG_API const char *emg_status_name(emg_status status);

/* Fill `err` (if not NULL) with `status`, `field` (may be NULL) and a
 * printf-style message; returns `status` so callers can `return emg_fail(...)`. */
EMG_API emg_status emg_fail(emg_error *err, emg_status status, const char *field, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Reset `err` (if not NULL) to EMG_OK with empty field and message. */
EMG_API void emg_error_clear(emg_error *err);

/* Give a failure reported by a lower layer its context: prepend
 * `field_prefix` (e.g. "model."; NULL or "" for none) to err->field and the
 * printf-style `fmt` (e.g. "gyro %d: "; NULL for none) to err->message,
 * keeping the lower layer's text after it (truncated at the end if the
 * whole does not fit), and set err->status to `status`. Does nothing to a
 * NULL `err`. Returns `status`, so a caller can write
 * `return emg_error_prefix(err, st, NULL, "gyro %d: ", i);`. */
EMG_API emg_status emg_error_prefix(emg_error *err, emg_status status, const char *field_prefix, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

#if defined(__clang_analyzer__)
/* For clang's static analyzer only (clang-tidy, scan-build; never in a build): emg_fail and emg_error_prefix
 * return their `status` argument, which the analyzer cannot see from another translation unit. Without this
 * it follows paths where a failure returns EMG_OK. The functions are still called. */
static inline emg_status emg_status_returned_(emg_status returned, emg_status status)
{
    (void)returned;
    return status;
}
#define emg_fail(err, status, ...) emg_status_returned_((emg_fail)((err), (status), __VA_ARGS__), (status))
#define emg_error_prefix(err, status, ...)                                                                             \
    emg_status_returned_((emg_error_prefix)((err), (status), __VA_ARGS__), (status))
#endif

#ifdef __cplusplus
}
#endif
#endif
