/* Unit tests of the assembled node (canopen/co_node.h): NMT, heartbeat, PDOs, CiA 402, EMCY. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "canopen/co_node.h"

#define ID 3u
#define PERIOD_US 10000u

typedef struct {
    co_node n;
    loop_report r;
    can_msg out[16];
    size_t k;
    loop_command cmd;
} fixture;

static int setup(void **state)
{
    static fixture f;
    memset(&f, 0, sizeof f);
    const co_node_config cfg = {ID, PERIOD_US, 60000000u, 0.01, 1000000u};
    assert_int_equal(co_node_init(&f.n, &cfg), 0);
    f.k = co_node_process(&f.n, &f.r, f.out, 16);
    *state = &f;
    return 0;
}

static can_msg frame(uint32_t id, size_t len, const uint8_t *data)
{
    can_msg m = {.id = id, .len = (uint8_t)len};
    if (len > 0) { /* a frame without data may come with data == NULL */
        memcpy(m.data, data, len);
    }
    return m;
}

static size_t rx(fixture *f, uint32_t id, size_t len, const uint8_t *data)
{
    bool sync = false;
    const can_msg m = frame(id, len, data);
    f->k = co_node_rx(&f->n, &m, &sync, f->out, 16);
    if (sync) {
        f->cmd = co_node_command(&f->n, PERIOD_US / 1e6);
    }
    return f->k;
}

/* A SYNC and the period it starts (the plant's time). */
static size_t period(fixture *f)
{
    rx(f, 0x080, 0, NULL);
    f->k = co_node_process(&f->n, &f->r, f->out, 16);
    return f->k;
}

/* us of wall time (the supervision's time). */
static size_t wall(fixture *f, uint32_t us)
{
    f->k = co_node_tick(&f->n, us, f->out, 16);
    return f->k;
}

/* The frame with that ID among the last outputs, or a frame with no ID (never NULL). */
static const can_msg *find(const fixture *f, uint32_t id)
{
    static const can_msg none = {.id = UINT32_MAX};
    for (size_t i = 0; i < f->k; i++) {
        if (f->out[i].id == id) {
            return &f->out[i];
        }
    }
    return &none;
}

static bool has(const fixture *f, uint32_t id)
{
    return find(f, id)->id == id;
}

static void nmt(fixture *f, uint8_t cmd, uint8_t node)
{
    const uint8_t d[2] = {cmd, node};
    rx(f, 0x000, 2, d);
}

static uint32_t sdo_write(fixture *f, uint16_t index, uint8_t sub, uint32_t v, unsigned n)
{
    const uint8_t d[8] = {(uint8_t)(0x23u | (4u - n) << 2),
                          (uint8_t)index,
                          (uint8_t)(index >> 8),
                          sub,
                          (uint8_t)v,
                          (uint8_t)(v >> 8),
                          (uint8_t)(v >> 16),
                          (uint8_t)(v >> 24)};
    if (rx(f, 0x600 + ID, 8, d) != 1) {
        return 0xFFFFFFFFu; /* no answer */
    }
    const uint8_t *a = f->out[0].data;
    return a[0] == 0x80 ? (uint32_t)a[4] | (uint32_t)a[5] << 8 | (uint32_t)a[6] << 16 | (uint32_t)a[7] << 24 : 0u;
}

/* RPDO1: controlword + target torque (per mille). */
static void rpdo1(fixture *f, uint16_t cw, int16_t torque)
{
    const uint16_t t = (uint16_t)torque;
    const uint8_t d[4] = {(uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)t, (uint8_t)(t >> 8)};
    rx(f, 0x200 + ID, 4, d);
}

/* OPERATIONAL, mode, target velocity (0.01 rpm), OPERATION ENABLED by SDO. */
static void enable_velocity(fixture *f, uint8_t mode, uint32_t target)
{
    nmt(f, 0x01, ID);
    assert_int_equal(sdo_write(f, 0x6060, 0, mode, 1), 0);
    assert_int_equal(sdo_write(f, 0x60FF, 0, target, 4), 0);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x06, 2), 0);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0);
}

static void boot_up_and_nmt_commands(void **state)
{
    fixture *f = *state;
    assert_int_equal(f->k, 1);
    assert_int_equal(f->out[0].id, 0x700 + ID);
    assert_int_equal(f->out[0].len, 1);
    assert_int_equal(f->out[0].data[0], 0);
    assert_int_equal(f->n.nmt.state, CO_NMT_PREOP);
    nmt(f, 0x01, ID + 1); /* another node */
    assert_int_equal(f->n.nmt.state, CO_NMT_PREOP);
    nmt(f, 0x01, 0); /* all nodes */
    assert_int_equal(f->n.nmt.state, CO_NMT_OPERATIONAL);
    nmt(f, 0x02, ID);
    assert_int_equal(f->n.nmt.state, CO_NMT_STOPPED);
    assert_int_equal(sdo_write(f, 0x1017, 0, 50, 2), 0xFFFFFFFFu); /* no SDO when stopped */
    nmt(f, 0x80, ID);
    assert_int_equal(f->n.nmt.state, CO_NMT_PREOP);
    assert_int_equal(sdo_write(f, 0x1017, 0, 50, 2), 0);
    nmt(f, 0x82, ID); /* reset communication: boot-up again, 0x1017 back to 100 */
    assert_int_equal(f->k, 1);
    assert_int_equal(f->out[0].id, 0x700 + ID);
    assert_int_equal(f->n.od.hb_producer_ms, 100);
}

