/* clock.c - see clock.h. */
#include "sim/clock.h"

#include <errno.h>
#include <time.h>

#define NS_PER_S 1000000000LL

static int64_t mono_now(void *ctx)
{
    (void)ctx;
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * NS_PER_S + (int64_t)ts.tv_nsec;
}

static int mono_sleep_until(void *ctx, int64_t t_ns)
{
    (void)ctx;
    const struct timespec ts = {.tv_sec = (time_t)(t_ns / NS_PER_S), .tv_nsec = (long)(t_ns % NS_PER_S)};
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    return rc == 0 ? 0 : -rc;
}

clk_time clk_monotonic(void)
{
    return (clk_time){mono_now, mono_sleep_until, NULL};
}

int clk_init(clk_state *c, const clk_config *cfg, clk_time time, lat_histogram *latency)
{
    if (cfg->period_ns <= 0 || (unsigned)cfg->mode > (unsigned)CLK_SYNC ||
        (unsigned)cfg->overrun > (unsigned)CLK_OVERRUN_SKIP || time.now_ns == NULL || time.sleep_until_ns == NULL) {
        return -EINVAL;
    }
    *c = (clk_state){.cfg = *cfg, .time = time, .latency = latency};
    return 0;
}

void clk_start(clk_state *c)
{
    c->start_ns = c->time.now_ns(c->time.ctx);
    c->next_ns = c->cfg.first_at_start ? c->start_ns : c->start_ns + c->cfg.period_ns;
    c->rx_deadline_ns = c->start_ns;
}

int64_t clk_deadline(const clk_state *c)
{
    return c->next_ns;
}

int clk_sleep(clk_state *c)
{
    return c->time.sleep_until_ns(c->time.ctx, c->next_ns) == -EINTR ? -EINTR : 0;
}

static unsigned saturate_u32(uint64_t n)
{
    return (unsigned)(n > UINT32_MAX ? UINT32_MAX : n);
}

clk_tick clk_wake(clk_state *c)
{
    const int64_t period = c->cfg.period_ns;
    clk_tick t = {.now_ns = c->time.now_ns(c->time.ctx), .periods = 1};
    t.late_ns = t.now_ns - c->next_ns;
    if (c->latency != NULL) {
        lat_record(c->latency, t.late_ns);
    }
    uint64_t missed = 0;
    if (c->cfg.overrun == CLK_OVERRUN_CATCH_UP && t.late_ns > 0) {
        missed = (uint64_t)(t.late_ns / period);
    }
    t.missed = saturate_u32(missed);
    c->overruns += missed;
    if (t.late_ns > c->max_late_ns) {
        c->max_late_ns = t.late_ns;
    }
    if (missed > c->cfg.max_catch_up) {
        c->next_ns += (int64_t)(missed - c->cfg.max_catch_up) * period; /* counted, not run */
        c->skipped += missed - c->cfg.max_catch_up;
        missed = c->cfg.max_catch_up;
    }
    c->caught_up += missed;
    t.periods += (unsigned)missed;
    c->next_ns += (int64_t)t.periods * period;
    return t;
}

unsigned clk_work_done(clk_state *c)
{
    if (c->cfg.overrun != CLK_OVERRUN_SKIP) {
        return 0;
    }
    const int64_t after = c->time.now_ns(c->time.ctx);
    if (after <= c->next_ns) {
        return 0;
    }
    if (after - c->next_ns > c->max_late_ns) { /* a stall during the work is no late wake-up */
        c->max_late_ns = after - c->next_ns;
    }
    const int64_t missed = (after - c->next_ns) / c->cfg.period_ns + 1;
    c->overruns += (uint64_t)missed;
    c->skipped += (uint64_t)missed;
    c->next_ns += missed * c->cfg.period_ns;
    return saturate_u32((uint64_t)missed);
}

void clk_rx_begin(clk_state *c, int64_t wait_ns)
{
    c->rx_deadline_ns = c->time.now_ns(c->time.ctx) + wait_ns;
}

int64_t clk_rx_left_us(const clk_state *c)
{
    if (c->cfg.mode != CLK_LOCKSTEP && c->cfg.mode != CLK_SYNC) {
        return 0;
    }
    const int64_t left_us = (c->rx_deadline_ns - c->time.now_ns(c->time.ctx)) / 1000;
    return left_us > 0 ? left_us : 0;
}

bool clk_frame_ends_period(const clk_state *c, bool ends_period)
{
    return ends_period && (c->cfg.mode == CLK_LOCKSTEP || c->cfg.mode == CLK_SYNC);
}

bool clk_simulated(const clk_state *c)
{
    return c->cfg.mode == CLK_LOCKSTEP || c->cfg.mode == CLK_SYNC;
}
