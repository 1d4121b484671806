/* bus_driver.c - see bus_driver.h. */
#include "sim/bus_driver.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <string.h>
#include <time.h>

#define NS_PER_S 1000000000LL
#define SIMULATED_SEND_WAIT_US 200000 /* lockstep and sync can afford to wait for the queue */
#define REALTIME_SEND_WAIT_US 500     /* a realtime period cannot */
#define DOWN_NAP_US 100000            /* longest nap on a down interface before the next receive */
#define EPS_S 1e-9
#define RT_OFFSET_REFRESH_NS NS_PER_S /* the wall clock's offset read again after a second */
#define RX_BATCH 16u                  /* frames per recv_many in a drain */

int bd_clock_init(clk_state *c, clk_mode mode, clk_overrun_policy overrun, const frontend *fe, lat_histogram *latency)
{
    const clk_config cc = {mode, overrun, (int64_t)llround(frontend_period_s(fe) * 1e9), BD_MAX_CATCH_UP, false};
    return clk_init(c, &cc, clk_monotonic(), latency);
}

void bd_init(bus_driver *d, const bd_setup *s)
{
    memset(d, 0, sizeof *d);
    d->s = *s;
}

const char *bd_fail_name(bd_fail_what w)
{
    switch (w) {
    case BD_FAIL_RECV:
        return "receive";
    case BD_FAIL_SEND:
        return "send";
    case BD_FAIL_TRACE:
        return "trace";
    case BD_FAIL_HOOK:
        return "hook";
    case BD_FAIL_NONE:
        break;
    }
    return "none";
}

const char *bd_stall_format(const clk_state *c, char *buf, size_t len)
{
    const double period_s = (double)c->cfg.period_ns / 1e9;
    snprintf(buf, len,
             "policy=%s caught_up=%" PRIu64 " compressed=%.3f s skipped=%" PRIu64 " lost=%.3f s longest_late=%.3f s",
             c->cfg.overrun == CLK_OVERRUN_SKIP ? "skip" : "catch-up", c->caught_up, (double)c->caught_up * period_s,
             c->skipped, (double)c->skipped * period_s, (double)c->max_late_ns / 1e9);
    return buf;
}

static int64_t now_ns(const bus_driver *d)
{
    const clk_time *t = &d->s.clock->time;
    return t->now_ns(t->ctx);
}

/* Records the first failure; returns rc. */
static int failed(bus_driver *d, bd_fail_what what, bool observe, int rc)
{
    if (d->fail.what == BD_FAIL_NONE) {
        d->fail = (bd_failure){what, observe, rc};
        d->end = BD_END_FAILED;
    }
    return rc;
}

static void tell(bus_driver *d, bd_event_kind kind, can_socket_bus_state state)
{
    if (d->s.hooks.event != NULL) {
        const bd_event ev = {kind, state};
        d->s.hooks.event(d->s.hooks.ctx, &ev);
    }
}

static int64_t wall_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * NS_PER_S + ts.tv_nsec;
}

/* The trace lines held since the last flush, to the stream in one fwrite (and with trace_sync to
 * the file: one write() per period rather than one per line, and nothing half-written between
 * periods). */
static void trace_flush(bus_driver *d)
{
    if (d->trace_len == 0) {
        return;
    }
    const size_t n = d->trace_len;
    d->trace_len = 0;
    if (d->fail.what == BD_FAIL_TRACE) {
        return;
    }
    errno = 0;
    if (fwrite(d->trace_buf, 1, n, d->s.trace) != n || (d->s.trace_sync && fflush(d->s.trace) != 0)) {
        (void)failed(d, BD_FAIL_TRACE, false, errno != 0 ? -errno : -EIO);
    }
}

#define TRACE_LINE_MAX 256 /* a candump -L line of a 64-byte FD frame with its newline fits */

