/* test_iomap.c - the I/O map (src/sim/iomap.h) against dbc/drillstring.dbc and against the
 * custom DBC of docs/hil-bench.md (tests/data/vfd.dbc + tests/data/vfd-bench.ini).
 * Frames are packed and checked by hand here (layouts of the DBC, CRC from its definition),
 * not through dbc/, so that the map is checked against the catalog, not against itself. */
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

#include <linux/can.h>

#include "config/hil.h"
#include "sim/frontend_dbc.h"
#include "sim/iomap.h"
#include "units.h"

#define PI UNITS_PI
#define TD_CMD 0x101u
#define TD_FB 0x181u
#define EMU_STATUS 0x301u
#define EMU_CTRL 0x081u

typedef struct {
    dbc_db db;
    iomap map;
    char msg[256];
} fixture;

static int setup_catalog(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    dbc_diag diag;
    if (fx == NULL || dbc_load_file(&fx->db, "dbc/drillstring.dbc", &diag) < 0) {
        free(fx);
        return -1;
    }
    iomap_config cfg;
    iomap_config_default(&cfg);
    if (iomap_init(&fx->map, &fx->db, &cfg, 0.0, fx->msg, sizeof fx->msg) < 0) {
        dbc_free(&fx->db);
        free(fx);
        return -1;
    }
    *state = fx;
    return 0;
}

static int setup_vfd(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    dbc_diag diag;
    if (fx == NULL || dbc_load_file(&fx->db, "tests/data/vfd.dbc", &diag) < 0) {
        free(fx);
        return -1;
    }
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    dbc_free(&fx->db);
    free(fx);
    return 0;
}

/* CRC-8/SAE-J1850 bit by bit: poly 0x1D, init 0xFF, xorout 0xFF, over ID low, ID high, bytes 1..7. */
static uint8_t crc_by_hand(uint32_t id, const uint8_t *data)
{
    uint8_t in[9] = {(uint8_t)(id & 0xFFu), (uint8_t)(id >> 8)};
    memcpy(in + 2, data + 1, 7);
    unsigned crc = 0xFFu;
    for (size_t i = 0; i < sizeof in; i++) {
        for (int bit = 7; bit >= 0; bit--) {
            const unsigned top = ((crc >> 7) ^ ((unsigned)in[i] >> bit)) & 1u;
            crc = (crc << 1) & 0xFFu;
            if (top != 0) {
                crc ^= 0x1Du;
            }
        }
    }
    return (uint8_t)(crc ^ 0xFFu);
}

static can_msg td_cmd(unsigned counter, unsigned mode, int32_t torque_mnm, int16_t speed_centirpm)
{
    can_msg f = {.id = TD_CMD, .len = 8};
    f.data[1] = (uint8_t)((counter & 0xFu) | ((mode & 3u) << 4));
    const uint32_t t = (uint32_t)torque_mnm;
    const uint16_t s = (uint16_t)speed_centirpm;
    for (int i = 0; i < 4; i++) {
        f.data[2 + i] = (uint8_t)(t >> (8 * i));
    }
    f.data[6] = (uint8_t)(s & 0xFFu);
    f.data[7] = (uint8_t)(s >> 8);
    f.data[0] = crc_by_hand(TD_CMD, f.data);
    return f;
}

static loop_report report_at(uint64_t tick)
{
    return (loop_report){.tick = tick, .period = tick, .t_s = 0.01 * (double)tick, .state = LOOP_STATE_RUNNING,
                         .meas_speed_rad_s = 40.0 * PI / 30.0, .meas_torque_nm = -1234.567};
}

static bool has(const can_msg *f, size_t n, uint32_t id)
{
    for (size_t i = 0; i < n; i++) {
        if (f[i].id == id) {
            return true;
        }
    }
    return false;
}

/* The kernel's rule (linux/can.h): a frame whose can_id, flags included, is rx passes when
 * (rx & mask) == (id & mask). */
static bool filter_passes(const can_filter_rule *r, uint32_t rx)
{
    return (rx & r->mask) == (r->id & r->mask);
}

/* The frame with this ID; the test fails when there is none. */
static const can_msg *find(const can_msg *f, size_t n, uint32_t id)
{
    static const can_msg none = {0};
    assert_true(has(f, n, id));
    for (size_t i = 0; i < n; i++) {
        if (f[i].id == id) {
            return &f[i];
        }
    }
    return &none;
}

