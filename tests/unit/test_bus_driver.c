/* test_bus_driver.c - the bus driver (src/sim/bus_driver.h) on a fake clock and a fake port:
 * nothing sleeps, no socket. A fake front end: ID 0x10 a valid command (it ends a period),
 * 0x11 a rejected one, 0x20 a control; after each report one frame 0x100 (data[0] = tick),
 * at shutdown 0x1FF. The loop is the real one around the field-2dof plant. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "sim/bus_driver.h"

#include "tests/unit/helpers/fake_clock.h"
#include "tests/unit/helpers/loop_fixture.h"

#define MS 1000000LL
#define PERIOD_NS (10 * MS)
#define TIMEOUT_PERIODS 10u
#define MAX_RX 2048u
#define MAX_TX 4096u

/* --- the fake port --------------------------------------------------------------------- */

typedef struct {
    fake_clock *time;
    can_msg rx[MAX_RX];
    int64_t rx_at[MAX_RX]; /* when each frame arrives */
    size_t n_rx, next_rx;
    int recv_netdown; /* the next receives that return -ENETDOWN */
    can_msg tx[MAX_TX];
    int64_t tx_at[MAX_TX];
    size_t n_tx;
    int send_rc[8]; /* the return codes of the next sends (0 = sent) */
    size_t n_send_rc;
    char order[MAX_TX]; /* 'r' a frame received, 's' a frame sent: what answered what */
    size_t n_order;
    size_t n_send_many; /* calls of port_send_many (when the bench's port has it) */
} fake_port;

static void note(fake_port *p, char c)
{
    if (p->n_order + 1u < sizeof p->order) {
        p->order[p->n_order++] = c;
    }
}

static int port_recv(void *ctx, can_msg *f, bd_rx_info *info, int64_t timeout_us)
{
    fake_port *p = ctx;
    if (p->recv_netdown > 0) {
        p->recv_netdown--;
        return -ENETDOWN;
    }
    if (p->next_rx < p->n_rx && p->rx_at[p->next_rx] <= p->time->now + timeout_us * 1000) {
        if (p->rx_at[p->next_rx] > p->time->now) {
            p->time->now = p->rx_at[p->next_rx]; /* waited for it */
        }
        *f = p->rx[p->next_rx];
        *info = (bd_rx_info){p->rx_at[p->next_rx], 0};
        p->next_rx++;
        note(p, 'r');
        return 1;
    }
    p->time->now += timeout_us * 1000;
    return 0;
}

static int port_send(void *ctx, const can_msg *f, int64_t wait_us)
{
    (void)wait_us;
    fake_port *p = ctx;
    if (p->n_send_rc > 0) {
        const int rc = p->send_rc[0];
        memmove(p->send_rc, p->send_rc + 1, --p->n_send_rc * sizeof p->send_rc[0]);
        if (rc != 0) {
            return rc;
        }
    }
    assert_true(p->n_tx < MAX_TX);
    p->tx_at[p->n_tx] = p->time->now;
    p->tx[p->n_tx++] = *f;
    note(p, 's');
    return 0;
}

/* The port's send_many: each frame as port_send would take it, counted as one call. */
static size_t port_send_many(void *ctx, const can_msg *f, size_t n, int64_t wait_us, int *rc)
{
    fake_port *p = ctx;
    p->n_send_many++;
    for (size_t i = 0; i < n; i++) {
        rc[i] = port_send(ctx, &f[i], wait_us);
        if (rc[i] != 0 && rc[i] != -ENOBUFS && rc[i] != -ENETDOWN) {
            return i + 1u;
        }
    }
    return n;
}

static void arrive(fake_port *p, uint32_t id, int64_t at_ns)
{
    assert_true(p->n_rx < MAX_RX);
    p->rx[p->n_rx] = (can_msg){.id = id, .len = 1};
    p->rx_at[p->n_rx++] = at_ns;
}

/* Commands (0x10) every every_ns from from_ns up to (not including) to_ns. */
static void commands(fake_port *p, int64_t from_ns, int64_t to_ns, int64_t every_ns)
{
    for (int64_t t = from_ns; t < to_ns; t += every_ns) {
        arrive(p, 0x10, t);
    }
}

