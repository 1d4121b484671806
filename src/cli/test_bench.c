/* test_bench.c - see test_bench.h. */
#include "cli/test_bench.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include "canbus/can_log.h"
#include "canbus/can_socket.h"
#include "cli/start_beacon.h"
#include "cli/test_proc.h"
#include "sim/clock.h"
#include "sim/frontend.h"

#define EPS_S 1e-9
#define RX_SLICE_NS 200000000LL /* longest receive before the stop flag and the controller are looked at */
#define LOCKSTEP_SEND_WAIT_US 200000
#define REALTIME_SEND_WAIT_US 500
#define MAX_RX_PER_DEADLINE 256u
#define MAX_CATCH_UP 100u
#define DROP_SEED 0x9E3779B97F4A7C15ull

typedef struct {
    bool active;
    double from, to, at_s, ramp_s;
} ramp_state;

typedef struct {
    tb_run *run;
    loop *lp;
    can_socket sock;
    clk_state clock;
    bool applied[SCN_MAX_EVENTS];
    ramp_state ramp[SCN_QTY_PLANT + PLANT_PARAM_COUNT]; /* the inputs, then per plant parameter */
    double silence_from_s, silence_to_s;
    double drop_p;
    uint64_t rng;
    long corrupt_left;
    start_beacon beacon;
    bool got_command;
} bench;

size_t tb_capacity(double duration_s, double period_s)
{
    return (size_t)ceil(duration_s / period_s) + MAX_CATCH_UP + 2u;
}

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static double sim_time(const bench *b)
{
    return loop_last_report(b->lp)->t_s;
}

static void trace_frame(const bench *b, const can_msg *f)
{
    if (b->run->trace == NULL) {
        return;
    }
    const int64_t t_ns = (int64_t)llround(sim_time(b) * 1e9);
    can_log_record rec = {.t = {(uint64_t)(t_ns / 1000000000LL), (uint32_t)((t_ns % 1000000000LL) / 1000), 6, 1},
                          .msg = *f};
    snprintf(rec.iface, sizeof rec.iface, "%s", b->run->iface);
    char line[256];
    if (can_log_format(&rec, line, sizeof line) > 0) {
        fprintf(b->run->trace, "%s\n", line);
    }
}

/* xorshift64*: the drop decisions, the same in every run of a scenario. */
static double uniform(bench *b)
{
    b->rng ^= b->rng >> 12;
    b->rng ^= b->rng << 25;
    b->rng ^= b->rng >> 27;
    return (double)((b->rng * 0x2545F4914F6CDD1Dull) >> 11) * 0x1.0p-53;
}

/* The bus faults on one outgoing frame: false when it is not to be sent. */
static bool fault_filter(bench *b, can_msg *f)
{
    const double t = sim_time(b);
    if (t > b->silence_from_s - EPS_S && t < b->silence_to_s - EPS_S) {
        return false;
    }
    const dbc_message *fb = b->run->rig->map.fb_msg;
    if (f->id != fb->id) {
        return true;
    }
    if (b->drop_p > 0.0 && uniform(b) < b->drop_p) {
        return false;
    }
    if (b->corrupt_left > 0) {
        b->corrupt_left--;
        f->data[0] ^= 0xFFu; /* the E2E CRC byte of TD_FB */
    }
    return true;
}

static int send_frames(bench *b, can_msg *frames, size_t n, bool faults, char *err, size_t err_len)
{
    const int64_t wait_us = clk_simulated(&b->clock) ? LOCKSTEP_SEND_WAIT_US : REALTIME_SEND_WAIT_US;
    for (size_t i = 0; i < n; i++) {
        if (faults && !fault_filter(b, &frames[i])) {
            continue;
        }
        const int rc = can_socket_send(&b->sock, &frames[i], wait_us);
        if (rc == -ENOBUFS) {
            b->run->tx_dropped++;
            loop_bus_fault(b->lp);
            continue;
        }
        if (rc < 0) {
            snprintf(err, err_len, "send on %s: %s", b->run->iface, strerror(-rc));
            return rc;
        }
        trace_frame(b, &frames[i]);
    }
    return 0;
}

