/* test_condition.c - `when` conditions (run/condition.h) and the triggers of a scenario
 * (run/trigger.h): parsing, each refusal, units against dbc/drillstring.dbc, the hold, repeat
 * with hold-off, frames decoded, and a check measured from an event's firing or never. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "run/condition.h"
#include "run/scenario.h"
#include "run/trigger.h"
#include "run/verdict.h"
#include "tests/unit/helpers/tmp_text.h"

static const char *const names[] = {"bit_rpm", "wob", "ssi"};
static const char *const units[] = {"rpm", "N", ""};
static const cond_columns cols = {names, units, 3};

static dbc_db *catalog(void)
{
    static dbc_db db;
    static bool loaded;
    dbc_diag diag;
    if (!loaded) {
        assert_int_equal(dbc_load_file(&db, "dbc/drillstring.dbc", &diag), 0);
        loaded = true;
    }
    return &db;
}

static void test_parse(void **state)
{
    (void)state;
    cond_expr e;
    char why[300];
    assert_int_equal(cond_parse(&e, "BIT_STATE.BIT_Speed < 1rpm for 2s", why, sizeof why), 0);
    assert_string_equal(e.signal, "BIT_STATE.BIT_Speed");
    assert_int_equal(e.op, COND_LT);
    assert_true(e.value == 1.0);
    assert_string_equal(e.unit, "rpm");
    assert_true(e.hold_s == 2.0);
    assert_int_equal(cond_parse(&e, "  wob>=120 kN  for 500 ms ", why, sizeof why), 0);
    assert_string_equal(e.signal, "wob");
    assert_int_equal(e.op, COND_GE);
    assert_string_equal(e.unit, "kN");
    assert_true(fabs(e.hold_s - 0.5) < 1e-12);
    assert_int_equal(cond_parse(&e, "ssi!=0", why, sizeof why), 0);
    assert_int_equal(e.op, COND_NE);
    assert_string_equal(e.unit, "");
    assert_true(e.hold_s == 0.0);
    assert_int_equal(cond_parse(&e, "bit_rpm <= -3 for 1", why, sizeof why), 0);
    assert_int_equal(e.op, COND_LE);
    assert_true(e.value == -3.0 && e.hold_s == 1.0);
    static const struct {
        const char *text, *msg;
    } bad[] = {
        {"", "expected SIGNAL OP VALUE"},
        {"bit_rpm", "expected an operator"},
        {"bit_rpm ~ 3", "expected an operator"},
        {"bit_rpm < ", "the value is not a finite number"},
        {"bit_rpm < inf", "the value is not a finite number"},
        {"bit_rpm < 3 for", "the hold is not a finite number"},
        {"bit_rpm < 3 for 2rpm", "the hold is a time"},
        {"bit_rpm < 3 for -1s", "the hold is a time >= 0"},
        {"bit_rpm < 3 rpm rpm", "unexpected after the condition"},
        {"bit_rpm < 3 for 2 s later", "unexpected after the condition"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        why[0] = '\0';
        if (cond_parse(&e, bad[i].text, why, sizeof why) != -EINVAL || strstr(why, bad[i].msg) == NULL) {
            fail_msg("case %zu '%s': %s", i, bad[i].text, why);
        }
    }
}

static void test_bind(void **state)
{
    (void)state;
    cond_expr e;
    cond c;
    char why[300];
    assert_int_equal(cond_parse(&e, "BIT_STATE.BIT_Speed < 0.1rad/s", why, sizeof why), 0);
    assert_int_equal(cond_bind(&c, &e, &cols, catalog(), false, 0.0, why, sizeof why), 0);
    assert_non_null(c.sig);
    assert_true(fabs(c.threshold - 0.1 * 30.0 / M_PI) < 1e-12); /* BIT_Speed is in rpm */
    assert_int_equal(cond_parse(&e, "wob > 100kN", why, sizeof why), 0);
    assert_int_equal(cond_bind(&c, &e, &cols, catalog(), false, 0.0, why, sizeof why), 0);
    assert_null(c.msg);
    assert_int_equal(c.column, 1);
    assert_true(c.threshold == 100000.0);
    /* a value name of the signal's table: its raw value (TD_FbStatus LIMITED = 5) */
    assert_int_equal(cond_parse(&e, "TD_FB.TD_FbStatus == LIMITED for 20ms", why, sizeof why), 0);
    assert_string_equal(e.name, "LIMITED");
    assert_true(e.hold_s == 0.02);
    assert_int_equal(cond_bind(&c, &e, &cols, catalog(), false, 0.0, why, sizeof why), 0);
    assert_true(c.threshold == 5.0);
    static const struct {
        const char *text;
        int rc;
        const char *msg;
    } bad[] = {
        {"rpm < 3", -ENOENT, "unknown signal 'rpm' (a column: bit_rpm, wob, ssi; or MESSAGE.SIGNAL"},
        {"BIT_STAT.BIT_Speed < 3", -ENOENT, "no message 'BIT_STAT' in the DBC"},
        {"BIT_STATE.BIT_Sped < 3", -ENOENT, "message BIT_STATE has no signal 'BIT_Sped'"},
        {"wob > 3furlong", -EINVAL, "unit 'furlong' unknown"},
        {"wob > 3rpm", -EINVAL, "'rpm' does not convert to the signal's unit 'N'"},
        {"ssi > 3kN", -EINVAL, "does not convert to the signal's unit '(none"},
        {"BIT_STATE.BIT_Speed < 3N.m", -EINVAL, "'N.m' does not convert to the signal's unit 'rpm'"},
        {"TD_FB.TD_FbStatus == LIMTED", -EINVAL,
         "TD_FB.TD_FbStatus: no value named 'LIMTED' (OK WATCHDOG E2E_REJECT STOPPED ENCODER_FAULT LIMITED)"},
        {"BIT_STATE.BIT_Speed == FAST", -EINVAL, "no value named 'FAST' (the signal has no value table)"},
        {"wob == HEAVY", -EINVAL, "wob: 'HEAVY' is not a number (a value name needs a DBC signal"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(cond_parse(&e, bad[i].text, why, sizeof why), 0);
        why[0] = '\0';
        const int rc = cond_bind(&c, &e, &cols, catalog(), false, 0.0, why, sizeof why);
        if (rc != bad[i].rc || strstr(why, bad[i].msg) == NULL) {
            fail_msg("case %zu '%s': rc %d: %s", i, bad[i].text, rc, why);
        }
    }
}

