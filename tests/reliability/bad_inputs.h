/* bad_inputs.h: the table of bad inputs. Every row is one thing wrong with a
 * scene or a command line, with what must come back: the loader's status,
 * the error's field (loader rows), the exit status of `emgyro` and a
 * substring of the message. Used by rel_test_scene_bad (loader rows, through
 * emg_scene_load_string / emg_scene_load_file) and rel_test_cli_bad (every
 * row, against the emgyro binary). */
#ifndef BAD_INPUTS_H
#define BAD_INPUTS_H

#include "emgyro/status.h"
#include "rel_scene.h"

/* Inputs too big to write in a row: made by the tests in a temp folder. */
typedef enum rel_special {
    REL_PLAIN = 0,   /* the scene text of (where, key, value) */
    REL_DIRECTORY,   /* the scene path is a directory */
    REL_NO_FILE,     /* the scene path does not exist */
    REL_FIFO,        /* the scene path is a FIFO with no writer (opening it would block forever) */
    REL_HUGE_FILE,   /* a 100 MB file (a valid scene padded with spaces) */
    REL_MANY_GYROS,  /* 10^6 gyros */
    REL_DEEP_NESTING /* 100000 nested arrays as the value of "gyros" */
} rel_special;

typedef struct bad_input {
    const char *label;
    rel_special special;
    rel_where where;
    const char *key;
    const char *value;  /* JSON text; NULL removes the key */
    emg_status status;  /* the loader's status; EMG_OK: the scene loads, the command line is what is bad */
    const char *field;  /* the loader's err.field (NULL: not checked) */
    const char *cli;    /* emgyro arguments; the scene path goes after the first word; {tmp} is the
                          * temp folder, {scene} the scene's path */
    int exit_status;    /* of emgyro */
    const char *needle; /* substring of the message (err.message, or emgyro's stderr) */
} bad_input;

#define RUN "run --engine rk4"
/* 40 and 320 zeros, for number literals longer than any fixed buffer */
#define ZEROS40 "0000000000000000000000000000000000000000"
#define ZEROS320 ZEROS40 ZEROS40 ZEROS40 ZEROS40 ZEROS40 ZEROS40 ZEROS40 ZEROS40