/* The ramp slot of a set event: its input, or SCN_QTY_PLANT + its plant parameter. */
static size_t ramp_slot(const scn_event *e)
{
    return e->qty == SCN_QTY_PLANT ? (size_t)SCN_QTY_PLANT + (size_t)e->param : (size_t)e->qty;
}

static void start_set(bench *b, const scn_event *e, const loop_report *r)
{
    double from = e->qty == SCN_QTY_WOB ? r->wob_n : r->friction_scale;
    if (e->qty == SCN_QTY_PLANT) {
        (void)plant_get_param(b->run->rig->plant, e->param, &from); /* a double: scn_resolve */
    }
    b->ramp[ramp_slot(e)] = (ramp_state){true, from, e->value, e->at_s, e->ramp_s};
}

static void start_event(bench *b, const scn_event *e, const loop_report *r)
{
    switch (e->action) {
    case SCN_ACT_SET:
        start_set(b, e, r);
        break;
    case SCN_ACT_SETPOINT:
        loop_set_operating_point(b->lp, NAN, NAN, e->value);
        break;
    case SCN_ACT_SILENCE:
    case SCN_ACT_DROP:
    case SCN_ACT_CORRUPT: /* a fault event ends the drops of the one before */
        b->drop_p = e->action == SCN_ACT_DROP ? e->value : 0.0;
        if (e->action == SCN_ACT_SILENCE) {
            b->silence_from_s = e->at_s;
            b->silence_to_s = e->at_s + e->value;
        }
        if (e->action == SCN_ACT_CORRUPT) {
            b->corrupt_left = (long)e->value;
        }
        break;
    case SCN_ACT_NONE:
        break;
    }
}

/* The value of ramp slot q at time t (NAN: no ramp in progress). */
static double ramp_value(ramp_state *p, double t)
{
    if (!p->active) {
        return NAN;
    }
    const double k = p->ramp_s > 0.0 ? fmin(1.0, (t - p->at_s) / p->ramp_s) : 1.0;
    p->active = k < 1.0;
    return p->from + (p->to - p->from) * k;
}

/* The events due at time t, then the ramps in progress: the inputs through the loop, the plant's
 * parameters into the plant, between its steps. 0, or the plant's refusal with err. */
static int apply_events(bench *b, char *err, size_t err_len)
{
    const loop_report *r = loop_last_report(b->lp);
    const scenario *s = b->run->scn;
    for (size_t i = 0; i < s->n_events; i++) {
        if (!b->applied[i] && s->events[i].at_s <= r->t_s + EPS_S) {
            b->applied[i] = true;
            start_event(b, &s->events[i], r);
        }
    }
    for (size_t q = SCN_QTY_PLANT; q < sizeof b->ramp / sizeof b->ramp[0]; q++) {
        const double v = ramp_value(&b->ramp[q], r->t_s);
        plant_diag pd;
        if (!isnan(v) && plant_set_param(b->run->rig->plant, (plant_param)(q - SCN_QTY_PLANT), v, &pd) < 0) {
            char why[256];
            plant_diag_format(&pd, why, sizeof why);
            snprintf(err, err_len, "at %g s: %s", r->t_s, why);
            return -EINVAL;
        }
    }
    const double wob = ramp_value(&b->ramp[SCN_QTY_WOB], r->t_s);
    loop_set_operating_point(b->lp, wob, ramp_value(&b->ramp[SCN_QTY_FRICTION_SCALE], r->t_s), NAN);
    return 0;
}

static bool finished(const bench *b)
{
    return sim_time(b) >= b->run->scn->duration_s - EPS_S;
}

