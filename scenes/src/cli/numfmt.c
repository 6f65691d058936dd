/* printf's %.<P>g of a double, exactly, without printf (see numfmt.h). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "numfmt.h"

__extension__ typedef unsigned __int128 u128;

/* 10^i, i = 0 .. 19. */
static const uint64_t k_pow10[20] = {1ULL,
                                     10ULL,
                                     100ULL,
                                     1000ULL,
                                     10000ULL,
                                     100000ULL,
                                     1000000ULL,
                                     10000000ULL,
                                     100000000ULL,
                                     1000000000ULL,
                                     10000000000ULL,
                                     100000000000ULL,
                                     1000000000000ULL,
                                     10000000000000ULL,
                                     100000000000000ULL,
                                     1000000000000000ULL,
                                     10000000000000000ULL,
                                     100000000000000000ULL,
                                     1000000000000000000ULL,
                                     10000000000000000000ULL};

/* Most k with m 5^k inside 128 bits for every 53-bit m: 2^53 5^32 < 2^127.4. */
#define MAX_SCALE 32

/* 5^k, k = 0 .. 27 (5^27 < 2^63). */
static const uint64_t k_pow5[28] = {1ULL,
                                    5ULL,
                                    25ULL,
                                    125ULL,
                                    625ULL,
                                    3125ULL,
                                    15625ULL,
                                    78125ULL,
                                    390625ULL,
                                    1953125ULL,
                                    9765625ULL,
                                    48828125ULL,
                                    244140625ULL,
                                    1220703125ULL,
                                    6103515625ULL,
                                    30517578125ULL,
                                    152587890625ULL,
                                    762939453125ULL,
                                    3814697265625ULL,
                                    19073486328125ULL,
                                    95367431640625ULL,
                                    476837158203125ULL,
                                    2384185791015625ULL,
                                    11920928955078125ULL,
                                    59604644775390625ULL,
                                    298023223876953125ULL,
                                    1490116119384765625ULL,
                                    7450580596923828125ULL};

/* floor(m 2^e2 10^k) into *q (when it is below 10^19) and how the rest
 * compares with one half (-1, 0, 1) into *half_cmp; 0 when m 2^e2 10^k does
 * not fit this exact path (k < 0 or too large, a shift out of range). */
static int scaled(uint64_t m, int e2, int k, uint64_t *q, int *half_cmp)
{
    if (k < 0 || k > MAX_SCALE) return 0;
    /* m 5^k: one product up to 5^27, two beyond (2^53 5^27 < 2^116) */
    u128 n = k <= 27 ? (u128)m * k_pow5[k] : (u128)m * k_pow5[27] * k_pow5[k - 27];
    int sh = e2 + k; /* m 2^e2 10^k = n 2^sh */
    if (sh >= 0) {
        if (sh > 60 || (n >> (64 - sh)) != 0) return 0;
        n <<= sh;
        if (n >= (u128)k_pow10[19]) return 0;
        *q = (uint64_t)n;
        *half_cmp = -1; /* an integer: no rest */
        return 1;
    }
    int s = -sh;
    if (s >= 127) return 0;
    u128 whole = n >> s, rest = n & (((u128)1 << s) - 1u), half = (u128)1 << (s - 1);
    if (whole >= (u128)k_pow10[19]) return 0;
    *q = (uint64_t)whole;
    *half_cmp = rest < half ? -1 : (rest > half ? 1 : 0);
    return 1;
}

/* "00" .. "99". */
static const char k_two_digits[201] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                                      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                                      "8081828384858687888990919293949596979899";

int numfmt_g(double value, int precision, char *out)
{
    int n = numfmt_g_exact(value, precision, out);
    if (n >= 0) return n;
    if (value == 0.0 && precision >= 1) {
        /* %g of a zero: "0", or "-0" for -0.0 */
        n = signbit(value) ? 2 : 1;
        memcpy(out, signbit(value) ? "-0" : "0", (size_t)n + 1);
        return n;
    }
    return snprintf(out, 32, "%.*g", precision, value);
}

/* The leading `precision` digits of m 2^e2 (the double of biased exponent
 * `biased`), rounded to nearest, ties to even (printf's rounding), into *q
 * (10^(P-1) <= q < 10^P) and the decimal exponent of the first into *x;
 * 0 when the value is outside the exact path. */
