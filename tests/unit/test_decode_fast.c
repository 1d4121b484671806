/* test_decode_fast.c - the fast paths of `drillhil decode` (issue 26) against the generic code
 * they stand in for, on random input: dbc_value_format_word against dbc_signal_decode_raw +
 * dbc_value_format over random signals (byte orders, signedness, lengths, places, factors and
 * offsets) and random frames. Each check also counts that the fast path was taken. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_value_word),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
