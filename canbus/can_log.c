/* can_log.c - candump -L lines <-> frames (see can_log.h). */
#include "canbus/can_log.h"

#include <errno.h>
#include <stdint.h>
#include <limits.h>
#include <string.h>

#define ERR_FLAG 0x20000000u /* CAN_ERR_FLAG as candump writes it into the ID */
#define EFF_MASK 0x1FFFFFFFu

/* A hex digit's value, -1 for any other byte: one load per digit (decode parses every data digit). */
static const signed char HEX[256] = {
    ['0'] = 1,  ['1'] = 2,  ['2'] = 3,  ['3'] = 4,  ['4'] = 5,  ['5'] = 6,  ['6'] = 7,  ['7'] = 8,
    ['8'] = 9,  ['9'] = 10, ['A'] = 11, ['B'] = 12, ['C'] = 13, ['D'] = 14, ['E'] = 15, ['F'] = 16,
    ['a'] = 11, ['b'] = 12, ['c'] = 13, ['d'] = 14, ['e'] = 15, ['f'] = 16,
}; /* value + 1: the table's zeros are the non-digits */

static int hexval(char c)
{
    return HEX[(unsigned char)c] - 1;
}

static bool is_blank(char c)
{
    return c == ' ' || c == '\t';
}

static bool fd_len_ok(size_t n)
{
    return n <= 8u || n == 12u || n == 16u || n == 20u || n == 24u || n == 32u || n == 48u || n == 64u;
}

double can_log_time_seconds(const can_log_time *t)
{
    double scale = t->frac_digits == 9 ? 1e-9 : 1e-6;
    return (double)t->sec + (double)t->frac * scale;
}

#define MAX_SEC ((uint64_t)(INT64_MAX / 1000000000))                        /* 9223372036 */
#define MAX_FRAC_NS ((uint32_t)(INT64_MAX - (int64_t)MAX_SEC * 1000000000)) /* 854775807 */

static uint32_t frac_ns(const can_log_time *t)
{
    return t->frac_digits == 9 ? t->frac : t->frac * 1000u;
}

int64_t can_log_time_ns(const can_log_time *t)
{
    if (t->sec > MAX_SEC || (t->sec == MAX_SEC && frac_ns(t) > MAX_FRAC_NS)) {
        return INT64_MAX;
    }
    return (int64_t)t->sec * 1000000000 + (int64_t)frac_ns(t);
}

/* Record a malformed line: kind at 0-based pos. */
static int fail(can_log_diag *diag, size_t pos, can_log_diag_kind kind)
{
    if (diag != NULL) {
        diag->kind = kind;
        diag->col = pos + 1u;
    }
    return -EBADMSG;
}

static size_t skip_blanks(const char *s, size_t n, size_t i)
{
    while (i < n && is_blank(s[i])) {
        i++;
    }
    return i;
}

static int parse_time(const char *s, size_t n, size_t *i, can_log_time *t, can_log_diag *diag)
{
    size_t p = *i;
    if (p >= n || s[p] != '(') {
        return fail(diag, p, CAN_LOG_DIAG_TIME);
    }
    p++;
    size_t d0 = p;
    uint64_t sec = 0;
    while (p < n && s[p] >= '0' && s[p] <= '9') {
        if (p - d0 >= 19u) { /* 19 digits always fit in 64 bits */
            return fail(diag, p, CAN_LOG_DIAG_TIME);
        }
        sec = sec * 10u + (uint64_t)(s[p] - '0');
        p++;
    }
    if (p == d0 || p >= n || s[p] != '.') {
        return fail(diag, p, CAN_LOG_DIAG_TIME);
    }
    t->sec_digits = (uint8_t)(p - d0);
    p++;
    size_t f0 = p;
    uint32_t frac = 0;
    while (p < n && s[p] >= '0' && s[p] <= '9' && p - f0 < 9u) {
        frac = frac * 10u + (uint32_t)(s[p] - '0');
        p++;
    }
    size_t nd = p - f0;
    if ((nd != 6u && nd != 9u) || p >= n || s[p] != ')') {
        return fail(diag, p, CAN_LOG_DIAG_TIME);
    }
    t->sec = sec;
    t->frac = frac;
    t->frac_digits = (uint8_t)nd;
    if (sec > MAX_SEC || (sec == MAX_SEC && frac_ns(t) > MAX_FRAC_NS)) {
        return fail(diag, d0, CAN_LOG_DIAG_TIME_RANGE); /* the tools count time in int64 ns */
    }
    *i = p + 1u;
    return 0;
}

