/*
 * dbc_format.c - a signal's value as text, fast (see dbc.h): `drillhil decode` formats a few
 * million values a second, which snprintf("%.*f") of a double cannot keep up with. A scaled
 * integer signal whose factor and offset are multiples of 10^-decimals has its value on that
 * decimal grid, so it is printed from integer arithmetic, exactly.
 */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <stdlib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dbc/dbc_impl.h"

#define EXACT_LIMIT 9007199254740992.0 /* 2^53: integers a double holds exactly */

/* x * 10^d as an integer, when it is one (within the tolerance of dbc_signal_decimals). */
static bool scaled_integer(double x, int d, long long *out)
{
    double s = x * pow(10.0, d);
    double r = round(s);
    if (!(fabs(r) < EXACT_LIMIT) || fabs(s - r) > 1e-6 * (fabs(s) > 1.0 ? fabs(s) : 1.0)) {
        return false;
    }
    *out = (long long)r;
    return true;
}

int dbc_value_format_init(dbc_value_fmt *f, const dbc_signal *sig)
{
    if (f == NULL || sig == NULL) {
        return -EINVAL;
    }
    memset(f, 0, sizeof *f);
    f->decimals = dbc_signal_decimals(sig);
    if (f->decimals < 0) {
        f->decimals = -1;
        return 0;
    }
    f->plain = !islessgreater(sig->factor, 1.0) && !islessgreater(sig->offset, 0.0);
    f->fixed = !f->plain && scaled_integer(sig->factor, f->decimals, &f->scale) &&
        scaled_integer(sig->offset, f->decimals, &f->bias);
    /* every raw value of the signal within fixed_value's bounds: its checks can be skipped */
    const double most_raw = ldexp(1.0, (int)sig->length);
    f->in_range = f->fixed && sig->length < 62u &&
        fabs((double)f->scale) * most_raw + fabs((double)f->bias) < ldexp(1.0, 61);
    if (f->plain) { /* what factor 1 and offset 0 are on the decimal grid of 0 decimals */
        f->scale = 1;
        f->bias = 0;
    }
    f->word = (f->plain || f->in_range) && sig->length >= 1u && sig->length <= 63u &&
        sig->layout_pos + sig->length <= 64u;
    if (f->word) {
        f->big = sig->order == DBC_MOTOROLA;
        f->is_signed = sig->is_signed;
        f->shift = (uint8_t)(f->big ? 64u - sig->layout_pos - sig->length : sig->layout_pos);
        f->length = (uint8_t)sig->length;
    }
    return 0;
}

/* A signed raw pattern of length bits (< 64) sign-extended: the same as dbc_raw_to_signed. */
static long long sign_extended(uint64_t raw, unsigned length)
{
    const uint64_t m = UINT64_C(1) << (length - 1u);
    const uint64_t r = raw & ((m << 1) - 1u);
    return r & m ? -(long long)((m << 1) - r) : (long long)r;
}

/* The two digits of each number 0..99: one division by 100 per pair of digits. */
static const char PAIRS[201] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                               "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                               "8081828384858687888990919293949596979899";

#define TEXT_AT 64 /* where the text ends in fixed_text's scratch: room for d up to 60 */

/* How many decimal digits v has (1 for 0). */
static size_t digit_count(unsigned long long v)
{
    static const unsigned long long pow10[20] = {1u,
                                                 10u,
                                                 100u,
                                                 1000u,
                                                 10000u,
                                                 100000u,
                                                 1000000u,
                                                 10000000u,
                                                 100000000u,
                                                 1000000000u,
                                                 10000000000u,
                                                 100000000000u,
                                                 1000000000000u,
                                                 10000000000000u,
                                                 100000000000000u,
                                                 1000000000000000u,
                                                 10000000000000000u,
                                                 100000000000000000u,
                                                 1000000000000000000u,
                                                 10000000000000000000u};
    /* without a branch (a value's digits are as random as its bits): log10 from the bit length,
     * one comparison to correct it; v | 1 has v's digits (no power of ten is odd) and 0 has 1 */
    const unsigned guess = (unsigned)(64 - __builtin_clzll(v | 1u)) * 1233u >> 12;
    return guess + 1u - (size_t)((v | 1u) < pow10[guess]);
}

/* v / 10^d with exactly d decimals, written backwards from end: returns the start. The point
 * goes in between the digits as they are made (no move afterwards), two digits per division. */
static char *fixed_back(unsigned long long v, int d, char *end)
{
    char *s = end;
    int left = d;
    for (; left >= 2; left -= 2) {
        const unsigned r = (unsigned)(v % 100u);
        v /= 100u;
        s -= 2;
        memcpy(s, &PAIRS[(size_t)r * 2u], 2);
    }
    if (left == 1) {
        *--s = (char)('0' + v % 10u);
        v /= 10u;
    }
    if (d > 0) {
        *--s = '.';
    }
    for (; v >= 100u; v /= 100u) {
        s -= 2;
        memcpy(s, &PAIRS[(size_t)(v % 100u) * 2u], 2);
    }
    if (v >= 10u) {
        s -= 2;
        memcpy(s, &PAIRS[(size_t)v * 2u], 2);
    } else {
        *--s = (char)('0' + v);
    }
    return s;
}