static size_t sent_with_id(const fake_port *p, uint32_t id)
{
    size_t n = 0;
    for (size_t i = 0; i < p->n_tx; i++) {
        n += p->tx[i].id == id ? 1u : 0u;
    }
    return n;
}

/* --- the fake front end ---------------------------------------------------------------- */

static size_t fe_consume(void *state, const can_msg *frame, fe_event *ev, can_msg *replies, size_t max)
{
    (void)state;
    (void)replies;
    (void)max;
    memset(ev, 0, sizeof *ev);
    if (frame->id == 0x10 || frame->id == 0x11) {
        ev->kind = FE_COMMAND;
        ev->valid = frame->id == 0x10;
        ev->ends_period = ev->valid;
        ev->cmd = (loop_command){LOOP_MODE_TORQUE, 1000.0, 0.0};
    } else if (frame->id == 0x20) {
        ev->kind = FE_CONTROL;
        ev->valid = true;
        ev->ctrl = (loop_control){LOOP_REQ_NOP, -1.0, -1.0, LOOP_INJECT_NONE};
    }
    return 0;
}

static size_t fe_frames_due(void *state, const loop_report *r, can_msg *out, size_t max)
{
    (void)state;
    (void)max;
    out[0] = (can_msg){.id = 0x100, .len = 1, .data = {(uint8_t)r->tick}};
    return 1;
}

static size_t fe_final(void *state, const loop_report *r, can_msg *out, size_t max)
{
    (void)state;
    (void)r;
    (void)max;
    out[0] = (can_msg){.id = 0x1FF, .len = 0};
    return 1;
}

static size_t fe_filters(const void *state, can_filter_rule *out, size_t max)
{
    (void)state;
    (void)out;
    (void)max;
    return 0;
}

static double fe_period(const void *state)
{
    (void)state;
    return 0.01;
}

static uint64_t fe_saturated(const void *state)
{
    (void)state;
    return 0;
}

static const fe_ops fake_fe_ops = {
    .name = "fake",
    .consume = fe_consume,
    .frames_due = fe_frames_due,
    .final_frames = fe_final,
    .filters = fe_filters,
    .period_s = fe_period,
    .saturated = fe_saturated,
};

/* --- the bench --------------------------------------------------------------------------- */

typedef struct {
    fake_clock time;
    fake_port port;
    frontend fe;
    clk_state clock;
    loop_fixture fx;
    bus_driver d;
    bd_setup s;
    int events[3]; /* by bd_event_kind */
    size_t reports;
    uint64_t frames_in_at_first_report;
    int poll_rc;
} bench;

static void on_event(void *ctx, const bd_event *ev)
{
    ((bench *)ctx)->events[ev->kind]++;
}

static void on_report(void *ctx, const loop_report *r)
{
    bench *b = ctx;
    (void)r;
    if (b->reports++ == 0) {
        b->frames_in_at_first_report = b->d.n.frames_in;
    }
}

static int on_poll(void *ctx)
{
    return ((bench *)ctx)->poll_rc;
}

static bench *bench_new(clk_mode mode, double duration_s)
{
    bench *b = calloc(1, sizeof *b);
    assert_non_null(b);
    b->time.now = 1000 * MS;
    b->port.time = &b->time;
    b->fe = (frontend){&fake_fe_ops, NULL};
    loop_fixture_open(&b->fx, TIMEOUT_PERIODS);
    const clk_config cc = {mode, CLK_OVERRUN_CATCH_UP, PERIOD_NS, 100, false};
    assert_int_equal(clk_init(&b->clock, &cc, fake_clock_time(&b->time), NULL), 0);
    b->s = (bd_setup){.lp = &b->fx.lp,
                      .fe = &b->fe,
                      .clock = &b->clock,
                      .bus = {port_recv, port_send, NULL, &b->port},
                      .hooks = {.after_period = on_report, .event = on_event, .poll = on_poll, .ctx = b},
                      .duration_s = duration_s};
    return b;
}

static int run(bench *b)
{
    bd_init(&b->d, &b->s);
    return bd_run(&b->d);
}

static void bench_free(bench *b)
{
    loop_fixture_close(&b->fx);
    free(b);
}

/* --- lockstep ----------------------------------------------------------------------------- */