/* The blank after the timestamp, then the interface name up to the next blank. */
static int parse_iface(const char *s, size_t n, size_t *i, char iface[CAN_LOG_IFNAME_MAX], can_log_diag *diag)
{
    size_t p = *i;
    if (p >= n || !is_blank(s[p])) {
        return fail(diag, p, CAN_LOG_DIAG_IFACE);
    }
    p = skip_blanks(s, n, p);
    size_t if0 = p;
    while (p < n && !is_blank(s[p])) {
        p++;
    }
    if (p == if0 || p - if0 >= CAN_LOG_IFNAME_MAX) {
        return fail(diag, if0, CAN_LOG_DIAG_IFACE);
    }
    memcpy(iface, s + if0, p - if0);
    *i = p;
    return 0;
}

/* 3 hex digits (11-bit ID) or 8 (29-bit ID, or an error frame's class bits with CAN_ERR_FLAG). */
static int parse_id(const char *s, size_t n, size_t *i, can_msg *m, can_log_diag *diag)
{
    size_t p = *i;
    if (p >= n) {
        return fail(diag, p, CAN_LOG_DIAG_ID);
    }
    p = skip_blanks(s, n, p);
    size_t id0 = p;
    uint32_t id = 0;
    while (p < n && hexval(s[p]) >= 0) {
        if (p - id0 >= 8u) {
            return fail(diag, id0, CAN_LOG_DIAG_ID);
        }
        id = id * 16u + (uint32_t)hexval(s[p]);
        p++;
    }
    size_t nd = p - id0;
    if (nd != 3u && nd != 8u) {
        bool bad_char = p < n && s[p] != '#' && !is_blank(s[p]);
        return fail(diag, bad_char ? p : id0, bad_char ? CAN_LOG_DIAG_HEX : CAN_LOG_DIAG_ID);
    }
    if (nd == 3u) {
        if (id > 0x7FFu) {
            return fail(diag, id0, CAN_LOG_DIAG_ID);
        }
    } else if (id & ERR_FLAG) {
        if (id & ~(ERR_FLAG | EFF_MASK)) {
            return fail(diag, id0, CAN_LOG_DIAG_ID);
        }
        m->flags |= CAN_MSG_ERR;
        id &= EFF_MASK;
    } else if (id > EFF_MASK) {
        return fail(diag, id0, CAN_LOG_DIAG_ID);
    } else {
        m->flags |= CAN_MSG_EXT;
    }
    m->id = id;
    *i = p;
    return 0;
}

/* Data bytes: pairs of hex digits, optionally separated by '.'; stops at a blank or the end. */
static int parse_data(const char *s, size_t n, size_t *i, can_msg *m, size_t max, can_log_diag *diag)
{
    size_t p = *i;
    size_t count = 0;
    while (p + 1u < n && count < max) { /* the common case: pairs of hex digits, one load each */
        const int hi = hexval(s[p]), lo = hexval(s[p + 1u]);
        if ((hi | lo) < 0) {
            break; /* anything else: the careful loop below says what */
        }
        m->data[count++] = (uint8_t)(hi * 16 + lo);
        p += 2;
    }
    while (p < n && !is_blank(s[p]) && s[p] != '\r' && s[p] != '\n') {
        if (s[p] == '.' && count > 0) {
            p++;
            continue;
        }
        int hi = hexval(s[p]);
        if (hi < 0) {
            return fail(diag, p, CAN_LOG_DIAG_HEX);
        }
        if (p + 1u >= n || hexval(s[p + 1u]) < 0) {
            return fail(diag, p + 1u, CAN_LOG_DIAG_HEX);
        }
        if (count >= max) {
            return fail(diag, p, CAN_LOG_DIAG_LEN);
        }
        m->data[count++] = (uint8_t)(hi * 16 + hexval(s[p + 1u]));
        p += 2;
    }
    m->len = (uint8_t)count;
    *i = p;
    return 0;
}

/* After "##": the flags nibble, then data of a valid FD length. */
static int parse_fd(const char *s, size_t n, size_t *i, can_msg *m, can_log_diag *diag)
{
    size_t p = *i;
    if (m->flags & CAN_MSG_ERR) {
        return fail(diag, p - 1u, CAN_LOG_DIAG_SEP);
    }
    int fl = p < n ? hexval(s[p]) : -EINVAL;
    if (fl < 0) {
        return fail(diag, p, CAN_LOG_DIAG_HEX);
    }
    p++;
    m->flags |= CAN_MSG_FD;
    m->flags |= (fl & 1) ? CAN_MSG_BRS : 0u;
    m->flags |= (fl & 2) ? CAN_MSG_ESI : 0u;
    size_t d0 = p;
    int rc = parse_data(s, n, &p, m, CAN_MSG_MAX_LEN, diag);
    if (rc != 0) {
        return rc;
    }
    if (!fd_len_ok(m->len)) {
        return fail(diag, d0, CAN_LOG_DIAG_LEN);
    }
    *i = p;
    return 0;
}