static void test_default_bindings(void **state)
{
    fixture *fx = *state;
    const iomap *m = &fx->map;
    assert_true(m->period_s == 0.01); /* TD_CMD GenMsgCycleTime */
    assert_string_equal(m->cmd_msg->name, "TD_CMD");
    assert_string_equal(m->ctrl_msg->name, "EMU_CTRL");
    assert_string_equal(m->fb_msg->name, "TD_FB");
    assert_string_equal(iomap_status_message(m)->name, "EMU_STATUS");
    for (int p = 0; p < (int)IOMAP_PORT_COUNT; p++) {
        char want[IOMAP_BINDING_MAX * 2];
        const iomap_binding *b = &m->port[p];
        assert_non_null(b->msg);
        snprintf(want, sizeof want, "%s.%s", b->msg->name, b->sig->name);
        assert_string_equal(want, iomap_port_default((iomap_port)p));
        assert_int_equal(iomap_port_from_name(iomap_port_name((iomap_port)p)), p);
    }
    assert_int_equal(iomap_port_from_name("no_such_port"), -1);
    assert_int_equal(m->n_tx, 6); /* TD_SETPOINT TD_FB TD_POS BIT_STATE AXIAL_STATE EMU_STATUS */
    /* units: rpm <-> rad/s, N.m as is */
    assert_true(fabs(m->port[IOMAP_FB_SPEED].to_dbc - 30.0 / PI) < 1e-15);
    assert_true(m->port[IOMAP_FB_TORQUE].to_dbc == 1.0);
    can_msg ctrl = {.id = EMU_CTRL, .len = 8};
    can_msg other = {.id = 0x7EE, .len = 8};
    can_msg cmd = td_cmd(1, 1, 0, 0);
    can_msg ext = cmd;
    ext.flags = CAN_MSG_EXT;
    assert_int_equal(iomap_classify(m, &cmd), IOMAP_RX_COMMAND);
    assert_int_equal(iomap_classify(m, &ctrl), IOMAP_RX_CONTROL);
    assert_int_equal(iomap_classify(m, &other), IOMAP_RX_OTHER);
    assert_int_equal(iomap_classify(m, &ext), IOMAP_RX_OTHER);
}

static void test_schedule(void **state)
{
    fixture *fx = *state;
    can_msg out[IOMAP_MAX_TX_MESSAGES];
    for (uint64_t tick = 0; tick <= 30; tick++) {
        const loop_report r = report_at(tick);
        const size_t n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
        const bool status_due = tick % 10 == 0;
        assert_int_equal(n, status_due ? 6 : 4); /* EMU_STATUS and TD_SETPOINT every 100 ms */
        assert_true(has(out, n, TD_FB));
        assert_true(has(out, n, 0x182));
        assert_true(has(out, n, 0x201));
        assert_true(has(out, n, 0x202));
        assert_true(has(out, n, EMU_STATUS) == status_due);
    }
    /* room for fewer frames than due: never more than asked */
    const loop_report r = report_at(0);
    assert_int_equal(iomap_encode_due(&fx->map, &r, out, 2), 2);
}

/* TD_FB as the DBC lays it out: CRC, counter +1 per frame, status nibble, speed, torque. */
static void test_feedback_e2e_and_layout(void **state)
{
    fixture *fx = *state;
    can_msg out[IOMAP_MAX_TX_MESSAGES];
    for (unsigned k = 0; k < 40; k++) {
        loop_report r = report_at(k);
        r.fb_status = (loop_fb_status)(k % 4);
        const size_t n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
        const can_msg *fb = find(out, n, TD_FB);
        assert_int_equal(fb->len, 8);
        assert_int_equal(fb->data[0], crc_by_hand(TD_FB, fb->data));
        assert_int_equal(fb->data[1] & 0x0Fu, (k + 1u) & 0x0Fu);
        assert_int_equal(fb->data[1] >> 4, k % 4);
        assert_int_equal((int16_t)(fb->data[2] | fb->data[3] << 8), 4000); /* 40 rpm in 0.01 rpm */
        const uint32_t t = (uint32_t)fb->data[4] | (uint32_t)fb->data[5] << 8 | (uint32_t)fb->data[6] << 16 |
                           (uint32_t)fb->data[7] << 24;
        assert_int_equal((int32_t)t, -1234567);
    }
}