/* Steps c over x[] (one value a period of 0.1 s); the times it fired into fired[]. */
static size_t run(cond *c, const double *x, size_t n, double *fired)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        const double v[3] = {x[i], 0.0, 0.0};
        if (cond_step(c, 0.1 * (double)i, v)) {
            fired[k++] = 0.1 * (double)i;
        }
    }
    return k;
}

static cond bound(const char *text, bool repeat, double holdoff_s)
{
    cond_expr e;
    cond c;
    char why[300];
    assert_int_equal(cond_parse(&e, text, why, sizeof why), 0);
    assert_int_equal(cond_bind(&c, &e, &cols, catalog(), repeat, holdoff_s, why, sizeof why), 0);
    return c;
}

static void test_hold_and_repeat(void **state)
{
    (void)state;
    /* 0 .. 1.9 s: true from 0.3 to 0.5 (broken at 0.6), then from 0.7 on */
    double x[20], fired[20];
    for (size_t i = 0; i < 20; i++) {
        x[i] = (i >= 3 && i <= 5) || i >= 7 ? 0.0 : 10.0;
    }
    cond c = bound("bit_rpm < 1", false, 0.0);
    assert_int_equal(run(&c, x, 20, fired), 1);
    assert_true(fabs(fired[0] - 0.3) < 1e-12); /* the first true period, once */
    c = bound("bit_rpm < 1 for 0.3 s", false, 0.0);
    assert_int_equal(run(&c, x, 20, fired), 1);
    assert_true(fabs(fired[0] - 1.0) < 1e-12); /* 0.3..0.5 is too short; 0.7 + 0.3 */
    c = bound("bit_rpm < 1 for 0.3 s", true, 0.5);
    assert_int_equal(run(&c, x, 20, fired), 2);
    assert_true(fabs(fired[1] - 1.8) < 1e-12); /* re-armed at 1.5, held 0.3 from there */
    c = bound("bit_rpm == 0", true, 0.2);
    assert_int_equal(run(&c, x, 20, fired), 9); /* 0.3, 0.5 (re-armed, still true), 0.7, 0.9 ... 1.9 */
    assert_true(fabs(fired[8] - 1.9) < 1e-12);
    c = bound("bit_rpm > 100", false, 0.0);
    assert_int_equal(run(&c, x, 20, fired), 0);
    const double nan[1] = {NAN};
    c = bound("bit_rpm != 3", false, 0.0);
    assert_int_equal(run(&c, nan, 1, fired), 0);
}