/* One candump -L line into the period's trace buffer: simulated time (reproducible logs) or wall_ns. */
static void trace_frame(bus_driver *d, const can_msg *f, int64_t wall_ns)
{
    if (d->s.trace == NULL || d->fail.what == BD_FAIL_TRACE) {
        return;
    }
    if (sizeof d->trace_buf - d->trace_len < TRACE_LINE_MAX + 1u) {
        trace_flush(d); /* a period of more frames than the buffer holds: one more write */
    }
    int64_t t_ns = wall_ns;
    if (!d->s.trace_wall) {
        t_ns = (int64_t)llround(loop_last_report(d->s.lp)->t_s * 1e9);
    }
    can_log_record rec = {.t = {(uint64_t)(t_ns / NS_PER_S), (uint32_t)((t_ns % NS_PER_S) / 1000), 6, 1}, .msg = *f};
    snprintf(rec.iface, sizeof rec.iface, "%s", d->s.trace_iface);
    const int n = can_log_format(&rec, d->trace_buf + d->trace_len, TRACE_LINE_MAX);
    if (n > 0) {
        d->trace_len += (size_t)n;
        d->trace_buf[d->trace_len++] = '\n';
    }
}

/* The interface went down (ENETDOWN): told once, the bus fault flagged; the run holds on and
 * resumes by itself when frames pass again (a USB adapter reset, `ip link set vcan0 down/up`). */
static void interface_down(bus_driver *d)
{
    loop_bus_fault(d->s.lp);
    if (!d->net_down) {
        d->net_down = true;
        d->n.net_downs++;
        tell(d, BD_EV_IFACE_DOWN, CAN_SOCKET_STATE_UNKNOWN);
    }
}

static int64_t send_wait_us(const bus_driver *d)
{
    return clk_simulated(d->s.clock) ? SIMULATED_SEND_WAIT_US : REALTIME_SEND_WAIT_US;
}

/* The stamp of the frames just sent in a wall-clock trace; no clock read without one. */
static int64_t sent_wall_ns(const bus_driver *d)
{
    return d->s.trace != NULL && d->s.trace_wall ? wall_now_ns() : 0;
}

/* What the port said (rc) to sending f: counted, traced. 0, or negative when the port failed. */
static int sent(bus_driver *d, const can_msg *f, int rc, int64_t wall_ns)
{
    const bool error_frame = (f->flags & CAN_MSG_ERR) != 0;
    d->n.error_frames_out += error_frame ? 1u : 0u;
    if (error_frame && (rc == -EINVAL || rc == -EPERM || rc == -EOPNOTSUPP)) {
        d->n.error_frames_unsent++; /* a port that cannot send error frames: counted, not a failure */
        return 0;
    }
    if (rc == -ENOBUFS || rc == -ENETDOWN) {
        d->n.tx_dropped++;
        if (rc == -ENETDOWN) {
            interface_down(d);
        }
        loop_bus_fault(d->s.lp);
        return 0;
    }
    if (rc < 0) {
        return failed(d, BD_FAIL_SEND, false, rc);
    }
    if (d->net_down) { /* a send, not a receive, proves it: frames queued before the outage still come in */
        d->net_down = false;
        tell(d, BD_EV_IFACE_UP, CAN_SOCKET_STATE_UNKNOWN);
    }
    d->n.frames_out++;
    trace_frame(d, f, wall_ns);
    return 0;
}

static int send_frame(bus_driver *d, const can_msg *f)
{
    const int rc = d->s.bus.send(d->s.bus.ctx, f, send_wait_us(d));
    return sent(d, f, rc, sent_wall_ns(d));
}

/* out[0..k) in order, in calls of the port's send_many of at most FE_MAX_FRAMES where it has one
 * (one system call each), else frame by frame. */
static int send_list(bus_driver *d, const can_msg *out, size_t k)
{
    if (d->s.bus.send_many == NULL) {
        for (size_t i = 0; i < k; i++) {
            const int rc = send_frame(d, &out[i]);
            if (rc < 0) {
                return rc;
            }
        }
        return 0;
    }
    for (size_t at = 0; at < k; at += FE_MAX_FRAMES) {
        const size_t chunk = k - at < FE_MAX_FRAMES ? k - at : FE_MAX_FRAMES;
        int rcs[FE_MAX_FRAMES];
        const size_t tried = d->s.bus.send_many(d->s.bus.ctx, out + at, chunk, send_wait_us(d), rcs);
        const int64_t wall_ns = sent_wall_ns(d);
        for (size_t i = 0; i < tried; i++) {
            const int rc = sent(d, &out[at + i], rcs[i], wall_ns);
            if (rc < 0) {
                return rc;
            }
        }
    }
    return 0;
}

