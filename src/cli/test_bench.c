/* test_bench.c - see test_bench.h. */
#include "cli/test_bench.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "canbus/can_socket.h"
#include "cli/test_proc.h"
#include "sim/bus_driver.h"
#include "sim/clock.h"
#include "sim/frontend.h"

#define EPS_S 1e-9
#define DROP_SEED 0x9E3779B97F4A7C15ull

typedef struct {
    bool active;
    double from, to, at_s, ramp_s;
} ramp_state;

/* A plant or friction fault's end: the value before it comes back. */
typedef struct {
    bool on;
    double at_s, value;
    size_t slot; /* ramp slot */
} restore_state;

typedef struct {
    tb_run *run;
    loop *lp;
    can_socket sock;
    bd_port bus; /* the socket's, tapped for the conditions (tap_recv, tap_send) */
    ramp_state ramp[SCN_QTY_PLANT + PLANT_PARAM_COUNT]; /* the inputs, then per plant parameter */
    restore_state restore[SCN_MAX_EVENTS];
    bus_fault faults;   /* the bus's (sim/bus_fault.h), applied by the bus driver */
    bus_driver *driver; /* the run's: the protocol's faults (a CANopen node's EMCY, reset) */
    char *msg;          /* the run's message buffer, for the hooks */
    size_t msg_len;
} bench;

size_t tb_capacity(double duration_s, double period_s)
{
    return (size_t)ceil(duration_s / period_s) + BD_MAX_CATCH_UP + 2u;
}

/* The ramp slot of a set event: its input, or SCN_QTY_PLANT + its plant parameter. */
static size_t ramp_slot(const scn_event *e)
{
    return e->qty == SCN_QTY_PLANT ? (size_t)SCN_QTY_PLANT + (size_t)e->param : (size_t)e->qty;
}

/* from_s: when the event took effect (its at, or the firing of its condition). */
static void start_set(bench *b, const scn_event *e, const loop_report *r, double from_s)
{
    double from = e->qty == SCN_QTY_WOB ? r->wob_n : r->friction_scale;
    if (e->qty == SCN_QTY_PLANT) {
        (void)plant_get_param(b->run->rig->plant, e->param, &from); /* a double: scn_resolve */
    }
    b->ramp[ramp_slot(e)] = (ramp_state){true, from, e->value, from_s, e->ramp_s};
}

/* A fault of the catalogue (run/fault_spec.h) from from_s (when the event took effect): on the
 * bus, or a parameter or the bit's friction moved (ramped where the event says) and, after its
 * `for`, put back. 0 or -EINVAL with msg. */
static int start_fault(bench *b, size_t i, const scn_event *e, const loop_report *r, double from_s)
{
    const fs_action a = fs_action_of(&e->fault);
    if (a.target == FS_ON_PROTOCOL) {
        const int rc = bd_protocol_fault(b->driver, &a.node);
        if (rc < 0) {
            snprintf(b->msg, b->msg_len, "[event.%s] at %g s: %s: %s", e->name, from_s, fs_kind_name(e->fault.kind),
                     rc == -ENOTSUP ? "the bus protocol has no such fault" : strerror(-rc));
        }
        return rc;
    }
    if (a.target == FS_ON_BUS) {
        const int rc = bf_start(&b->faults, &a.bus, from_s);
        if (rc < 0) {
            snprintf(b->msg, b->msg_len, "[event.%s] at %g s: %s = %g: %s", e->name, from_s,
                     fs_kind_name(e->fault.kind), e->fault.arg,
                     rc == -ERANGE ? "a delay is 1 to 50 periods" : "refused by the bus fault module");
            return -EINVAL;
        }
        return 0;
    }
    double before = r->friction_scale;
    size_t slot = SCN_QTY_FRICTION_SCALE;
    double to = before * a.value;
    if (a.target == FS_ON_PLANT) {
        slot = (size_t)SCN_QTY_PLANT + (size_t)a.param;
        (void)plant_get_param(b->run->rig->plant, a.param, &before); /* a double: fault_spec.h */
        to = a.value;
    }
    const double from = a.from_load && !(before < HUGE_VAL) ? fabs(r->torque_motor_nm) : before;
    b->ramp[slot] = (ramp_state){true, from, to, from_s, e->ramp_s};
    if (a.for_s < HUGE_VAL) {
        b->restore[i] = (restore_state){true, from_s + a.for_s, before, slot};
    }
    return 0;
}

/* from_s: when the event took effect (its at, or the firing of its condition). */
static int start_event(bench *b, size_t i, const scn_event *e, const loop_report *r, double from_s)
{
    const bf_request bus[] = {{BF_SILENCE, e->value, e->value, CAN_SOCKET_STATE_UNKNOWN},
                              {BF_DROP, e->value, e->fault.for_s, CAN_SOCKET_STATE_UNKNOWN},
                              {BF_CORRUPT, e->value, HUGE_VAL, CAN_SOCKET_STATE_UNKNOWN}};
    switch (e->action) {
    case SCN_ACT_SET:
        start_set(b, e, r, from_s);
        break;
    case SCN_ACT_SETPOINT:
        loop_set_operating_point(b->lp, NAN, NAN, e->value);
        break;
    case SCN_ACT_SILENCE:
    case SCN_ACT_DROP:
    case SCN_ACT_CORRUPT: /* a fault event ends the drops of the one before */
        (void)bf_start(&b->faults, &bus[e->action - SCN_ACT_SILENCE], from_s); /* in range: scn_load */
        break;
    case SCN_ACT_FAULT:
        return start_fault(b, i, e, r, from_s);
    case SCN_ACT_NONE:
        break;
    }
    return 0;
}