/* The text of mag / 10^d (d <= 60), after a '-' when neg, into buf (size > 0), NUL-terminated;
 * returns its length. Written in place from its end, its length counted first: no copy. */
static size_t fixed_text(bool neg, unsigned long long mag, int d, char *buf, size_t size)
{
    const size_t digits = digit_count(mag) > (size_t)d + 1u ? digit_count(mag) : (size_t)d + 1u;
    const size_t n = (size_t)neg + digits + (d > 0);
    if (n < size) {
        buf[0] = '-'; /* the first digit's place when !neg: fixed_back writes over it */
        (void)fixed_back(mag, d, buf + n);
        buf[n] = '\0';
        return n;
    }
    char tmp[TEXT_AT + 1];
    char *s = fixed_back(mag, d, tmp + TEXT_AT);
    if (neg) {
        *--s = '-';
    }
    memcpy(buf, s, size - 1u); /* truncated */
    buf[size - 1u] = '\0';
    return size - 1u;
}

/* raw * scale + bias without overflow, or false. */
static bool fixed_value(const dbc_value_fmt *f, const dbc_signal *sig, uint64_t raw, bool *neg, unsigned long long *mag)
{
    long long r;
    if (sig->is_signed) {
        r = (long long)dbc_raw_to_signed(sig, raw);
    } else if (raw <= (uint64_t)LLONG_MAX) {
        r = (long long)raw;
    } else {
        return false;
    }
    long long lim = 4611686018427387903LL; /* 2^62 - 1: the sum below cannot overflow */
    unsigned long long prod;               /* |r| * |scale| > lim, as |r| > lim / |scale| without the division */
    if (r == LLONG_MIN ||
        __builtin_mul_overflow((unsigned long long)llabs(r), (unsigned long long)llabs(f->scale), &prod) ||
        prod > (unsigned long long)lim) {
        return false;
    }
    long long v = r * f->scale;
    if (llabs(f->bias) > lim) {
        return false;
    }
    v += f->bias;
    *neg = v < 0;
    *mag = v < 0 ? (unsigned long long)(-(v + 1)) + 1u : (unsigned long long)v;
    return true;
}

size_t dbc_value_format(const dbc_value_fmt *f, const dbc_signal *sig, uint64_t raw, char *buf, size_t size)
{
    if (f == NULL || sig == NULL || buf == NULL || size == 0) {
        return 0;
    }
    bool neg;
    unsigned long long mag;
    if (f->plain && sig->is_signed) {
        int64_t v = dbc_raw_to_signed(sig, raw);
        return fixed_text(v < 0, v < 0 ? (unsigned long long)(-(v + 1)) + 1u : (unsigned long long)v, 0, buf, size);
    }
    if (f->plain) {
        return fixed_text(false, raw, 0, buf, size);
    }
    if (f->in_range) { /* the usual scaled signal: no bound to check */
        const long long r = sig->is_signed ? sign_extended(raw, sig->length) : (long long)raw;
        const long long v = r * f->scale + f->bias;
        return fixed_text(v < 0, v < 0 ? (unsigned long long)(-(v + 1)) + 1u : (unsigned long long)v, f->decimals, buf,
                          size);
    }
    if (f->fixed && fixed_value(f, sig, raw, &neg, &mag)) {
        return fixed_text(neg, mag, f->decimals, buf, size);
    }
    double v = dbc_raw_to_physical(sig, raw);
    int n = f->decimals < 0 ? snprintf(buf, size, "%.*g", sig->value_type == DBC_VT_FLOAT32 ? 9 : 17, v)
                            : snprintf(buf, size, "%.*f", f->decimals, v);
    return n < 0 ? 0 : ((size_t)n < size ? (size_t)n : size - 1u);
}

size_t dbc_value_format_word(const dbc_value_fmt *f, const uint8_t *data, char *buf)
{
    if (!f->word) {
        return 0;
    }
    const uint64_t raw = (dbc_word(data, f->big) >> f->shift) & ((UINT64_C(1) << f->length) - 1u);
    /* sign-extended without a branch (raw < 2^63): an unsigned signal's sign bit is taken as 0 */
    const uint64_t sign = (uint64_t)f->is_signed << (f->length - 1u);
    const long long v = ((long long)(raw ^ sign) - (long long)sign) * f->scale + f->bias;
    /* the digits straight into buf (a copy of bytes just stored would stall on their forwarding) */
    return fixed_text(v < 0, v < 0 ? 0u - (unsigned long long)v : (unsigned long long)v, f->decimals, buf,
                      DBC_VALUE_WORD_MAX);
}
