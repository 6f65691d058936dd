/* numfmt.h: printf's "%.<P>g" of a double, the same characters, about ten
 * times faster than printf for the CSV files of the command (1.4 million
 * numbers for the default comparison's data file). Hand-written because no
 * C library in Debian 12 formats a double at a given precision faster than
 * printf ({fmt} and double-conversion are C++); it stays small by handling
 * only what it can do exactly in 128-bit integers and handing the rest to
 * snprintf, and tests/scenes/test_numfmt.c holds it to printf's output. */
#ifndef EMGYRO_NUMFMT_H
#define EMGYRO_NUMFMT_H

/* Write `value` as snprintf(out, 32, "%.*g", precision, value) would (1 <=
 * precision <= 17; other precisions, zero, subnormal, non-finite and very
 * large or very small values go through snprintf itself) into out (at
 * least 32 bytes); returns the length. Exact: the digits are those of the
 * double's exact value rounded to nearest, ties to even, in 128-bit integer
 * arithmetic. */
int numfmt_g(double value, int precision, char *out);

/* The same without the snprintf fallback: -1 (out untouched) for what
 * numfmt_g hands to snprintf; it formats every value from 1e-16 to 1e17 at
 * precision 17 (from 1e-24 to 1e9 at precision 9). */
int numfmt_g_exact(double value, int precision, char *out);

#endif
