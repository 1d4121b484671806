/* test_decode_fast.c - the fast paths of `drillhil decode` (issue 26) against the generic code
 * they stand in for, on random input: dbc_value_format_word against dbc_signal_decode_raw +
 * dbc_value_format over random signals (byte orders, signedness, lengths, places, factors and
 * offsets) and random frames; can_log_parse_canonical against can_log_parse's careful path on
 * random candump lines, good and damaged; the block reader over a descriptor (can_log_fd_read)
 * against can_log_read over a stream on random traces with lines too long and blocks that
 * end inside lines. Each check also counts that the fast path was taken. */
#include <errno.h>
#include <fcntl.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "canbus/can_log.h"
#include "canbus/can_log_fd.h"
#include "dbc/dbc.h"

/* xorshift64: the same numbers on every run */
static uint64_t next_random(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

static unsigned pick(uint64_t *s, unsigned n)
{
    return (unsigned)(next_random(s) % n);
}

/* A random 8-byte frame: random bits, or the all-zero / all-one extremes of a field. */
static void random_frame(uint64_t *s, uint8_t data[8])
{
    const uint64_t w = next_random(s);
    const unsigned kind = pick(s, 8);
    for (unsigned i = 0; i < 8; i++) {
        data[i] = kind == 0 ? 0x00u : kind == 1 ? 0xFFu : (uint8_t)(w >> (8u * i));
    }
}

/* One random signal of one 8-byte message as DBC text: an Intel or Motorola field of 1..64 bits
 * anywhere in the 64, signed or not, with factors and offsets of several decimals. */
static void random_signal(uint64_t *s, char *text, size_t size)
{
    static const char *const factor[] = {"1", "0.1", "0.01", "0.5", "0.25", "2", "0.001", "-1", "-0.5", "1000",
                                         "0.0625", "1e-05", "3.3", "123456789", "0.000001"};
    static const char *const offset[] = {"0", "0", "-40", "10", "0.5", "-273.15", "1000000", "-0.001", "7"};
    const unsigned length = 1u + pick(s, 64);
    const unsigned pos = pick(s, 65u - length); /* Intel: the LSB; Motorola: the MSB's linear place */
    const bool motorola = pick(s, 2) == 1;
    const unsigned start = motorola ? 8u * (pos / 8u) + 7u - pos % 8u : pos;
    snprintf(text, size, "BO_ 256 M: 8 A\n SG_ S : %u|%u@%c%c (%s,%s) [0|0] \"\" B\n", start, length,
             motorola ? '0' : '1', pick(s, 2) ? '-' : '+', factor[pick(s, sizeof factor / sizeof factor[0])],
             offset[pick(s, sizeof offset / sizeof offset[0])]);
}

/* dbc_value_format_word gives dbc_value_format's text for every signal it applies to. */
static void test_value_word(void **state)
{
    (void)state;
    uint64_t seed = 0x9E3779B97F4A7C15u;
    unsigned words = 0, generic = 0;
    for (unsigned n = 0; n < 3000; n++) {
        char text[256];
        random_signal(&seed, text, sizeof text);
        dbc_db db;
        dbc_diag d;
        if (dbc_load_string(&db, text, "word.dbc", &d) != 0) {
            char buf[512];
            fail_msg("%s: %s", text, dbc_diag_format(&d, buf, sizeof buf));
        }
        const dbc_signal *s = &db.messages[0].signals[0];
        dbc_value_fmt f;
        assert_int_equal(dbc_value_format_init(&f, s), 0);
        if (!f.word) {
            char out[DBC_VALUE_WORD_MAX] = "unchanged";
            assert_int_equal(dbc_value_format_word(&f, (const uint8_t *)"\0\0\0\0\0\0\0\0", out), 0);
            assert_string_equal(out, "unchanged");
            generic++;
            dbc_free(&db);
            continue;
        }
        words++;
        for (unsigned k = 0; k < 64; k++) {
            uint8_t data[8];
            random_frame(&seed, data);
            uint64_t raw;
            assert_int_equal(dbc_signal_decode_raw(s, data, 8, &raw), 0);
            char want[64], got[DBC_VALUE_WORD_MAX];
            const size_t wn = dbc_value_format(&f, s, raw, want, sizeof want);
            const size_t gn = dbc_value_format_word(&f, data, got);
            if (gn != wn || strcmp(got, want) != 0) {
                fail_msg("%s raw %llu: word path '%s' (%zu), generic '%s' (%zu)", text, (unsigned long long)raw, got,
                         gn, want, wn);
            }
        }
        dbc_free(&db);
    }
    /* both kinds met: the random signals do reach the fast path, and its limits */
    assert_true(words > 1500);
    assert_true(generic > 100);
}

/* A random candump -L line: mostly as candump writes it, often damaged by one byte changed,
 * dropped or added (a blank, a '\r', a NUL, a digit, a '#', ...) somewhere. Returns its length. */
static size_t random_line(uint64_t *s, char *line, size_t size)
{
    static const char *const ids[] = {"123", "7FF", "000", "800", "1ABCDEF0", "1FFFFFFF", "20000004", "3FFFFFFF",
                                      "12",  "1234", "abc", "18f00001"};
    static const char *const times[] = {"1700000000.123456", "0.000000", "1.123456789", "9223372036.854775807",
                                        "9223372036.854775808", "9999999999999999999.000000", "12345678901234567890.000000",
                                        "1.12345", "1.1234567", ".123456", "00001700000000.999999"};
    static const char *const ifaces[] = {"vcan0", "can1", "x", "abcdefghijklmno", "abcdefghijklmnop"};
    char data[40] = "";
    const unsigned bytes = pick(s, 10);
    const bool lower = pick(s, 4) == 0;
    for (unsigned i = 0; i < bytes; i++) {
        snprintf(data + (size_t)2 * i, sizeof data - (size_t)2 * i, lower ? "%02x" : "%02X", (unsigned)pick(s, 256));
    }
    int n = snprintf(line, size, "(%s) %s %s#%s", times[pick(s, sizeof times / sizeof times[0])],
                     ifaces[pick(s, sizeof ifaces / sizeof ifaces[0])], ids[pick(s, sizeof ids / sizeof ids[0])],
                     pick(s, 4) == 0 ? "R" : data);
    size_t len = (size_t)n;
    static const char edits[] = " \t\r\n#.()Zz09aAfF/:@G`g\x7f\xb0\xc1\x10\x19";
    const unsigned kind = pick(s, 6);
    const size_t at = pick(s, (unsigned)len + 1u);
    if (kind == 0 && at < len) { /* one byte changed (a NUL among them) */
        line[at] = edits[pick(s, sizeof edits - 1u)];
        if (pick(s, 8) == 0) {
            line[at] = '\0';
        }
    } else if (kind == 1 && at < len) { /* one dropped */
        memmove(line + at, line + at + 1u, len - at);
        len--;
    } else if (kind == 2 && len + 2u < size) { /* one added */
        memmove(line + at + 1u, line + at, len - at + 1u);
        line[at] = edits[pick(s, sizeof edits - 1u)];
        len++;
    } else if (kind == 3) {
        line[len++] = '\n';
    }
    return len;
}

/* Whether two records hold the same time stamp, interface and frame (every data byte). */
static bool same_record(const can_log_record *r, const can_log_record *b)
{
    return r->t.sec == b->t.sec && r->t.frac == b->t.frac && r->t.frac_digits == b->t.frac_digits &&
        r->t.sec_digits == b->t.sec_digits && memcmp(r->iface, b->iface, sizeof b->iface) == 0 &&
        r->msg.id == b->msg.id && r->msg.len == b->msg.len && r->msg.flags == b->msg.flags &&
        memcmp(r->msg.data, b->msg.data, sizeof b->msg.data) == 0;
}

/* can_log_parse_canonical takes a line only as can_log_parse's careful path reads it. The line
 * after a blank is never canonical (the careful path skips the blank): the same record from the
 * careful path, the same verdict and diagnostic one column on. */
static void test_parse_canonical(void **state)
{
    (void)state;
    uint64_t seed = 0x2545F4914F6CDD1Du;
    unsigned fast = 0, careful = 0;
    for (unsigned n = 0; n < 200000; n++) {
        char line[128], shifted[130];
        const size_t len = random_line(&seed, line, sizeof line - 2u);
        shifted[0] = ' ';
        memcpy(shifted + 1, line, len);
        can_log_record a, b, c;
        can_log_diag da, db;
        const int canonical = can_log_parse_canonical(line, len, &c);
        const int ra = can_log_parse(line, len, &a, &da);
        const int rb = can_log_parse(shifted, len + 1u, &b, &db);
        if (ra != rb || da.kind != db.kind || (ra < 0 && da.col + 1u != db.col)) {
            fail_msg("'%.*s': %d (kind %d col %zu), after a blank %d (kind %d col %zu)", (int)len, line, ra,
                     (int)da.kind, da.col, rb, (int)db.kind, db.col);
        }
        assert_true(canonical == 0 || canonical == 1);
        if (canonical == 1) {
            fast++;
            assert_int_equal(rb, 1);
        } else {
            careful++;
        }
        const can_log_record *got[] = {&a, &c};
        for (unsigned k = 0; k < (canonical == 1 ? 2u : ra == 1 ? 1u : 0u); k++) {
            if (!same_record(got[k], &b)) {
                fail_msg("'%.*s': the %s path's record differs from the careful path's", (int)len, line,
                         k == 1 ? "canonical" : "default");
            }
        }
    }
    assert_true(fast > 10000);
    assert_true(careful > 100000);
}

/* One answer of a reader: its return, the diagnostic, the record and the line's number. */
typedef struct {
    int rc;
    can_log_diag diag;
    can_log_record rec;
    unsigned long line;
} event;

/* Every answer of can_log_read over f from its start (at most max); how many. */
static size_t read_stream(FILE *f, event *ev, size_t max)
{
    static char buf[CAN_LOG_LINE_MAX];
    rewind(f);
    can_log_reader rd;
    can_log_reader_init(&rd, f, buf, sizeof buf);
    size_t n = 0;
    for (; n < max; n++) {
        memset(&ev[n], 0, sizeof ev[n]);
        ev[n].rc = can_log_read(&rd, &ev[n].rec, &ev[n].diag);
        ev[n].line = rd.line;
        if (ev[n].rc == 0 || ev[n].rc == -EIO) {
            return n + 1u;
        }
    }
    return n;
}

/* The same through can_log_fd_read over fd with a buffer of cap bytes. */
static size_t read_fd(int fd, size_t cap, event *ev, size_t max)
{
    char *buf = malloc(cap);
    assert_non_null(buf);
    assert_int_equal(lseek(fd, 0, SEEK_SET), 0);
    can_log_fd_reader rd;
    can_log_fd_init(&rd, fd, buf, cap);
    size_t n = 0;
    for (; n < max; n++) {
        memset(&ev[n], 0, sizeof ev[n]);
        ev[n].rc = can_log_fd_read(&rd, &ev[n].rec, &ev[n].diag);
        ev[n].line = rd.line;
        if (ev[n].rc == 0 || ev[n].rc == -EIO) {
            n++;
            break;
        }
    }
    free(buf);
    return n;
}

static void same_events(const event *a, size_t na, const event *b, size_t nb)
{
    assert_int_equal(na, nb);
    for (size_t i = 0; i < na; i++) {
        const can_log_diag *x = &a[i].diag, *y = &b[i].diag;
        if (a[i].rc != b[i].rc || a[i].line != b[i].line || x->kind != y->kind || x->line != y->line ||
            x->col != y->col || x->sys_errno != y->sys_errno) {
            fail_msg("answer %zu: rc %d line %lu diag %d %lu:%zu, the fd reader rc %d line %lu diag %d %lu:%zu", i,
                     a[i].rc, a[i].line, (int)x->kind, x->line, x->col, b[i].rc, b[i].line, (int)y->kind, y->line,
                     y->col);
        }
        if (a[i].rc == 1 && !same_record(&a[i].rec, &b[i].rec)) {
            fail_msg("answer %zu (line %lu): the records differ", i, a[i].line);
        }
    }
}

/* A random trace: random lines, now and then one too long (around the limit), blank lines and
 * comments, CRLF endings; the last line with or without its newline. */
static void random_trace(uint64_t *s, FILE *f)
{
    static char big[3u * CAN_LOG_LINE_MAX];
    memset(big, 'x', sizeof big);
    const size_t longs[] = {CAN_LOG_LINE_MAX - 2u, CAN_LOG_LINE_MAX - 1u, CAN_LOG_LINE_MAX, CAN_LOG_LINE_MAX + 1u,
                            2u * CAN_LOG_LINE_MAX + 5u};
    const unsigned lines = 2000u + pick(s, 2000);
    for (unsigned i = 0; i < lines; i++) {
        const unsigned kind = pick(s, 50);
        if (kind == 0) {
            fwrite(big, 1, longs[pick(s, sizeof longs / sizeof longs[0])], f);
        } else if (kind == 1) {
            fputs(pick(s, 2) ? "# comment" : "  ", f);
        } else {
            char line[128];
            const size_t n = random_line(s, line, sizeof line - 2u);
            fwrite(line, 1, n, f);
            if (kind == 2) {
                fputc('\r', f);
            }
        }
        if (i + 1u < lines || pick(s, 2)) {
            fputc('\n', f);
        }
    }
    fflush(f);
}

/* can_log_fd_read answers as can_log_read does, whatever the block size. */
static void test_fd_reader(void **state)
{
    (void)state;
    enum { MAX = 5000 };
    event *a = calloc(MAX, sizeof *a), *b = calloc(MAX, sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    uint64_t seed = 0xD1B54A32D192ED03u;
    unsigned records = 0, toolong = 0;
    for (unsigned t = 0; t < 12; t++) {
        FILE *f = tmpfile();
        assert_non_null(f);
        random_trace(&seed, f);
        const size_t na = read_stream(f, a, MAX);
        const size_t caps[] = {(size_t)2 * CAN_LOG_LINE_MAX, (size_t)2 * CAN_LOG_LINE_MAX + 1u + pick(&seed, 5000), 1u << 20};
        for (size_t c = 0; c < sizeof caps / sizeof caps[0]; c++) {
            same_events(a, na, b, read_fd(fileno(f), caps[c], b, MAX));
        }
        for (size_t i = 0; i < na; i++) {
            records += a[i].rc == 1;
            toolong += a[i].rc == -EMSGSIZE;
        }
        fclose(f);
    }
    assert_true(records > 3000);
    assert_true(toolong > 100);
    /* a read error: the same diagnostic (a directory: EISDIR at line 1) */
    FILE *dir = fopen(".", "r");
    assert_non_null(dir);
    const size_t na = read_stream(dir, a, MAX);
    assert_int_equal(a[0].rc, -EIO);
    same_events(a, na, b, read_fd(fileno(dir), 1u << 16, b, MAX));
    fclose(dir);
    can_log_fd_reader rd;
    can_log_record r;
    can_log_fd_init(&rd, 0, (char *)a, (size_t)2 * CAN_LOG_LINE_MAX - 1u);
    assert_int_equal(can_log_fd_read(&rd, &r, NULL), -EINVAL); /* a buffer too small */
    can_log_fd_init(&rd, -1, (char *)a, (size_t)2 * CAN_LOG_LINE_MAX);
    assert_int_equal(can_log_fd_read(&rd, &r, NULL), -EINVAL);
    free(a);
    free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_value_word),
        cmocka_unit_test(test_parse_canonical),
        cmocka_unit_test(test_fd_reader),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
