/* test_bus_fault.c - the bus fault module (sim/bus_fault.h): each kind's effect on a period's
 * frames, its window, determinism from the seed, and the refusals. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/bus_fault.h"

#define FB 0x181u
#define POS 0x182u
#define BIT 0x201u
#define PERIOD 0.01
#define RPDO1 0x201u /* BF_RX_LOSS's first message */
#define RPDO2 0x301u

static bus_fault *fresh(void)
{
    static bus_fault f;
    const bf_config c = {FB, BIT, PERIOD, 0x9E3779B97F4A7C15ull, {RPDO1, RPDO2, UINT32_MAX, UINT32_MAX}};
    assert_int_equal(bf_init(&f, &c), 0);
    return &f;
}

/* The frames of period p (ending at p * PERIOD): TD_FB, TD_POS and BIT_STATE, data[1] = p. */
static size_t period_frames(unsigned p, can_msg in[3])
{
    const uint32_t ids[3] = {FB, POS, BIT};
    for (size_t i = 0; i < 3; i++) {
        memset(&in[i], 0, sizeof in[i]);
        in[i].id = ids[i];
        in[i].len = 8;
        in[i].data[0] = 0x5A;
        in[i].data[1] = (uint8_t)p;
    }
    return 3;
}

static size_t run_period(bus_fault *f, unsigned p)
{
    can_msg in[3];
    return bf_outgoing(f, p * PERIOD, in, period_frames(p, in));
}

static size_t count_id(const bus_fault *f, size_t n, uint32_t id)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        k += f->out[i].id == id && (f->out[i].flags & CAN_MSG_ERR) == 0;
    }
    return k;
}

static void start(bus_fault *f, bf_kind k, double value, double for_s, double at_s)
{
    const bf_request r = {k, value, for_s, CAN_SOCKET_STATE_PASSIVE};
    assert_int_equal(bf_start(f, &r, at_s), 0);
}

static void test_silence_window(void **state)
{
    (void)state;
    bus_fault *f = fresh();
    start(f, BF_SILENCE, 0.05, 0.05, 0.1); /* the frames of the periods that end in [0.1, 0.15) */
    for (unsigned p = 1; p <= 20; p++) {
        const size_t n = run_period(f, p);
        assert_int_equal(n, p >= 10 && p <= 14 ? 0u : 3u);
    }
}

static void test_drop_deterministic(void **state)
{
    (void)state;
    unsigned long kept[2] = {0, 0};
    for (int run = 0; run < 2; run++) {
        bus_fault *f = fresh();
        start(f, BF_DROP, 0.5, HUGE_VAL, 0.0);
        for (unsigned p = 1; p <= 200; p++) {
            const size_t n = run_period(f, p);
            assert_int_equal(count_id(f, n, POS), 1u); /* only TD_FB is dropped */
            kept[run] = kept[run] * 3u + count_id(f, n, FB);
        }
        assert_true(f->n.dropped > 60 && f->n.dropped < 140);
    }
    assert_true(kept[0] == kept[1]);
    bus_fault *f = fresh();
    start(f, BF_DROP, 1.0, HUGE_VAL, 0.0);
    start(f, BF_CORRUPT, 2.0, HUGE_VAL, 0.0); /* ends the drops */
    for (unsigned p = 1; p <= 3; p++) {
        const size_t n = run_period(f, p);
        assert_int_equal(count_id(f, n, FB), 1u);
        assert_int_equal(f->out[0].data[0], p <= 2 ? 0xA5 : 0x5A);
    }
}

static void test_delay(void **state)
{
    (void)state;
    bus_fault *f = fresh();
    start(f, BF_DELAY, 0.03, 0.1, 0.0); /* 3 periods, in force at 0.01 .. 0.09 */
    for (unsigned p = 1; p <= 9; p++) {
        const size_t n = run_period(f, p);
        assert_int_equal(n, p <= 3 ? 0u : 3u);
        for (size_t i = 0; i < n; i++) {
            assert_int_equal(f->out[i].data[1], p - 3u);
        }
    }
    const size_t n = run_period(f, 10); /* over: the 3 held periods, then this one */
    assert_int_equal(n, 12u);
    for (size_t i = 0; i < n; i++) {
        assert_int_equal(f->out[i].data[1], 7u + i / 3u);
    }
    const bf_request too_long = {BF_DELAY, 0.6, 1.0, CAN_SOCKET_STATE_UNKNOWN};
    assert_int_equal(bf_start(f, &too_long, 0.0), -ERANGE);
}

static void test_duplicate_reorder(void **state)
{
    (void)state;
    bus_fault *f = fresh();
    start(f, BF_DUPLICATE, 1.0, 0.015, 0.0);
    size_t n = run_period(f, 1);
    assert_int_equal(count_id(f, n, FB), 2u);
    assert_true(f->out[0].id == f->out[1].id && f->out[0].len == f->out[1].len);
    assert_int_equal(memcmp(f->out[0].data, f->out[1].data, f->out[0].len), 0);
    n = run_period(f, 2);
    assert_int_equal(count_id(f, n, FB), 1u);
    start(f, BF_REORDER, 1.0, 0.015, 0.02); /* period 3 held back */
    n = run_period(f, 3);
    assert_int_equal(count_id(f, n, FB), 0u);
    n = run_period(f, 4); /* over: period 4's TD_FB, then period 3's */
    assert_int_equal(count_id(f, n, FB), 2u);
    assert_int_equal(f->out[0].data[1], 4);
    assert_int_equal(f->out[1].data[1], 3);
    assert_int_equal(f->n.reordered, 1u);
}