static void test_frames(void **state)
{
    (void)state;
    cond c = bound("BIT_STATE.BIT_Speed < 1rpm", false, 0.0);
    const double none[3] = {0};
    assert_false(cond_step(&c, 0.0, none)); /* no frame yet: false, not 0 rpm */
    can_msg f = {.id = c.msg->id, .len = 8};
    assert_int_equal(dbc_signal_encode(c.sig, 50.0, f.data, f.len), 0);
    cond_frame(&c, &f);
    assert_false(cond_step(&c, 0.1, none));
    can_msg other = f;
    other.id = 0x101;
    assert_int_equal(dbc_signal_encode(c.sig, 0.0, other.data, other.len), 0);
    cond_frame(&c, &other); /* another message: not taken */
    assert_false(cond_step(&c, 0.2, none));
    assert_int_equal(dbc_signal_encode(c.sig, 0.5, f.data, f.len), 0);
    cond_frame(&c, &f);
    assert_true(cond_step(&c, 0.3, none));
    assert_false(cond_step(&c, 0.4, none)); /* once */
}

/* scn_load of text from a temporary file; its return code. */
static int load_text(scenario *s, const char *text, scn_diag *d)
{
    char path[256];
    const int rc = scn_load(s, tmp_text_file(text, "condition", "ini", path, sizeof path), d);
    unlink(path);
    return rc;
}

#define HEAD "[scenario]\nduration = 2\n[check.c]\nsignal = wob\nmax = 1\n" /* lines 1-5 */

static void test_scenario_refusals(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        int line;
        const char *msg;
    } bad[] = {
        {HEAD "[event.e]\nsilence = 1\n", 6, "[event.e]: needs at = S or when = CONDITION"},
        {HEAD "[event.e]\nat = 1\nwhen = wob > 1\nsilence = 1\n", 6, "at and when both given"},
        {HEAD "[event.e]\nwhen = wob >\nsilence = 1\n", 7, "when = wob >: '': the value is not a finite number"},
        {HEAD "[event.e]\nwhen = wob\nsilence = 1\n", 7, "expected an operator"},
        {HEAD "[event.e]\nat = 1\nrepeat = yes\nholdoff = 1\nsilence = 1\n", 6, "repeat and holdoff go with when"},
        {HEAD "[event.e]\nwhen = wob > 1\nrepeat = yes\nsilence = 1\n", 6, "repeat = yes and holdoff = S go together"},
        {HEAD "[event.e]\nwhen = wob > 1\nholdoff = 1\nsilence = 1\n", 6, "go together"},
        {HEAD "[event.e]\nwhen = wob > 1\nrepeat = often\nsilence = 1\n", 8, "repeat"},
        {HEAD "[event.e]\nwhen = wob > 1\nrepeat = yes\nholdoff = 0\nsilence = 1\n", 9, "holdoff"},
        {HEAD "after = x\n", 6, "after = x: no [event.x]"},
        {HEAD "never_fired = skip\n", 3, "never_fired goes with after = EVENT"},
        {HEAD "after = e\nnever_fired = maybe\n[event.e]\nat = 1\nsilence = 1\n", 7, "never_fired"},
    };
    static scenario s;
    scn_diag d;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char msg[800];
        const int rc = load_text(&s, bad[i].text, &d);
        scn_diag_format(&d, msg, sizeof msg);
        if (rc >= 0 || d.line != bad[i].line || strstr(d.msg, bad[i].msg) == NULL) {
            fail_msg("case %zu: rc %d line %d: %s", i, rc, d.line, msg);
        }
    }
}