static void test_fault_injection(void **state)
{
    fixture *fx = *state;
    can_msg out[IOMAP_MAX_TX_MESSAGES];
    loop_report r = report_at(1);
    size_t n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
    const unsigned c0 = find(out, n, TD_FB)->data[1] & 0x0Fu;

    r = report_at(2);
    r.fault_inject = LOOP_INJECT_CORRUPT_CRC;
    n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
    const can_msg *fb = find(out, n, TD_FB);
    assert_true(fb->data[0] != crc_by_hand(TD_FB, fb->data));
    assert_int_equal(fb->data[1] & 0x0Fu, (c0 + 1u) & 0x0Fu);

    r = report_at(3);
    r.fault_inject = LOOP_INJECT_DROP_FB;
    n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
    assert_false(has(out, n, TD_FB));
    assert_int_equal(n, 3); /* the others still go */

    r = report_at(4);
    r.fault_inject = LOOP_INJECT_FREEZE_COUNTER;
    for (int i = 0; i < 3; i++) {
        n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
        fb = find(out, n, TD_FB);
        assert_int_equal(fb->data[0], crc_by_hand(TD_FB, fb->data)); /* CRC still right */
        assert_int_equal(fb->data[1] & 0x0Fu, (c0 + 1u) & 0x0Fu);
    }
    r.fault_inject = LOOP_INJECT_NONE;
    n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
    fb = find(out, n, TD_FB);
    assert_int_equal(fb->data[0], crc_by_hand(TD_FB, fb->data));
    assert_int_equal(fb->data[1] & 0x0Fu, (c0 + 2u) & 0x0Fu);
}

static void test_decode_command(void **state)
{
    fixture *fx = *state;
    loop_command c;
    e2e_verdict v;
    can_msg f = td_cmd(1, 2, -1234500, 5550);
    assert_true(iomap_decode_command(&fx->map, &f, &c, &v));
    assert_int_equal(v, E2E_OK);
    assert_int_equal(c.mode, LOOP_MODE_SPEED);
    assert_true(fabs(c.torque_nm - -1234.5) < 1e-9);
    assert_true(fabs(c.speed_rad_s - 55.5 * PI / 30.0) < 1e-12);

    assert_false(iomap_decode_command(&fx->map, &f, &c, &v)); /* same counter again */
    assert_int_equal(v, E2E_REPEATED);

    f = td_cmd(2, 1, 1000, 0);
    f.data[0] ^= 0x01u;
    assert_false(iomap_decode_command(&fx->map, &f, &c, &v));
    assert_int_equal(v, E2E_BAD_CRC);

    f = td_cmd(4, 1, 1000, 0); /* 1 -> 4: above the default max delta 1 */
    assert_false(iomap_decode_command(&fx->map, &f, &c, &v));
    assert_int_equal(v, E2E_WRONG_SEQUENCE);

    f = td_cmd(2, 3, 1000, 0); /* mode 3 is not in TD_CmdMode's table */
    assert_false(iomap_decode_command(&fx->map, &f, &c, &v));
    assert_int_equal(v, E2E_OK);
    assert_int_equal(fx->map.last_reject, IOMAP_REJECT_MODE);

    f = td_cmd(2, 1, 1000, 0);
    f.len = 7;
    assert_false(iomap_decode_command(&fx->map, &f, &c, &v));
    assert_int_equal(fx->map.last_reject, IOMAP_REJECT_DLC);

    f = td_cmd(2, 0, 1000, 0); /* neither the jump, the bad mode nor the short frame moved the sequence */
    assert_true(iomap_decode_command(&fx->map, &f, &c, &v));
    assert_int_equal(c.mode, LOOP_MODE_COAST);
    const uint64_t want[IOMAP_REJECT_COUNT] = {[IOMAP_REJECT_NONE] = 2, [IOMAP_REJECT_DLC] = 1,
                                               [IOMAP_REJECT_CRC] = 1,  [IOMAP_REJECT_REPEATED] = 1,
                                               [IOMAP_REJECT_SEQUENCE] = 1, [IOMAP_REJECT_MODE] = 1};
    assert_memory_equal(fx->map.rejects, want, sizeof want);
}

/* Finding 3 of issue 12: values outside the signal's range or the drive's limit are rejected
 * under their own cause, and strangers' frames on the command ID do not take over the sequence. */