/* The heartbeat runs on the wall clock: no SYNC needed (a master that waits for it before
 * starting its SYNC producer sees the node alive), and periods alone do not send it. */
static void heartbeat_producer_on_the_wall_clock(void **state)
{
    fixture *f = *state;
    for (int i = 0; i < 30; i++) {
        period(f);
        assert_false(has(f, 0x700 + ID));
    }
    for (int i = 1; i <= 9; i++) {
        wall(f, 10000);
        assert_false(has(f, 0x700 + ID));
    }
    wall(f, 10000);
    const can_msg *hb = find(f, 0x700 + ID);
    assert_int_not_equal(hb->id, UINT32_MAX);
    assert_int_equal(hb->data[0], CO_NMT_PREOP);
}

static void state_machine_walk_with_fault_and_reset(void **state)
{
    fixture *f = *state;
    nmt(f, 0x01, ID);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x40); /* switch on disabled */
    rpdo1(f, 0x06, 500);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x40); /* synchronous: not before the SYNC */
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x21);
    rpdo1(f, 0x07, 500);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x23);
    assert_int_equal(f->cmd.mode, LOOP_MODE_COAST);
    rpdo1(f, 0x0F, 500);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x27);
    assert_int_equal(f->cmd.mode, LOOP_MODE_TORQUE);
    assert_true(f->cmd.torque_nm > 29999.0 && f->cmd.torque_nm < 30001.0);
    assert_int_equal(sdo_write(f, 0x6072, 0, 300, 2), 0);
    period(f);
    assert_true(f->cmd.torque_nm > 17999.0 && f->cmd.torque_nm < 18001.0);
    assert_true((f->n.od.statusword & 0x0800) != 0); /* internal limit active */
    const can_msg *tpdo1 = find(f, 0x180 + ID);
    assert_int_not_equal(tpdo1->id, UINT32_MAX);
    assert_int_equal(tpdo1->len, 4);
    rpdo1(f, 0x02, 0); /* quick stop */
    period(f);
    assert_int_equal(f->cmd.mode, LOOP_MODE_SPEED);
    period(f); /* standing still: the ramp is done, 0x605A = 2 -> switch on disabled */
    assert_int_equal(f->n.od.statusword & 0x6F, 0x40);
    rpdo1(f, 0x0F, 0);
    period(f);
    rpdo1(f, 0x06, 0);
    period(f);
    rpdo1(f, 0x0F, 0);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x27);
    can_msg emcy;
    co_node_fault(&f->n, CO_EMCY_INJECTED, &emcy);
    assert_int_equal(emcy.id, 0x080 + ID);
    assert_int_equal(f->n.od.statusword & 0x4F, 0x0F); /* fault reaction active */
    period(f);
    assert_int_equal(f->cmd.mode, LOOP_MODE_COAST);
    assert_int_equal(f->n.od.statusword & 0x4F, 0x08); /* fault */
    assert_int_equal(f->n.od.error_code, CO_EMCY_INJECTED);
    rpdo1(f, 0x80, 0); /* fault reset: rising edge of bit 7 */
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x40);
    const can_msg *clear = find(f, 0x080 + ID);
    assert_int_not_equal(clear->id, UINT32_MAX);
    assert_int_equal(clear->data[0] | clear->data[1], 0);
    assert_int_equal(f->n.od.error_register, 0);
    rpdo1(f, 0x80, 0); /* bit 7 held: no second reset, no command */
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x40);
}

/* Bit 11 internal limit active also while the plant's top drive clips the command to its envelope
 * (the report's LOOP_FB_LIMITED, TD_FbStatus LIMITED on the DBC path), in the period's TPDO1. */
