/* test_com_master.c - drive-fw's CANopen master (com_master.h) against scripted frames: boot-up ->
 * SDO sequence -> NMT start -> state walk -> cyclic PDOs; an SDO abort; an SDO timeout; an EMCY and a
 * fault -> fault reset -> OPERATION ENABLED again; the PDO units. No bus: each frame the master sends
 * is checked byte by byte against CiA 301 / CiA 402, each answer is written here by hand. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "firmware-sim/host/com_master.h"

#define NODE 5u
#define RATED_MNM 60000000u /* 60 kN.m */

static can_msg frame(uint32_t id, uint8_t len, const uint8_t *data)
{
    can_msg f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.len = len;
    if (len > 0) {
        memcpy(f.data, data, len);
    }
    return f;
}

static void assert_frame(const can_msg *f, uint32_t id, uint8_t len, const uint8_t *data)
{
    assert_int_equal(f->id, id);
    assert_int_equal(f->len, len);
    if (len > 0) {
        assert_memory_equal(f->data, data, len);
    }
}

static void init(com_master *m, com_mode mode)
{
    com_config c;
    com_config_defaults(&c, NODE);
    c.mode = mode;
    assert_int_equal(com_init(m, &c), 0);
}

static unsigned boot(com_master *m, com_tx *tx)
{
    const uint8_t zero = 0;
    const can_msg f = frame(0x700 + NODE, 1, &zero);
    return com_rx(m, &f, tx);
}

/* The request the master sends next: one frame, 0x600+N. */
static const can_msg *next_request(com_master *m, com_tx *tx)
{
    assert_int_equal(com_process(m, 1000, tx), 0);
    assert_int_equal(tx->n, 1);
    assert_int_equal(tx->frames[0].id, 0x600 + NODE);
    assert_int_equal(tx->frames[0].len, 8);
    return &tx->frames[0];
}

/* The server's answer to req: expedited upload of value (4 bytes) or a download confirmation. */
static unsigned answer(com_master *m, const can_msg *req, uint32_t value, com_tx *tx)
{
    uint8_t d[8] = {0x60, req->data[1], req->data[2], req->data[3], 0, 0, 0, 0};
    if (req->data[0] == 0x40) {
        d[0] = 0x43;
        for (int i = 0; i < 4; i++) {
            d[4 + i] = (uint8_t)(value >> (8 * i));
        }
    }
    const can_msg f = frame(0x580 + NODE, 8, d);
    return com_rx(m, &f, tx);
}

/* The expected configuration sequence, each request checked, each confirmed. */
static void configure(com_master *m, com_mode mode, com_tx *tx)
{
    const uint8_t unused_rpdo = mode == COM_MODE_CST ? 0x01 : 0x00; /* 0x1401 in CST, 0x1400 in CSV */
    const uint8_t unused_cob = mode == COM_MODE_CST ? 0x03 : 0x02;  /* 0x305 / 0x205 */
    const uint8_t want[6][8] = {
        {0x40, 0x76, 0x60, 0x00, 0, 0, 0, 0},                          /* upload 0x6076 rated torque */
        {0x23, 0x06, 0x10, 0x00, 0x10, 0x27, 0x00, 0x00},              /* 0x1006 = 10000 us */
        {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0x00, 0x00},              /* 0x1017 = 100 ms */
        {0x23, 0x16, 0x10, 0x01, 0x2C, 0x01, 0x7F, 0x00},              /* 0x1016:1 = node 127, 300 ms */
        {0x23, unused_rpdo, 0x14, 0x01, NODE, unused_cob, 0x00, 0x80}, /* unused RPDO off (bit 31) */
        {0x2F, 0x60, 0x60, 0x00, (uint8_t)mode, 0, 0, 0},              /* 0x6060 = 10 or 9 */
    };
    for (int k = 0; k < 6; k++) {
        const can_msg *req = next_request(m, tx);
        assert_memory_equal(req->data, want[k], 8);
        const can_msg copy = *req;
        assert_int_equal(com_process(m, 1000, tx), 0); /* nothing while the response is awaited */
        assert_int_equal(tx->n, 0);
        assert_int_equal(answer(m, &copy, RATED_MNM, tx), 0);
    }
    assert_int_equal(m->rated_torque_mnm, RATED_MNM);
    assert_int_equal(com_process(m, 1000, tx), COM_EV_STARTED);
    assert_int_equal(tx->n, 1);
    const uint8_t start[2] = {0x01, NODE};
    assert_frame(&tx->frames[0], 0x000, 2, start);
}