/* Each valid command runs one period, answered before the next frame is taken; a rejected one
 * is counted and advances nothing. */
static void test_lockstep_command_ends_period(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 0.02);
    const int64_t t0 = b->time.now;
    arrive(&b->port, 0x10, t0 + 1 * MS);
    arrive(&b->port, 0x11, t0 + 2 * MS);
    arrive(&b->port, 0x10, t0 + 3 * MS);
    arrive(&b->port, 0x10, t0 + 4 * MS); /* after the duration: never taken */
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.end, BD_END_DURATION);
    assert_int_equal(b->d.n.frames_in, 3);
    assert_int_equal(b->d.n.accepted, 2);
    assert_int_equal(b->reports, 2);
    assert_int_equal(loop_last_report(&b->fx.lp)->period, 2);
    assert_int_equal(loop_last_report(&b->fx.lp)->rx_rejected, 1);
    /* time 0, command -> answer, rejected (no answer), command -> answer, final frame */
    assert_string_equal(b->port.order, "srsrrss");
    assert_int_equal(b->port.tx[0].id, 0x100);
    assert_int_equal(b->port.tx[1].data[0], 1);
    assert_int_equal(b->port.tx[2].data[0], 2);
    assert_int_equal(b->port.tx[3].id, 0x1FF);
    bench_free(b);
}

/* The time-0 frames go out again every 100 ms until the first accepted command, then never. */
static void test_beacon_repeats_until_first_command(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 0.02);
    b->s.beacon = true;
    const int64_t t0 = b->time.now;
    arrive(&b->port, 0x11, t0 + 120 * MS); /* rejected: the beacon goes on */
    arrive(&b->port, 0x10, t0 + 350 * MS);
    arrive(&b->port, 0x10, t0 + 900 * MS);
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.beacon.repeats, 3); /* at 100, 200, 300 ms */
    size_t time0 = 0;
    for (size_t i = 0; i < b->port.n_tx; i++) {
        time0 += b->port.tx[i].id == 0x100 && b->port.tx[i].data[0] == 0 ? 1u : 0u;
        assert_true(b->port.tx[i].id != 0x100 || b->port.tx[i].data[0] != 0 || b->port.tx_at[i] <= t0 + 300 * MS);
    }
    assert_int_equal(time0, 4); /* the first send and 3 repeats */
    assert_int_equal(b->d.n.frames_out, 4); /* time 0, two periods, the final frame: repeats not counted */
    bench_free(b);
}

/* Only rejected commands: the run ends at the idle limit, not never. */
static void test_idle_limit_counts_accepted_commands_only(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 10.0);
    b->s.idle_limit_ns = 1000 * MS;
    for (int k = 1; k < 500; k++) {
        arrive(&b->port, 0x11, b->time.now + (int64_t)k * 10 * MS);
    }
    const int64_t t0 = b->time.now;
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.end, BD_END_IDLE);
    assert_int_equal(b->d.n.accepted, 0);
    assert_true(b->time.now - t0 >= 1000 * MS && b->time.now - t0 < 1300 * MS);
    bench_free(b);
}

/* Accepted commands, but too slow for the wall-clock limit: the run ends there. */
static void test_wall_clock_limit(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 1.0);
    const int64_t t0 = b->time.now;
    b->s.wall_end_ns = t0 + 3000 * MS;
    b->s.idle_limit_ns = 1000 * MS;
    commands(&b->port, t0 + 900 * MS, t0 + 10000 * MS, 900 * MS); /* each within the idle limit */
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.end, BD_END_WALL);
    assert_int_equal(b->reports, 3);
    assert_true(b->time.now >= t0 + 3000 * MS && b->time.now < t0 + 3300 * MS);
    bench_free(b);
}

/* The caller's poll ends the run with its value; the final frame still goes out. */
static void test_poll_hook_ends_run(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 10.0);
    b->poll_rc = -ECHILD;
    assert_int_equal(run(b), -ECHILD);
    assert_int_equal(b->d.fail.what, BD_FAIL_HOOK);
    assert_int_equal(b->port.tx[b->port.n_tx - 1].id, 0x1FF);
    bench_free(b);
}