static void test_command_values_and_strangers(void **state)
{
    fixture *fx = *state;
    iomap_config cfg;
    iomap_config_default(&cfg);
    cfg.torque_limit_nm = 60e3;
    iomap m;
    assert_int_equal(iomap_init(&m, &fx->db, &cfg, 0.0, fx->msg, sizeof fx->msg), 0);
    loop_command c;
    e2e_verdict v;
    can_msg f = td_cmd(1, 1, 60000000, 0); /* 60 kN.m: at the limit */
    assert_true(iomap_decode_command(&m, &f, &c, &v));
    f = td_cmd(2, 1, 2100000000, 0); /* 2.1 MN.m: beyond TD_TorqueCmd's [-200000|200000] */
    assert_false(iomap_decode_command(&m, &f, &c, &v));
    assert_int_equal(m.last_reject, IOMAP_REJECT_RANGE);
    f = td_cmd(2, 1, -184000000, 0); /* -184 kN.m: in range, beyond the drive's 60 kN.m */
    assert_false(iomap_decode_command(&m, &f, &c, &v));
    assert_int_equal(m.last_reject, IOMAP_REJECT_LIMIT);
    f = td_cmd(2, 1, 1000, 0); /* the rejected values did not move the counter: 1 -> 2 */
    assert_true(iomap_decode_command(&m, &f, &c, &v));
    /* a stranger's valid frame with a counter far off, then the drive goes on */
    f = td_cmd(9, 1, 5000, 0);
    assert_false(iomap_decode_command(&m, &f, &c, &v));
    assert_int_equal(m.last_reject, IOMAP_REJECT_SEQUENCE);
    for (unsigned k = 3; k < 40; k++) {
        f = td_cmd(k & 0xFu, 1, 1000, 0);
        assert_true(iomap_decode_command(&m, &f, &c, &v));
        f = td_cmd((k + 7u) & 0xFu, 1, 5000, 0); /* a stranger between every two commands */
        assert_false(iomap_decode_command(&m, &f, &c, &v));
    }
    assert_int_equal(m.rejects[IOMAP_REJECT_NONE], 2u + 37u);
    assert_int_equal(m.rejects[IOMAP_REJECT_SEQUENCE], 1u + 37u);
    assert_int_equal(m.rejects[IOMAP_REJECT_RANGE], 1u);
    assert_int_equal(m.rejects[IOMAP_REJECT_LIMIT], 1u);
    assert_string_equal(iomap_reject_name(IOMAP_REJECT_LIMIT), "limit");
}

static void test_decode_command_unchecked(void **state)
{
    fixture *fx = *state;
    iomap_config cfg;
    iomap_config_default(&cfg);
    cfg.e2e_check = false;
    iomap m;
    assert_int_equal(iomap_init(&m, &fx->db, &cfg, 0.0, fx->msg, sizeof fx->msg), 0);
    can_msg f = td_cmd(3, 1, 42000, 0);
    f.data[0] ^= 0xFFu;
    loop_command c;
    e2e_verdict v;
    assert_true(iomap_decode_command(&m, &f, &c, &v));
    assert_true(iomap_decode_command(&m, &f, &c, &v));
    assert_true(fabs(c.torque_nm - 42.0) < 1e-12);
    cfg.e2e_max_delta = 0;
    assert_int_equal(iomap_init(&m, &fx->db, &cfg, 0.0, fx->msg, sizeof fx->msg), -EINVAL);
    assert_non_null(strstr(fx->msg, "e2e_max_delta"));
}

static can_msg emu_ctrl_seq(unsigned request, unsigned inject, unsigned friction_raw, uint32_t wob_n, unsigned seq)
{
    can_msg f = {.id = EMU_CTRL, .len = 8};
    const uint64_t raw = (uint64_t)(seq & 0xFu) << 8 | (uint64_t)(request & 0xFu) << 12 |
                         (uint64_t)(inject & 0xFu) << 16 | (uint64_t)(friction_raw & 0xFFu) << 24 |
                         (uint64_t)(wob_n & 0xFFFFFu) << 32;
    for (int i = 0; i < 8; i++) {
        f.data[i] = (uint8_t)(raw >> (8 * i));
    }
    f.data[0] = crc_by_hand(EMU_CTRL, f.data);
    return f;
}

static can_msg emu_ctrl(unsigned request, unsigned inject, unsigned friction_raw, uint32_t wob_n)
{
    return emu_ctrl_seq(request, inject, friction_raw, wob_n, 0);
}

static void test_decode_control(void **state)
{
    fixture *fx = *state;
    loop_control c;
    can_msg f = emu_ctrl(LOOP_REQ_PAUSE, LOOP_INJECT_FREEZE_COUNTER, 75, 120000);
    assert_true(iomap_decode_control(&fx->map, &f, &c));
    assert_int_equal(c.request, LOOP_REQ_PAUSE);
    assert_int_equal(c.fault_inject, LOOP_INJECT_FREEZE_COUNTER);
    assert_true(fabs(c.friction_scale - 0.75) < 1e-12);
    assert_true(c.wob_n == 120000.0);
    f = emu_ctrl(7, 0, 100, 0); /* request 7 is not in EMU_Request's table */
    assert_false(iomap_decode_control(&fx->map, &f, &c));
    f = emu_ctrl(1, 9, 100, 0);
    assert_false(iomap_decode_control(&fx->map, &f, &c));
    f = emu_ctrl(1, 0, 100, 0);
    f.len = 4;
    assert_false(iomap_decode_control(&fx->map, &f, &c));
    /* EMU_CtrlCounter: the same counter again is a repetition, not a new request */
    f = emu_ctrl(LOOP_REQ_START, 0, 100, 0);
    assert_false(iomap_decode_control(&fx->map, &f, &c));
    assert_int_equal(fx->map.ctrl_repeats, 1);
    f = emu_ctrl_seq(LOOP_REQ_START, 0, 100, 0, 1);
    assert_true(iomap_decode_control(&fx->map, &f, &c));
    assert_int_equal(c.request, LOOP_REQ_START);
    f = emu_ctrl_seq(LOOP_REQ_STOP, 0, 100, 0, 1);
    assert_false(iomap_decode_control(&fx->map, &f, &c));
    assert_int_equal(fx->map.ctrl_repeats, 2);
}

