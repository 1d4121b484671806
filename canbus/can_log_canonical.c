/*
 * can_log_canonical.c - can_log_parse_canonical (see can_log.h): the line as candump -L writes
 * it, its time stamp's digits and its data's hex digits 8 characters at a time: a window of the
 * line is one 64-bit word, its bytes classified by additions that set a byte's top bit without
 * a carry between bytes, a run of digits made its number by three multiplications (the pairs,
 * the fours, the eight). Anything unusual returns 0 and can_log_parse's careful path (can_log.c)
 * reads the line, so this file needs to be right only about what it accepts.
 */
#include <string.h>

#include "canbus/can_log.h"
#include "canbus/can_log_impl.h"

/* The 8 characters at s as a word, the first in the low byte (compilers make it one load). */
static inline uint64_t text_word(const char *s)
{
    const unsigned char *u = (const unsigned char *)s;
    return (uint64_t)u[7] << 56 | (uint64_t)u[6] << 48 | (uint64_t)u[5] << 40 | (uint64_t)u[4] << 32 |
        (uint64_t)u[3] << 24 | (uint64_t)u[2] << 16 | (uint64_t)u[1] << 8 | (uint64_t)u[0];
}

#define ONES UINT64_C(0x0101010101010101) /* a byte's constant in every byte of a word */

/* Of the 8 characters at s, how many leading ones are decimal digits (0..8), and their number:
 * all 8 at once (the pairs, the fours, the eight, each by one multiplication). */
static inline unsigned leading_digits(const char *s, uint64_t *v)
{
    const uint64_t x = text_word(s), high = 0x80u * ONES, low7 = x & 0x7Fu * ONES;
    /* for bytes below 0x80, b + (0x80 - k) has its top bit set exactly when b >= k (no carry) */
    const uint64_t digit = (low7 + (0x80u - '0') * ONES) & ~(low7 + (0x80u - '9' - 1u) * ONES) & ~x & high;
    const unsigned k = digit == high ? 8u : (unsigned)__builtin_ctzll(~digit & high) / 8u;
    if (k == 0) {
        *v = 0;
        return 0;
    }
    /* the k digits (the low bytes: no borrow reaches them) to the top, zeros (leading) below */
    uint64_t y = (x - 0x30u * ONES) << (8u * (8u - k));
    y = (y & 0x0Fu * ONES) * (10u * 256u + 1u) >> 8;
    y = (y & UINT64_C(0x00FF00FF00FF00FF)) * (100u * 65536u + 1u) >> 16;
    *v = (y & UINT64_C(0x0000FFFF0000FFFF)) * (UINT64_C(10000) << 32 | 1u) >> 32;
    return k;
}

/* 8 hex digits at s as 4 bytes to out (8 at once); false, nothing written, when one is not a hex
 * digit of either case. */
static inline bool eight_hex(const char *s, uint8_t *out)
{
    const uint64_t x = text_word(s), high = 0x80u * ONES;
    const uint64_t l = x | 0x20u * ONES; /* 'A'..'F' as 'a'..'f' (the digits have the bit already) */
    /* for bytes below 0x80, b + (0x80 - k) has its top bit set exactly when b >= k (no carry) */
    const uint64_t digit = (x + (0x80u - '0') * ONES) & ~(x + (0x80u - '9' - 1u) * ONES);
    const uint64_t alpha = (l + (0x80u - 'a') * ONES) & ~(l + (0x80u - 'f' - 1u) * ONES);
    if ((x & high) != 0 || ((digit | alpha) & high) != high) {
        return false;
    }
    const uint64_t v = (x & 0x0Fu * ONES) + ((x >> 6) & ONES) * 9u; /* letters have bit 6: + 9 */
    const uint64_t lanes = UINT64_C(0x00FF00FF00FF00FF);
    uint64_t w = (v & lanes) << 4 | (v >> 8 & lanes); /* a byte per 16-bit lane */
    w = (w | w >> 8) & UINT64_C(0x0000FFFF0000FFFF);
    w = (w | w >> 16) & UINT64_C(0xFFFFFFFF);
    out[0] = (uint8_t)w;
    out[1] = (uint8_t)(w >> 8);
    out[2] = (uint8_t)(w >> 16);
    out[3] = (uint8_t)(w >> 24);
    return true;
}