static void test_trigger(void **state)
{
    (void)state;
    static scenario s;
    scn_diag d;
    assert_int_equal(load_text(&s,
                               "[scenario]\nduration = 1\n"
         "[event.slow]\nwhen = bit_rpm < 1rpm for 0.2s\nsilence = 0.1\n"
         "[event.late]\nat = 0.45\nsilence = 0.1\n"
         "[event.never]\nwhen = BIT_STATE.BIT_Speed > 1000\nsilence = 0.1\n"
         "[event.bad]\nwhen = EMU_STATUS.EMU_State == 3 furlong\nsilence = 0.1\n"
         "[check.after_slow]\nsignal = bit_rpm\nafter = slow\nwindow = 0:0.2\nmax = 5\n"
         "[check.after_never]\nsignal = bit_rpm\nafter = never\nmax = 5\n"
         "[check.skipped]\nsignal = bit_rpm\nafter = never\nnever_fired = skip\nmax = 5\n",
                               &d),
                     0);
    assert_true(isinf(s.events[0].at_s));
    static trg_set t;
    assert_int_equal(trg_init(&t, &s, catalog(), &d), -EINVAL);
    assert_int_equal(d.line, 13);
    assert_non_null(strstr(d.msg, "[event.bad]: when = EMU_STATUS.EMU_State == 3 furlong: EMU_STATUS.EMU_State: unit "
                                  "'furlong' unknown"));
    s.n_events = 3;
    for (size_t i = 0; i < s.n_checks; i++) {
        s.checks[i].t0_s = s.checks[i].window[0] != '\0' ? s.checks[i].t0_s : 0.0;
        s.checks[i].t1_s = s.checks[i].window[0] != '\0' ? s.checks[i].t1_s : 1.0;
    }
    assert_int_equal(trg_init(&t, &s, catalog(), &d), 0);
    vrd_record rec;
    assert_int_equal(vrd_init(&rec, 16, 0.1), 0);
    for (int i = 0; i <= 10; i++) {
        loop_report r = {.t_s = 0.1 * i, .bit_speed_rad_s = i >= 2 && i <= 6 ? 0.0 : 10.0};
        trg_step(&t, &r);
        assert_int_equal(trg_due(&t, 0), i == 4);
        assert_int_equal(trg_due(&t, 1), i == 5);
        assert_false(trg_due(&t, 2));
        assert_int_equal(vrd_push_report(&rec, &r), 0);
    }
    assert_int_equal(t.fired[0].n, 1);
    assert_true(fabs(t.fired[0].t_s[0] - 0.4) < 1e-12);
    assert_int_equal(t.fired[2].n, 0);
    const vrd_result a = trg_evaluate(&s, t.fired, &s.checks[0], &rec);
    assert_true(a.pass && fabs(a.t0_s - 0.4) < 1e-12 && fabs(a.t1_s - 0.6) < 1e-12 && a.value == 0.0);
    const vrd_result n = trg_evaluate(&s, t.fired, &s.checks[1], &rec);
    assert_true(n.unfired && !n.pass && isnan(n.value));
    const vrd_result k = trg_evaluate(&s, t.fired, &s.checks[2], &rec);
    assert_true(k.unfired && k.pass);
    vrd_free(&rec);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse),
        cmocka_unit_test(test_bind),
        cmocka_unit_test(test_hold_and_repeat),
        cmocka_unit_test(test_frames),
        cmocka_unit_test(test_scenario_refusals),
        cmocka_unit_test(test_trigger),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