/* The node's answer to a SYNC: TPDO1 (statusword, torque per mille), TPDO2 (statusword, 0.01 rpm). */
static unsigned tpdos(com_master *m, uint16_t sw, int16_t torque_pm, int32_t vel, com_tx *tx)
{
    const uint8_t d1[4] = {(uint8_t)sw, (uint8_t)(sw >> 8), (uint8_t)torque_pm, (uint8_t)((uint16_t)torque_pm >> 8)};
    const uint32_t v = (uint32_t)vel;
    const uint8_t d2[6] = {(uint8_t)sw,       (uint8_t)(sw >> 8), (uint8_t)v,
                           (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    const can_msg f1 = frame(0x180 + NODE, 4, d1);
    const can_msg f2 = frame(0x280 + NODE, 6, d2);
    assert_int_equal(com_rx(m, &f1, tx), 0); /* the period's feedback is complete with both */
    return com_rx(m, &f2, tx);
}

/* One period: the master's RPDO (checked: its controlword) and SYNC. */
static void cycle(com_master *m, com_tx *tx, uint16_t want_cw)
{
    assert_int_equal(com_process(m, 10000, tx), 0);
    assert_int_equal(tx->n, 2); /* the heartbeat is com_heartbeat's */
    const can_msg *pdo = &tx->frames[0];
    assert_true(pdo->id == 0x200 + NODE || pdo->id == 0x300 + NODE);
    assert_int_equal(pdo->data[0] | (pdo->data[1] << 8), want_cw);
    assert_frame(&tx->frames[1], 0x080, 0, NULL);
}

/* SWITCH ON DISABLED -> shutdown -> switch on -> enable operation -> OPERATION ENABLED, one
 * statusword per SYNC. */
static void walk_from_disabled(com_master *m, com_tx *tx)
{
    assert_int_equal(tpdos(m, 0x0250, 0, 0, tx), COM_EV_FEEDBACK); /* SWITCH ON DISABLED */
    assert_int_equal(m->fb.state, COM_DS_SWITCH_ON_DISABLED);
    cycle(m, tx, 0x0006);                                          /* shutdown */
    assert_int_equal(tpdos(m, 0x0231, 0, 0, tx), COM_EV_FEEDBACK); /* READY TO SWITCH ON */
    cycle(m, tx, 0x0007);                                          /* switch on */
    assert_int_equal(tpdos(m, 0x0233, 0, 0, tx), COM_EV_FEEDBACK); /* SWITCHED ON */
    assert_false(com_enabled(m));
    cycle(m, tx, 0x000F); /* enable operation */
    assert_int_equal(tpdos(m, 0x0237, 0, 0, tx), COM_EV_FEEDBACK | COM_EV_ENABLED);
    assert_true(com_enabled(m));
}

/* Boot-up to OPERATION ENABLED; returns with the enabled feedback taken. */
static void walk_to_enabled(com_master *m, com_mode mode, com_tx *tx)
{
    init(m, mode);
    assert_int_equal(com_process(m, 5000, tx), 0); /* nothing before the boot-up */
    assert_int_equal(tx->n, 0);
    assert_int_equal(boot(m, tx), COM_EV_BOOTED);
    configure(m, mode, tx);
    cycle(m, tx, 0x0000); /* first SYNC at once, no statusword yet: disable voltage */
    assert_int_equal(m->syncs, 1);
    walk_from_disabled(m, tx);
    assert_int_equal(m->enables, 1);
}

/* The fixture of the tests that start in OPERATION ENABLED (CST) with a 6 kN.m target. */
typedef struct rig {
    com_master m;
    com_tx tx;
} rig;

static int enabled_cst(void **state)
{
    static rig r;
    walk_to_enabled(&r.m, COM_MODE_CST, &r.tx);
    com_set_target(&r.m, 6000.0);
    *state = &r;
    return 0;
}

/* The fixture of the tests that start just after the boot-up (CST). */
static int booted_cst(void **state)
{
    static rig r;
    init(&r.m, COM_MODE_CST);
    assert_int_equal(boot(&r.m, &r.tx), COM_EV_BOOTED);
    *state = &r;
    return 0;
}

static void test_boot_sdo_start_walk_cyclic_cst(void **state)
{
    rig *r = *state;
    /* cyclic: the target goes out as per mille of 0x6076: 6 kN.m of 60 = 100 per mille */
    com_set_target(&r->m, 6000.0);
    cycle(&r->m, &r->tx, 0x000F);
    const can_msg *rpdo = &r->tx.frames[r->tx.n - 2];
    const uint8_t want[4] = {0x0F, 0x00, 100, 0};
    assert_frame(rpdo, 0x200 + NODE, 4, want);
    /* feedback in SI: -250 per mille = -15 kN.m; 6000 x 0.01 rpm = 60 rpm */
    assert_int_equal(tpdos(&r->m, 0x0237, -250, 6000, &r->tx), COM_EV_FEEDBACK);
    assert_true(fabs(r->m.fb.motor_torque_nm + 15000.0) < 1e-9);
    assert_true(fabs(r->m.fb.speed_rad_s - 60.0 * 0.10471975511965977) < 1e-12);
    /* a huge target is clamped to the i16 field and counted */
    com_set_target(&r->m, 1e9);
    cycle(&r->m, &r->tx, 0x000F);
    assert_int_equal(r->tx.frames[r->tx.n - 2].data[2] | (r->tx.frames[r->tx.n - 2].data[3] << 8), 0x7FFF);
    assert_int_equal(r->m.saturated, 1);
    /* the master's heartbeat every 100 ms of wall time (com_heartbeat), none from the periods */
    unsigned hb = 0;
    for (int k = 0; k < 20; k++) {
        assert_int_equal(com_process(&r->m, 10000, &r->tx), 0);
        hb += r->tx.n == 3;
        com_heartbeat(&r->m, 10000, &r->tx);
        const uint8_t operational = 0x05;
        if (r->tx.n == 1) {
            assert_frame(&r->tx.frames[0], 0x77F, 1, &operational);
            hb += 10;
        }
    }
    assert_int_equal(hb, 20);
}

static void test_csv_sends_rpdo2_velocity(void **state)
{
    (void)state;
    com_master m;
    com_tx tx;
    walk_to_enabled(&m, COM_MODE_CSV, &tx);
    com_set_target(&m, 110.0 * 0.10471975511965977); /* 110 rpm = 11000 x 0.01 rpm */
    cycle(&m, &tx, 0x000F);
    const uint8_t want[6] = {0x0F, 0x00, 0xF8, 0x2A, 0x00, 0x00};
    assert_frame(&tx.frames[tx.n - 2], 0x300 + NODE, 6, want);
}

static void test_target_zero_until_enabled(void **state)
{
    rig *r = *state;
    com_set_target(&r->m, 5000.0);
    configure(&r->m, COM_MODE_CST, &r->tx);
    cycle(&r->m, &r->tx, 0x0000);
    assert_int_equal(r->tx.frames[0].data[2] | r->tx.frames[0].data[3], 0);
}

static void test_sdo_abort_stops_with_its_name(void **state)
{
    rig *r = *state;
    const can_msg r1 = *next_request(&r->m, &r->tx);
    assert_int_equal(answer(&r->m, &r1, RATED_MNM, &r->tx), 0);
    const can_msg r2 = *next_request(&r->m, &r->tx); /* 0x1006 */
    const uint8_t abort[8] = {0x80, r2.data[1], r2.data[2], r2.data[3], 0x30, 0x00, 0x09, 0x06};
    const can_msg f = frame(0x580 + NODE, 8, abort);
    assert_int_equal(com_rx(&r->m, &f, &r->tx), COM_EV_ERROR);
    assert_int_equal(r->m.phase, COM_PH_ERROR);
    assert_int_equal(r->m.error.kind, COM_ERR_SDO_ABORT);
    assert_int_equal(r->m.error.abort_code, 0x06090030);
    char buf[160];
    assert_string_equal(com_error_text(&r->m, buf, sizeof buf),
                        "SDO abort 0x06090030 (invalid value for parameter) on 0x1006:00");
    assert_string_equal(com_abort_name(0x06020000), "object does not exist in the object dictionary");
    assert_string_equal(com_abort_name(0x12345678), "unknown abort code");
    /* stopped: nothing more goes out, whatever comes in */
    assert_int_equal(com_process(&r->m, 1000000, &r->tx), 0);
    assert_int_equal(r->tx.n, 0);
}

static void test_sdo_timeout_sends_abort(void **state)
{
    rig *r = *state;
    (void)next_request(&r->m, &r->tx);
    assert_int_equal(com_process(&r->m, 999999, &r->tx), 0); /* 1 s from the request on */
    assert_int_equal(com_process(&r->m, 1, &r->tx), COM_EV_ERROR);
    const uint8_t want[8] = {0x80, 0x76, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05};
    assert_int_equal(r->tx.n, 1);
    assert_frame(&r->tx.frames[0], 0x600 + NODE, 8, want);
    assert_int_equal(r->m.error.kind, COM_ERR_SDO_TIMEOUT);
}

static void test_foreign_and_bad_replies(void **state)
{
    rig *r = *state;
    const can_msg r1 = *next_request(&r->m, &r->tx);
    /* a response about another object (another client's) is ignored */
    const uint8_t other[8] = {0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0};
    const can_msg fo = frame(0x580 + NODE, 8, other);
    assert_int_equal(com_rx(&r->m, &fo, &r->tx), 0);
    assert_true(r->m.sdo_pending);
    /* a segmented upload response for the 4-byte 0x6076 is refused with an abort */
    const uint8_t seg[8] = {0x41, r1.data[1], r1.data[2], r1.data[3], 4, 0, 0, 0};
    const can_msg fs = frame(0x580 + NODE, 8, seg);
    assert_int_equal(com_rx(&r->m, &fs, &r->tx), COM_EV_ERROR);
    assert_int_equal(r->m.error.kind, COM_ERR_SDO_BAD_REPLY);
    assert_int_equal(r->tx.n, 1);
    assert_int_equal(r->tx.frames[0].data[0], 0x80);
}

static void test_boot_timeout_and_reboot(void **state)
{
    (void)state;
    com_master m;
    com_tx tx;
    init(&m, COM_MODE_CST);
    assert_int_equal(com_process(&m, 9999999, &tx), 0);
    assert_int_equal(com_process(&m, 1, &tx), COM_EV_ERROR);
    assert_int_equal(m.error.kind, COM_ERR_BOOT_TIMEOUT);
    init(&m, COM_MODE_CST);
    assert_int_equal(boot(&m, &tx), COM_EV_BOOTED);
    const uint8_t preop = 0x7F; /* a heartbeat is no boot-up */
    const can_msg hb = frame(0x700 + NODE, 1, &preop);
    assert_int_equal(com_rx(&m, &hb, &tx), 0);
    assert_int_equal(m.reboots, 0);
    /* a second boot-up (the node was reset): configured again from the first SDO request */
    assert_int_equal(boot(&m, &tx), COM_EV_BOOTED);
    assert_int_equal(m.phase, COM_PH_SDO);
    assert_int_equal(m.sdo_step, 0);
    assert_int_equal(m.reboots, 1);
    assert_int_equal(m.fb.state, COM_DS_UNKNOWN);
}

/* A node reset while running: the master configures it again and walks it back to enabled. */
static void test_reset_node_configured_again(void **state)
{
    rig *r = *state;
    assert_true(com_enabled(&r->m));
    assert_int_equal(boot(&r->m, &r->tx), COM_EV_BOOTED);
    assert_int_equal(r->m.reboots, 1);
    assert_int_equal(r->m.phase, COM_PH_SDO);
    assert_false(com_enabled(&r->m));
    configure(&r->m, COM_MODE_CST, &r->tx);
    cycle(&r->m, &r->tx, 0x0000); /* no statusword of the new incarnation yet: disable voltage */
    walk_from_disabled(&r->m, &r->tx);
    assert_int_equal(r->m.enables, 2);
    assert_int_equal(r->m.phase, COM_PH_CYCLIC);
    assert_true(com_enabled(&r->m));
}

static void test_emcy_fault_reset_and_walk_back(void **state)
{
    rig *r = *state;
    /* the node reports an RPDO timeout and falls into FAULT */
    const uint8_t emcy[8] = {0x50, 0x82, 0x11, 0, 0, 0, 0, 0};
    const can_msg fe = frame(0x080 + NODE, 8, emcy);
    assert_int_equal(com_rx(&r->m, &fe, &r->tx), COM_EV_EMCY);
    assert_int_equal(r->m.emcy_code, 0x8250);
    assert_int_equal(r->m.emcy_register, 0x11);
    assert_string_equal(com_emcy_name(r->m.emcy_code), "RPDO timeout");
    assert_string_equal(com_emcy_name(0x2310), "current");
    cycle(&r->m, &r->tx, 0x000F);
    assert_int_equal(tpdos(&r->m, 0x0218, 0, 0, &r->tx), COM_EV_FEEDBACK | COM_EV_FAULT);
    assert_false(com_enabled(&r->m));
    cycle(&r->m, &r->tx, 0x0080); /* rising edge of bit 7 (the last controlword had bit 7 low) */
    assert_int_equal(r->tx.frames[r->tx.n - 2].data[2] | r->tx.frames[r->tx.n - 2].data[3], 0); /* no torque */
    assert_int_equal(tpdos(&r->m, 0x0218, 0, 0, &r->tx), COM_EV_FEEDBACK); /* still FAULT: no new event */
    cycle(&r->m, &r->tx, 0x0000);                                          /* bit 7 low again ... */
    assert_int_equal(tpdos(&r->m, 0x0218, 0, 0, &r->tx), COM_EV_FEEDBACK);
    cycle(&r->m, &r->tx, 0x0080); /* ... for the next edge */
    assert_int_equal(r->m.fault_resets, 2);
    walk_from_disabled(&r->m, &r->tx);
    assert_int_equal(r->m.enables, 2);
    cycle(&r->m, &r->tx, 0x000F);
    assert_int_equal(r->tx.frames[r->tx.n - 2].data[2], 100); /* the target again */
}

static void test_enable_timeout_names_the_state(void **state)
{
    (void)state;
    com_master m;
    com_tx tx;
    init(&m, COM_MODE_CST);
    assert_int_equal(boot(&m, &tx), COM_EV_BOOTED);
    configure(&m, COM_MODE_CST, &tx);
    unsigned ev = 0;
    for (int k = 0; k < 200 && ev == 0; k++) {
        ev = com_process(&m, 10000, &tx);
        if (ev == 0) {
            (void)tpdos(&m, 0x0000, 0, 0, &tx); /* NOT READY TO SWITCH ON, forever */
        }
    }
    assert_int_equal(ev, COM_EV_ERROR);
    assert_int_equal(m.error.kind, COM_ERR_ENABLE_TIMEOUT);
    assert_int_equal(m.syncs, 100); /* 1 s = 100 periods from NMT start */
    char buf[160];
    assert_string_equal(com_error_text(&m, buf, sizeof buf),
                        "OPERATION ENABLED not reached within 1000 ms (stuck in NOT READY TO SWITCH ON)");
}

static void test_bad_frames_and_config(void **state)
{
    rig *r = *state;
    const uint8_t d[8] = {0};
    const can_msg short1 = frame(0x180 + NODE, 2, d);
    assert_int_equal(com_rx(&r->m, &short1, &r->tx), 0);
    assert_int_equal(r->m.rx_rejected, 1);
    const can_msg other_node = frame(0x180 + NODE + 1, 4, d);
    assert_int_equal(com_rx(&r->m, &other_node, &r->tx), 0);
    assert_int_equal(r->m.rx_rejected, 1);
    assert_int_equal(com_state_of(0x0208), COM_DS_FAULT);
    assert_int_equal(com_state_of(0x020F), COM_DS_FAULT_REACTION);
    assert_int_equal(com_state_of(0x0207), COM_DS_QUICK_STOP);
    com_config c;
    com_config_defaults(&c, 127);
    assert_int_equal(com_init(&r->m, &c), -EINVAL); /* the master's own id */
    com_config_defaults(&c, 0);
    assert_int_equal(com_init(&r->m, &c), -EINVAL);
    com_config_defaults(&c, 1);
    c.consumer_ms = 100; /* not above the master's heartbeat period */
    assert_int_equal(com_init(&r->m, &c), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_boot_sdo_start_walk_cyclic_cst, enabled_cst),
        cmocka_unit_test(test_csv_sends_rpdo2_velocity),
        cmocka_unit_test_setup(test_target_zero_until_enabled, booted_cst),
        cmocka_unit_test_setup(test_sdo_abort_stops_with_its_name, booted_cst),
        cmocka_unit_test_setup(test_sdo_timeout_sends_abort, booted_cst),
        cmocka_unit_test_setup(test_foreign_and_bad_replies, booted_cst),
        cmocka_unit_test(test_boot_timeout_and_reboot),
        cmocka_unit_test_setup(test_emcy_fault_reset_and_walk_back, enabled_cst),
        cmocka_unit_test_setup(test_reset_node_configured_again, enabled_cst),
        cmocka_unit_test(test_enable_timeout_names_the_state),
        cmocka_unit_test_setup(test_bad_frames_and_config, enabled_cst),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