/* Finding 2 of issue 12: EMU_CTRL is E2E-protected; a random STOP with a bad CRC is not obeyed. */
static void test_control_e2e(void **state)
{
    fixture *fx = *state;
    loop_control c;
    can_msg f = emu_ctrl_seq(LOOP_REQ_STOP, 0, 100, 0, 5);
    f.data[0] ^= 0x5Au;
    assert_false(iomap_decode_control(&fx->map, &f, &c));
    assert_int_equal(fx->map.ctrl_rejected, 1);
    f.data[0] ^= 0x5Au;
    assert_true(iomap_decode_control(&fx->map, &f, &c)); /* the first good frame */
    assert_int_equal(c.request, LOOP_REQ_STOP);
    f = emu_ctrl_seq(LOOP_REQ_START, 0, 100, 0, 9); /* any step but 0 is a new request */
    assert_true(iomap_decode_control(&fx->map, &f, &c));
    f = emu_ctrl_seq(LOOP_REQ_START, 0, 100, 0, 9);
    assert_false(iomap_decode_control(&fx->map, &f, &c));
    assert_int_equal(fx->map.ctrl_repeats, 1);
    /* without the E2E check (iomap.e2e_check = no) the CRC is not looked at */
    iomap_config cfg;
    iomap_config_default(&cfg);
    cfg.e2e_check = false;
    iomap m;
    assert_int_equal(iomap_init(&m, &fx->db, &cfg, 0.0, fx->msg, sizeof fx->msg), 0);
    f = emu_ctrl_seq(LOOP_REQ_PAUSE, 0, 100, 0, 2);
    f.data[0] ^= 0xFFu;
    assert_true(iomap_decode_control(&m, &f, &c));
}

/* The catalog's "keep" codes: all-ones WOB or friction leaves that quantity alone (issue 10). */
static void test_control_keep_values(void **state)
{
    fixture *fx = *state;
    loop_control c;
    can_msg f = emu_ctrl_seq(LOOP_REQ_NOP, 0, 255, 90000, 3); /* friction: keep */
    assert_true(iomap_decode_control(&fx->map, &f, &c));
    assert_true(isnan(c.friction_scale));
    assert_true(c.wob_n == 90000.0);
    f = emu_ctrl_seq(LOOP_REQ_NOP, 0, 254, 0xFFFFFu, 4); /* WOB: keep; 2.54 is the largest scale */
    assert_true(iomap_decode_control(&fx->map, &f, &c));
    assert_true(isnan(c.wob_n));
    assert_true(fabs(c.friction_scale - 2.54) < 1e-12);
}

/* TD_SETPOINT: every 100 ms, and at once when the setpoint changes; its counter +1 per frame. */
static void test_setpoint_on_change(void **state)
{
    fixture *fx = *state;
    can_msg out[IOMAP_MAX_TX_MESSAGES];
    unsigned sent = 0;
    for (uint64_t tick = 0; tick <= 25; tick++) {
        loop_report r = report_at(tick);
        r.setpoint_rpm = tick < 13 ? 60.0 : -12.34;
        const size_t n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
        const bool due = has(out, n, 0x103);
        assert_true(due == (tick % 10 == 0 || tick == 13));
        const can_msg *sp = due ? find(out, n, 0x103) : NULL;
        assert_true(n == 0 || out[0].id == 0x103 || sp == NULL); /* first: before TD_FB */
        if (sp != NULL) {
            sent++;
            const int16_t raw = (int16_t)(sp->data[0] | sp->data[1] << 8);
            assert_int_equal(raw, tick < 13 ? 6000 : -1234);
            assert_int_equal(sp->data[2], sent);
        }
    }
    assert_int_equal(sent, 4); /* ticks 0, 10, 13, 20 */
}