static void internal_limit_follows_the_drive_envelope(void **state)
{
    fixture *f = *state;
    nmt(f, 0x01, ID);
    period(f);
    const uint16_t walk[] = {0x06, 0x07, 0x0F};
    for (size_t i = 0; i < 3; i++) {
        rpdo1(f, walk[i], 100);
        period(f);
    }
    assert_int_equal(f->n.od.statusword & 0x086F, 0x27); /* enabled, 0x6072 clamps nothing */
    f->r.fb_status = LOOP_FB_LIMITED;
    period(f);
    assert_int_equal(f->n.od.statusword & 0x086F, 0x0827);
    const can_msg *tpdo1 = find(f, 0x180 + ID);
    assert_int_not_equal(tpdo1->id, UINT32_MAX);
    assert_int_equal(tpdo1->data[1] & 0x08, 0x08);
    f->r.fb_status = LOOP_FB_OK;
    period(f);
    assert_int_equal(f->n.od.statusword & 0x086F, 0x27);
}

static void fault_reaction_ends_without_sync(void **state)
{
    fixture *f = *state;
    can_msg emcy;
    nmt(f, 0x01, ID);
    co_node_fault(&f->n, CO_EMCY_INJECTED, &emcy);
    assert_int_equal(f->n.od.statusword & 0x4F, 0x0F);
    f->k = co_node_process(&f->n, &f->r, f->out, 16); /* a realtime period, no SYNC */
    assert_int_equal(f->n.od.statusword & 0x4F, 0x08);
    rpdo1(f, 0x80, 0); /* not a synchronous RPDO's effect yet: the SYNC applies it */
    period(f);
    assert_int_equal(f->n.od.statusword & 0x4F, 0x40);
    co_node_fault(&f->n, CO_EMCY_INJECTED, &emcy); /* --clock sync with SYNC stopped: the wall clock ends it */
    wall(f, PERIOD_US - 1u);
    assert_int_equal(f->n.od.statusword & 0x4F, 0x0F);
    wall(f, 1);
    assert_int_equal(f->n.od.statusword & 0x4F, 0x08);
}

static void velocity_modes_and_actual_values(void **state)
{
    fixture *f = *state;
    enable_velocity(f, 9, 6000); /* CSV, 60 rpm */
    period(f);
    assert_int_equal(f->n.od.modes_display, 9);
    assert_int_equal(f->cmd.mode, LOOP_MODE_SPEED);
    assert_true(f->cmd.speed_rad_s > 6.2831 && f->cmd.speed_rad_s < 6.2832);
    assert_int_equal(sdo_write(f, 0x6060, 0, 3, 1), 0);      /* profile velocity: ramps at 0x6083 */
    assert_int_equal(sdo_write(f, 0x6083, 0, 100000, 4), 0); /* 1000 rpm/s: 10 rpm per period */
    f->r.meas_speed_rad_s = 0.0;
    period(f);
    period(f);
    assert_true(f->cmd.speed_rad_s > 0.5 && f->cmd.speed_rad_s < 2.2);
    f->r.meas_speed_rad_s = 6.283185307179586;
    f->r.torque_motor_nm = -6000.0;
    f->r.top_revolutions = 2;
    f->r.top_angle_rad = 3.141592653589793;
    period(f);
    assert_int_equal(f->n.od.velocity, 6000);
    assert_int_equal(f->n.od.torque, -100);
    assert_int_equal(f->n.od.position, 2 * 65536 + 32768);
    const can_msg *tpdo3 = find(f, 0x380 + ID);
    assert_int_not_equal(tpdo3->id, UINT32_MAX);
    assert_int_equal(tpdo3->len, 8);
    assert_int_equal(tpdo3->data[0] | tpdo3->data[1] << 8 | tpdo3->data[2] << 16, 2 * 65536 + 32768);
}

/* Profile torque (4): the torque approaches 0x6071 at 0x6087 per mille per second, from the
 * actual torque, and holds it. */
static void profile_torque_ramps_at_the_slope(void **state)
{
    fixture *f = *state;
    nmt(f, 0x01, ID);
    assert_int_equal(sdo_write(f, 0x6060, 0, 4, 1), 0);
    assert_int_equal(sdo_write(f, 0x6071, 0, 500, 2), 0);   /* 500 per mille of 60 kN.m */
    assert_int_equal(sdo_write(f, 0x6087, 0, 10000, 4), 0); /* 100 per mille (6 kN.m) per period */
    f->r.torque_motor_nm = 0.0;
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x06, 2), 0);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0);
    double last = 0.0;
    for (int k = 1; k <= 8; k++) {
        period(f);
        assert_int_equal(f->n.od.modes_display, 4);
        assert_int_equal(f->cmd.mode, LOOP_MODE_TORQUE);
        const double want = k < 5 ? 6000.0 * k : 30000.0;
        assert_true(fabs(f->cmd.torque_nm - want) < 1.0);
        assert_true(f->cmd.torque_nm - last < 6000.0 + 1.0);
        last = f->cmd.torque_nm;
    }
    assert_true((f->n.od.statusword & 0x0400) != 0); /* target reached */
}

