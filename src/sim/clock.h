/*
 * clock.h - when a period ends, for every program that runs one (prefix clk_).
 *
 * `drillhil run` and drive-fw share this module: it keeps the deadline grid, waits
 * (clock_nanosleep TIMER_ABSTIME, bounded receive waits), measures how late each
 * wake-up was (sim/latency.h) and counts overruns. It neither receives nor sends:
 * the program does, asking the clock how long it may wait and what to run.
 *
 * Modes:
 *   CLK_LOCKSTEP  a frame that the front end says ends a period (TD_CMD for the DBC
 *                 I/O map, sim/frontend.h) advances one period, answered at once;
 *                 time is simulated only (trace stamps come from the loop), and a
 *                 receive waits at most the configured rx_wait_ns before the
 *                 program re-checks its stop condition;
 *   CLK_REALTIME  absolute deadlines every period_ns; frames received since the
 *                 last deadline are taken at the next one; overruns per policy;
 *   CLK_FREE      no waiting at all: one period after each poll of the bus;
 *   CLK_SYNC      a bus-synchronised front end (`drillhil run --protocol cia402
 *                 --clock sync`): each CANopen SYNC (the frame the front end says
 *                 ends a period) advances one period of 0x1006, answered at once;
 *                 as in lockstep, time is simulated only (trace stamps from the
 *                 loop, every node timer counted in periods), so runs reproduce.
 *
 * Overrun policy (realtime; one option, two rules, each the one a program had):
 *   CLK_OVERRUN_CATCH_UP  a late wake-up is measured at the deadline: each whole
 *                 period of lateness is counted and run at once, so that simulated
 *                 time keeps up with the wall clock; beyond max_catch_up periods
 *                 the rest is counted and skipped (drillhil's default).
 *   CLK_OVERRUN_SKIP  after a period's work, every deadline already passed is
 *                 counted and not run; the clock resumes on the grid (drive-fw's
 *                 default; cyclictest skips them too, but silently).
 * Either way a missed period is counted in overruns and in one of caught_up (run
 * late: simulated time compressed) or skipped (never run: simulated time lost), so a
 * program can say what a stall of its host cost (drillhil run's "stall" line).
 *
 * Time is injected: a clk_time supplies now() and sleep_until(), so the bookkeeping
 * is tested with a fake clock (tests/unit/test_clock.c). clk_monotonic() is the real
 * one (CLOCK_MONOTONIC). No function allocates; none waits longer than told.
 */
#ifndef DRILLHIL_SIM_CLOCK_H
#define DRILLHIL_SIM_CLOCK_H

#include <stdbool.h>
#include <stdint.h>

#include "sim/latency.h"

typedef enum { CLK_LOCKSTEP, CLK_REALTIME, CLK_FREE, CLK_SYNC } clk_mode;

/* Values are the index of the loop.overrun choices (src/config/hil.c). */
typedef enum { CLK_OVERRUN_CATCH_UP = 0, CLK_OVERRUN_SKIP = 1 } clk_overrun_policy;

/** The time source: now [ns] and an absolute sleep (0, or -EINTR when a signal cut it short). */
typedef struct {
    int64_t (*now_ns)(void *ctx);
    int (*sleep_until_ns)(void *ctx, int64_t t_ns);
    void *ctx;
} clk_time;

typedef struct {
    clk_mode mode;
    clk_overrun_policy overrun;
    int64_t period_ns;     /* > 0 */
    unsigned max_catch_up; /* CATCH_UP: most missed periods run at one wake-up */
    bool first_at_start;   /* the first deadline is the start (drive-fw) rather than one period later */
} clk_config;

typedef struct {
    clk_config cfg;
    clk_time time;
    lat_histogram *latency; /* NULL: wake-ups are not measured */
    int64_t start_ns;
    int64_t next_ns;        /* the deadline slept to next */
    int64_t rx_deadline_ns; /* end of the current bounded receive wait */
    uint64_t overruns;      /* periods missed, whichever the policy */
    uint64_t caught_up;     /* of them, run late at once (simulated time compressed) */
    uint64_t skipped;       /* of them, never run (simulated time lost behind the wall clock) */
    int64_t max_late_ns;    /* furthest behind a deadline (a wake-up; skip: also after the work) */
} clk_state;

/** What a wake-up at a deadline asks for. */
typedef struct {
    int64_t now_ns;   /* the time of the wake-up */
    int64_t late_ns;  /* now - deadline (recorded in the histogram) */
    unsigned periods; /* periods to run now: 1, plus those caught up */
    unsigned missed;  /* periods missed at this wake-up (counted in overruns) */
} clk_tick;

/** CLOCK_MONOTONIC and clock_nanosleep(TIMER_ABSTIME). */
clk_time clk_monotonic(void);

/** Sets c up; latency may be NULL. -EINVAL for a period <= 0 or an unknown mode/policy. */
int clk_init(clk_state *c, const clk_config *cfg, clk_time time, lat_histogram *latency);

/** Starts the grid at now: the first deadline is now (first_at_start) or now + period. */
void clk_start(clk_state *c);

/** The deadline the next clk_sleep waits for [ns]. */
int64_t clk_deadline(const clk_state *c);

/** Sleeps until the deadline; 0, or -EINTR (the caller checks its stop flag and sleeps again). */
int clk_sleep(clk_state *c);

/**
 * After the deadline: measures the wake-up, applies the catch-up rule and moves the
 * deadline on by every period it hands out (plus those skipped beyond the bound).
 */
clk_tick clk_wake(clk_state *c);

/**
 * After the work of a wake-up: the skip rule counts and skips the deadlines passed
 * meanwhile and returns how many (saturated at UINT32_MAX); catch-up returns 0.
 */
unsigned clk_work_done(clk_state *c);

/** Starts a bounded receive wait of wait_ns from now. */
void clk_rx_begin(clk_state *c, int64_t wait_ns);

/** What is left of the receive wait [us], 0 when it is over. Lockstep and sync only; 0 otherwise. */
int64_t clk_rx_left_us(const clk_state *c);

/** Whether a frame the front end says ends_period advances one period now (lockstep and sync). */
bool clk_frame_ends_period(const clk_state *c, bool ends_period);

/** Whether time is simulated only (lockstep, sync): stamps from the loop, sends may wait for the queue. */
bool clk_simulated(const clk_state *c);

#endif