/* The ends of the faults due at t: each slot back to its value, a step. */
static void restore_due(bench *b, double t)
{
    for (size_t i = 0; i < SCN_MAX_EVENTS; i++) {
        restore_state *p = &b->restore[i];
        if (p->on && p->at_s <= t + EPS_S) {
            p->on = false;
            b->ramp[p->slot] = (ramp_state){true, p->value, p->value, p->at_s, 0.0};
        }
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
    if (!p->active && !isfinite(p->to - p->from)) {
        return p->to; /* a limit back to none (inf) */
    }
    return p->from + (p->to - p->from) * k;
}

/* The events due at time t (their triggers: run/trigger.h), then the ramps in progress: the inputs through the loop,
 * the plant's parameters into the plant, between its steps. 0, or the plant's refusal with msg. */
static int apply_events(void *ctx)
{
    bench *b = ctx;
    const loop_report *r = loop_last_report(b->lp);
    const scenario *s = b->run->scn;
    restore_due(b, r->t_s);
    trg_step(b->run->trig, r);
    for (size_t i = 0; i < s->n_events; i++) {
        if (trg_due(b->run->trig, i)) {
            const double at = s->events[i].at_s;
            const int rc = start_event(b, i, &s->events[i], r, isfinite(at) ? at : r->t_s);
            if (rc < 0) {
                return rc;
            }
        }
    }
    for (size_t q = SCN_QTY_PLANT; q < sizeof b->ramp / sizeof b->ramp[0]; q++) {
        const double v = ramp_value(&b->ramp[q], r->t_s);
        plant_diag pd;
        if (!isnan(v) && plant_set_param(b->run->rig->plant, (plant_param)(q - SCN_QTY_PLANT), v, &pd) < 0) {
            char why[256];
            plant_diag_format(&pd, why, sizeof why);
            snprintf(b->msg, b->msg_len, "at %g s: %s", r->t_s, why);
            return -EINVAL;
        }
    }
    const double wob = ramp_value(&b->ramp[SCN_QTY_WOB], r->t_s);
    loop_set_operating_point(b->lp, wob, ramp_value(&b->ramp[SCN_QTY_FRICTION_SCALE], r->t_s), NAN);
    return 0;
}

static void record(void *ctx, const loop_report *r)
{
    const bench *b = ctx;
    (void)vrd_push_report(b->run->rec, r); /* capacity: tb_capacity */
}

/* Between receives: the controller. */
static int controller_alive(void *ctx)
{
    bench *b = ctx;
    int status;
    if (b->run->controller_pid > 0 && tp_exited(b->run->controller_pid, &status)) {
        const bool sig = WIFSIGNALED(status);
        snprintf(b->msg, b->msg_len, "controller died during the run (%s %d)", sig ? "signal" : "exit status",
                 sig ? WTERMSIG(status) : WEXITSTATUS(status));
        b->run->controller_reaped = true;
        return -ECHILD;
    }
    return 0;
}

/* The socket's frames, both ways, seen by the conditions as they pass. */
static int tap_recv(void *ctx, can_msg *f, bd_rx_info *info, int64_t timeout_us)
{
    bench *b = ctx;
    const int rc = b->bus.recv(b->bus.ctx, f, info, timeout_us);
    if (rc == 1) {
        trg_frame(b->run->trig, f);
    }
    return rc;
}

static int tap_send(void *ctx, const can_msg *f, int64_t wait_us)
{
    bench *b = ctx;
    const int rc = b->bus.send(b->bus.ctx, f, wait_us);
    if (rc == 0) {
        trg_frame(b->run->trig, f);
    }
    return rc;
}

/* The clock of the scenario, with the [loop] overrun policy, and the socket. */
static int open_bus(bench *b, clk_state *clock, char *msg, size_t msg_len)
{
    const frontend *fe = &b->run->rig->fe;
    const bool lockstep = b->run->scn->clock == SCN_CLOCK_LOCKSTEP;
    const clk_mode step = b->run->scn->protocol == SCN_PROTOCOL_CIA402 ? CLK_SYNC : CLK_LOCKSTEP;
    (void)bd_clock_init(clock, lockstep ? step : CLK_REALTIME, b->run->overrun, fe,
                        NULL); /* period checked by the rig */
    const int rc = bd_port_socket_open(&b->sock, b->run->iface, fe, true, 0);
    if (rc < 0) {
        char why[160];
        snprintf(msg, msg_len, "--iface %s: %s", b->run->iface,
                 can_socket_open_why(rc, b->run->iface, why, sizeof why));
    }
    return rc;
}

/* Why the driver ended the run, as the scenario's error; 0 when it reached its duration. */
static int outcome(const tb_run *r, const bus_driver *d, int rc, char *msg, size_t msg_len)
{
    if (rc < 0 && d->fail.what == BD_FAIL_HOOK) {
        return rc; /* the hook wrote msg */
    }
    if (rc < 0 && d->fail.what == BD_FAIL_TRACE) {
        snprintf(msg, msg_len, "trace: write failed: %s", strerror(-rc));
        return rc;
    }
    if (rc < 0) {
        snprintf(msg, msg_len, "%s on %s: %s", bd_fail_name(d->fail.what), r->iface, strerror(-rc));
        return rc;
    }
    switch (d->end) {
    case BD_END_STOP:
        snprintf(msg, msg_len, "interrupted (signal %d)", (int)*r->stop);
        return -EINTR;
    case BD_END_IDLE:
        snprintf(msg, msg_len, "no accepted command from the controller for %g s", r->stall_s);
        return -ETIMEDOUT;
    case BD_END_WALL:
        snprintf(msg, msg_len, "wall-clock limit of %g s reached at simulated time %g s", r->wall_limit_s,
                 loop_last_report(&r->rig->lp)->t_s);
        return -ETIMEDOUT;
    case BD_END_PLANT_FAULT: {
        uint64_t period;
        char what[160];
        const plant_fault *pf = loop_plant_fault(&r->rig->lp, &period);
        snprintf(msg, msg_len, "the plant diverged in period %llu: %s", (unsigned long long)period,
                 pf != NULL ? plant_fault_format(pf, what, sizeof what) : "?");
        return -EDOM;
    }
    case BD_END_NONE:
    case BD_END_DURATION:
    case BD_END_SOURCE:
    case BD_END_FAILED:
        break;
    }
    return 0;
}

/* The messages the bus faults act on: on the catalog's bus TD_FB and BIT_STATE; on a CANopen bus
 * TPDO1 (the drive's feedback), the node's heartbeat and the RPDOs (fault_spec.h). */
static void fault_ids(bus_fault *f, const tb_run *r)
{
    const bf_config fc = rig_fault_config(r->rig, DROP_SEED);
    (void)bf_init(f, &fc); /* the period checked by the rig */
}

double tb_wall_limit_s(const scenario *s, double stall_s)
{
    return stall_s + (s->clock == SCN_CLOCK_LOCKSTEP ? TB_LOCKSTEP_SLOWDOWN : 2.0) * s->duration_s + TB_WALL_MARGIN_S;
}

/* The command's large state, on the heap (commands.h). */
typedef struct tb_scenario_state {
    bench b;
    bus_driver d;
} tb_scenario_state;

static int tb_run_scenario_body(tb_scenario_state *c, tb_run *r, char *msg, size_t msg_len)
{
    bench *const b = &c->b;
    bus_driver *const d = &c->d;
    clk_state clock;
    b->run = r;
    b->lp = &r->rig->lp;
    fault_ids(&b->faults, r);
    b->msg = msg;
    b->msg_len = msg_len;
    int rc = open_bus(b, &clock, msg, msg_len);
    if (rc < 0) {
        return rc;
    }
    b->bus = bd_port_socket(&b->sock);
    (void)vrd_push_report(r->rec, loop_last_report(b->lp));
    r->wall_limit_s = tb_wall_limit_s(r->scn, r->stall_s);
    const bd_setup s = {
        .lp = b->lp,
        .fe = &r->rig->fe,
        .clock = &clock,
        .bus = {.recv = tap_recv, .send = tap_send, .ctx = b},
        .hooks = {.before_period = apply_events, .after_period = record, .poll = controller_alive, .ctx = b},
        .trace = r->trace,
        .trace_iface = r->iface,
        /* both clocks: a controller switched on late finds the run at time 0; not a CANopen node,
         * whose repeated boot-up would be a reset to its master */
        .beacon = r->scn->protocol != SCN_PROTOCOL_CIA402,
        .duration_s = r->scn->duration_s,
        .wall_end_ns = clock.time.now_ns(clock.time.ctx) + (int64_t)llround(r->wall_limit_s * 1e9),
        .idle_limit_ns = (int64_t)llround(r->stall_s * 1e9),
        .stop = r->stop,
        .faults = &b->faults,
    };
    bd_init(d, &s);
    b->driver = d;
    rc = outcome(r, d, bd_run(d), msg, msg_len);
    r->counts = d->n;
    r->stall = clock;
    can_socket_close(&b->sock);
    return rc;
}

int tb_run_scenario(tb_run *r, char *msg, size_t msg_len)
{
    tb_scenario_state *c = calloc(1, sizeof *c);
    if (c == NULL) {
        snprintf(msg, msg_len, "out of memory");
        return -ENOMEM;
    }
    const int rc = tb_run_scenario_body(c, r, msg, msg_len);
    free(c);
    return rc;
}