static int run_period(bench *b, char *err, size_t err_len)
{
    const int rc = apply_events(b, err, err_len);
    if (rc < 0) {
        return rc;
    }
    const loop_report *r = loop_period(b->lp);
    (void)vrd_push_report(b->run->rec, r); /* capacity: tb_capacity */
    can_msg frames[FE_MAX_FRAMES];
    const size_t n = frontend_frames_due(&b->run->rig->fe, r, frames, FE_MAX_FRAMES);
    return send_frames(b, frames, n, true, err, err_len);
}

/* One received frame; a command that ends a period runs it. 0 or negative. */
static int handle_frame(bench *b, const can_msg *f, char *err, size_t err_len)
{
    trace_frame(b, f);
    if ((f->flags & CAN_MSG_ERR) != 0) {
        loop_bus_fault(b->lp);
        return 0;
    }
    fe_event ev;
    can_msg replies[FE_MAX_FRAMES];
    const size_t n = frontend_consume(&b->run->rig->fe, f, &ev, replies, FE_MAX_FRAMES);
    int rc = send_frames(b, replies, n, false, err, err_len);
    if (rc < 0) {
        return rc;
    }
    b->got_command |= ev.kind == FE_COMMAND;
    frontend_deliver(&ev, b->lp);
    if (clk_frame_ends_period(&b->clock, ev.ends_period) && !finished(b)) {
        rc = run_period(b, err, err_len);
    }
    return rc;
}

/* Between receives: the stop flag and the controller. */
static int still_going(const bench *b, char *err, size_t err_len)
{
    if (*b->run->stop != 0) {
        snprintf(err, err_len, "interrupted (signal %d)", (int)*b->run->stop);
        return -EINTR;
    }
    int status;
    if (b->run->controller_pid > 0 && tp_exited(b->run->controller_pid, &status)) {
        const bool sig = WIFSIGNALED(status);
        snprintf(err, err_len, "controller died during the run (%s %d)", sig ? "signal" : "exit status",
                 sig ? WTERMSIG(status) : WEXITSTATUS(status));
        b->run->controller_pid = 0;
        return -ECHILD;
    }
    return 0;
}

/* Both clocks: the start beacon until the first TD_CMD (lockstep: it runs the first period;
 * realtime: the clock starts after it), so a controller switched on late finds the run at time 0. */
static int await_command(bench *b, char *err, size_t err_len)
{
    while (!b->got_command && !finished(b)) {
        can_msg f;
        const int rc = can_socket_recv(&b->sock, &f, NULL, sb_wait_us(&b->beacon, now_ns(), RX_SLICE_NS / 1000));
        if (rc < 0) {
            snprintf(err, err_len, "receive on %s: %s", b->run->iface, strerror(-rc));
            return rc;
        }
        int st = still_going(b, err, err_len);
        if (st == 0 && rc == 1) {
            st = handle_frame(b, &f, err, err_len);
        }
        if (st == 0 && !b->got_command) {
            st = sb_tick(&b->beacon, &b->sock, now_ns());
            if (st < 0) {
                snprintf(err, err_len, "send on %s: %s", b->run->iface, strerror(-st));
            }
        }
        if (st < 0) {
            return st;
        }
    }
    return 0;
}

static int run_lockstep(bench *b, char *err, size_t err_len)
{
    int rc = await_command(b, err, err_len);
    int64_t last_rx = now_ns();
    while (rc == 0 && !finished(b)) {
        can_msg f;
        const int got = can_socket_recv(&b->sock, &f, NULL, RX_SLICE_NS / 1000);
        if (got < 0) {
            snprintf(err, err_len, "receive on %s: %s", b->run->iface, strerror(-got));
            return got;
        }
        rc = still_going(b, err, err_len);
        if (rc == 0 && got == 1) {
            last_rx = now_ns();
            rc = handle_frame(b, &f, err, err_len);
        } else if (rc == 0 && (double)(now_ns() - last_rx) * 1e-9 > b->run->stall_s) {
            snprintf(err, err_len, "no frame from the controller for %g s", b->run->stall_s);
            rc = -ETIMEDOUT;
        }
    }
    return rc;
}

