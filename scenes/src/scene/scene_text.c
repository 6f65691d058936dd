/* Checks of a scene's raw JSON text (see scene_text.h). */
#include "scene_text.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void emg_scene_text_line_column(const char *text, size_t pos, int *line, int *column)
{
    int l = 1, c = 1;
    for (size_t i = 0; i < pos; ++i) {
        if (text[i] == '\n') {
            ++l;
            c = 1;
        } else {
            ++c;
        }
    }
    *line = l;
    *column = c;
}

long emg_scene_text_control_at(const char *s)
{
    const unsigned char *u = (const unsigned char *)s;
    for (long i = 0; u[i]; ++i)
        if (u[i] < 0x20 || u[i] == 0x7F || (u[i] == 0xC2 && u[i + 1] >= 0x80 && u[i + 1] <= 0x9F)) return i;
    return -1;
}

int emg_scene_text_blank(const char *text, size_t len)
{
    for (size_t i = 0; i < len; ++i)
        if (text[i] != ' ' && text[i] != '\t' && text[i] != '\n' && text[i] != '\r' && text[i] != '\0') return 0;
    return 1;
}

long emg_scene_text_depth_at(const char *text, size_t pos)
{
    long depth = 0;
    int in_string = 0;
    for (size_t i = 0; i < pos; ++i) {
        char c = text[i];
        if (in_string) {
            if (c == '\\') ++i;
            else if (c == '"') in_string = 0;
        } else if (c == '"') {
            in_string = 1;
        } else if (c == '[' || c == '{') {
            ++depth;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return depth;
}

/* Length (1 to 4) of the well-formed UTF-8 sequence at s[0..n), 0 if there
 * is none (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF). */
static size_t utf8_sequence(const unsigned char *s, size_t n)
{
    unsigned char c = s[0];
    if (c < 0x80) return 1;
    size_t len;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) {
        len = 3;
        lo = 0xA0;
    } else if (c == 0xED) {
        len = 3;
        hi = 0x9F;
    } else if (c >= 0xE1 && c <= 0xEF) len = 3;
    else if (c == 0xF0) {
        len = 4;
        lo = 0x90;
    } else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else if (c == 0xF4) {
        len = 4;
        hi = 0x8F;
    } else return 0;
    if (n < len || s[1] < lo || s[1] > hi) return 0;
    for (size_t k = 2; k < len; ++k)
        if (s[k] < 0x80 || s[k] > 0xBF) return 0;
    return len;
}

/* Where the scan is in the document: one entry per open object or array. */
enum { PATH_LEVELS = 16 };
typedef struct json_path {
    int depth;
    struct {
        int is_array;
        long index;
        char key[48];
    } level[PATH_LEVELS];
} json_path;

/* The key path of the value being read ("gyros[0].A"), as the loader's
 * messages name fields. */
static void path_text(const json_path *p, char *out, size_t size)
{
    size_t n = 0;
    out[0] = '\0';
    for (int i = 0; i < p->depth && i < PATH_LEVELS && n + 1 < size; ++i) {
        int w = p->level[i].is_array ? snprintf(out + n, size - n, "[%ld]", p->level[i].index)
                                     : snprintf(out + n, size - n, "%s%s", n ? "." : "", p->level[i].key);
        if (w < 0 || (size_t)w >= size - n) break;
        n += (size_t)w;
    }
}

/* emg_fail with "source:line:column: " before the message, at byte `pos` of `text`. */
static emg_status fail_at(emg_error *err, emg_status status, const char *field, const char *text, size_t pos,
                          const char *source, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 7, 8)))
#endif
    ;