/* After "#R": an optional DLC digit 0..8. */
static int parse_rtr(const char *s, size_t n, size_t *i, can_msg *m, can_log_diag *diag)
{
    size_t p = *i;
    if (m->flags & CAN_MSG_ERR) {
        return fail(diag, p, CAN_LOG_DIAG_HEX);
    }
    m->flags |= CAN_MSG_RTR;
    p++;
    if (p < n && !is_blank(s[p])) {
        if (s[p] < '0' || s[p] > '8') {
            return fail(diag, p, CAN_LOG_DIAG_LEN);
        }
        m->len = (uint8_t)(s[p] - '0');
        p++;
    }
    *i = p;
    return 0;
}

/* ID#data, ID##Fdata (FD) or ID#R[n] (remote request). */
static int parse_frame(const char *s, size_t n, size_t *i, can_msg *m, can_log_diag *diag)
{
    int rc = parse_id(s, n, i, m, diag);
    if (rc != 0) {
        return rc;
    }
    size_t p = *i;
    if (p >= n || s[p] != '#') {
        return fail(diag, p, CAN_LOG_DIAG_SEP);
    }
    p++;
    if (p < n && s[p] == '#') {
        p++;
        rc = parse_fd(s, n, &p, m, diag);
    } else if (p < n && (s[p] == 'R' || s[p] == 'r')) {
        rc = parse_rtr(s, n, &p, m, diag);
    } else {
        rc = parse_data(s, n, &p, m, 8u, diag);
    }
    *i = p;
    return rc;
}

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
    return sec < MAX_SEC || (sec == MAX_SEC && frac_ns(t) <= MAX_FRAC_NS);
}