static void test_error_frames_bus_off_mute(void **state)
{
    (void)state;
    bus_fault *f = fresh();
    start(f, BF_ERROR_FRAMES, 2.0, HUGE_VAL, 0.0);
    for (unsigned p = 1; p <= 3; p++) {
        const size_t n = run_period(f, p);
        assert_int_equal(n, p <= 2 ? 4u : 3u);
        if (p <= 2) {
            assert_true((f->out[3].flags & CAN_MSG_ERR) != 0);
            can_socket_error_info e;
            assert_int_equal(can_socket_error_decode(&f->out[3], &e), 0);
            assert_int_equal(e.state, CAN_SOCKET_STATE_PASSIVE);
        }
    }
    start(f, BF_BUS_OFF, 0.02, 0.02, 0.03);
    assert_false(bf_deaf(f, 0.02));
    assert_true(bf_deaf(f, 0.03));
    assert_true(bf_deaf(f, 0.04));
    assert_false(bf_deaf(f, 0.05));
    assert_int_equal(run_period(f, 4), 0u);
    assert_int_equal(run_period(f, 6), 3u);
    start(f, BF_MUTE, 0.01, 0.01, 0.07);
    const size_t n = run_period(f, 7);
    assert_int_equal(n, 2u);
    assert_int_equal(count_id(f, n, BIT), 0u);
    assert_int_equal(f->n.muted, 1u);
    /* the RPDOs lost on their way for 0.02 s from 0.08; other frames and error frames still heard */
    const can_msg rpdo1 = {.id = RPDO1, .len = 8}, rpdo2 = {.id = RPDO2, .len = 8}, sync = {.id = 0x080, .len = 0};
    const can_msg err = {.id = RPDO1, .len = 8, .flags = CAN_MSG_ERR};
    assert_false(bf_lost_rx(f, 0.08, &rpdo1));
    start(f, BF_RX_LOSS, 0.02, 0.02, 0.08);
    assert_true(bf_lost_rx(f, 0.08, &rpdo1)); /* heard after the periods that end in [0.08, 0.10) */
    assert_true(bf_lost_rx(f, 0.09, &rpdo1));
    assert_true(bf_lost_rx(f, 0.09, &rpdo2));
    assert_false(bf_lost_rx(f, 0.09, &sync));
    assert_false(bf_lost_rx(f, 0.09, &err));
    assert_false(bf_lost_rx(f, 0.10, &rpdo1));
    assert_int_equal(f->n.rx_lost, 3u);
}

static void test_encoder(void **state)
{
    (void)state;
    bus_fault *f = fresh();
    loop_report r = {.t_s = 0.01, .meas_speed_rad_s = 5.0};
    start(f, BF_ENCODER_FROZEN, 0.025, 0.025, 0.0);
    bf_report(f, &r);
    assert_true(r.meas_speed_rad_s == 5.0);
    r = (loop_report){.t_s = 0.02, .meas_speed_rad_s = 7.0};
    bf_report(f, &r);
    assert_true(r.meas_speed_rad_s == 5.0); /* held */
    r = (loop_report){.t_s = 0.03, .meas_speed_rad_s = 7.0};
    bf_report(f, &r);
    assert_true(r.meas_speed_rad_s == 7.0); /* over */
    start(f, BF_ENCODER_NOISE, 0.5, HUGE_VAL, 0.0);
    double sum2 = 0.0;
    for (int i = 0; i < 1000; i++) {
        r = (loop_report){.t_s = 0.04, .meas_speed_rad_s = 7.0};
        bf_report(f, &r);
        sum2 += (r.meas_speed_rad_s - 7.0) * (r.meas_speed_rad_s - 7.0);
    }
    assert_true(fabs(sqrt(sum2 / 1000.0) - 0.5) < 0.05);
    start(f, BF_ENCODER_LOSS, 1.0, 1.0, 0.0);
    r = (loop_report){.t_s = 0.05, .meas_speed_rad_s = 7.0, .fb_status = LOOP_FB_OK};
    bf_report(f, &r);
    assert_int_equal(r.fb_status, LOOP_FB_ENCODER_FAULT);
}

static void test_refusals(void **state)
{
    (void)state;
    bus_fault *f = fresh();
    const bf_request bad[] = {
        {BF_DROP, 1.5, 1.0, CAN_SOCKET_STATE_UNKNOWN},       {BF_CORRUPT, 0.0, 1.0, CAN_SOCKET_STATE_UNKNOWN},
        {BF_SILENCE, 1.0, 0.0, CAN_SOCKET_STATE_UNKNOWN},    {BF_ERROR_FRAMES, 1.0, 1.0, CAN_SOCKET_STATE_ACTIVE},
        {BF_KIND_COUNT, 1.0, 1.0, CAN_SOCKET_STATE_UNKNOWN},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(bf_start(f, &bad[i], 0.0), -EINVAL);
    }
    const bf_config zero = bf_config_of(FB, 0.0, 1);
    assert_int_equal(bf_init(f, &zero), -EINVAL);
    assert_string_equal(bf_kind_name(BF_ENCODER_LOSS), "encoder_loss");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_silence_window),
        cmocka_unit_test(test_drop_deterministic),
        cmocka_unit_test(test_delay),
        cmocka_unit_test(test_duplicate_reorder),
        cmocka_unit_test(test_error_frames_bus_off_mute),
        cmocka_unit_test(test_encoder),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
