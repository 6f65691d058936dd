#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "emgyro/emgyro.h"
#include "emgyro/version.h"

/* The definitions, not emgyro/status.h's stand-ins for the static analyzer. */
#undef emg_fail
#undef emg_error_prefix

const char *emg_status_name(emg_status status)
{
    switch (status) {
    case EMG_OK: return "EMG_OK";
    case EMG_ERR_INVALID: return "EMG_ERR_INVALID";
    case EMG_ERR_SINGULAR: return "EMG_ERR_SINGULAR";
    case EMG_ERR_NONFINITE: return "EMG_ERR_NONFINITE";
    case EMG_ERR_REFUSED: return "EMG_ERR_REFUSED";
    case EMG_ERR_NOMEM: return "EMG_ERR_NOMEM";
    case EMG_ERR_IO: return "EMG_ERR_IO";
    case EMG_ERR_PARSE: return "EMG_ERR_PARSE";
    case EMG_ERR_UNSUPPORTED: return "EMG_ERR_UNSUPPORTED";
    }
    return "EMG_ERR_UNKNOWN";
}

emg_status emg_fail(emg_error *err, emg_status status, const char *field, const char *fmt, ...)
{
    if (err) {
        err->status = status;
        snprintf(err->field, sizeof err->field, "%s", field ? field : "");
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return status;
}

void emg_error_clear(emg_error *err)
{
    if (!err) return;
    err->status = EMG_OK;
    err->field[0] = '\0';
    err->message[0] = '\0';
}

/* Put `head` in front of the string in buf[cap], truncating the tail. */
static void prepend(char *buf, size_t cap, const char *head)
{
    size_t nh = strlen(head), nb = strlen(buf);
    if (nh >= cap) nh = cap - 1;
    if (nh + nb >= cap) nb = cap - 1 - nh;
    memmove(buf + nh, buf, nb);
    memcpy(buf, head, nh);
    buf[nh + nb] = '\0';
}

emg_status emg_error_prefix(emg_error *err, emg_status status, const char *field_prefix, const char *fmt, ...)
{
    if (!err) return status;
    err->status = status;
    if (field_prefix) prepend(err->field, sizeof err->field, field_prefix);
    if (fmt) {
        char head[sizeof err->message];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(head, sizeof head, fmt, ap);
        va_end(ap);
        prepend(err->message, sizeof err->message, head);
    }
    return status;
}

const char *emg_version(void) { return EMGYRO_VERSION; }