static emg_status fail_at(emg_error *err, emg_status status, const char *field, const char *text, size_t pos,
                          const char *source, const char *fmt, ...)
{
    int line, column;
    emg_scene_text_line_column(text, pos, &line, &column);
    char body[sizeof err->message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(body, sizeof body, fmt, ap);
    va_end(ap);
    return emg_fail(err, status, field, "%.200s:%d:%d: %s", source, line, column, body);
}

/* Refuse the number literal text[start, end) when it is not zero but its
 * magnitude is below the doubles' normal range. The literal is read whole
 * (any length) from a copy of its own size. */
static emg_status check_number(const char *text, size_t start, size_t end, const json_path *path, const char *source,
                               emg_error *err)
{
    size_t length = end - start;
    char *literal = malloc(length + 1);
    if (!literal)
        return emg_fail(err, EMG_ERR_NOMEM, "number", "%.200s: out of memory for a number literal of %zu characters",
                        source, length);
    memcpy(literal, text + start, length);
    literal[length] = '\0';
    double v = strtod(literal, NULL);
    int zero = 1;
    for (const char *p = literal; *p && *p != 'e' && *p != 'E'; ++p) zero &= *p < '1' || *p > '9';
    emg_status st = EMG_OK;
    /* (an overflow reads as inf, which the loader refuses as not finite) */
    if (!zero && fabs(v) < DBL_MIN) {
        char key[256], shown[64];
        path_text(path, key, sizeof key);
        if (length <= 40) snprintf(shown, sizeof shown, "%s", literal);
        else snprintf(shown, sizeof shown, "%.20s...%s", literal, literal + length - 12);
        char size_note[64] = "";
        if (length > 40) snprintf(size_note, sizeof size_note, " (a literal of %zu characters)", length);
        st = fail_at(err, EMG_ERR_INVALID, key[0] ? key : "number", text, start, source,
                     "%.120s%s%s%s underflows: its magnitude is below the smallest normal double, "
                     "2.2250738585072014e-308, and would be read as %s (allowed: 0, or a magnitude from "
                     "2.2250738585072014e-308)",
                     key, key[0] ? ": " : "", shown, size_note, v == 0.0 ? "0" : "a denormal");
    }
    free(literal);
    return st;
}

emg_status emg_scene_text_check(const char *text, size_t len, const char *source, emg_error *err)
{
    const unsigned char *u = (const unsigned char *)text;
    json_path path = {0};
    int in_string = 0;
    size_t string_start = 0;
    for (size_t i = 0; i < len;) {
        size_t n = utf8_sequence(u + i, len - i);
        if (n == 0)
            return fail_at(err, EMG_ERR_PARSE, "utf8", text, i, source,
                           "the byte 0x%02X is not UTF-8 (allowed: UTF-8 text, the encoding of JSON; re-save the "
                           "file as UTF-8)",
                           u[i]);
        char c = text[i];
        int top = path.depth - 1;
        if (in_string) {
            if (u[i] < 0x20)
                return fail_at(err, EMG_ERR_PARSE, "json", text, i, source,
                               "malformed JSON: the control character 0x%02X inside a string (JSON strings hold "
                               "control characters only escaped, e.g. \\u%04X)",
                               u[i], u[i]);
            if (c == '\\' && i + 5 < len && memcmp(text + i + 1, "u0000", 5) == 0) {
                char key[256];
                path_text(&path, key, sizeof key);
                return fail_at(err, EMG_ERR_INVALID, key[0] ? key : "string", text, i, source,
                               "%.120s%sthe string holds \\u0000 (NUL), which would cut it short there (allowed: "
                               "any character but NUL)",
                               key, key[0] ? ": " : "");
            }
            if (c == '\\') {
                n = 2;
            } else if (c == '"') {
                in_string = 0;
                /* a key when ':' follows */
                size_t j = i + 1;
                while (j < len && (text[j] == ' ' || text[j] == '\t' || text[j] == '\n' || text[j] == '\r')) ++j;
                if (j < len && text[j] == ':' && top >= 0 && top < PATH_LEVELS && !path.level[top].is_array)
                    snprintf(path.level[top].key, sizeof path.level[top].key, "%.*s", (int)(i - string_start),
                             text + string_start);
            }
        } else if (c == '"') {
            in_string = 1;
            string_start = i + 1;
        } else if (c == '{' || c == '[') {
            if (path.depth < PATH_LEVELS) {
                path.level[path.depth].is_array = c == '[';
                path.level[path.depth].index = 0;
                path.level[path.depth].key[0] = '\0';
            }
            ++path.depth;
        } else if (c == '}' || c == ']') {
            if (path.depth > 0) --path.depth;
        } else if (c == ',' && top >= 0 && top < PATH_LEVELS && path.level[top].is_array) {
            ++path.level[top].index;
        } else if (c == '-' || (c >= '0' && c <= '9')) {
            /* a number literal (the reader has checked its syntax) */
            size_t end = i + 1;
            while (end < len && strchr("0123456789.eE+-", text[end]) != NULL && text[end] != '\0') ++end;
            emg_status st = check_number(text, i, end, &path, source, err);
            if (st != EMG_OK) return st;
            n = end - i;
        } else if (u[i] < 0x20 && c != ' ' && c != '\t' && c != '\n' && c != '\r') {
            return fail_at(err, EMG_ERR_PARSE, "json", text, i, source,
                           "malformed JSON: the control byte 0x%02X between tokens (allowed there: space, tab, line "
                           "feed, carriage return)",
                           u[i]);
        }
        i += n;
    }
    return EMG_OK;
}
