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

/* floor(m 2^e2 10^k) into *q (when it is below 10^19) and how the rest
 * compares with one half (-1, 0, 1) into *half_cmp; 0 when m 2^e2 10^k does
 * not fit this exact path (k < 0 or too large, a shift out of range). */
static int scaled(uint64_t m, int e2, int k, uint64_t *q, int *half_cmp)
{
    if (k < 0 || k > MAX_SCALE) return 0;
    u128 n = (u128)m;
    for (int i = 0; i < k; ++i) n *= 5u;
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

int numfmt_g(double value, int precision, char *out)
{
    int n = numfmt_g_exact(value, precision, out);
    return n >= 0 ? n : snprintf(out, 32, "%.*g", precision, value);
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
    /* the decimal exponent of the leading digit, then q = the leading
     * `precision` digits: 10^(P-1) <= q < 10^P */
    int x = (int)floor(log10(fabs(value)));
    uint64_t q = 0;
    int half_cmp = 0, found = 0;
    for (int tries = 0; tries < 3 && !found; ++tries) {
        if (!scaled(m, e2, precision - 1 - x, &q, &half_cmp)) {
            /* log10 rounded up to the next power of ten (99999999999999984) */
            if (tries == 0 && precision - 1 - x == -1) {
                --x;
                continue;
            }
            return -1;
        }
        if (q >= k_pow10[precision]) ++x;
        else if (q < k_pow10[precision - 1]) --x;
        else found = 1;
    }
    if (!found) return -1;
    /* round to nearest, ties to even (printf's rounding) */
    if (half_cmp > 0 || (half_cmp == 0 && (q & 1u))) ++q;
    if (q == k_pow10[precision]) {
        q = k_pow10[precision - 1];
        ++x;
    }
    char digits[20];
    for (int i = precision - 1; i >= 0; --i) {
        digits[i] = (char)('0' + (int)(q % 10u));
        q /= 10u;
    }
    int nd = precision; /* significant digits kept: trailing zeros go (no '#') */
    while (nd > 1 && digits[nd - 1] == '0') --nd;
    char *p = out;
    if (negative) *p++ = '-';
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
    *p = '\0';
    return (int)(p - out);
}