static void test_saturation_counted(void **state)
{
    fixture *fx = *state;
    can_msg out[IOMAP_MAX_TX_MESSAGES];
    loop_report r = report_at(1);
    (void)iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
    assert_int_equal(fx->map.saturated, 0);
    r.meas_speed_rad_s = 1000.0; /* 9549 rpm: above TD_Speed's 327.67 */
    size_t n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
    const can_msg *fb = find(out, n, TD_FB);
    assert_int_equal((int16_t)(fb->data[2] | fb->data[3] << 8), 32767);
    assert_int_equal(fx->map.saturated, 1);
    r.meas_speed_rad_s = -1000.0;
    r.bit_speed_rad_s = 1e4; /* BIT_Speed too */
    n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
    fb = find(out, n, TD_FB);
    assert_int_equal((int16_t)(fb->data[2] | fb->data[3] << 8), -32768);
    assert_int_equal(fx->map.saturated, 3);
}

/* TD_Angle (24 bits, 1 urad, [0|6.283185]): an angle a hair below a whole turn - a string resting
 * just short of 0 rad, revolution -1 - is sent as the next turn's start, angle 0 of revolution 0
 * (TD_Revolutions, bytes 4..7), not counted as saturated; an angle a raw step further from the
 * turn is sent as it is, with its own revolution. */
static void test_angle_wraps_at_the_turn(void **state)
{
    fixture *fx = *state;
    can_msg out[IOMAP_MAX_TX_MESSAGES];
    loop_report r = report_at(1);
    const double angle[] = {2.0 * PI - 1e-12, 2.0 * PI - 0.4e-6, 2.0 * PI - 1e-5, 0.0};
    const uint32_t raw[] = {0u, 0u, 6283175u, 0u};
    const int32_t revs[] = {0, 0, -1, -1};
    for (size_t k = 0; k < sizeof angle / sizeof angle[0]; k++) {
        r.top_angle_rad = angle[k];
        r.top_revolutions = -1;
        const size_t n = iomap_encode_due(&fx->map, &r, out, IOMAP_MAX_TX_MESSAGES);
        const can_msg *pos = find(out, n, 0x182u);
        assert_non_null(pos);
        assert_int_equal((uint32_t)pos->data[0] | (uint32_t)pos->data[1] << 8 | (uint32_t)pos->data[2] << 16, raw[k]);
        const uint32_t rev = (uint32_t)pos->data[4] | (uint32_t)pos->data[5] << 8 | (uint32_t)pos->data[6] << 16 |
                             (uint32_t)pos->data[7] << 24;
        assert_int_equal((int32_t)rev, revs[k]);
        assert_int_equal(fx->map.saturated, 0);
    }
}

/* --- the custom DBC of docs/hil-bench.md --------------------------------------------------- */

/* The [iomap] and [loop] keys of tests/data/vfd-bench.ini, read as drillhil run reads them. */
/* The map as a front end (sim/frontend_dbc.h): what each frame means and whether it ends a period. */
static void test_frontend_events(void **state)
{
    fixture *fx = *state;
    frontend fe;
    frontend_dbc(&fe, &fx->map);
    fe_event ev;
    can_msg replies[FE_MAX_FRAMES];
    can_msg f = td_cmd(1, 1, 2500000, 0);
    assert_int_equal(frontend_consume(&fe, &f, &ev, replies, FE_MAX_FRAMES), 0);
    assert_int_equal(ev.kind, FE_COMMAND);
    assert_true(ev.ends_period && ev.valid);
    assert_int_equal(ev.cmd.mode, LOOP_MODE_TORQUE);
    assert_true(fabs(ev.cmd.torque_nm - 2500.0) < 1e-9);
    /* a rejected command is counted by the loop but never advances lockstep time */
    assert_int_equal(frontend_consume(&fe, &f, &ev, replies, FE_MAX_FRAMES), 0);
    assert_int_equal(ev.kind, FE_COMMAND);
    assert_false(ev.ends_period);
    assert_false(ev.valid);
    assert_int_equal(ev.verdict, E2E_REPEATED);

    f = emu_ctrl_seq(LOOP_REQ_STOP, 0, 100, 0, 3);
    (void)frontend_consume(&fe, &f, &ev, replies, FE_MAX_FRAMES);
    assert_int_equal(ev.kind, FE_CONTROL);
    assert_false(ev.ends_period);
    assert_true(ev.valid);
    assert_int_equal(ev.ctrl.request, LOOP_REQ_STOP);
    (void)frontend_consume(&fe, &f, &ev, replies, FE_MAX_FRAMES); /* a repetition */
    assert_int_equal(ev.kind, FE_CONTROL);
    assert_false(ev.valid);

    const can_msg others[] = {{.id = TD_FB, .len = 8}, {.id = TD_CMD, .len = 8, .flags = CAN_MSG_EXT},
                              {.id = TD_CMD, .len = 8, .flags = CAN_MSG_ERR}, {.id = TD_CMD, .flags = CAN_MSG_RTR}};
    for (size_t i = 0; i < sizeof others / sizeof others[0]; i++) {
        (void)frontend_consume(&fe, &others[i], &ev, replies, FE_MAX_FRAMES);
        assert_int_equal(ev.kind, FE_IGNORED);
        assert_false(ev.ends_period);
    }
}

