/* Scene loader: JSON (libcjson) -> emg_scene, with errors that name the
 * file, the key path or the line/column, the value and what is allowed. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "emgyro/scene.h"
#include "scene_keys.h"
#include "scene_text.h"

/* The built-in default scene: byte for byte scenes/paper-fig3.json, embedded
 * at configure time (scenes/CMakeLists.txt writes paper_fig3_json.inc). */
static const char k_default_scene_json[] = {
#include "paper_fig3_json.inc"
    0x00};

/* Replace every control byte of the NUL-terminated `s` (capacity `size`)
 * by \xNN, so a message never carries a scene's ESC or newline to a
 * terminal (truncated at a whole escape when it no longer fits). */
static void escape_control_bytes(char *s, size_t size)
{
    if (emg_scene_text_control_at(s) < 0) return;
    char copy[sizeof((emg_error *)0)->message];
    snprintf(copy, sizeof copy, "%s", s);
    size_t n = 0;
    for (const unsigned char *c = (const unsigned char *)copy; *c; ++c) {
        int control = *c < 0x20 || *c == 0x7F || (*c == 0xC2 && c[1] >= 0x80 && c[1] <= 0x9F);
        if (*c == 0xC2 && control) ++c; /* the C1 control's second byte names it */
        size_t need = control ? 4 : 1;
        if (n + need >= size) break;
        if (control) n += (size_t)snprintf(s + n, size - n, "\\x%02x", *c);
        else s[n++] = (char)*c;
    }
    s[n] = '\0';
}

emg_status emg_scene_load_string(const char *json, size_t len, const char *source_name, emg_scene *scene_out,
                                 emg_error *err)
{
    memset(scene_out, 0, sizeof *scene_out);
    emg_error_clear(err);
    const char *source = source_name ? source_name : "<scene>";
    if (!json) return emg_fail(err, EMG_ERR_INVALID, "", "%.60s: no JSON text (NULL)", source);
    if (len > EMG_SCENE_MAX_FILE_BYTES)
        return emg_fail(err, EMG_ERR_IO, "", "%.60s: %zu bytes is too large (allowed: at most %u bytes)", source, len,
                        EMG_SCENE_MAX_FILE_BYTES);
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(json, len, &end, 0);
    if (!root) {
        size_t pos = end && end >= json && end <= json + len ? (size_t)(end - json) : 0;
        int line, column;
        emg_scene_text_line_column(json, pos, &line, &column);
        char near[24] = "";
        size_t k = 0;
        for (size_t i = pos; i < len && k + 1 < sizeof near && json[i] != '\n'; ++i)
            near[k++] = (json[i] >= 32 && json[i] < 127) ? json[i] : '?';
        near[k] = '\0';
        /* cJSON reports running out of input at the last byte (len - 1) */
        if (pos >= len || emg_scene_text_blank(json, len))
            return emg_fail(err, EMG_ERR_PARSE, "", "%.200s:%d:%d: malformed JSON: unexpected end of input", source,
                            line, column);
        if (emg_scene_text_depth_at(json, pos) >= CJSON_NESTING_LIMIT)
            return emg_fail(err, EMG_ERR_PARSE, "",
                            "%.200s:%d:%d: malformed JSON: nested more than %d levels deep (the reader's limit)",
                            source, line, column, CJSON_NESTING_LIMIT);
        return emg_fail(err, EMG_ERR_PARSE, "", "%.200s:%d:%d: malformed JSON: syntax error at \"%s\"%s", source, line,
                        column, near, pos + 1 >= len ? " (the end of the input: is it cut short?)" : "");
    }
    /* trailing garbage after the document */
    size_t pos = (size_t)(end - json);
    while (pos < len &&
           (json[pos] == ' ' || json[pos] == '\t' || json[pos] == '\n' || json[pos] == '\r' || json[pos] == '\0'))
        ++pos;
    if (pos < len) {
        int line, column;
        emg_scene_text_line_column(json, pos, &line, &column);
        cJSON_Delete(root);
        return emg_fail(err, EMG_ERR_PARSE, "",
                        "%.200s:%d:%d: malformed JSON: text after the end of the top-level object", source, line,
                        column);
    }
    /* what the reader accepted but would misrepresent: bytes that are not
     * UTF-8, numbers outside the doubles' range */
    emg_status st = emg_scene_text_check(json, len, source, err);
    if (st == EMG_OK) st = emg_scene_keys_load(root, source, scene_out, err);
    cJSON_Delete(root);
    if (st != EMG_OK) {
        emg_scene_free(scene_out);
        if (err) {
            escape_control_bytes(err->message, sizeof err->message);
            escape_control_bytes(err->field, sizeof err->field);
        }
    }
    return st;
}

