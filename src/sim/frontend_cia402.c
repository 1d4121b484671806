/* frontend_cia402.c - see frontend_cia402.h. */
#include "sim/frontend_cia402.h"

#include <errno.h>
#include <math.h>

#include <linux/can.h>

static size_t co_consume(void *state, const can_msg *frame, fe_event *ev, can_msg *replies, size_t max)
{
    fe_cia402 *st = state;
    *ev = (fe_event){.kind = FE_IGNORED, .cmd = {LOOP_MODE_COAST, 0.0, 0.0}, .verdict = E2E_OK};
    bool sync = false;
    const size_t n = co_node_rx(&st->node, frame, &sync, replies, max);
    if (sync) {
        ev->kind = FE_COMMAND;
        ev->ends_period = true;
        ev->valid = true;
        ev->cmd = co_node_command(&st->node, st->period_s);
        st->limited += st->node.drive.limited ? 1u : 0u;
    }
    return n;
}

static size_t co_frames_due(void *state, const loop_report *report, can_msg *out, size_t max)
{
    fe_cia402 *st = state;
    const bool first = !st->node.booted;
    size_t k = co_node_process(&st->node, report, out, max);
    if (st->sim_supervision && !first) { /* the supervision's period of simulated time */
        k += co_node_tick(&st->node, st->period_us, &out[k], max - k);
    }
    return k;
}

static size_t co_tick(void *state, int64_t now_ns, can_msg *out, size_t max, int64_t *next_ns)
{
    fe_cia402 *st = state;
    if (!st->wall_started) {
        st->wall_started = true;
        st->wall_ns = now_ns;
    }
    int64_t dt_us = now_ns > st->wall_ns ? (now_ns - st->wall_ns) / 1000 : 0;
    dt_us = dt_us > UINT32_MAX ? UINT32_MAX : dt_us;
    st->wall_ns += dt_us * 1000; /* the remainder counts next time */
    *next_ns = now_ns + 1000 * (int64_t)CO_NODE_TICK_US;
    return co_node_tick(&st->node, (uint32_t)dt_us, out, max);
}

static size_t co_final_frames(void *state, const loop_report *report, can_msg *out, size_t max)
{
    (void)state;
    (void)report;
    (void)out;
    (void)max;
    return 0;
}

static size_t co_filters(const void *state, can_filter_rule *out, size_t max)
{
    (void)state;
    if (max == 0) {
        return 0;
    }
    out[0] = (can_filter_rule){0, CAN_EFF_FLAG}; /* every standard frame */
    return 1;
}

static double co_period_s(const void *state)
{
    return ((const fe_cia402 *)state)->period_s;
}

static uint64_t co_saturated(const void *state)
{
    return ((const fe_cia402 *)state)->limited;
}

static int co_fault(void *state, const fe_fault *f, can_msg *out, size_t max)
{
    fe_cia402 *st = state;
    if (max == 0) {
        return 0;
    }
    switch (f->kind) {
    case FE_FAULT_EMCY:
        co_node_fault(&st->node, f->code, out);
        return 1;
    case FE_FAULT_RESET:
        return (int)co_node_reset(&st->node, out, max);
    }
    return -ENOTSUP;
}

/* The node's ops, its supervision ticked by the wall clock (tick) or by each period (no tick). */
#define CIA402_OPS(tick_op) \
    { \
        .name = "cia402", .consume = co_consume, .frames_due = co_frames_due, .final_frames = co_final_frames, \
        .tick = (tick_op), .filters = co_filters, .period_s = co_period_s, .saturated = co_saturated, \
        .fault = co_fault, \
    }
static const fe_ops cia402_ops = CIA402_OPS(co_tick);
static const fe_ops cia402_sim_ops = CIA402_OPS(NULL);

int frontend_cia402(frontend *fe, fe_cia402 *st, co_node_config cfg, double period_s, bool sim_supervision)
{
    const double us = round(period_s * 1e6);
    if (!(us >= 1.0 && us <= 4294967295.0) || fabs(us - period_s * 1e6) > 1e-6) {
        return -EINVAL;
    }
    cfg.cycle_us = (uint32_t)us;
    const int rc = co_node_init(&st->node, &cfg);
    if (rc < 0) {
        return rc;
    }
    st->period_s = period_s;
    st->period_us = cfg.cycle_us;
    st->limited = 0;
    st->wall_started = false;
    st->wall_ns = 0;
    st->sim_supervision = sim_supervision;
    *fe = (frontend){sim_supervision ? &cia402_sim_ops : &cia402_ops, st};
    return 0;
}