static void test_frontend_frames_and_filters(void **state)
{
    fixture *fx = *state;
    frontend fe;
    frontend_dbc(&fe, &fx->map);
    can_msg out[FE_MAX_FRAMES];
    loop_report r = report_at(0);
    size_t n = frontend_frames_due(&fe, &r, out, FE_MAX_FRAMES);
    assert_int_equal(n, 6); /* tick 0: every message, EMU_STATUS and TD_SETPOINT included */
    assert_true(has(out, n, EMU_STATUS));
    r = report_at(1);
    n = frontend_frames_due(&fe, &r, out, FE_MAX_FRAMES);
    assert_int_equal(n, 4);
    assert_false(has(out, n, EMU_STATUS));
    r.state = LOOP_STATE_STOPPED;
    n = frontend_final_frames(&fe, &r, out, FE_MAX_FRAMES);
    assert_int_equal(n, 1);
    assert_int_equal(out[0].id, EMU_STATUS);
    assert_int_equal(out[0].data[0], LOOP_STATE_STOPPED); /* EMU_State: 0|8@1+ */
    assert_int_equal(frontend_final_frames(&fe, &r, out, 0), 0);

    can_filter_rule rules[FE_MAX_FILTERS];
    assert_int_equal(frontend_filters(&fe, rules, FE_MAX_FILTERS), 2);
    assert_int_equal(rules[0].id, TD_CMD);
    assert_true(filter_passes(&rules[0], TD_CMD));
    /* the same number as an extended ID or a remote request is a stranger (issue 28 item 14) */
    assert_false(filter_passes(&rules[0], TD_CMD | CAN_EFF_FLAG));
    assert_false(filter_passes(&rules[0], TD_CMD | CAN_RTR_FLAG));
    assert_false(filter_passes(&rules[0], TD_CMD + 1u));
    assert_int_equal(rules[1].id, EMU_CTRL);
    assert_true(filter_passes(&rules[1], EMU_CTRL));
    assert_false(filter_passes(&rules[1], EMU_CTRL | CAN_RTR_FLAG));
    assert_int_equal(frontend_filters(&fe, rules, 1), 1);
    assert_true(frontend_period_s(&fe) == 0.01);
    assert_int_equal(frontend_saturated(&fe), fx->map.saturated);
}

static void load_bench_ini(hil_config *hc)
{
    static config cfg;
    char msg[256];
    hil_config_default(hc);
    config_init(&cfg);
    assert_int_equal(hil_config_register(&cfg, hc), 0);
    assert_int_equal(config_load_file(&cfg, "tests/data/vfd-bench.ini", msg, sizeof msg), 0);
    hc->iomap.e2e_check = hc->e2e_check == 1;
    hc->iomap.e2e_max_delta = (uint8_t)hc->e2e_max_delta;
}

static int16_t be16(const uint8_t *p)
{
    return (int16_t)((unsigned)p[0] << 8 | p[1]);
}

static void test_vfd_bindings_and_units(void **state)
{
    fixture *fx = *state;
    static hil_config hc;
    load_bench_ini(&hc);
    assert_true(hc.cmd_period_s == 0.02);
    iomap *m = &fx->map;
    assert_int_equal(iomap_init(m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), 0);
    assert_true(m->period_s == 0.02);
    assert_string_equal(m->cmd_msg->name, "VFD_REF");
    assert_string_equal(m->fb_msg->name, "VFD_ACT");
    assert_null(m->ctrl_msg);
    assert_null(iomap_status_message(m));
    assert_int_equal(m->n_tx, 1); /* TD_POS, BIT_STATE, ... are not in this DBC: not sent */

    /* TorqueRef: Motorola, MSB first in byte 0; 12345 * 0.01 kN.m = 123450 N.m */
    can_msg ref = {.id = 0x210, .len = 8, .data = {0x30, 0x39}};
    loop_command c;
    e2e_verdict v;
    assert_int_equal(iomap_classify(m, &ref), IOMAP_RX_COMMAND);
    assert_true(iomap_decode_command(m, &ref, &c, &v));
    assert_true(iomap_decode_command(m, &ref, &c, &v)); /* no E2E: a repeated frame is fine */
    assert_int_equal(c.mode, LOOP_MODE_TORQUE);          /* no mode signal: torque */
    assert_true(fabs(c.torque_nm - 123450.0) < 1e-9);
    ref.data[0] = 0xCF; /* -12345 */
    ref.data[1] = 0xC7;
    assert_true(iomap_decode_command(m, &ref, &c, &v));
    assert_true(fabs(c.torque_nm - -123450.0) < 1e-9);

    /* VFD_ACT every period, values in rad/s and kN.m, big-endian */
    loop_report r = {.tick = 0, .meas_speed_rad_s = 12.345, .meas_torque_nm = -98765.4};
    can_msg out[IOMAP_MAX_TX_MESSAGES];
    for (uint64_t tick = 0; tick < 12; tick++) {
        r.tick = tick;
        const size_t n = iomap_encode_due(m, &r, out, IOMAP_MAX_TX_MESSAGES);
        assert_int_equal(n, 1);
        assert_int_equal(out[0].id, 0x290);
        assert_int_equal(out[0].len, 8);
        assert_int_equal(be16(out[0].data), 12345);     /* 0.001 rad/s */
        assert_int_equal(be16(out[0].data + 2), -9877); /* -98.7654 kN.m in 0.01 */
        for (int i = 4; i < 8; i++) {
            assert_int_equal(out[0].data[i], 0);
        }
    }
    assert_int_equal(m->saturated, 0);
}

