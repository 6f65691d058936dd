/* scene_text.h: checks of a scene's raw JSON text that the JSON reader
 * does not make (internal to the scene loader). */
#ifndef EMGYRO_SCENE_TEXT_H
#define EMGYRO_SCENE_TEXT_H

#include <stddef.h>
#include "emgyro/status.h"

/* Line and column (1-based) of byte offset `pos` in `text`. */
void emg_scene_text_line_column(const char *text, size_t pos, int *line, int *column);

/* Byte offset of the first control character in the NUL-terminated `s`
 * (U+0000-U+001F, U+007F or a C1 control U+0080-U+009F, which a terminal
 * may act on), or -1 when it holds none. */
long emg_scene_text_control_at(const char *s);

/* 1 when the `len` bytes of `text` are all JSON white space (or NUL). */
int emg_scene_text_blank(const char *text, size_t len);

/* Depth of [ and { nesting at byte `pos` of `text` (strings skipped). */
long emg_scene_text_depth_at(const char *text, size_t pos);

/* Refuse what the reader would turn into a value the file does not hold:
 * bytes that are not UTF-8 (a scene is UTF-8 text; a name with other bytes
 * would reach the command's JSON output), and a non-zero number literal
 * below the doubles' normal range (1e-400 would read as 0, 1e-320 as a
 * denormal; the whole literal is read, whatever its length), what RFC 8259
 * refuses but the reader skips or keeps (a control byte, NUL included,
 * between tokens; a raw control character inside a string), and a string
 * holding \u0000 (the reader would cut it short there). Call on text the
 * JSON reader accepted. `source` names the text in messages. Returns
 * EMG_OK, or EMG_ERR_PARSE (not UTF-8: err->field "utf8"; a control byte:
 * "json") / EMG_ERR_INVALID (an underflow or \u0000: err->field the key
 * path, e.g. "gyros[0].A"), with the line, column, the byte or literal and
 * what is allowed in err; EMG_ERR_NOMEM when a literal cannot be copied. */
emg_status emg_scene_text_check(const char *text, size_t len, const char *source, emg_error *err);

#endif