/* issue 28 item 6: ten SYNCs in one realtime period advance the profile velocity ramp by one period only */
static void ramps_follow_time_not_syncs(void **state)
{
    fixture *f = *state;
    assert_int_equal(sdo_write(f, 0x6083, 0, 5000, 4), 0); /* 50 rpm/s: 0.5 rpm per 10 ms period */
    enable_velocity(f, 3, 6000);                           /* profile velocity towards 60 rpm */
    for (int k = 0; k < 50; k++) {                         /* 0.5 s of realtime periods, ten SYNCs in each */
        for (int s = 0; s < 10; s++) {
            rx(f, 0x080, 0, NULL);
        }
        f->k = co_node_process(&f->n, &f->r, f->out, 16);
    }
    const double rpm = f->cmd.speed_rad_s * 30.0 / 3.141592653589793;
    assert_true(fabs(rpm - 25.0) < 0.01); /* 50 rpm/s x 0.5 s, not 10 x that */
}

/* issue 28 item 6: the quick stop ramp at 0x6085 takes its time, however many SYNCs come */
static void quick_stop_ramp_follows_time(void **state)
{
    fixture *f = *state;
    enable_velocity(f, 9, 6000);                     /* CSV, 60 rpm */
    f->r.meas_speed_rad_s = 2.0 * 3.141592653589793; /* the shaft at 60 rpm */
    period(f);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0B, 2), 0); /* quick stop: 0x6085 = 100 rpm/s */
    for (int k = 0; k < 30; k++) {
        for (int s = 0; s < 10; s++) {
            rx(f, 0x080, 0, NULL);
        }
        f->k = co_node_process(&f->n, &f->r, f->out, 16);
    }
    const double rpm = f->cmd.speed_rad_s * 30.0 / 3.141592653589793;
    assert_true(fabs(rpm - 30.0) < 0.01); /* 60 - 100 rpm/s x 0.3 s */
    assert_int_equal(f->n.od.statusword & 0x6F, 0x07);
}

/* issue 27 item 1: 0x6502 follows the modes the drive has, profile torque (bit 3) included */
static void supported_modes_follow_the_mode_table(void **state)
{
    fixture *f = *state;
    assert_int_equal(f->n.od.supported_modes, 1u << 0 | 1u << 2 | 1u << 3 | 1u << 5 | 1u << 8 | 1u << 9);
    for (int m = -128; m <= 127; m++) {
        const bool bit = m >= 1 && m <= 32 && ((f->n.od.supported_modes >> (unsigned)(m - 1)) & 1u) != 0;
        assert_int_equal(co_od_mode_supported(m), bit);
    }
}

#define SW_HM_BITS 0x3400u /* statusword bits 13 homing error, 12 homing attained, 10 target reached */

/* Starts the homing (controlword bit 4, rising edge) with method and offset; the period it takes. */
static void start_homing(fixture *f, int8_t method, int32_t offset)
{
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0);
    period(f);
    assert_int_equal(sdo_write(f, 0x6098, 0, (uint32_t)(uint8_t)method, 1), 0);
    assert_int_equal(sdo_write(f, 0x607C, 0, (uint32_t)offset, 4), 0);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x1F, 2), 0);
    period(f);
}

/* issue 27 item 5: homing 35 and 37 make the current position the home (0x6064 = 0x607C), no
 * motion; 0 (no homing required) keeps the position; other methods are refused */
static void homing_current_position(void **state)
{
    fixture *f = *state;
    f->r.top_revolutions = 3;
    enable_velocity(f, 6, 0);
    assert_int_equal(sdo_write(f, 0x6098, 0, 36, 1), 0x06090030u);
    assert_int_equal(sdo_write(f, 0x6098, 0, 1, 1), 0x06090030u);
    period(f);
    assert_int_equal(f->n.od.modes_display, 6);
    assert_int_equal(f->n.od.statusword & SW_HM_BITS, 0x0400); /* not started */
    assert_int_equal(f->n.od.position, 3 * 65536);
    start_homing(f, 35, 1000);
    assert_int_equal(f->n.od.statusword & (SW_HM_BITS | 0x6F), 0x1400 | 0x27); /* attained */
    assert_int_equal(f->n.od.position, 1000);
    assert_int_equal(f->cmd.mode, LOOP_MODE_SPEED);
    assert_true(f->cmd.speed_rad_s == 0.0);
    f->r.top_angle_rad = 3.141592653589793; /* half a turn further: the home offset stays */
    period(f);
    assert_int_equal(f->n.od.position, 1000 + 32768);
    assert_int_equal(f->n.od.statusword & SW_HM_BITS, 0x1400);
    start_homing(f, 37, -5);
    assert_int_equal(f->n.od.statusword & SW_HM_BITS, 0x1400);
    assert_int_equal(f->n.od.position, -5);
    start_homing(f, 0, 777); /* no homing: the position is as it was */
    assert_int_equal(f->n.od.statusword & SW_HM_BITS, 0x1400);
    assert_int_equal(f->n.od.position, -5);
    assert_int_equal(sdo_write(f, 0x6060, 0, 9, 1), 0); /* another mode: no homing bits */
    period(f);
    assert_int_equal(f->n.od.statusword & SW_HM_BITS, 0);
}