/* The decimal digits from s[*p] up to the first non-digit (at most max of them) as a value; how
 * many were read. */
static inline size_t digits_at(const char *s, size_t n, size_t *p, size_t max, uint64_t *value)
{
    const size_t p0 = *p, end = n - p0 < max ? n : p0 + max;
    size_t i = p0; /* a local index: a store through p could alias s, every digit would reload */
    uint64_t v = 0, part;
    static const uint64_t scale[9] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};
    while (end - i >= 8u) { /* 8 characters at a time while they are there; max <= 19: no overflow */
        const unsigned k = leading_digits(s + i, &part);
        v = v * scale[k] + part;
        i += k;
        if (k < 8u) {
            *value = v;
            *p = i;
            return i - p0;
        }
    }
    for (; i < end; i++) {
        const unsigned d = (unsigned)(unsigned char)s[i] - '0';
        if (d > 9u) {
            break;
        }
        v = v * 10u + d;
    }
    *value = v;
    *p = i;
    return i - p0;
}

/* "SEC.FRAC) " after the canonical line's '(' (see can_log_parse_canonical) into t; false for
 * anything else, a time stamp beyond the range included. */
static bool canonical_time(const char *s, size_t n, size_t *p, can_log_time *t)
{
    uint64_t sec, frac;
    *p = 1;
    const size_t sd = digits_at(s, n, p, 19, &sec);
    if (sd == 0 || *p >= n || s[*p] != '.') {
        return false;
    }
    (*p)++;
    const size_t fd = digits_at(s, n, p, 9, &frac);
    if ((fd != 6u && fd != 9u) || *p + 1u >= n || s[*p] != ')' || s[*p + 1u] != ' ') {
        return false;
    }
    *p += 2;
    *t = (can_log_time){.sec = sec, .frac = (uint32_t)frac, .frac_digits = (uint8_t)fd, .sec_digits = (uint8_t)sd};
    return can_log_time_in_range(t);
}

/* "ID#DATA" of the canonical line, to its end, into m; false for anything else. */
static bool canonical_frame(const char *s, size_t n, size_t p, can_msg *m)
{
    const size_t id0 = p;
    uint32_t id = 0;
    for (; p < n && p - id0 < 8u && can_log_hexval(s[p]) >= 0; p++) {
        id = id * 16u + (uint32_t)can_log_hexval(s[p]);
    }
    const size_t nd = p - id0;
    if ((nd == 3u && id > 0x7FFu) || (nd == 8u && id > CAN_LOG_EFF_MASK) || (nd != 3u && nd != 8u) || p >= n ||
        s[p] != '#') {
        return false; /* error frames (8 digits with CAN_ERR_FLAG) are above CAN_LOG_EFF_MASK: the careful path */
    }
    m->id = id;
    m->flags = nd == 8u ? CAN_MSG_EXT : 0u;
    size_t count = 0;
    for (p++; count < 8u && n - p >= 8u && eight_hex(s + p, m->data + count); p += 8) {
        count += 4;
    }
    for (; p + 1u < n && count < 8u; p += 2) {
        const int hi = can_log_hexval(s[p]), lo = can_log_hexval(s[p + 1u]);
        if ((hi | lo) < 0) {
            return false;
        }
        m->data[count++] = (uint8_t)(hi * 16 + lo);
    }
    m->len = (uint8_t)count;
    return p == n;
}

int can_log_parse_canonical(const char *line, size_t len, can_log_record *rec)
{
    if (line == NULL || rec == NULL) {
        return 0;
    }
    const size_t n = len > 0 && line[len - 1u] == '\n' ? len - 1u : len;
    if (n == 0 || line[0] != '(') {
        return 0; /* comments and blank lines among them: rec untouched, as can_log_parse leaves it */
    }
    memset(rec, 0, sizeof *rec);
    size_t p, if0;
    if (!canonical_time(line, n, &p, &rec->t)) {
        return 0;
    }
    for (if0 = p; p < n && (unsigned char)line[p] > ' ';) { /* control bytes: the careful path */
        p++;
    }
    if (p == if0 || p - if0 >= CAN_LOG_IFNAME_MAX || p >= n || line[p] != ' ') {
        return 0;
    }
    memcpy(rec->iface, line + if0, p - if0);
    return canonical_frame(line, n, p + 1u, &rec->msg) ? 1 : 0;
}