/* frames[0..n) (n <= FE_MAX_FRAMES) on the main bus, in order: a period's (faulted) through the
 * faults (a silence, a delay line, duplicates, a reorder, counted drops: sim/bus_fault.h). */
static int send_frames(bus_driver *d, can_msg *frames, size_t n, bool faulted)
{
    const size_t k = n < FE_MAX_FRAMES ? n : FE_MAX_FRAMES;
    if (faulted && d->s.faults != NULL) {
        return send_list(d, d->s.faults->out, bf_outgoing(d->s.faults, loop_last_report(d->s.lp)->t_s, frames, k));
    }
    return send_list(d, frames, k);
}

/* An EMU_CTRL on the observe bus: to the loop; 1 when it starts a fault injection. */
static int observe_control(bus_driver *d, const can_msg *f)
{
    fe_event ev;
    (void)frontend_consume(d->s.observe_fe, f, &ev, NULL, 0);
    if (ev.kind != FE_CONTROL || !ev.valid) {
        return 0; /* a TD_CMD here commands nothing: the CANopen master does */
    }
    const int starts = ev.ctrl.fault_inject != LOOP_INJECT_NONE && d->last_inject == LOOP_INJECT_NONE;
    d->last_inject = ev.ctrl.fault_inject;
    frontend_deliver(&ev, d->s.lp);
    return starts;
}

/* The observe bus after report r: its frames out, then what arrived there taken. */
static int observe_period(bus_driver *d, const loop_report *r)
{
    bd_port *p = &d->s.observe;
    if (!bd_port_present(p)) {
        return 0;
    }
    can_msg frames[FE_MAX_FRAMES];
    const size_t n = frontend_frames_due(d->s.observe_fe, r, frames, FE_MAX_FRAMES);
    for (size_t i = 0; i < n; i++) {
        const int rc = p->send(p->ctx, &frames[i], send_wait_us(d));
        if (rc == -ENOBUFS || rc == -ENETDOWN) {
            d->n.observe_tx_dropped++;
        } else if (rc < 0) {
            return failed(d, BD_FAIL_SEND, true, rc);
        }
    }
    for (unsigned i = 0; i < FE_MAX_FRAMES; i++) {
        can_msg f;
        bd_rx_info info;
        const int rc = p->recv(p->ctx, &f, &info, 0);
        if (rc == 0 || rc == -ENETDOWN || rc == -ENODATA) {
            break;
        }
        if (rc < 0) {
            return failed(d, BD_FAIL_RECV, true, rc);
        }
        can_msg out;
        if ((f.flags & CAN_MSG_ERR) == 0 && observe_control(d, &f) == 1) {
            /* one per period at most: the first injection of it */
            const bool send = d->s.hooks.inject_started != NULL && d->s.hooks.inject_started(d->s.hooks.ctx, &out) == 1;
            return send ? send_frame(d, &out) : 0;
        }
    }
    return 0;
}

/* The frames due after report r: the period's (filtered), or time 0's (kept as the beacon). */
static int publish(bus_driver *d, const loop_report *r, bool time0)
{
    can_msg frames[FE_MAX_FRAMES];
    loop_report seen = *r; /* as the drive's sensors report it */
    if (d->s.faults != NULL && !time0) {
        bf_report(d->s.faults, &seen);
    }
    const size_t n = frontend_frames_due(d->s.fe, &seen, frames, FE_MAX_FRAMES);
    if (time0) {
        sb_init(&d->beacon, frames, n, now_ns(d));
    }
    const int rc = send_frames(d, frames, n, !time0);
    return rc < 0 ? rc : observe_period(d, &seen);
}