/* --- sending ------------------------------------------------------------------------------- */

static void test_enobufs_counted(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 0.03);
    commands(&b->port, b->time.now + MS, b->time.now + 40 * MS, 10 * MS);
    b->port.send_rc[0] = 0;        /* time 0 */
    b->port.send_rc[1] = -ENOBUFS; /* the first period's frame */
    b->port.send_rc[2] = -ENOBUFS;
    b->port.n_send_rc = 3;
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.n.tx_dropped, 2);
    assert_int_equal(b->d.n.frames_out, 3); /* time 0, the third period, the final frame */
    assert_true((loop_last_report(&b->fx.lp)->faults & LOOP_FAULT_BUS) != 0);
    assert_int_equal(b->events[BD_EV_IFACE_DOWN], 0);
    bench_free(b);
}

/* Through the port's send_many (the socket's sendmmsg): one call per batch of frames due, and the
 * drops counted per frame as with single sends; a failed send ends the run. */
static void test_send_many_per_frame_results(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 0.03);
    b->s.bus.send_many = port_send_many;
    commands(&b->port, b->time.now + MS, b->time.now + 40 * MS, 10 * MS);
    b->port.send_rc[0] = 0;
    b->port.send_rc[1] = -ENOBUFS;
    b->port.send_rc[2] = -ENOBUFS;
    b->port.n_send_rc = 3;
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.n.tx_dropped, 2);
    assert_int_equal(b->d.n.frames_out, 3);
    assert_int_equal(b->port.n_send_many, 5); /* time 0, three periods, the final frame */
    bench_free(b);

    b = bench_new(CLK_LOCKSTEP, 0.03);
    b->s.bus.send_many = port_send_many;
    commands(&b->port, b->time.now + MS, b->time.now + 40 * MS, 10 * MS);
    b->port.send_rc[0] = 0;
    b->port.send_rc[1] = -EIO;
    b->port.n_send_rc = 2;
    assert_int_equal(run(b), -EIO);
    assert_int_equal(b->d.fail.what, BD_FAIL_SEND);
    assert_int_equal(b->d.n.frames_out, 1);
    bench_free(b);
}

/* -ENETDOWN: told once, counted; the next send that passes says it is up again. */
static void test_interface_down_and_up(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 0.03);
    commands(&b->port, b->time.now + 500 * MS, b->time.now + 540 * MS, 10 * MS);
    b->port.recv_netdown = 3;
    b->port.send_rc[0] = 0;
    b->port.send_rc[1] = -ENETDOWN;
    b->port.send_rc[2] = -ENETDOWN;
    b->port.n_send_rc = 3;
    assert_int_equal(run(b), 0);
    assert_int_equal(b->events[BD_EV_IFACE_DOWN], 1);
    assert_int_equal(b->events[BD_EV_IFACE_UP], 1);
    assert_int_equal(b->d.n.net_downs, 1);
    assert_int_equal(b->d.n.tx_dropped, 2);
    assert_false(b->d.net_down);
    assert_int_equal(b->d.end, BD_END_DURATION);
    bench_free(b);
}

/* The faults see the periods' frames, not time 0's or the final one: a counted drop of 0x100. */
static void test_faults_on_period_frames(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_LOCKSTEP, 0.06);
    static bus_fault faults;
    const bf_config fc = bf_config_of(0x7FF, 0.01, 1);
    assert_int_equal(bf_init(&faults, &fc), 0);
    assert_int_equal(bf_count(&faults, 0x100, false, 3, false), 0);
    b->s.faults = &faults;
    commands(&b->port, b->time.now + MS, b->time.now + 60 * MS, 10 * MS);
    assert_int_equal(run(b), 0);
    assert_int_equal(b->reports, 6);
    assert_int_equal(sent_with_id(&b->port, 0x100), 1u + 3u); /* time 0, then ticks 4, 5, 6 */
    assert_int_equal(sent_with_id(&b->port, 0x1FF), 1);
    assert_int_equal(faults.n.dropped, 3u);
    bench_free(b);
}

/* --- realtime ------------------------------------------------------------------------------- */