/* A period on a stiff shaft: it turns at the commanded speed. */
static void turning_period(fixture *f, double *angle_rad)
{
    period(f);
    *angle_rad += f->cmd.speed_rad_s * (PERIOD_US / 1e6);
    const double revs = floor(*angle_rad / (2.0 * 3.141592653589793));
    f->r.top_revolutions = (int64_t)revs;
    f->r.top_angle_rad = *angle_rad - revs * 2.0 * 3.141592653589793;
    f->r.meas_speed_rad_s = f->cmd.speed_rad_s;
}

/* issue 27 item 6: profile position, a quarter turn absolute then a quarter turn relative, with
 * the set-point handshake (controlword bit 4, statusword bit 12) and target reached (bit 10) */
static void profile_position_moves(void **state)
{
    fixture *f = *state;
    double angle = 0.0;
    assert_int_equal(sdo_write(f, 0x6081, 0, 3000, 4), 0); /* 30 rpm */
    assert_int_equal(sdo_write(f, 0x6083, 0, 6000, 4), 0); /* 60 rpm/s: a triangle of 1 s for 90 degrees */
    assert_int_equal(sdo_write(f, 0x6084, 0, 6000, 4), 0);
    assert_int_equal(sdo_write(f, 0x607A, 0, 16384, 4), 0);
    enable_velocity(f, 1, 0);
    turning_period(f, &angle);
    assert_int_equal(f->n.od.modes_display, 1);
    assert_int_equal(f->n.od.statusword & 0x1400, 0x0400); /* at the target in force: here */
    static const uint16_t cws[] = {0x1F, 0x5F};            /* absolute, then relative */
    static const int32_t want[] = {16384, 32768};
    for (size_t m = 0; m < 2; m++) {
        assert_int_equal(sdo_write(f, 0x6040, 0, cws[m], 2), 0);
        turning_period(f, &angle);
        assert_int_equal(f->n.od.statusword & 0x1400, 0x1000); /* acknowledged, moving */
        assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0);
        double top = 0.0;
        int k = 1;
        for (; k < 300 && (f->n.od.statusword & 0x0400) == 0; k++) {
            turning_period(f, &angle);
            assert_int_equal(f->n.od.statusword & 0x1000, 0);
            top = fmax(top, fabs(f->cmd.speed_rad_s));
        }
        assert_true(k > 95 && k < 130); /* 1 s of profile and the position loop's settling */
        assert_true(top < 30.0 * (1.0 + 5.0 * 0.01) * 3.141592653589793 / 30.0 +
                        1e-9); /* + the loop on the last period's position */
        assert_true(abs(f->n.od.position - want[m]) <= 100);
    }
}

/* Periods on the stiff shaft until bit 10 (at most 400); how many. */
static int periods_to_target(fixture *f, double *angle)
{
    int k = 0;
    do {
        turning_period(f, angle);
        k++;
    } while (k < 400 && (f->n.od.statusword & 0x0400) == 0);
    return k;
}

/* issue 27 item 6: a new set-point during a move waits for its end (one buffered); with change
 * set immediately (bit 5) it replaces the target at once */
static void profile_position_buffered_and_immediate(void **state)
{
    fixture *f = *state;
    double angle = 0.0;
    assert_int_equal(sdo_write(f, 0x6081, 0, 3000, 4), 0);
    assert_int_equal(sdo_write(f, 0x6083, 0, 6000, 4), 0);
    assert_int_equal(sdo_write(f, 0x6084, 0, 6000, 4), 0);
    assert_int_equal(sdo_write(f, 0x607A, 0, 16384, 4), 0);
    enable_velocity(f, 1, 0);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x1F, 2), 0);
    turning_period(f, &angle);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0);
    turning_period(f, &angle);
    assert_int_equal(sdo_write(f, 0x607A, 0, (uint32_t)-16384, 4), 0); /* queued behind the move */
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x1F, 2), 0);
    turning_period(f, &angle);
    assert_int_equal(f->n.od.statusword & 0x1400, 0x1000);
    int k = periods_to_target(f, &angle);
    assert_true(k > 180); /* there and back: two moves */
    assert_true(abs(f->n.od.position + 16384) <= 100);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0);
    assert_int_equal(sdo_write(f, 0x607A, 0, 16384, 4), 0);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x1F, 2), 0);
    for (int i = 0; i < 20; i++) {
        turning_period(f, &angle);
    }
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0);
    assert_int_equal(sdo_write(f, 0x607A, 0, 0, 4), 0); /* at once: turns back before 16384 */
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x3F, 2), 0);
    double furthest = -1e9;
    for (k = 0; k < 400 && (f->n.od.statusword & 0x0400) == 0; k++) {
        turning_period(f, &angle);
        furthest = fmax(furthest, (double)f->n.od.position);
    }
    assert_true(furthest < 8192.0 && abs(f->n.od.position) <= 100);
}