static bool finished(const bus_driver *d)
{
    return d->end != BD_END_NONE || (d->s.stop != NULL && *d->s.stop != 0) || loop_plant_fault(d->s.lp, NULL) != NULL ||
        loop_last_report(d->s.lp)->t_s >= d->s.duration_s - EPS_S;
}

/* Whether the run is over; sets d->end. The caller's poll runs here, once per turn. */
static bool stopping(bus_driver *d)
{
    if (finished(d)) {
        if (d->end == BD_END_NONE) {
            d->end = d->s.stop != NULL && *d->s.stop != 0 ? BD_END_STOP
                : loop_plant_fault(d->s.lp, NULL) != NULL ? BD_END_PLANT_FAULT
                                                          : BD_END_DURATION;
        }
        return true;
    }
    /* the clock only for a limit that needs it: in lockstep a clock read is a system call per frame */
    const bool timed = d->s.wall_end_ns != 0 || (d->waiting && d->s.idle_limit_ns > 0);
    const int64_t now = timed ? now_ns(d) : 0;
    if (d->s.wall_end_ns != 0 && now >= d->s.wall_end_ns) {
        d->end = BD_END_WALL;
    } else if (d->waiting && d->s.idle_limit_ns > 0 && now - d->last_accepted_ns >= d->s.idle_limit_ns) {
        d->end = BD_END_IDLE;
    } else if (d->s.hooks.poll != NULL) {
        const int rc = d->s.hooks.poll(d->s.hooks.ctx);
        if (rc != 0) {
            (void)failed(d, BD_FAIL_HOOK, false, rc);
        }
    }
    return d->end != BD_END_NONE;
}

/* One period standing for the slot from since_ns (INT64_MAX: none): events, run, publish, report. */
static int run_period(bus_driver *d, int64_t since_ns)
{
    if (d->s.hooks.before_period != NULL) {
        const int rc = d->s.hooks.before_period(d->s.hooks.ctx);
        if (rc < 0) {
            return failed(d, BD_FAIL_HOOK, false, rc);
        }
    }
    const loop_report *r = loop_period_since(d->s.lp, since_ns);
    const int rc = publish(d, r, false);
    trace_flush(d); /* the period's lines, received and sent, at its end */
    if (rc < 0) {
        return rc;
    }
    if (d->s.hooks.after_period != NULL) {
        d->s.hooks.after_period(d->s.hooks.ctx, r);
    }
    return 0;
}

static void bus_error_frame(bus_driver *d, const can_msg *f)
{
    can_socket_error_info e;
    if (can_socket_error_decode(f, &e) == 0) {
        tell(d, BD_EV_BUS_ERROR, e.state);
    }
    d->n.bus_errors++;
    loop_bus_fault(d->s.lp);
}

/* When the frame of info arrived, on the clock's time base: the kernel's stamp (CLOCK_REALTIME)
 * less the wall clock's offset, read (two clock reads) once per RT_OFFSET_REFRESH_NS of wake-ups
 * rather than per frame; a stamp after the wake-up's period, which a stale offset alone gives (the
 * wall clock stepped), is converted exactly and the offset read again. */
static int64_t rx_mono_ns(bus_driver *d, const bd_rx_info *info)
{
    if (info->rx_mono_ns != 0) {
        return info->rx_mono_ns;
    }
    if (info->wall_ns == 0) {
        return now_ns(d);
    }
    if (d->wake_ns == 0) {
        return bd_rx_monotonic_ns(info->wall_ns);
    }
    if (d->rt_offset_at_ns == 0 || d->wake_ns - d->rt_offset_at_ns >= RT_OFFSET_REFRESH_NS) {
        d->rt_offset_ns = bd_realtime_offset_ns();
        d->rt_offset_at_ns = d->wake_ns;
    }
    const int64_t rx = info->wall_ns - d->rt_offset_ns;
    if (rx > d->wake_ns + d->s.clock->cfg.period_ns) {
        d->rt_offset_at_ns = 0;
        return bd_rx_monotonic_ns(info->wall_ns);
    }
    return rx;
}