static const bad_input k_bad_inputs[] = {
    /* ---- required keys missing ---- */
    {"gyros missing", REL_PLAIN, REL_TOP, "gyros", NULL, EMG_ERR_PARSE, "gyros", RUN, 2,
     "gyros: missing (required: an array of 1 to 100000 gyro objects)"},
    {"A missing", REL_PLAIN, REL_GYRO, "A", NULL, EMG_ERR_PARSE, "gyros[0].A", RUN, 2, "gyros[0].A: missing"},
    {"C missing", REL_PLAIN, REL_GYRO, "C", NULL, EMG_ERR_PARSE, "gyros[0].C", RUN, 2, "gyros[0].C: missing"},
    {"mass missing", REL_PLAIN, REL_GYRO, "mass", NULL, EMG_ERR_PARSE, "gyros[0].mass", RUN, 2,
     "gyros[0].mass: missing"},
    {"newtonian lambda without distance", REL_PLAIN, REL_TOP, "newtonian", "{\"lambda\": 1}", EMG_ERR_PARSE,
     "newtonian.distance", RUN, 2, "\"lambda\" and \"distance\" must be given together"},
    {"newtonian empty", REL_PLAIN, REL_TOP, "newtonian", "{}", EMG_ERR_PARSE, "newtonian", RUN, 2, "newtonian: empty"},
    /* ---- wrong types ---- */
    {"name a number", REL_PLAIN, REL_TOP, "name", "5", EMG_ERR_PARSE, "name", RUN, 2,
     "name: 5 is a number, expected a string"},
    {"description an array", REL_PLAIN, REL_TOP, "description", "[]", EMG_ERR_PARSE, "description", RUN, 2,
     "expected a string"},
    {"gravity a string", REL_PLAIN, REL_TOP, "gravity", "\"9.81\"", EMG_ERR_PARSE, "gravity", RUN, 2,
     "gravity: \"9.81\" is a string, expected a number"},
    {"magnetic_field a number", REL_PLAIN, REL_TOP, "magnetic_field", "0.05", EMG_ERR_PARSE, "magnetic_field", RUN, 2,
     "expected an array of 3 numbers"},
    {"magnetic_field 2 elements", REL_PLAIN, REL_TOP, "magnetic_field", "[0, 0]", EMG_ERR_PARSE, "magnetic_field", RUN,
     2, "has 2 elements, expected an array of 3 numbers"},
    {"magnetic_field element a string", REL_PLAIN, REL_TOP, "magnetic_field", "[0, \"a\", 0]", EMG_ERR_PARSE,
     "magnetic_field[1]", RUN, 2, "magnetic_field[1]: \"a\" is a string, expected a number"},
    {"newtonian a number", REL_PLAIN, REL_TOP, "newtonian", "3", EMG_ERR_PARSE, "newtonian", RUN, 2,
     "expected an object"},
    {"dt a string", REL_PLAIN, REL_TOP, "dt", "\"1e-3\"", EMG_ERR_PARSE, "dt", RUN, 2, "expected a number"},
    {"t_end null", REL_PLAIN, REL_TOP, "t_end", "null", EMG_ERR_PARSE, "t_end", RUN, 2,
     "t_end: null is null, expected a number"},
    {"output_every a boolean", REL_PLAIN, REL_TOP, "output_every", "true", EMG_ERR_PARSE, "output_every", RUN, 2,
     "is a boolean, expected a number"},
    {"gyros an object", REL_PLAIN, REL_TOP, "gyros", "{}", EMG_ERR_PARSE, "gyros", RUN, 2,
     "expected an array of gyro objects"},
    {"gyro a number", REL_PLAIN, REL_TOP, "gyros", "[1]", EMG_ERR_PARSE, "gyros[0]", RUN, 2,
     "gyros[0]: 1 is a number, expected an object"},
    {"A a string", REL_PLAIN, REL_GYRO, "A", "\"1\"", EMG_ERR_PARSE, "gyros[0].A", RUN, 2, "expected a number"},
    {"C an array", REL_PLAIN, REL_GYRO, "C", "[1.3]", EMG_ERR_PARSE, "gyros[0].C", RUN, 2, "expected a number"},
    {"mass an object", REL_PLAIN, REL_GYRO, "mass", "{}", EMG_ERR_PARSE, "gyros[0].mass", RUN, 2,
     "is an object, expected a number"},
    {"com_offset a boolean", REL_PLAIN, REL_GYRO, "com_offset", "false", EMG_ERR_PARSE, "gyros[0].com_offset", RUN, 2,
     "expected a number"},
    {"charge a string", REL_PLAIN, REL_GYRO, "charge", "\"big\"", EMG_ERR_PARSE, "gyros[0].charge", RUN, 2,
     "expected a number"},
    {"charge_offset null", REL_PLAIN, REL_GYRO, "charge_offset", "null", EMG_ERR_PARSE, "gyros[0].charge_offset", RUN,
     2, "expected a number"},
    {"fixed_point a string", REL_PLAIN, REL_GYRO, "fixed_point", "\"origin\"", EMG_ERR_PARSE, "gyros[0].fixed_point",
     RUN, 2, "expected an array of 3 numbers"},
    {"euler 2 elements", REL_PLAIN, REL_GYRO, "euler", "[0, 0.5]", EMG_ERR_PARSE, "gyros[0].euler", RUN, 2,
     "has 2 elements"},
    {"w_body element a string", REL_PLAIN, REL_GYRO, "w_body", "[0, 0, \"fast\"]", EMG_ERR_PARSE, "gyros[0].w_body[2]",
     RUN, 2, "expected a number"},
    {"damping a number", REL_PLAIN, REL_GYRO, "damping", "1", EMG_ERR_PARSE, "gyros[0].damping", RUN, 2,
     "expected an object"},
    {"damping.I1 a string", REL_PLAIN, REL_GYRO, "damping", "{\"I1\": \"x\"}", EMG_ERR_PARSE, "gyros[0].damping.I1",
     RUN, 2, "expected a number"},
    /* ---- unknown and duplicate keys ---- */
    {"unknown top key", REL_PLAIN, REL_TOP, "gravty", "9.81", EMG_ERR_PARSE, "gravty", RUN, 2,
     "unknown key \"gravty\" (allowed here: name, description, gravity"},
    {"unknown gyro key", REL_PLAIN, REL_GYRO, "mas", "1", EMG_ERR_PARSE, "gyros[0].mas", RUN, 2, "unknown key \"mas\""},
    {"unknown damping key", REL_PLAIN, REL_GYRO, "damping", "{\"I2\": 1}", EMG_ERR_PARSE, "gyros[0].damping.I2", RUN, 2,
     "unknown key \"I2\" (allowed here: I1, I3, tau3)"},
    {"unknown newtonian key", REL_PLAIN, REL_TOP, "newtonian", "{\"M\": 1}", EMG_ERR_PARSE, "newtonian.M", RUN, 2,
     "unknown key \"M\""},
    {"duplicate key", REL_PLAIN, REL_GYRO, "A", "1.0, \"A\": 2.0", EMG_ERR_PARSE, "gyros[0].A", RUN, 2,
     "appears twice"},
    {"newtonian both forms", REL_PLAIN, REL_TOP, "newtonian", "{\"N\": 1, \"lambda\": 1, \"distance\": 2}",
     EMG_ERR_PARSE, "newtonian", RUN, 2, "not both forms"},
    /* ---- non-finite (JSON has no NaN: a literal that overflows a double) ---- */
    {"A overflows", REL_PLAIN, REL_GYRO, "A", "1e999", EMG_ERR_INVALID, "gyros[0].A", RUN, 2, "is not a finite number"},
    {"gravity overflows", REL_PLAIN, REL_TOP, "gravity", "-1e999", EMG_ERR_INVALID, "gravity", RUN, 2,
     "not a finite number"},
    {"w_body overflows", REL_PLAIN, REL_GYRO, "w_body", "[0, 0, 1e400]", EMG_ERR_INVALID, "gyros[0].w_body[2]", RUN, 2,
     "not a finite number"},
    {"dt overflows", REL_PLAIN, REL_TOP, "dt", "1e400", EMG_ERR_INVALID, "dt", RUN, 2, "not a finite number"},
    {"dt underflows", REL_PLAIN, REL_TOP, "dt", "1e-400", EMG_ERR_INVALID, "dt", RUN, 2,
     "dt: 1e-400 underflows: its magnitude is below the smallest normal double"},
    {"A underflows to a denormal", REL_PLAIN, REL_GYRO, "A", "-4.9e-324", EMG_ERR_INVALID, "gyros[0].A", RUN, 2,
     "gyros[0].A: -4.9e-324 underflows"},
    {"magnetic_field element underflows", REL_PLAIN, REL_TOP, "magnetic_field", "[0, 1e-320, 0]", EMG_ERR_INVALID,
     "magnetic_field[1]", RUN, 2, "magnetic_field[1]: 1e-320 underflows"},
    {"charge a denormal written with 320 zeros", REL_PLAIN, REL_GYRO, "charge", "0." ZEROS320 "1", EMG_ERR_INVALID,
     "gyros[0].charge", RUN, 2,
     "gyros[0].charge: 0.000000000000000000...000000000001 (a literal of 323 characters) "
     "underflows"},
    {"dt 0 written with 400 zeros and a 1", REL_PLAIN, REL_TOP, "dt", "0." ZEROS320 ZEROS40 ZEROS40 "1",
     EMG_ERR_INVALID, "dt", RUN, 2,
     "(a literal of 403 characters) underflows: its magnitude is below the smallest "
     "normal double, 2.2250738585072014e-308, and would be read as 0"},
    {"a control byte between tokens", REL_PLAIN, REL_RAW, NULL, "{\"name\": \"x\",\x1b \"gyros\": []}", EMG_ERR_PARSE,
     "json", RUN, 2, ":1:14: malformed JSON: the control byte 0x1B between tokens (allowed there: space, tab"},
    {"a raw tab inside a string", REL_PLAIN, REL_TOP, "description", "\"a\tb\"", EMG_ERR_PARSE, "json", RUN, 2,
     ":1:34: malformed JSON: the control character 0x09 inside a string (JSON strings hold control characters only "
     "escaped, e.g. \\u0009)"},
    {"a raw line feed inside a string (a name on two lines)", REL_PLAIN, REL_TOP, "name", "\"to\np\"", EMG_ERR_PARSE,
     "json", RUN, 2,
     "malformed JSON: the control character 0x0A inside a string (JSON strings hold control characters"},
    {"name holding \\u0000", REL_PLAIN, REL_TOP, "name", "\"top\\u0000secret\"", EMG_ERR_INVALID, "name", RUN, 2,
     ":1:14: name: the string holds \\u0000 (NUL), which would cut it short there"},
    {"name holding an escaped ESC", REL_PLAIN, REL_TOP, "name", "\"\\u001b[31mred\"", EMG_ERR_INVALID, "name", RUN, 2,
     "name: the control character U+001B at byte 1 (allowed: a one-line name without control characters"},
    {"unknown key holding an escaped ESC", REL_PLAIN, REL_TOP, "\\u001b[2J", "1", EMG_ERR_PARSE, "\\x1b[2J", RUN, 2,
     "unknown key \"\\x1b[2J\" (allowed here:"},
    {"name not UTF-8", REL_PLAIN, REL_TOP, "name", "\"top\xff\xfe\"", EMG_ERR_PARSE, "utf8", "oracle --json", 2,
     "the byte 0xFF is not UTF-8 (allowed: UTF-8 text"},
    {"description an overlong UTF-8 form", REL_PLAIN, REL_TOP, "description", "\"\xc0\xaf\"", EMG_ERR_PARSE, "utf8",
     RUN, 2, "the byte 0xC0 is not UTF-8"},
    {"name a UTF-16 surrogate in UTF-8", REL_PLAIN, REL_TOP, "name", "\"\xed\xa0\x80\"", EMG_ERR_PARSE, "utf8", RUN, 2,
     "the byte 0xED is not UTF-8"},
    {"tau3 overflows", REL_PLAIN, REL_GYRO, "damping", "{\"tau3\": -1e309}", EMG_ERR_INVALID, "gyros[0].damping.tau3",
     RUN, 2, "not a finite number"},
    {"w_body whose energy overflows", REL_PLAIN, REL_GYRO, "w_body", "[0, 0, 1e300]", EMG_ERR_INVALID,
     "gyros[0].w_body", RUN, 2, "gives an energy of inf J, beyond a double"},
    /* ---- zero or negative where not allowed ---- */
    {"A zero", REL_PLAIN, REL_GYRO, "A", "0", EMG_ERR_INVALID, "gyros[0].A", RUN, 2, "must be > 0"},
    {"A negative", REL_PLAIN, REL_GYRO, "A", "-1", EMG_ERR_INVALID, "gyros[0].A", RUN, 2, "A = -1 kg m^2 must be > 0"},
    {"C zero", REL_PLAIN, REL_GYRO, "C", "0", EMG_ERR_INVALID, "gyros[0].C", RUN, 2, "must be > 0"},
    {"mass zero", REL_PLAIN, REL_GYRO, "mass", "0", EMG_ERR_INVALID, "gyros[0].mass", RUN, 2,
     "mass = 0 kg must be > 0"},
    {"mass negative", REL_PLAIN, REL_GYRO, "mass", "-2", EMG_ERR_INVALID, "gyros[0].mass", RUN, 2, "must be > 0"},
    {"gravity negative", REL_PLAIN, REL_TOP, "gravity", "-9.81", EMG_ERR_INVALID, "gravity", RUN, 2,
     "-9.8100000000000005 m/s^2 is negative (allowed: >= 0"},
    {"dt zero", REL_PLAIN, REL_TOP, "dt", "0", EMG_ERR_INVALID, "dt", RUN, 2, "dt: 0 s is not > 0"},
    {"dt negative", REL_PLAIN, REL_TOP, "dt", "-1e-3", EMG_ERR_INVALID, "dt", RUN, 2, "is not > 0"},
    {"t_end zero", REL_PLAIN, REL_TOP, "t_end", "0", EMG_ERR_INVALID, "t_end", RUN, 2, "t_end: 0 s is not > 0"},
    {"t_end negative", REL_PLAIN, REL_TOP, "t_end", "-5", EMG_ERR_INVALID, "t_end", RUN, 2, "is not > 0"},
    {"output_every zero", REL_PLAIN, REL_TOP, "output_every", "0", EMG_ERR_INVALID, "output_every", RUN, 2,
     "0 is not a whole number >= 1"},
    {"output_every fractional", REL_PLAIN, REL_TOP, "output_every", "2.5", EMG_ERR_INVALID, "output_every", RUN, 2,
     "2.5 is not a whole number >= 1"},
    {"I1 negative", REL_PLAIN, REL_GYRO, "damping", "{\"I1\": -0.1}", EMG_ERR_INVALID, "gyros[0].damping.I1", RUN, 2,
     "I1 = -0.1 N m s must be >= 0"},
    {"I3 negative", REL_PLAIN, REL_GYRO, "damping", "{\"I3\": -1}", EMG_ERR_INVALID, "gyros[0].damping.I3", RUN, 2,
     "must be >= 0"},
    {"newtonian distance zero", REL_PLAIN, REL_TOP, "newtonian", "{\"lambda\": 1, \"distance\": 0}", EMG_ERR_INVALID,
     "newtonian.distance", RUN, 2, "0 m is not > 0"},
    {"newtonian direction zero", REL_PLAIN, REL_TOP, "newtonian", "{\"N\": 1, \"direction\": [0, 0, 0]}",
     EMG_ERR_INVALID, "newtonian.direction", RUN, 2, "has zero length"},
    /* ---- out of range ---- */
    {"C > 2A", REL_PLAIN, REL_GYRO, "C", "2.5", EMG_ERR_INVALID, "gyros[0].C", RUN, 2, "C = 2.5 kg m^2 must be <= 2A"},
    {"com_offset far outside", REL_PLAIN, REL_GYRO, "com_offset", "2", EMG_ERR_INVALID, "gyros[0].com_offset", RUN, 2,
     "com_offset = 2 m puts the centre of mass"},
    {"com_offset breaks A_cm >= C/2", REL_PLAIN, REL_GYRO, "com_offset", "-0.6", EMG_ERR_INVALID, "gyros[0].com_offset",
     RUN, 2, "allowed: |com_offset| <= sqrt((A - C/2)/mass)"},
    {"name empty", REL_PLAIN, REL_TOP, "name", "\"\"", EMG_ERR_INVALID, "name", RUN, 2,
     "a name of 0 characters (allowed: 1 to 127)"},
    {"name too long", REL_PLAIN, REL_TOP, "name",
     "\"nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn"
     "nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn\"",
     EMG_ERR_INVALID, "name", RUN, 2, "a name of 158 characters (allowed: 1 to 127)"},
    {"t_end / dt too many steps", REL_PLAIN, REL_TOP, "t_end", "1e7", EMG_ERR_INVALID, "t_end", RUN, 2,
     "(allowed: at most 2000000000 steps)"},
    {"gyros empty", REL_PLAIN, REL_TOP, "gyros", "[]", EMG_ERR_INVALID, "gyros", RUN, 2,
     "0 gyros (allowed: 1 to 100000)"},
    {"10^6 gyros", REL_MANY_GYROS, REL_NONE, NULL, NULL, EMG_ERR_INVALID, "gyros", RUN, 2,
     "1000000 gyros (allowed: 1 to 100000)"},
    /* ---- not a scene at all ---- */
    {"empty file", REL_PLAIN, REL_RAW, NULL, "", EMG_ERR_PARSE, "", RUN, 2,
     ":1:1: malformed JSON: unexpected end of input"},
    {"only spaces", REL_PLAIN, REL_RAW, NULL, "  \n ", EMG_ERR_PARSE, "", RUN, 2, "unexpected end of input"},
    {"top level an array", REL_PLAIN, REL_RAW, NULL, "[1, 2]", EMG_ERR_PARSE, "", RUN, 2,
     "the top level is an array, expected an object"},
    {"truncated", REL_PLAIN, REL_RAW, NULL, "{\"gyros\": [{\"A\": 1,", EMG_ERR_PARSE, "", RUN, 2,
     "the end of the input: is it cut short?"},
    {"single quotes", REL_PLAIN, REL_RAW, NULL, "{\n  'gyros': []\n}", EMG_ERR_PARSE, "", RUN, 2,
     ":2:4: malformed JSON: syntax error at"},
    {"trailing garbage", REL_PLAIN, REL_RAW, NULL, "{\"gyros\": []} x", EMG_ERR_PARSE, "", RUN, 2,
     ":1:15: malformed JSON: text after the end of the top-level object"},
    {"binary bytes", REL_PLAIN, REL_RAW, NULL, "\x01\xff\xfe{", EMG_ERR_PARSE, "", RUN, 2,
     "malformed JSON: syntax error"},
    {"deeply nested", REL_DEEP_NESTING, REL_NONE, NULL, NULL, EMG_ERR_PARSE, "", RUN, 2,
     "malformed JSON: nested more than 1000 levels deep"},
    {"100 MB file", REL_HUGE_FILE, REL_NONE, NULL, NULL, EMG_ERR_IO, "path", RUN, 2, "(the limit for a scene file)"},
    {"a directory", REL_DIRECTORY, REL_NONE, NULL, NULL, EMG_ERR_IO, "path", RUN, 2,
     "is a directory, expected a scene file"},
    {"a FIFO with no writer", REL_FIFO, REL_NONE, NULL, NULL, EMG_ERR_IO, "path", RUN, 2,
     "is not a regular file (a pipe, device or socket)"},
    {"no such file", REL_NO_FILE, REL_NONE, NULL, NULL, EMG_ERR_IO, "path", RUN, 2,
     "cannot open the scene file: No such file or directory"},
    /* ---- a step too large for a stiff Lorentz term (h Q B l^2 / A = 3 at 60 Hz): the engine blows up, and its
     * warning, which says why, is printed with the failure ---- */
    {"stiff Lorentz term at 60 Hz in ODE", REL_PLAIN, REL_RAW, NULL,
     "{\"name\": \"stiff\", \"gravity\": 9.81, \"magnetic_field\": [0, 0, 1], \"dt\": 0.016666666666666666, "
     "\"t_end\": 1, \"gyros\": [{\"A\": 1, \"C\": 1.3, \"mass\": 1, \"com_offset\": 0.4, \"charge\": 180, "
     "\"charge_offset\": 1, \"euler\": [0, 0.7, 0], \"w_body\": [0, 0.5, 20]}]}",
     EMG_OK, NULL, "run --engine ode", 1,
     "emgyro run: warning from ode: ode: 10 step(s) too large for a Lorentz term: h |Q B l^2| / A up to 3 > 1"},
    /* ---- the Euler form at its singularity (the averaged predictor needs sin(theta) > 0) ---- */
    {"theta 0 for the Euler form", REL_PLAIN, REL_GYRO, "euler", "[0, 0, 0]", EMG_OK, NULL, "run --engine averaged", 1,
     "sin(theta0) = 0 (theta0 = 0 rad) is below"},
    {"theta pi for the Euler form", REL_PLAIN, REL_GYRO, "euler", "[0, 3.141592653589793, 0]", EMG_OK, NULL,
     "run --engine averaged", 1, "the Euler angles are undefined on the vertical"},
    {"averaged over a horizon its closed form overflows", REL_PLAIN, REL_GYRO, "damping", "{\"I3\": 1e5}", EMG_OK, NULL,
     "run --engine averaged", 1, "exceeds 700 (I3 = 100000 N m s"},
    /* ---- the command line ---- */
    {"--dt 0", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --dt 0", 2,
     "--dt = \"0\" is not allowed (allowed: a finite number from 2.2250738585072014e-308, the smallest normal "
     "double)"},
    {"--dt a denormal", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --dt 1e-320", 2,
     "--dt = \"1e-320\" is not allowed: it is below the smallest normal double, so it reads as 0 or a denormal "
     "(allowed: a finite number from 2.2250738585072014e-308"},
    {"--csv= with an empty value", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --csv=", 2,
     "option --csv needs a value, got an empty one (usage: --csv VALUE or --csv=VALUE)"},
    {"--plot - (run)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --plot -", 2,
     "emgyro run: --plot - is not allowed: the plot needs a file name"},
    {"--plot=- (compare)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, "compare --engines rk4 --t-end 0.1 --plot=-",
     2, "emgyro compare: --plot - is not allowed: the plot needs a file name"},
    {"--dt negative", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --dt -1e-3", 2,
     "--dt = \"-1e-3\" is not allowed"},
    {"--dt not a number", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --dt 1ms", 2,
     "--dt = \"1ms\" is not allowed"},
    {"--dt nan", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --dt=nan", 2, "--dt = \"nan\" is not allowed"},
    {"--dt larger than t_end (run)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --dt 0.5", 2,
     "the step dt = 0.5 s is larger than t_end = 0.01 s (allowed: dt <= t_end)"},
    {"--dt larger than t_end (compare)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4 --dt 1 --t-end 0.5", 2, "dt = 1 s is larger than t_end = 0.5 s"},
    {"--dt larger than t_end (converge)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "converge --engines rk4 --dt 0.02", 2, "dt = 0.02 s is larger than t_end = 0.01 s"},
    {"--t-end inf", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --t-end inf", 2,
     "--t-end = \"inf\" is not allowed"},
    {"--t-end too many steps (run)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --t-end 1e9", 2,
     "steps is too many (allowed: at most 2e9)"},
    {"--t-end too many steps (compare)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4 --t-end 1e12", 2, "steps is too many (allowed: at most 2e9)"},
    {"--levels too many steps (converge)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "converge --engines rk4 --t-end 1e6 --levels 12", 2, "steps is too many (allowed: at most 2e9)"},
    {"unbounded rk4 reference (total work)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4 --t-end 10 --ref rk4 --ref-tol 1e-300 --ref-max-halvings 24", 2,
     "up to 3.36e+11 steps of the rk4 reference's 24 levels"},
    {"unbounded reference, default dop853", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4 --t-end 10 --ref-tol 1e-300 --ref-max-halvings 24", 2,
     "reference tolerance 1e-300 is not allowed with the dop853 reference (allowed: >= 1e-12"},
    {"total work of converge", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "converge --engines rk4,ode --t-end 1e4 --levels 8 --ref rk4", 2, "more than the 2e+10 allowed"},
    {"stored states count every trajectory", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4,ode --t-end 10000 --every 1 --ref rk4 --ref-max-halvings 1 --plot {tmp}/p.png", 2,
     "x 4 trajectories held at once is 40000004 states, more than the 20000000"},
    {"--ref unknown", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, "compare --engines rk4 --ref euler", 2,
     "--ref \"euler\" is not a reference (allowed: dop853, rk4)"},
    {"--every 0", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --every 0", 2,
     "--every = \"0\" is not allowed (allowed: a whole number from 1"},
    {"--dt without its value", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --dt", 2,
     "option --dt needs a value"},
    {"unknown option", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --fast", 2, "unknown option \"--fast\""},
    {"unknown engine", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, "run --engine havok", 2,
     "unknown engine \"havok\""},
    {"unknown engine in a list", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, "compare --engines rk4,havok", 2,
     "unknown engine \"havok\""},
    {"--levels out of range", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, "converge --levels 1", 2,
     "--levels = \"1\" is not allowed (allowed: a whole number from 2 to 12)"},
    {"unknown command", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, "simulate", 2, "unknown command \"simulate\""},
    {"unwritable output (no such folder)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     RUN " --csv {tmp}/no-such-folder/out.csv", 1, "no-such-folder/out.csv: No such file or directory"},
    {"output path is a directory", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --csv {tmp}/outdir", 1,
     "outdir: Is a directory (give a file name)"},
    {"plot path is a directory", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4 --plot {tmp}/outdir", 1, "outdir: Is a directory (give a file name)"},
    {"unwritable plot path", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4 --plot {tmp}/no-such-folder/p.png", 1, "no-such-folder/p.png: No such file or directory"},
    {"plot path with a newline (a gnuplot command)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     RUN " --plot {tmp}/a\n!touch\n#.png", 2, "holds the control character 0x0a"},
    {"--plot-timeout 0", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --plot {tmp}/p.png --plot-timeout 0", 2,
     "--plot-timeout = \"0\" is not allowed (allowed: a finite number from 2.2250738585072014e-308"},
    {"output is the scene (run --csv)", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --csv {scene}", 2,
     "is the same file as the input"},
    {"run: CSV and --json both on stdout", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --json - --csv -", 2,
     "cannot both go to standard output"},
    {"run: --json is the scene", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL, RUN " --json {scene}", 2,
     "is the same file as the input"},
    {"compare: --plot is the scene", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     "compare --engines rk4 --t-end 0.1 --plot {scene}", 2, "is the same file as the input"},
    {"run: --json and --csv the same file", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     RUN " --json {tmp}/outdir/a --csv {tmp}/outdir/a", 2, "are the same file"},
    {"compare --strict with an engine that cannot run the scene", REL_PLAIN, REL_GYRO, "euler", "[0, 0, 0]", EMG_OK,
     NULL, "compare --engines rk4,averaged --strict", 1,
     "emgyro compare: --strict: 1 of 2 engines failed or were unavailable"},
    {"converge where no engine gives an order", REL_PLAIN, REL_GYRO, "euler", "[0, 0, 0]", EMG_OK, NULL,
     "converge --engines averaged", 1, "emgyro converge: no engine gave an order"},
    {"run: --json is the file standard output goes to", REL_PLAIN, REL_NONE, NULL, NULL, EMG_OK, NULL,
     RUN " --json {tmp}/cap/out", 2, "is the same file as standard output"},
    {"oracle: bad scene", REL_PLAIN, REL_GYRO, "C", "2.5", EMG_ERR_INVALID, "gyros[0].C", "oracle", 2, "must be <= 2A"},
    {"compare: bad scene", REL_PLAIN, REL_GYRO, "mass", "-1", EMG_ERR_INVALID, "gyros[0].mass", "compare", 2,
     "must be > 0"},
    {"converge: bad scene", REL_PLAIN, REL_TOP, "dt", "0", EMG_ERR_INVALID, "dt", "converge", 2, "is not > 0"},
};

#define BAD_INPUT_COUNT ((int)(sizeof k_bad_inputs / sizeof k_bad_inputs[0]))

#endif