/* "ID#DATA" of the canonical line, to its end, into m; false for anything else. */
static bool canonical_frame(const char *s, size_t n, size_t p, can_msg *m)
{
    const size_t id0 = p;
    uint32_t id = 0;
    for (; p < n && p - id0 < 8u && hexval(s[p]) >= 0; p++) {
        id = id * 16u + (uint32_t)hexval(s[p]);
    }
    const size_t nd = p - id0;
    if ((nd == 3u && id > 0x7FFu) || (nd == 8u && id > EFF_MASK) || (nd != 3u && nd != 8u) || p >= n ||
        s[p] != '#') {
        return false; /* error frames (8 digits with CAN_ERR_FLAG) are above EFF_MASK: the careful path */
    }
    m->id = id;
    m->flags = nd == 8u ? CAN_MSG_EXT : 0u;
    size_t count = 0;
    for (p++; count < 8u && n - p >= 8u && eight_hex(s + p, m->data + count); p += 8) {
        count += 4;
    }
    for (; p + 1u < n && count < 8u; p += 2) {
        const int hi = hexval(s[p]), lo = hexval(s[p + 1u]);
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

int can_log_parse(const char *line, size_t len, can_log_record *rec, can_log_diag *diag)
{
    if (diag != NULL) {
        memset(diag, 0, sizeof *diag);
    }
    if (line == NULL || rec == NULL) {
        return -EINVAL;
    }
    if (can_log_parse_canonical(line, len, rec) == 1) {
        return 1;
    }
    const char *s = line;
    size_t n = len;
    const char *nul = memchr(s, '\0', n);
    if (nul != NULL) {
        return fail(diag, (size_t)(nul - s), CAN_LOG_DIAG_NUL);
    }
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r' || is_blank(s[n - 1]))) {
        n--;
    }
    size_t i = skip_blanks(s, n, 0);
    if (i == n || s[i] == '#') {
        return 0;
    }
    memset(rec, 0, sizeof *rec);
    int rc = parse_time(s, n, &i, &rec->t, diag);
    if (rc == 0) {
        rc = parse_iface(s, n, &i, rec->iface, diag);
    }
    if (rc == 0) {
        rc = parse_frame(s, n, &i, &rec->msg, diag);
    }
    if (rc != 0) {
        return rc;
    }
    i = skip_blanks(s, n, i);
    return i < n ? fail(diag, i, CAN_LOG_DIAG_TRAILING) : 1;
}

static const char hexdig[] = "0123456789ABCDEF";

int can_log_format_frame(const can_msg *m, char *buf, size_t size)
{
    if (m == NULL || buf == NULL) {
        return -EINVAL;
    }
    /* 8 ID + "##" + flags + 128 data + NUL */
    char tmp[8 + 2 + 1 + 2 * CAN_MSG_MAX_LEN + 1];
    size_t o = 0;
    bool fd = (m->flags & CAN_MSG_FD) != 0;
    if ((m->len > 8u && !fd) || (fd && !fd_len_ok(m->len)) || m->len > CAN_MSG_MAX_LEN) {
        return -EINVAL;
    }
    uint32_t id = m->id;
    int digits;
    if (m->flags & CAN_MSG_ERR) {
        id = (id & EFF_MASK) | ERR_FLAG;
        digits = 8;
    } else if (m->flags & CAN_MSG_EXT) {
        id &= EFF_MASK;
        digits = 8;
    } else {
        id &= 0x7FFu;
        digits = 3;
    }
    for (int d = digits - 1; d >= 0; d--) {
        tmp[o++] = hexdig[(id >> (4 * d)) & 0xFu];
    }
    tmp[o++] = '#';
    if (fd) {
        tmp[o++] = '#';
        unsigned fl = ((m->flags & CAN_MSG_BRS) ? 1u : 0u) | ((m->flags & CAN_MSG_ESI) ? 2u : 0u);
        tmp[o++] = hexdig[fl];
    }
    if ((m->flags & CAN_MSG_RTR) && !fd) {
        tmp[o++] = 'R';
        if (m->len > 0) {
            tmp[o++] = hexdig[m->len];
        }
    } else {
        for (size_t k = 0; k < m->len; k++) {
            tmp[o++] = hexdig[m->data[k] >> 4];
            tmp[o++] = hexdig[m->data[k] & 0xFu];
        }
    }
    if (o + 1u > size) {
        return -ENOSPC;
    }
    memcpy(buf, tmp, o);
    buf[o] = '\0';
    return (int)o;
}

int can_log_format(const can_log_record *rec, char *buf, size_t size)
{
    if (rec == NULL || buf == NULL || (rec->t.frac_digits != 6 && rec->t.frac_digits != 9) || rec->t.sec_digits > 20 ||
        memchr(rec->iface, '\0', sizeof rec->iface) == NULL || rec->iface[0] == '\0') {
        return -EINVAL;
    }
    char head[64];
    int n = snprintf(head, sizeof head, "(%0*llu.%0*lu) %s ", (int)rec->t.sec_digits, (unsigned long long)rec->t.sec,
                     (int)rec->t.frac_digits, (unsigned long)rec->t.frac, rec->iface);
    if (n < 0 || (size_t)n >= sizeof head) {
        return -EINVAL;
    }
    if ((size_t)n >= size) {
        return -ENOSPC;
    }
    memcpy(buf, head, (size_t)n);
    int f = can_log_format_frame(&rec->msg, buf + n, size - (size_t)n);
    return f < 0 ? f : n + f;
}

const char *can_log_diag_text(can_log_diag_kind kind)
{
    switch (kind) {
    case CAN_LOG_DIAG_NONE:
        return "no error";
    case CAN_LOG_DIAG_TIME:
        return "expected a timestamp (seconds.fraction) with 6 or 9 decimals";
    case CAN_LOG_DIAG_IFACE:
        return "expected an interface name (at most 15 characters)";
    case CAN_LOG_DIAG_ID:
        return "expected a CAN ID of 3 hex digits (11-bit, <= 7FF) or 8 hex digits (29-bit, or 2xxxxxxx error frame)";
    case CAN_LOG_DIAG_SEP:
        return "expected '#' after the CAN ID";
    case CAN_LOG_DIAG_HEX:
        return "bad hex digit (data is pairs of hex digits)";
    case CAN_LOG_DIAG_LEN:
        return "bad length (classic: at most 8 bytes, RTR DLC 0..8; FD: 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes)";
    case CAN_LOG_DIAG_TRAILING:
        return "unexpected characters after the frame";
    case CAN_LOG_DIAG_NUL:
        return "NUL byte in a text line";
    case CAN_LOG_DIAG_TOOLONG:
        return "line too long";
    case CAN_LOG_DIAG_READ:
        return "read error";
    case CAN_LOG_DIAG_TIME_RANGE:
        return "time stamp beyond 9223372036.854775807 s (the largest int64 nanoseconds hold)";
    }
    return "unknown error";
}

char *can_log_diag_format(const can_log_diag *diag, const char *name, char *buf, size_t size)
{
    if (buf == NULL || size == 0) {
        return buf;
    }
    if (diag == NULL) {
        buf[0] = '\0';
        return buf;
    }
    char where[48] = "";
    if (diag->line > 0 && diag->col > 0) {
        snprintf(where, sizeof where, ":%lu:%zu", diag->line, diag->col);
    } else if (diag->line > 0) {
        snprintf(where, sizeof where, ":%lu", diag->line);
    }
    const char *text = can_log_diag_text(diag->kind);
    if (diag->kind == CAN_LOG_DIAG_READ && diag->sys_errno != 0) {
        snprintf(buf, size, "%s%s: %s: %s", name != NULL ? name : "", where, text, strerror(diag->sys_errno));
    } else {
        snprintf(buf, size, "%s%s: %s", name != NULL ? name : "", where, text);
    }
    return buf;
}

void can_log_reader_init(can_log_reader *r, FILE *fp, char *buf, size_t cap)
{
    r->fp = fp;
    r->buf = buf;
    r->cap = cap;
    r->len = 0;
    r->line = 0;
    r->dirty = cap; /* the whole buffer filled before the first line */
}

/* The line's length in r->buf after one fgets() into a buffer filled with '\n' first: the data's
 * own newline is followed by fgets' NUL, the fill's first newline preceded by it (a NUL inside the
 * line, a parse error, keeps its place). *nl: it ended with a newline; SIZE_MAX: the buffer is full. */
static size_t fgets_length(const can_log_reader *r, bool *nl)
{
    const char *q = memchr(r->buf, '\n', r->cap);
    *nl = false;
    if (q == NULL) {
        return SIZE_MAX;
    }
    const size_t at = (size_t)(q - r->buf);
    if (at + 1u < r->cap && r->buf[at + 1u] == '\0') {
        *nl = true;
        return at;
    }
    return at - 1u; /* no newline: the end of the file */
}

/* The rest of a line too long for the buffer, discarded. */
static void skip_line(FILE *fp)
{
    int c;
    do {
        c = getc(fp);
    } while (c != EOF && c != '\n');
}

/* Read one line into r->buf (without '\n'): 1 line read, 0 end of file, < 0 error. One fgets()
 * per line, into a buffer filled with '\n' where the last line wrote (r->dirty: the fill is
 * restored over a line's length, not over the whole buffer). */
static int read_line(can_log_reader *r, can_log_diag *diag)
{
    memset(r->buf, '\n', r->dirty);
    errno = 0;
    const bool got = fgets(r->buf, (int)(r->cap > INT_MAX ? INT_MAX : r->cap), r->fp) != NULL;
    bool nl = false;
    size_t n = got ? fgets_length(r, &nl) : 0u;
    r->dirty = !got ? 0u : n == SIZE_MAX ? r->cap : n + (nl ? 2u : 1u); /* the line, and fgets' NUL */
    bool toolong = false;
    if (n == SIZE_MAX) { /* cap - 1 characters: the line fits when its newline (or the end) comes next */
        n = r->cap - 1u;
        const int c = getc(r->fp);
        if (c != '\n' && c != EOF) {
            toolong = true; /* the next call starts at the next line */
            skip_line(r->fp);
        }
    }
    if (ferror(r->fp)) {
        if (diag != NULL) {
            *diag = (can_log_diag){.kind = CAN_LOG_DIAG_READ, .line = r->line + 1u, .sys_errno = errno};
        }
        return -EIO;
    }
    if (!got) {
        return 0;
    }
    r->buf[n] = '\0';
    r->len = n;
    r->line++;
    if (!toolong) {
        return 1; /* a NUL in it is can_log_parse's to refuse, as for every reader */
    }
    (void)fail(diag, r->cap - 1u, CAN_LOG_DIAG_TOOLONG);
    if (diag != NULL) {
        diag->line = r->line;
    }
    return -EMSGSIZE;
}

int can_log_read(can_log_reader *r, can_log_record *rec, can_log_diag *diag)
{
    if (diag != NULL) {
        memset(diag, 0, sizeof *diag);
    }
    if (r == NULL || r->fp == NULL || r->buf == NULL || r->cap < 2u || rec == NULL) {
        return -EINVAL;
    }
    for (;;) {
        int rc = read_line(r, diag);
        if (rc != 1) {
            return rc;
        }
        rc = can_log_parse(r->buf, r->len, rec, diag);
        if (rc < 0 && diag != NULL) {
            diag->line = r->line;
        }
        if (rc != 0 || feof(r->fp)) {
            return rc;
        }
    }
}