/* What a command or control does to the loop on this clock. */
static void deliver(bus_driver *d, const fe_event *ev, const bd_rx_info *info)
{
    const clk_mode mode = d->s.clock->cfg.mode;
    if (ev->kind == FE_COMMAND && ev->valid) {
        d->n.accepted++;
        if (d->s.idle_limit_ns > 0) {
            d->last_accepted_ns = now_ns(d);
        }
    }
    if (ev->kind == FE_COMMAND && mode == CLK_FREE) {
        return; /* the internal drive turns the string */
    }
    if (ev->kind == FE_COMMAND && mode == CLK_REALTIME) {
        /* the watchdog judges the controller by when its commands arrived (loop.h) */
        loop_command_received_at(d->s.lp, &ev->cmd, ev->valid, rx_mono_ns(d, info));
    } else {
        frontend_deliver(ev, d->s.lp);
    }
}

/* A frame the emulator off the bus does not hear: its period still runs (lockstep, sync), the
 * command is not acted on; the idle limit still sees a controller that sends. 1, 0 or negative. */
static int deaf_frame(bus_driver *d, const fe_event *ev)
{
    d->n.deaf++;
    if (ev->kind == FE_COMMAND && ev->valid) {
        d->last_accepted_ns = now_ns(d);
    }
    if (!clk_frame_ends_period(d->s.clock, ev->ends_period) || finished(d)) {
        return 0;
    }
    const int rc = run_period(d, INT64_MAX);
    return rc < 0 ? rc : 1;
}

/* One received frame; a frame that ends a period (lockstep, sync) runs it: 1 when it did, 0, or negative. */
static int handle_frame(bus_driver *d, const can_msg *f, const bd_rx_info *info)
{
    d->n.frames_in++;
    trace_frame(d, f, info->wall_ns);
    if ((f->flags & CAN_MSG_ERR) != 0) {
        bus_error_frame(d, f);
        return 0;
    }
    if (d->s.faults != NULL && bf_lost_rx(d->s.faults, loop_last_report(d->s.lp)->t_s, f)) {
        return 0; /* lost on its way: the front end never sees it */
    }
    fe_event ev;
    can_msg replies[FE_MAX_FRAMES];
    const size_t n = frontend_consume(d->s.fe, f, &ev, replies, FE_MAX_FRAMES);
    if (d->s.faults != NULL && bf_deaf(d->s.faults, loop_last_report(d->s.lp)->t_s)) {
        return deaf_frame(d, &ev);
    }
    const int rc = send_frames(d, replies, n, false);
    if (rc < 0) {
        return rc;
    }
    if (ev.kind == FE_CONTROL && !ev.valid) {
        d->n.ctrl_refused++;
    }
    if (ev.kind == FE_CONTROL && d->s.no_ctrl) {
        d->n.ctrl_ignored++;
        return 0;
    }
    deliver(d, &ev, info);
    if (!clk_frame_ends_period(d->s.clock, ev.ends_period) || finished(d)) {
        return 0;
    }
    const int prc = run_period(d, INT64_MAX);
    return prc < 0 ? prc : 1;
}

/* What a receive of wait_us returned (rc: frames, or a negative code): the count, 0 for none
 * (the source ended, a down interface: waited out), negative failed. */
static int received(bus_driver *d, int rc, int64_t wait_us)
{
    if (rc == -ENODATA) {
        d->end = BD_END_SOURCE;
        return 0;
    }
    if (rc == -ENETDOWN) {
        interface_down(d);
        if (wait_us > 0) { /* wait the receive out rather than spin on the error */
            const clk_time *t = &d->s.clock->time;
            (void)t->sleep_until_ns(t->ctx, now_ns(d) + 1000 * (wait_us < DOWN_NAP_US ? wait_us : DOWN_NAP_US));
        }
        return 0;
    }
    return rc < 0 ? failed(d, BD_FAIL_RECV, false, rc) : rc;
}

/* The one receive on the bus: 1 a frame, 0 none (timeout, signal, a down interface), negative failed. */
static int receive(bus_driver *d, can_msg *f, bd_rx_info *info, int64_t wait_us)
{
    if (wait_us > 0) {
        trace_flush(d); /* nothing held while waiting: a kill there leaves every line written */
    }
    return received(d, d->s.bus.recv(d->s.bus.ctx, f, info, wait_us), wait_us);
}

