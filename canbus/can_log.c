/* can_log.c - candump -L lines <-> frames (see can_log.h). */
#include "canbus/can_log.h"
#include "canbus/can_log_impl.h"

#include <errno.h>
#include <stdint.h>
#include <limits.h>
#include <string.h>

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

int64_t can_log_time_ns(const can_log_time *t)
{
    if (!can_log_time_in_range(t)) {
        return INT64_MAX;
    }
    return (int64_t)t->sec * 1000000000 + (int64_t)can_log_frac_ns(t);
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
    if (!can_log_time_in_range(t)) {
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
    while (p < n && can_log_hexval(s[p]) >= 0) {
        if (p - id0 >= 8u) {
            return fail(diag, id0, CAN_LOG_DIAG_ID);
        }
        id = id * 16u + (uint32_t)can_log_hexval(s[p]);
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
    } else if (id & CAN_LOG_ERR_FLAG) {
        if (id & ~(CAN_LOG_ERR_FLAG | CAN_LOG_EFF_MASK)) {
            return fail(diag, id0, CAN_LOG_DIAG_ID);
        }
        m->flags |= CAN_MSG_ERR;
        id &= CAN_LOG_EFF_MASK;
    } else if (id > CAN_LOG_EFF_MASK) {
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
        const int hi = can_log_hexval(s[p]), lo = can_log_hexval(s[p + 1u]);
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
        int hi = can_log_hexval(s[p]);
        if (hi < 0) {
            return fail(diag, p, CAN_LOG_DIAG_HEX);
        }
        if (p + 1u >= n || can_log_hexval(s[p + 1u]) < 0) {
            return fail(diag, p + 1u, CAN_LOG_DIAG_HEX);
        }
        if (count >= max) {
            return fail(diag, p, CAN_LOG_DIAG_LEN);
        }
        m->data[count++] = (uint8_t)(hi * 16 + can_log_hexval(s[p + 1u]));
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
    int fl = p < n ? can_log_hexval(s[p]) : -EINVAL;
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
        id = (id & CAN_LOG_EFF_MASK) | CAN_LOG_ERR_FLAG;
        digits = 8;
    } else if (m->flags & CAN_MSG_EXT) {
        id &= CAN_LOG_EFF_MASK;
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