/* issue 27 item 7: in profile velocity, bit 10 is the actual speed within 0x606D of 0x60FF for
 * 0x606E ms, bit 12 the actual speed within 0x606F of 0 for 0x6070 ms */
static void profile_velocity_window_and_threshold(void **state)
{
    fixture *f = *state;
    assert_int_equal(sdo_write(f, 0x606E, 0, 50, 2), 0); /* five periods */
    assert_int_equal(sdo_write(f, 0x6070, 0, 20, 2), 0);
    enable_velocity(f, 3, 6000);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x1400, 0);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x1400, 0x1000);   /* standing still for 20 ms */
    f->r.meas_speed_rad_s = 59.5 * 3.141592653589793 / 30.0; /* within 1 rpm (0x606D = 100) */
    period(f); /* the actual value is taken at its end, and seen from the next period on */
    for (int k = 0; k < 4; k++) {
        period(f);
        assert_int_equal(f->n.od.statusword & 0x1400, 0);
    }
    period(f);
    assert_int_equal(f->n.od.statusword & 0x1400, 0x0400);
    f->r.meas_speed_rad_s = 58.0 * 3.141592653589793 / 30.0; /* out of the window */
    period(f);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x1400, 0);
    f->r.meas_speed_rad_s = 0.5 * 3.141592653589793 / 30.0; /* within 0x606F = 1 rpm of 0 */
    period(f);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x1400, 0);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x1400, 0x1000);
}

/* issue 27 item 4: an RPDO may carry any 0x6060; 0x6061 shows the mode only once the drive took it */
static void mode_display_only_for_an_accepted_mode(void **state)
{
    fixture *f = *state;
    assert_int_equal(sdo_write(f, 0x1400, 1, 0x80000200u + ID, 4), 0); /* RPDO1: controlword + 0x6060 */
    assert_int_equal(sdo_write(f, 0x1600, 0, 0, 1), 0);
    assert_int_equal(sdo_write(f, 0x1600, 1, 0x60400010u, 4), 0);
    assert_int_equal(sdo_write(f, 0x1600, 2, 0x60600008u, 4), 0);
    assert_int_equal(sdo_write(f, 0x1600, 0, 2, 1), 0);
    assert_int_equal(sdo_write(f, 0x1400, 1, 0x200u + ID, 4), 0);
    nmt(f, 0x01, ID);
    const uint8_t ip[3] = {0x06, 0x00, 7}; /* interpolated position: the drive has it not */
    rx(f, 0x200 + ID, 3, ip);
    period(f);
    assert_int_equal(f->n.od.modes, 7);
    assert_int_equal(f->n.od.modes_display, 10);
    const uint8_t pt[3] = {0x06, 0x00, 4};
    rx(f, 0x200 + ID, 3, pt);
    period(f);
    assert_int_equal(f->n.od.modes_display, 4);
}

/* issue 27 item 4: halt (bit 8) in profile velocity ramps to 0 at 0x6084 and stays enabled */
static void halt_ramps_down_and_stays_enabled(void **state)
{
    fixture *f = *state;
    assert_int_equal(sdo_write(f, 0x6083, 0, 100000, 4), 0); /* 1000 rpm/s */
    assert_int_equal(sdo_write(f, 0x6084, 0, 100000, 4), 0);
    enable_velocity(f, 3, 6000);
    for (int k = 0; k < 10; k++) {
        period(f);
    }
    assert_true(fabs(f->cmd.speed_rad_s - 2.0 * 3.141592653589793) < 1e-9);
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x010F, 2), 0); /* halt */
    period(f);
    assert_true(fabs(f->cmd.speed_rad_s * 30.0 / 3.141592653589793 - 50.0) < 1e-6);
    for (int k = 0; k < 6; k++) {
        period(f);
    }
    assert_true(f->cmd.speed_rad_s == 0.0);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x27);
    assert_true((f->n.od.statusword & 0x0400) != 0);       /* target reached: stopped */
    assert_int_equal(sdo_write(f, 0x6040, 0, 0x0F, 2), 0); /* halt released: the ramp resumes */
    period(f);
    assert_true(fabs(f->cmd.speed_rad_s * 30.0 / 3.141592653589793 - 10.0) < 1e-6);
}

