/* Unit tests of the CiA 402 node as a front end (sim/frontend_cia402.h): the contract of
 * sim/frontend.h as `drillhil run --protocol cia402` relies on it (the node below it has
 * its own tests in test_co_node.c). */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include <linux/can.h>

#include "sim/frontend_cia402.h"

#define ID 5u

typedef struct {
    frontend fe;
    fe_cia402 st;
    loop_report r;
    can_msg out[FE_MAX_FRAMES];
    fe_event ev;
    size_t at_boot; /* frames due at tick 0 */
} fixture;

static co_node_config node_config(void)
{
    return (co_node_config){ID, 0, 60000000u, 0.01, 1000000u};
}

static size_t consume(fixture *f, uint32_t id, size_t len, const uint8_t *data)
{
    can_msg m = {.id = id, .len = (uint8_t)len};
    if (len > 0) {
        memcpy(m.data, data, len);
    }
    return frontend_consume(&f->fe, &m, &f->ev, f->out, FE_MAX_FRAMES);
}

static int setup(void **state)
{
    static fixture f;
    memset(&f, 0, sizeof f);
    assert_int_equal(frontend_cia402(&f.fe, &f.st, node_config(), 0.01, false), 0);
    const uint8_t upload_1000[8] = {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0};
    assert_int_equal(consume(&f, 0x600 + ID, 8, upload_1000), 0); /* not booted: silent */
    f.at_boot = frontend_frames_due(&f.fe, &f.r, f.out, FE_MAX_FRAMES);
    *state = &f;
    return 0;
}

/* A SYNC, then the report of the period it ended. */
static size_t sync_period(fixture *f)
{
    (void)consume(f, 0x080, 0, NULL);
    f->r.tick++;
    return frontend_frames_due(&f->fe, &f->r, f->out, FE_MAX_FRAMES);
}

static void rpdo1(fixture *f, uint16_t controlword, int16_t torque_per_mille)
{
    const uint16_t t = (uint16_t)torque_per_mille;
    const uint8_t d[4] = {(uint8_t)controlword, (uint8_t)(controlword >> 8), (uint8_t)t, (uint8_t)(t >> 8)};
    (void)consume(f, 0x200 + ID, 4, d);
}

static void period_must_be_whole_microseconds(void **state)
{
    (void)state;
    static frontend fe;
    static fe_cia402 st;
    assert_int_equal(frontend_cia402(&fe, &st, node_config(), 0.0, false), -EINVAL);
    assert_int_equal(frontend_cia402(&fe, &st, node_config(), 1e-7, false), -EINVAL);
    assert_int_equal(frontend_cia402(&fe, &st, node_config(), 0.0100005, false), -EINVAL);
    assert_int_equal(frontend_cia402(&fe, &st, node_config(), 5000.0, false), -EINVAL);
    co_node_config bad = node_config();
    bad.node_id = 0;
    assert_int_equal(frontend_cia402(&fe, &st, bad, 0.01, false), -EINVAL);
    assert_int_equal(frontend_cia402(&fe, &st, node_config(), 0.002, false), 0);
    assert_int_equal(st.node.cfg.cycle_us, 2000);
    assert_true(frontend_period_s(&fe) == 0.002);
}

static void boot_up_at_tick_0_then_sync_ends_each_period(void **state)
{
    fixture *f = *state;
    assert_int_equal(f->at_boot, 1);
    assert_int_equal(f->out[0].id, 0x700 + ID);
    assert_int_equal(f->out[0].data[0], 0);
    assert_int_equal(consume(f, 0x080, 0, NULL), 0);
    assert_int_equal(f->ev.kind, FE_COMMAND);
    assert_true(f->ev.ends_period);
    assert_true(f->ev.valid);
    assert_int_equal(f->ev.cmd.mode, LOOP_MODE_COAST); /* PRE-OPERATIONAL: no drive yet */
}