static int leading_digits(uint64_t m, int e2, int biased, int precision, uint64_t *q_out, int *x_out)
{
    /* |value| = (1 + f) 2^(biased - 1023) with log2(1 + f) in [f, f +
     * 0.087]: x starts at floor((biased - 1023 + f) log10(2)), the exponent
     * or one below it (rarely); the loop moves it up when q has a digit too
     * many. */
    double f = (double)(m - (1ULL << 52)) * 0x1p-52;
    int x = (int)floor(((double)(biased - 1023) + f) * 0.30102999566398119521);
    uint64_t q = 0;
    int half_cmp = 0, found = 0;
    for (int tries = 0; tries < 4 && !found; ++tries) {
        if (!scaled(m, e2, precision - 1 - x, &q, &half_cmp)) {
            /* x one below the exponent, one scale past the exact path's */
            if (tries == 0 && precision - 1 - x == MAX_SCALE + 1) {
                ++x;
                continue;
            }
            return 0;
        }
        if (q >= k_pow10[precision]) ++x;
        else if (q < k_pow10[precision - 1]) --x;
        else found = 1;
    }
    if (!found) return 0;
    if (half_cmp > 0 || (half_cmp == 0 && (q & 1u))) ++q;
    if (q == k_pow10[precision]) {
        q = k_pow10[precision - 1];
        ++x;
    }
    *q_out = q;
    *x_out = x;
    return 1;
}

/* q's `precision` digits into digits, two at a time from the last (in 32
 * bits once eight are written). */
static void digits_of(uint64_t q, int precision, char digits[20])
{
    int left = precision; /* digits still to write */
    if (left > 8) {
        uint32_t low = (uint32_t)(q % 100000000u);
        q /= 100000000u;
        for (int k = 0; k < 4; ++k, low /= 100u) memcpy(&digits[left - 2 - 2 * k], &k_two_digits[(low % 100u) * 2], 2);
        left -= 8;
    }
    uint32_t q32 = (uint32_t)q;
    for (; left >= 2; left -= 2, q32 /= 100u) memcpy(&digits[left - 2], &k_two_digits[(q32 % 100u) * 2], 2);
    if (left == 1) digits[0] = (char)('0' + (int)q32);
}

/* %g's layout at p of the `nd` significant digits with the leading one's
 * decimal exponent x: exponent form when x < -4 or x >= precision, else
 * fixed; returns the end (not terminated). */
static char *lay_out(char *p, const char *digits, int nd, int x, int precision)
{
    if (x < -4 || x >= precision) {
        *p++ = digits[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, digits + 1, (size_t)(nd - 1));
            p += nd - 1;
        }
        *p++ = 'e';
        *p++ = x < 0 ? '-' : '+';
        int ax = x < 0 ? -x : x;
        if (ax >= 100) *p++ = (char)('0' + ax / 100);
        *p++ = (char)('0' + ax / 10 % 10);
        *p++ = (char)('0' + ax % 10);
    } else if (x >= 0) {
        int whole = x + 1; /* digits before the point */
        for (int i = 0; i < whole; ++i) *p++ = i < nd ? digits[i] : '0';
        if (nd > whole) {
            *p++ = '.';
            memcpy(p, digits + whole, (size_t)(nd - whole));
            p += nd - whole;
        }
    } else {
        *p++ = '0';
        *p++ = '.';
        for (int i = 0; i < -x - 1; ++i) *p++ = '0';
        memcpy(p, digits, (size_t)nd);
        p += nd;
    }
    return p;
}

int numfmt_g_exact(double value, int precision, char *out)
{
    if (precision < 1 || precision > 17 || !isfinite(value) || value == 0.0) return -1;
    uint64_t bits;
    memcpy(&bits, &value, sizeof bits);
    int negative = (int)(bits >> 63);
    int biased = (int)((bits >> 52) & 0x7ff);
    if (biased == 0) return -1; /* subnormal */
    uint64_t m = (bits & ((1ULL << 52) - 1)) | (1ULL << 52);
    int e2 = biased - 1075; /* |value| = m 2^e2 */
    uint64_t q;
    int x;
    if (!leading_digits(m, e2, biased, precision, &q, &x)) return -1;
    char digits[20];
    digits_of(q, precision, digits);
    int nd = precision; /* significant digits kept: trailing zeros go (no '#') */
    while (nd > 1 && digits[nd - 1] == '0') --nd;
    char *p = out;
    if (negative) *p++ = '-';
    p = lay_out(p, digits, nd, x, precision);
    *p = '\0';
    return (int)(p - out);
}