static void bench_with(hil_config *hc, const char *port, const char *binding)
{
    load_bench_ini(hc);
    const int p = iomap_port_from_name(port);
    assert_true(p >= 0);
    snprintf(hc->iomap.binding[p], IOMAP_BINDING_MAX, "%s", binding);
}

static void test_vfd_bad_bindings(void **state)
{
    fixture *fx = *state;
    static hil_config hc;
    iomap m;

    bench_with(&hc, "torque_cmd", "VFD_REF.TorqueSetpoint");
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), -ENOENT);
    assert_string_equal(fx->msg,
                        "iomap.torque_cmd = 'VFD_REF.TorqueSetpoint': message VFD_REF has no signal 'TorqueSetpoint'");

    bench_with(&hc, "fb_torque", "VFD_STATUS.TorqueAct");
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), -ENOENT);
    assert_string_equal(fx->msg, "iomap.fb_torque = 'VFD_STATUS.TorqueAct': the DBC has no message 'VFD_STATUS'");

    /* a speed port on a torque signal: kN.m is no angular speed */
    bench_with(&hc, "fb_speed", "VFD_ACT.TorqueAct");
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), -EINVAL);
    assert_string_equal(fx->msg, "iomap.fb_speed = 'VFD_ACT.TorqueAct': unit 'kN.m' has no known conversion; "
                                 "set iomap.fb_speed_scale");
    hc.iomap.scale[IOMAP_FB_SPEED] = 2.0; /* with the scale it is accepted */
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), 0);
    assert_true(m.port[IOMAP_FB_SPEED].to_dbc == 2.0);

    /* the defaults of drillstring.dbc do not fit this DBC: the required ports say so */
    bench_with(&hc, "torque_cmd", "");
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), -ENOENT);
    assert_non_null(strstr(fx->msg, "iomap.torque_cmd = 'TD_CMD.TD_TorqueCmd'"));
    bench_with(&hc, "torque_cmd", "-");
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), -EINVAL);
    assert_string_equal(fx->msg, "iomap.torque_cmd: this port cannot be left unbound");
    bench_with(&hc, "fb_speed", "");
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), -ENOENT);
    assert_non_null(strstr(fx->msg, "iomap.fb_speed = 'TD_FB.TD_Speed'"));
    bench_with(&hc, "fb_speed", "VFD_ACT");
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, hc.cmd_period_s, fx->msg, sizeof fx->msg), -EINVAL);
    assert_string_equal(fx->msg, "iomap.fb_speed = 'VFD_ACT': expected MESSAGE.SIGNAL");

    /* without cmd_period the command cycle of VFD_REF (20 ms) is the period */
    load_bench_ini(&hc);
    assert_int_equal(iomap_init(&m, &fx->db, &hc.iomap, 0.0, fx->msg, sizeof fx->msg), 0);
    assert_true(m.period_s == 0.02);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_default_bindings, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_schedule, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_feedback_e2e_and_layout, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_fault_injection, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_command_values_and_strangers, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_control_e2e, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_decode_command, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_decode_command_unchecked, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_decode_control, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_control_keep_values, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_setpoint_on_change, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_saturation_counted, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_angle_wraps_at_the_turn, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_frontend_events, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_frontend_frames_and_filters, setup_catalog, teardown),
        cmocka_unit_test_setup_teardown(test_vfd_bindings_and_units, setup_vfd, teardown),
        cmocka_unit_test_setup_teardown(test_vfd_bad_bindings, setup_vfd, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