emg_status emg_scene_load_file(const char *path, emg_scene *scene_out, emg_error *err)
{
    memset(scene_out, 0, sizeof *scene_out);
    emg_error_clear(err);
    if (!path) return emg_fail(err, EMG_ERR_INVALID, "path", "no scene file name (NULL)");
    struct stat sb;
    if (stat(path, &sb) != 0)
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: cannot open the scene file: %s", path, strerror(errno));
    if (S_ISDIR(sb.st_mode))
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: is a directory, expected a scene file (JSON)", path);
    /* A FIFO with no writer would block fopen forever, a device may never end: only regular files. */
    if (!S_ISREG(sb.st_mode))
        return emg_fail(err, EMG_ERR_IO, "path",
                        "%.300s: is not a regular file (a pipe, device or socket), expected a scene file (JSON)", path);
    if ((unsigned long long)sb.st_size > (unsigned long long)EMG_SCENE_MAX_FILE_BYTES)
        return emg_fail(err, EMG_ERR_IO, "path",
                        "%.300s: %lld bytes is larger than %u bytes (the limit for a scene file)", path,
                        (long long)sb.st_size, EMG_SCENE_MAX_FILE_BYTES);
    FILE *f = fopen(path, "rb");
    if (!f) return emg_fail(err, EMG_ERR_IO, "path", "%.300s: cannot open the scene file: %s", path, strerror(errno));
    size_t cap = 65536, len = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return emg_fail(err, EMG_ERR_NOMEM, "path", "%.300s: out of memory reading the scene", path);
    }
    for (;;) {
        if (len == cap) {
            if (cap > EMG_SCENE_MAX_FILE_BYTES) break;
            char *grown = realloc(buf, cap * 2);
            if (!grown) {
                free(buf);
                fclose(f);
                return emg_fail(err, EMG_ERR_NOMEM, "path", "%.300s: out of memory reading the scene", path);
            }
            buf = grown;
            cap *= 2;
        }
        size_t n = fread(buf + len, 1, cap - len, f);
        len += n;
        if (n == 0) break;
    }
    int read_error = ferror(f);
    fclose(f);
    if (read_error) {
        free(buf);
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: read error", path);
    }
    if (len > EMG_SCENE_MAX_FILE_BYTES) {
        free(buf);
        return emg_fail(err, EMG_ERR_IO, "path", "%.300s: larger than %u bytes (the limit for a scene file)", path,
                        EMG_SCENE_MAX_FILE_BYTES);
    }
    emg_status st = emg_scene_load_string(buf, len, path, scene_out, err);
    free(buf);
    return st;
}

emg_status emg_scene_load_default(emg_scene *scene_out, emg_error *err)
{
    return emg_scene_load_string(k_default_scene_json, sizeof k_default_scene_json - 1, "paper-fig3.json (built in)",
                                 scene_out, err);
}

void emg_scene_free(emg_scene *scene)
{
    if (!scene) return;
    free(scene->description);
    free(scene->gyros);
    memset(scene, 0, sizeof *scene);
}