/* 1 s of realtime, commands every 10 ms for commanding_ns, the 30th wake-up 500 ms late. */
static bench *stalled_run(int64_t commanding_ns)
{
    bench *b = bench_new(CLK_REALTIME, 1.0);
    commands(&b->port, b->time.now + 5 * MS, b->time.now + commanding_ns, 10 * MS);
    b->time.stall_at_sleep = 30;
    b->time.stall_ns = 500 * MS;
    assert_int_equal(run(b), 0);
    assert_int_equal(b->clock.caught_up, 50);
    return b;
}

/* The controller kept sending through the stall: 50 periods caught up at once, each judged by
 * the commands that arrived in its slot: no watchdog trip. */
static void test_realtime_catch_up_judged_by_arrivals(void **state)
{
    (void)state;
    bench *b = stalled_run(2000 * MS);
    assert_int_equal(b->fx.lp.watchdog_trips, 0);
    assert_int_equal(loop_last_report(&b->fx.lp)->faults & LOOP_FAULT_WATCHDOG, 0);
    bench_free(b);
}

/* The same stall with the controller silent from 200 ms on: the watchdog does trip. */
static void test_realtime_silence_trips(void **state)
{
    (void)state;
    bench *b = stalled_run(200 * MS);
    assert_int_equal(b->fx.lp.watchdog_trips, 1);
    bench_free(b);
}

/* Realtime with the beacon: the clock starts at the first accepted command. */
static void test_realtime_beacon_waits_for_command(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_REALTIME, 0.1);
    b->s.beacon = true;
    const int64_t t0 = b->time.now;
    commands(&b->port, t0 + 750 * MS, t0 + 2000 * MS, 10 * MS);
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.beacon.repeats, 7);
    assert_int_equal(b->clock.start_ns, t0 + 750 * MS);
    assert_int_equal(b->fx.lp.watchdog_trips, 0);
    bench_free(b);
}

/* 1000 frames waiting at the first deadline: one wake-up takes 256, not all. */
static void test_bounded_work_per_wakeup(void **state)
{
    (void)state;
    bench *b = bench_new(CLK_REALTIME, 0.1);
    for (int k = 0; k < 1000; k++) {
        arrive(&b->port, 0x30, b->time.now + 1 * MS);
    }
    assert_int_equal(run(b), 0);
    assert_int_equal(b->frames_in_at_first_report, BD_MAX_RX_PER_DEADLINE);
    assert_int_equal(b->d.n.frames_in, 1000);
    bench_free(b);
}

/* --- the log port ----------------------------------------------------------------------------- */

/* A candump -L log as the bus: its commands run the periods, its end ends the run. */
static void test_log_port_replays(void **state)
{
    (void)state;
    static char text[] = "(0.000000) vcan0 010#00\n(0.001000) vcan0 100#00\n(0.010000) vcan0 011#00\n"
                         "(0.020000) vcan0 010#00\n";
    FILE *fp = fmemopen(text, strlen(text), "r");
    assert_non_null(fp);
    bench *b = bench_new(CLK_LOCKSTEP, 10.0);
    bd_log_source src;
    b->s.bus = bd_port_log(&src, fp);
    assert_int_equal(run(b), 0);
    assert_int_equal(b->d.end, BD_END_SOURCE);
    assert_int_equal(b->d.n.frames_in, 4);
    assert_int_equal(loop_last_report(&b->fx.lp)->period, 2);
    bd_port_close(&b->s.bus);
    bench_free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lockstep_command_ends_period),
        cmocka_unit_test(test_beacon_repeats_until_first_command),
        cmocka_unit_test(test_idle_limit_counts_accepted_commands_only),
        cmocka_unit_test(test_wall_clock_limit),
        cmocka_unit_test(test_poll_hook_ends_run),
        cmocka_unit_test(test_enobufs_counted),
        cmocka_unit_test(test_send_many_per_frame_results),
        cmocka_unit_test(test_interface_down_and_up),
        cmocka_unit_test(test_faults_on_period_frames),
        cmocka_unit_test(test_realtime_catch_up_judged_by_arrivals),
        cmocka_unit_test(test_realtime_silence_trips),
        cmocka_unit_test(test_realtime_beacon_waits_for_command),
        cmocka_unit_test(test_bounded_work_per_wakeup),
        cmocka_unit_test(test_log_port_replays),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
