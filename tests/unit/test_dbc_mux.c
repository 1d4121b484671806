/* test_dbc_mux.c - extended multiplexing (tests/data/extmux.dbc: SG_MUL_VAL_ ranges, several
 * values per signal, a nested switch) decoded from frames packed by hand, against values
 * computed by hand; the SG_MUL_VAL_ forms; dbc_value_format against printf. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "dbc/dbc.h"

#define EXTMUX "tests/data/extmux.dbc"

static void load(dbc_db *db)
{
    dbc_diag d;
    if (dbc_load_file(db, EXTMUX, &d) != 0) { /* strict: the file has no deviation */
        char buf[512];
        fail_msg("%s", dbc_diag_format(&d, buf, sizeof buf));
    }
}

/* The signals of EXTMUX carried by data, as "Name=value" joined by spaces. */
static void carried(const dbc_message *m, const uint8_t *data, char *out, size_t size)
{
    size_t o = 0;
    out[0] = '\0';
    for (size_t k = 0; k < m->n_signals; k++) {
        double v;
        if (dbc_signal_active(m, &m->signals[k], data, 8) && dbc_signal_decode(&m->signals[k], data, 8, &v) == 0) {
            o += (size_t)snprintf(out + o, size - o, "%s%s=%g", o > 0 ? " " : "", m->signals[k].name, v);
        }
    }
}

static void test_extended_decoding(void **state)
{
    (void)state;
    dbc_db db;
    load(&db);
    const dbc_message *m = dbc_message_by_id(&db, 0x18FECA15u, true);
    assert_non_null(m);
    assert_string_equal(m->mux_switch->name, "Top");
    assert_ptr_equal(dbc_signal_by_name(m, "A")->mux_parent, dbc_signal_by_name(m, "Sub"));
    assert_ptr_equal(dbc_signal_by_name(m, "C")->mux_parent, m->mux_switch); /* m5, no SG_MUL_VAL_ */
    assert_true(dbc_signal_by_name(m, "Sub")->is_switch);
    assert_int_equal(dbc_signal_by_name(m, "B")->n_mux_ranges, 2);
    static const struct {
        uint8_t data[8];
        const char *want; /* worked out by hand from the layout in the file */
    } frames[] = {
        /* Top 1 selects Sub; Sub 2 (in 2..3) selects A = 0x1234 * 0.5 = 2330 */
        {{0x01, 0x02, 0x34, 0x12, 0, 0, 0, 0x07}, "Top=1 Sub=2 A=2330 Always=7"},
        {{0x01, 0x03, 0x34, 0x12, 0, 0, 0, 0x07}, "Top=1 Sub=3 A=2330 Always=7"},
        /* Sub 4: neither A (2..3) nor D (0) */
        {{0x01, 0x04, 0x34, 0x12, 0, 0, 0, 0x07}, "Top=1 Sub=4 Always=7"},
        /* Sub 0 selects D: byte 3 = 0xF6 = -10 signed, offset -10 */
        {{0x01, 0x00, 0x00, 0xF6, 0, 0, 0, 0x00}, "Top=1 Sub=0 D=-20 Always=0"},
        /* Top 2: Sub is not carried, so nothing below it either, whatever byte 1 says */
        {{0x02, 0x02, 0x34, 0x12, 0, 0, 0, 0x01}, "Top=2 Always=1"},
        /* B on 16 and 18..20 (several values per signal), not on 17: 0x8000 signed = -32768 */
        {{0x10, 0x00, 0x00, 0x80, 0, 0, 0, 0xFF}, "Top=16 B=-32768 Always=255"},
        {{0x11, 0x00, 0x00, 0x80, 0, 0, 0, 0xFF}, "Top=17 Always=255"},
        {{0x12, 0x00, 0xFF, 0xFF, 0, 0, 0, 0xFF}, "Top=18 B=-1 Always=255"},
        {{0x14, 0x00, 0x01, 0x00, 0, 0, 0, 0xFF}, "Top=20 B=1 Always=255"},
        {{0x15, 0x00, 0x01, 0x00, 0, 0, 0, 0xFF}, "Top=21 Always=255"},
        /* C on its m5: byte 4 = 0x42 = 66 * 0.1 */
        {{0x05, 0x00, 0x00, 0x00, 0x42, 0, 0, 0x01}, "Top=5 C=6.6 Always=1"},
    };
    for (size_t i = 0; i < sizeof frames / sizeof frames[0]; i++) {
        char got[256];
        carried(m, frames[i].data, got, sizeof got);
        assert_string_equal(got, frames[i].want);
    }
    dbc_free(&db);
}