/* drain through the port's recv_many: RX_BATCH frames a call, until a call brings fewer (a
 * period's one command: one recvmmsg, no second call to learn that none is left). */
static int drain_many(bus_driver *d)
{
    for (unsigned taken = 0; taken < BD_MAX_RX_PER_DEADLINE; taken += RX_BATCH) {
        can_msg f[RX_BATCH];
        bd_rx_info info[RX_BATCH];
        const int got = received(d, d->s.bus.recv_many(d->s.bus.ctx, f, info, RX_BATCH), 0);
        for (int i = 0; i < got; i++) {
            const int rc = handle_frame(d, &f[i], &info[i]);
            if (rc < 0) {
                return rc;
            }
        }
        if (got < (int)RX_BATCH) {
            return got < 0 ? got : 0;
        }
    }
    return 0;
}

/* The frames waiting, at most BD_MAX_RX_PER_DEADLINE: bounded work per wake-up. 0 or negative. */
static int drain(bus_driver *d)
{
    if (d->s.bus.recv_many != NULL) {
        return drain_many(d);
    }
    for (unsigned i = 0; i < BD_MAX_RX_PER_DEADLINE; i++) {
        can_msg f;
        bd_rx_info info;
        const int got = receive(d, &f, &info, 0);
        if (got <= 0) {
            return got;
        }
        const int rc = handle_frame(d, &f, &info);
        if (rc < 0) {
            return rc;
        }
    }
    return 0;
}

/* The front end's wall-clock timers (a CANopen node's heartbeat, SDO timeout: sim/frontend.h) at
 * now: the frames due, unfiltered; *next_ns the latest time to call again. 0 or negative. */
static int tick(bus_driver *d, int64_t now, int64_t *next_ns)
{
    if (!frontend_has_tick(d->s.fe)) {
        *next_ns = INT64_MAX;
        return 0;
    }
    can_msg frames[FE_MAX_FRAMES];
    const size_t n = frontend_tick(d->s.fe, now, frames, FE_MAX_FRAMES, next_ns);
    return send_frames(d, frames, n, false);
}

/* A receive's wait [us] from now: at most max_us, and no later than the front end's next timer
 * (a timer due a fixed time after the tick: the same wait each turn, no SO_RCVTIMEO change). */
static int64_t wait_until_us(int64_t now, int64_t next_ns, int64_t max_us)
{
    if (next_ns == INT64_MAX) {
        return max_us;
    }
    const int64_t left_us = (next_ns - now + 999) / 1000;
    return left_us < 0 ? 0 : left_us < max_us ? left_us : max_us;
}

/* The beacon's repeat when it is due; the queue full or the interface down: the next one tries again. */
static int beacon_tick(bus_driver *d)
{
    if (!sb_due(&d->beacon, now_ns(d))) {
        return 0;
    }
    for (size_t i = 0; i < d->beacon.n; i++) {
        const int rc = d->s.bus.send(d->s.bus.ctx, &d->beacon.frames[i], SB_SEND_WAIT_US);
        if (rc < 0 && rc != -ENOBUFS && rc != -ENETDOWN) {
            return failed(d, BD_FAIL_SEND, false, rc);
        }
    }
    return 0;
}

/* One frame at a time, waiting for commands (lockstep, sync; realtime until its first command:
 * until_command), with the beacon until the first accepted command. 0 or negative. */
