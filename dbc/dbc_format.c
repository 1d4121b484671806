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
    return 0;
}

/* Digits of v (v >= 0) into the end of tmp; returns where they start. */
static char *digits_of(unsigned long long v, char *end)
{
    do {
        *--end = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0);
    return end;
}

/* v / 10^d with exactly d decimals (d <= 15). */
static size_t fixed_text(bool neg, unsigned long long mag, int d, char *buf, size_t size)
{
    char tmp[48];
    char *end = tmp + sizeof tmp;
    char *s = digits_of(mag, end);
    while (end - s <= d) { /* at least one digit before the point */
        *--s = '0';
    }
    if (d > 0) { /* open the point: the integer digits move one place left */
        size_t ilen = (size_t)(end - s) - (size_t)d;
        memmove(s - 1, s, ilen);
        s--;
        s[ilen] = '.';
    }
    if (neg) {
        *--s = '-';
    }
    size_t n = (size_t)(end - s);
    n = n < size ? n : size - 1u;
    memcpy(buf, s, n);
    buf[n] = '\0';
    return n;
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
    if (r == LLONG_MIN || (f->scale != 0 && llabs(r) > lim / llabs(f->scale))) {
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
    if (f->fixed && fixed_value(f, sig, raw, &neg, &mag)) {
        return fixed_text(neg, mag, f->decimals, buf, size);
    }
    double v = dbc_raw_to_physical(sig, raw);
    int n = f->decimals < 0 ? snprintf(buf, size, "%.*g", sig->value_type == DBC_VT_FLOAT32 ? 9 : 17, v)
                            : snprintf(buf, size, "%.*f", f->decimals, v);
    return n < 0 ? 0 : ((size_t)n < size ? (size_t)n : size - 1u);
}