static void catalog_frames_are_ignored_and_sdo_answered(void **state)
{
    fixture *f = *state;
    const uint8_t td_cmd[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    assert_int_equal(consume(f, 0x101, 8, td_cmd), 0);
    assert_int_equal(f->ev.kind, FE_IGNORED);
    assert_false(f->ev.ends_period);
    const uint8_t upload_1000[8] = {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0};
    assert_int_equal(consume(f, 0x600 + ID, 8, upload_1000), 1);
    assert_int_equal(f->out[0].id, 0x580 + ID);
    assert_int_equal(f->out[0].data[0] & 0xE0, 0x40); /* upload response, not an abort */
    assert_int_equal(f->ev.kind, FE_IGNORED);
    assert_false(f->ev.ends_period);
    can_filter_rule rules[FE_MAX_FILTERS];
    assert_int_equal(frontend_filters(&f->fe, rules, FE_MAX_FILTERS), 1);
    assert_int_equal(rules[0].id, 0);
    assert_int_equal(rules[0].mask, CAN_EFF_FLAG);
    assert_int_equal(frontend_filters(&f->fe, rules, 0), 0);
}

/* Enabled in CST: each SYNC's event carries the target torque; periods in which 0x6072
 * clamps it are what the front end reports as saturated. */
static void enabled_drive_commands_torque_and_counts_limited_periods(void **state)
{
    fixture *f = *state;
    const uint8_t start[2] = {0x01, ID};
    (void)consume(f, 0x000, 2, start);
    static const uint16_t walk[] = {0x06, 0x07, 0x0F};
    for (size_t i = 0; i < sizeof walk / sizeof walk[0]; i++) {
        rpdo1(f, walk[i], 500);
        (void)sync_period(f);
    }
    rpdo1(f, 0x0F, 500);
    (void)consume(f, 0x080, 0, NULL);
    assert_int_equal(f->ev.cmd.mode, LOOP_MODE_TORQUE);
    assert_true(f->ev.cmd.torque_nm > 29999.0 && f->ev.cmd.torque_nm < 30001.0);
    assert_int_equal(frontend_saturated(&f->fe), 0);
    const uint8_t max_torque_300[8] = {0x2B, 0x72, 0x60, 0x00, 0x2C, 0x01, 0, 0};
    assert_int_equal(consume(f, 0x600 + ID, 8, max_torque_300), 1);
    assert_int_equal(f->out[0].data[0], 0x60); /* download acknowledged */
    for (int k = 0; k < 3; k++) {
        (void)consume(f, 0x080, 0, NULL);
        assert_true(f->ev.cmd.torque_nm > 17999.0 && f->ev.cmd.torque_nm < 18001.0);
    }
    assert_int_equal(frontend_saturated(&f->fe), 3);
    assert_int_equal(frontend_final_frames(&f->fe, &f->r, f->out, FE_MAX_FRAMES), 0);
}

/* The wall clock (frontend_tick): the heartbeat 0x1017 after the boot-up without any SYNC, and
 * the next call asked for within the node's resolution. */
static void tick_sends_the_heartbeat_on_the_wall_clock(void **state)
{
    fixture *f = *state;
    const int64_t t0 = 5000000000;
    int64_t next = 0;
    assert_int_equal(frontend_tick(&f->fe, t0, f->out, FE_MAX_FRAMES, &next), 0); /* starts the clock */
    assert_true(next == t0 + 1000 * (int64_t)CO_NODE_TICK_US);
    assert_int_equal(frontend_tick(&f->fe, t0 + 99999999, f->out, FE_MAX_FRAMES, &next), 0);
    assert_int_equal(frontend_tick(&f->fe, t0 + 100000000, f->out, FE_MAX_FRAMES, &next), 1);
    assert_int_equal(f->out[0].id, 0x700 + ID);
    assert_int_equal(f->out[0].data[0], 0x7F); /* PRE-OPERATIONAL */
    assert_int_equal(frontend_tick(&f->fe, t0, f->out, FE_MAX_FRAMES, &next), 0); /* time going back: none */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(period_must_be_whole_microseconds),
        cmocka_unit_test_setup(boot_up_at_tick_0_then_sync_ends_each_period, setup),
        cmocka_unit_test_setup(catalog_frames_are_ignored_and_sdo_answered, setup),
        cmocka_unit_test_setup(enabled_drive_commands_torque_and_counts_limited_periods, setup),
        cmocka_unit_test_setup(tick_sends_the_heartbeat_on_the_wall_clock, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