static int receive_loop(bus_driver *d, bool until_command)
{
    d->waiting = true;
    while (!stopping(d) && !(until_command && d->n.accepted > 0)) {
        const bool beacon = d->s.beacon && d->beacon.n > 0 && d->n.accepted == 0;
        /* one clock read a turn, only for the timers or the beacon: the DBC map's lockstep reads none */
        const int64_t now = beacon || frontend_has_tick(d->s.fe) ? now_ns(d) : 0;
        int64_t next_ns;
        int rc = tick(d, now, &next_ns);
        if (rc < 0) {
            return rc;
        }
        const int64_t slice_us = wait_until_us(now, next_ns, BD_RX_SLICE_US);
        const int64_t wait_us = beacon ? sb_wait_us(&d->beacon, now, slice_us) : slice_us;
        can_msg f;
        bd_rx_info info;
        rc = receive(d, &f, &info, wait_us);
        if (rc == 1) {
            rc = handle_frame(d, &f, &info);
        }
        if (rc >= 0 && beacon && d->n.accepted == 0) {
            rc = beacon_tick(d);
        }
        if (rc < 0) {
            return rc;
        }
    }
    d->waiting = false;
    return 0;
}

static int run_realtime(bus_driver *d)
{
    if (d->s.beacon) {
        const int rc = receive_loop(d, true);
        if (rc < 0 || d->end != BD_END_NONE) {
            return rc;
        }
    }
    clk_state *c = d->s.clock;
    clk_start(c);
    while (!stopping(d)) {
        trace_flush(d);
        while (clk_sleep(c) == -EINTR && !finished(d)) {
        }
        const clk_tick t = clk_wake(c);
        d->wake_ns = t.now_ns;
        int64_t next_ns;
        int rc = drain(d);
        if (rc == 0) {
            rc = tick(d, t.now_ns, &next_ns); /* the wake-up's time: the timers count milliseconds */
        }
        if (rc < 0) {
            return rc;
        }
        loop_overruns(d->s.lp, t.missed);
        for (unsigned k = 0; k < t.periods && !finished(d); k++) {
            /* the k-th period handed out ends at deadline - (periods - k - 1) periods */
            const int64_t slot_ns = clk_deadline(c) - (int64_t)(t.periods - k + 1u) * c->cfg.period_ns;
            const int prc = run_period(d, slot_ns);
            if (prc < 0) {
                return prc;
            }
        }
        loop_overruns(d->s.lp, clk_work_done(c));
    }
    return 0;
}

static int run_free(bus_driver *d)
{
    loop_use_internal_drive(d->s.lp, d->s.internal);
    while (!stopping(d)) {
        int64_t next_ns;
        int rc = drain(d);
        if (rc == 0) {
            rc = tick(d, frontend_has_tick(d->s.fe) ? now_ns(d) : 0, &next_ns);
        }
        if (rc == 0 && !finished(d)) {
            rc = run_period(d, INT64_MAX);
        }
        if (rc < 0) {
            return rc;
        }
    }
    return 0;
}

int bd_protocol_fault(bus_driver *d, const fe_fault *f)
{
    can_msg out[FE_MAX_FRAMES];
    const int n = frontend_fault(d->s.fe, f, out, FE_MAX_FRAMES);
    return n < 0 ? n : send_frames(d, out, (size_t)n, false);
}

int bd_run(bus_driver *d)
{
    d->last_accepted_ns = now_ns(d);
    int rc = publish(d, loop_last_report(d->s.lp), true); /* time 0 */
    if (rc == 0) {
        switch (d->s.clock->cfg.mode) {
        case CLK_LOCKSTEP:
        case CLK_SYNC: /* the SYNC is the frame that ends a period */
            rc = receive_loop(d, false);
            break;
        case CLK_REALTIME:
            rc = run_realtime(d);
            break;
        case CLK_FREE:
            rc = run_free(d);
            break;
        }
    }
    const loop_report *last = loop_stop(d->s.lp);
    const bool bus_ok = !((d->fail.what == BD_FAIL_SEND || d->fail.what == BD_FAIL_RECV) && !d->fail.observe);
    if (bus_ok) {
        can_msg frames[FE_MAX_FRAMES];
        const int frc = send_frames(d, frames, frontend_final_frames(d->s.fe, last, frames, FE_MAX_FRAMES), false);
        rc = rc < 0 ? rc : frc;
    }
    trace_flush(d);
    if (rc == 0 && d->fail.what != BD_FAIL_NONE) {
        rc = d->fail.rc; /* found by a stop condition: the trace, the caller's poll */
    }
    return rc;
}