/* issue 28 item 7: the restricted CAN-IDs of CiA 301 are refused for a valid PDO and the SYNC */
static void restricted_can_ids_refused(void **state)
{
    fixture *f = *state;
    static const uint32_t bad[] = {0x001, 0x07F, 0x101, 0x180, 0x585, 0x605, 0x6E0, 0x701, 0x7FF};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(sdo_write(f, 0x1800, 1, 0x80000000u | bad[i], 4), 0); /* not valid: any ID */
        assert_int_equal(sdo_write(f, 0x1800, 1, bad[i], 4), 0x06090030u);
        assert_int_equal(sdo_write(f, 0x1400, 1, 0x80000200u + ID, 4), 0);
        assert_int_equal(sdo_write(f, 0x1400, 1, bad[i], 4), 0x06090030u);
        assert_int_equal(sdo_write(f, 0x1005, 0, bad[i], 4), 0x06090030u);
    }
    assert_int_equal(sdo_write(f, 0x1800, 1, 0x190u, 4), 0);
    assert_int_equal(sdo_write(f, 0x1005, 0, 0x081u, 4), 0);
    assert_int_equal(f->n.od.sync_cob_id, 0x081u);
}

/* issue 28 item 7: a short RPDO is the EMCY 0x8210 (once per run); 0x1015 spaces EMCYs */
static void short_rpdo_emcy_and_inhibit_time(void **state)
{
    fixture *f = *state;
    assert_int_equal(sdo_write(f, 0x1015, 0, 1000, 2), 0); /* 100 ms */
    nmt(f, 0x01, ID);
    const uint8_t two[2] = {0x06, 0};
    rx(f, 0x200 + ID, 2, two);
    rx(f, 0x200 + ID, 2, two);
    wall(f, 0);
    const can_msg *e = find(f, 0x080 + ID);
    assert_int_equal(e->data[0] | e->data[1] << 8, CO_EMCY_PDO_LENGTH);
    assert_int_equal(e->data[2] & 0x11, 0x11);
    assert_int_equal(f->k, 1); /* the second short frame: no second EMCY */
    rpdo1(f, 0x06, 0);
    rx(f, 0x200 + ID, 2, two); /* a new run: a new EMCY, held back by the inhibit time */
    wall(f, 99000);
    assert_false(has(f, 0x080 + ID));
    wall(f, 1000);
    assert_true(has(f, 0x080 + ID));
}

/* issue 28 item 7: an abort names the transfer it aborts */
static void abort_names_the_transfer_it_aborts(void **state)
{
    fixture *f = *state;
    const uint8_t up[8] = {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}; /* 0x1008: segmented */
    assert_int_equal(rx(f, 0x600 + ID, 8, up), 1);
    assert_int_equal(f->out[0].data[0], 0x41);
    const uint8_t seg[4] = {0x60, 0, 0, 0};
    assert_int_equal(rx(f, 0x600 + ID, 4, seg), 1); /* not 8 bytes: the upload of 0x1008 is aborted */
    const uint8_t *a = f->out[0].data;
    assert_int_equal(a[0], 0x80);
    assert_int_equal(a[1] | a[2] << 8, 0x1008);
    assert_int_equal(a[3], 0);
    assert_int_equal(a[4] | a[5] << 8 | a[6] << 16 | a[7] << 24, 0x05040001);
    const uint8_t dn_seg[8] = {0x00, 1, 2, 3, 4, 5, 6, 7}; /* a segment with no transfer: 0:0 */
    assert_int_equal(rx(f, 0x600 + ID, 8, dn_seg), 1);
    assert_int_equal(a[0], 0x80);
    assert_int_equal(a[1] | a[2] << 8 | a[3] << 16, 0);
}

static void heartbeat_loss_is_a_fault(void **state)
{
    fixture *f = *state;
    assert_int_equal(sdo_write(f, 0x1016, 1, 1u << 16 | 100u, 4), 0);
    assert_int_equal(sdo_write(f, 0x1016, 1, 200u << 16 | 100u, 4), 0x06090030u);
    for (int i = 0; i < 30; i++) { /* not armed before the first heartbeat */
        wall(f, 10000);
        assert_false(has(f, 0x080 + ID));
    }
    const uint8_t hb = CO_NMT_OPERATIONAL;
    rx(f, 0x701, 1, &hb);
    for (int i = 1; i <= 9; i++) {
        period(f); /* periods do not count: SYNCs faster than real time are no heartbeat loss */
        wall(f, 10000);
        assert_false(has(f, 0x080 + ID));
    }
    wall(f, 10000); /* 100 ms of wall time after the last heartbeat */
    const can_msg *emcy = find(f, 0x080 + ID);
    assert_int_not_equal(emcy->id, UINT32_MAX);
    assert_int_equal(emcy->data[0] | emcy->data[1] << 8, CO_EMCY_HEARTBEAT);
    assert_int_equal(emcy->data[2], 0x11);
    assert_int_equal(f->n.od.error_code, 0x8130);
    assert_true(cia402_in_fault(&f->n.drive));
    wall(f, 10000);
    assert_false(has(f, 0x080 + ID)); /* once */
}