/* SG_MUL_VAL_ spellings: "1-3" (lexed as 1 and -3), "1 - 3", several ranges, large values. */
static void test_mul_val_forms(void **state)
{
    (void)state;
    const char *text = "BO_ 256 M: 8 A\n"
                       " SG_ Sw M : 0|16@1+ (1,0) [0|0] \"\" B\n"
                       " SG_ X m1 : 16|8@1+ (1,0) [0|0] \"\" B\n"
                       " SG_ Y m1 : 24|8@1+ (1,0) [0|0] \"\" B\n"
                       "SG_MUL_VAL_ 256 X Sw 1-3;\n"
                       "SG_MUL_VAL_ 256 Y Sw 1 - 1, 7-7,  1000-65535 ;\n";
    dbc_db db;
    dbc_diag d;
    assert_int_equal(dbc_load_string(&db, text, "forms.dbc", &d), 0);
    const dbc_message *m = &db.messages[0];
    const dbc_signal *x = dbc_signal_by_name(m, "X"), *y = dbc_signal_by_name(m, "Y");
    assert_int_equal(x->n_mux_ranges, 1);
    assert_true(x->mux_ranges[0].lo == 1 && x->mux_ranges[0].hi == 3);
    assert_int_equal(y->n_mux_ranges, 3);
    assert_true(y->mux_ranges[2].lo == 1000 && y->mux_ranges[2].hi == 65535);
    static const struct {
        uint16_t sw;
        bool x, y;
    } want[] = {{0, false, false}, {1, true, true},    {3, true, false},   {4, false, false},
                {7, false, true},  {999, false, false}, {1000, false, true}, {65535, false, true}};
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        uint8_t data[8] = {(uint8_t)(want[i].sw & 0xFF), (uint8_t)(want[i].sw >> 8)};
        assert_int_equal(dbc_signal_active(m, x, data, 8), want[i].x);
        assert_int_equal(dbc_signal_active(m, y, data, 8), want[i].y);
    }
    dbc_free(&db);
    const char *empty = "BO_ 256 M: 8 A\n SG_ Sw M : 0|8@1+ (1,0) [0|0] \"\" B\n"
                        " SG_ X m1 : 8|8@1+ (1,0) [0|0] \"\" B\nSG_MUL_VAL_ 256 X Sw 5-2;\n";
    assert_int_equal(dbc_load_string(&db, empty, "empty.dbc", &d), -EBADMSG);
    char buf[512];
    assert_string_equal(dbc_diag_format(&d, buf, sizeof buf), "empty.dbc:4:22: error: empty multiplexer range 5-2");
}

/* dbc_value_format prints what "%.*f" / "%.*g" of the physical value print. */
static void test_value_format(void **state)
{
    (void)state;
    static const struct {
        const char *sg;
        uint64_t raw;
        const char *want;
    } cases[] = {
        {" SG_ S : 0|16@1- (0.01,0) [0|0] \"\" B\n", 0xFFFF, "-0.01"},
        {" SG_ S : 0|16@1- (0.01,0) [0|0] \"\" B\n", 12345, "123.45"},
        {" SG_ S : 0|16@1+ (0.5,-40) [0|0] \"\" B\n", 0, "-40.0"},
        {" SG_ S : 0|16@1+ (0.5,-40) [0|0] \"\" B\n", 81, "0.5"},
        {" SG_ S : 0|16@1+ (0.125,0) [0|0] \"\" B\n", 7, "0.875"},
        {" SG_ S : 0|64@1+ (1,0) [0|0] \"\" B\n", UINT64_MAX, "18446744073709551615"},
        {" SG_ S : 0|64@1- (1,0) [0|0] \"\" B\n", UINT64_C(1) << 63, "-9223372036854775808"},
        {" SG_ S : 0|8@1+ (2,10) [0|0] \"\" B\n", 3, "16"},
        /* raw beyond 2^63: no exact integer path, printf of the double (2^64 / 1000) */
        {" SG_ S : 0|64@1+ (0.001,0) [0|0] \"\" B\n", UINT64_MAX, "18446744073709552.000"},
        {" SG_ S : 0|64@1- (0.001,0) [0|0] \"\" B\n", UINT64_MAX, "-0.001"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[256];
        snprintf(text, sizeof text, "BO_ 256 M: 8 A\n%s", cases[i].sg);
        dbc_db db;
        dbc_diag d;
        assert_int_equal(dbc_load_string(&db, text, "fmt.dbc", &d), 0);
        const dbc_signal *s = &db.messages[0].signals[0];
        dbc_value_fmt f;
        assert_int_equal(dbc_value_format_init(&f, s), 0);
        char got[64];
        size_t n = dbc_value_format(&f, s, cases[i].raw, got, sizeof got);
        assert_string_equal(got, cases[i].want);
        assert_int_equal(n, strlen(cases[i].want));
        dbc_free(&db);
    }
    /* every raw value of a scaled 12-bit signal: the same text as printf of the double */
    dbc_db db;
    dbc_diag d;
    assert_int_equal(dbc_load_string(&db, "BO_ 1 M: 8 A\n SG_ S : 0|12@1- (0.05,-3.3) [0|0] \"\" B\n", "x", &d), 0);
    const dbc_signal *s = &db.messages[0].signals[0];
    dbc_value_fmt f;
    dbc_value_format_init(&f, s);
    for (uint64_t raw = 0; raw < 4096; raw++) {
        char got[64], want[64];
        dbc_value_format(&f, s, raw, got, sizeof got);
        snprintf(want, sizeof want, "%.2f", dbc_raw_to_physical(s, raw));
        if (strcmp(want, "-0.00") == 0) {
            strcpy(want, "0.00"); /* the exact value is 0: printf shows the double's noise */
        }
        assert_string_equal(got, want);
    }
    char small[4];
    assert_int_equal(dbc_value_format(&f, s, 100, small, sizeof small), 3); /* truncated, terminated */
    assert_string_equal(small, "1.7");
    assert_int_equal(dbc_value_format_init(NULL, s), -EINVAL);
    dbc_free(&db);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_extended_decoding),
        cmocka_unit_test(test_mul_val_forms),
        cmocka_unit_test(test_value_format),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