static int run_realtime(bench *b, char *err, size_t err_len)
{
    const int rc0 = await_command(b, err, err_len);
    if (rc0 < 0) {
        return rc0;
    }
    clk_start(&b->clock);
    while (!finished(b)) {
        (void)clk_sleep(&b->clock); /* a signal cuts it short: the stop flag is looked at next */
        int rc = still_going(b, err, err_len);
        const clk_tick t = clk_wake(&b->clock);
        for (unsigned i = 0; i < MAX_RX_PER_DEADLINE && rc == 0; i++) {
            can_msg f;
            const int got = can_socket_recv(&b->sock, &f, NULL, 0);
            if (got <= 0) {
                break;
            }
            rc = handle_frame(b, &f, err, err_len);
        }
        loop_overruns(b->lp, t.missed);
        for (unsigned k = 0; k < t.periods && rc == 0 && !finished(b); k++) {
            rc = run_period(b, err, err_len);
        }
        loop_overruns(b->lp, clk_work_done(&b->clock));
        if (rc < 0) {
            return rc;
        }
    }
    return 0;
}

static int open_socket(bench *b, char *err, size_t err_len)
{
    const frontend *fe = &b->run->rig->fe;
    const bool lockstep = b->run->scn->clock == SCN_CLOCK_LOCKSTEP;
    const clk_config cc = {lockstep ? CLK_LOCKSTEP : CLK_REALTIME, CLK_OVERRUN_CATCH_UP,
                           (int64_t)llround(frontend_period_s(fe) * 1e9), MAX_CATCH_UP, false};
    (void)clk_init(&b->clock, &cc, clk_monotonic(), NULL); /* period checked by the rig */
    can_filter_rule rules[FE_MAX_FILTERS];
    can_socket_opts so = can_socket_default_opts();
    so.n_filters = frontend_filters(fe, rules, FE_MAX_FILTERS);
    so.filters = rules;
    so.set_filters = true;
    so.err_mask = CAN_ERR_MASK;
    const int rc = can_socket_open(&b->sock, b->run->iface, &so);
    if (rc < 0) {
        char why[160];
        snprintf(err, err_len, "--iface %s: %s", b->run->iface,
                 can_socket_open_why(rc, b->run->iface, why, sizeof why));
    }
    return rc;
}

int tb_run_scenario(tb_run *r, char *err, size_t err_len)
{
    static bench b;
    memset(&b, 0, sizeof b);
    b.run = r;
    b.lp = &r->rig->lp;
    b.rng = DROP_SEED;
    b.silence_from_s = b.silence_to_s = -1.0;
    int rc = open_socket(&b, err, err_len);
    if (rc < 0) {
        return rc;
    }
    const loop_report *r0 = loop_last_report(b.lp);
    (void)vrd_push_report(r->rec, r0);
    can_msg first[FE_MAX_FRAMES];
    const size_t n0 = frontend_frames_due(&r->rig->fe, r0, first, FE_MAX_FRAMES);
    sb_init(&b.beacon, first, n0, now_ns());
    rc = send_frames(&b, first, n0, false, err, err_len);
    if (rc == 0) {
        rc = r->scn->clock == SCN_CLOCK_LOCKSTEP ? run_lockstep(&b, err, err_len) : run_realtime(&b, err, err_len);
    }
    const loop_report *last = loop_stop(b.lp);
    can_msg frames[FE_MAX_FRAMES];
    const size_t n = frontend_final_frames(&r->rig->fe, last, frames, FE_MAX_FRAMES);
    if (rc == 0) {
        rc = send_frames(&b, frames, n, false, err, err_len);
    }
    can_socket_close(&b.sock);
    return rc;
}