static void rpdo_deadline_while_operation_enabled(void **state)
{
    fixture *f = *state;
    nmt(f, 0x01, ID);
    rpdo1(f, 0x06, 0);
    period(f);
    rpdo1(f, 0x0F, 0);
    period(f);
    assert_int_equal(f->n.od.statusword & 0x6F, 0x27);
    for (int i = 1; i <= 9; i++) { /* 0x1400 sub 5 = 100 ms: the 10th period without RPDO1 faults */
        period(f);
        assert_false(has(f, 0x080 + ID));
    }
    period(f);
    const can_msg *emcy = find(f, 0x080 + ID);
    assert_int_not_equal(emcy->id, UINT32_MAX);
    assert_int_equal(emcy->data[0] | emcy->data[1] << 8, CO_EMCY_RPDO_TIMEOUT);
}

static void remapped_tpdo_and_event_types(void **state)
{
    fixture *f = *state;
    assert_int_equal(sdo_write(f, 0x1800, 1, 0x80000180u + ID, 4), 0);
    assert_int_equal(sdo_write(f, 0x1A00, 0, 0, 1), 0);
    assert_int_equal(sdo_write(f, 0x1A00, 1, 0x60640020u, 4), 0);
    assert_int_equal(sdo_write(f, 0x1A00, 2, 0x60410010u, 4), 0);
    assert_int_equal(sdo_write(f, 0x1A00, 0, 2, 1), 0);
    assert_int_equal(sdo_write(f, 0x1800, 2, 254, 1), 0);
    assert_int_equal(sdo_write(f, 0x1800, 5, 50, 2), 0);
    assert_int_equal(sdo_write(f, 0x1800, 1, 0x180u + ID, 4), 0);
    assert_int_equal(sdo_write(f, 0x1801, 2, 2, 1), 0); /* TPDO2 on every 2nd SYNC */
    nmt(f, 0x01, ID);
    period(f);
    const can_msg *t1 = find(f, 0x180 + ID);
    assert_int_not_equal(t1->id, UINT32_MAX); /* an event TPDO is sent once on entering OPERATIONAL */
    assert_int_equal(t1->len, 6);
    assert_int_equal(t1->data[4] | t1->data[5] << 8, f->n.od.statusword);
    assert_false(has(f, 0x280 + ID));
    int sent1 = 0;
    int sent2 = 0;
    for (int i = 0; i < 10; i++) {
        period(f);
        sent1 += has(f, 0x180 + ID);
        sent2 += has(f, 0x280 + ID);
    }
    assert_int_equal(sent1, 2); /* the event timer (50 ms), nothing changed */
    assert_int_equal(sent2, 5);
    f->r.top_angle_rad = 1.0; /* a change is sent at once */
    period(f);
    assert_true(has(f, 0x180 + ID));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(boot_up_and_nmt_commands, setup),
        cmocka_unit_test_setup(heartbeat_producer_on_the_wall_clock, setup),
        cmocka_unit_test_setup(state_machine_walk_with_fault_and_reset, setup),
        cmocka_unit_test_setup(internal_limit_follows_the_drive_envelope, setup),
        cmocka_unit_test_setup(fault_reaction_ends_without_sync, setup),
        cmocka_unit_test_setup(velocity_modes_and_actual_values, setup),
        cmocka_unit_test_setup(profile_torque_ramps_at_the_slope, setup),
        cmocka_unit_test_setup(ramps_follow_time_not_syncs, setup),
        cmocka_unit_test_setup(quick_stop_ramp_follows_time, setup),
        cmocka_unit_test_setup(supported_modes_follow_the_mode_table, setup),
        cmocka_unit_test_setup(mode_display_only_for_an_accepted_mode, setup),
        cmocka_unit_test_setup(halt_ramps_down_and_stays_enabled, setup),
        cmocka_unit_test_setup(restricted_can_ids_refused, setup),
        cmocka_unit_test_setup(short_rpdo_emcy_and_inhibit_time, setup),
        cmocka_unit_test_setup(abort_names_the_transfer_it_aborts, setup),
        cmocka_unit_test_setup(heartbeat_loss_is_a_fault, setup),
        cmocka_unit_test_setup(rpdo_deadline_while_operation_enabled, setup),
        cmocka_unit_test_setup(remapped_tpdo_and_event_types, setup),
        cmocka_unit_test_setup(homing_current_position, setup),
        cmocka_unit_test_setup(profile_velocity_window_and_threshold, setup),
        cmocka_unit_test_setup(profile_position_moves, setup),
        cmocka_unit_test_setup(profile_position_buffered_and_immediate, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
