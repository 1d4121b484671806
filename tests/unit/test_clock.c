/* Unit tests of the clock (src/sim/clock.h) on a fake time source: nothing sleeps. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "sim/clock.h"

#define MS 1000000LL

/* Fake time: sleep_until jumps to the deadline plus an injected oversleep; work advances by hand. */
typedef struct {
    int64_t now;
    int64_t oversleep; /* added to the next sleep only */
    int interrupt;     /* the next sleep returns -EINTR without moving time */
    int sleeps;
} fake_time;

static int64_t fake_now(void *ctx)
{
    return ((fake_time *)ctx)->now;
}

static int fake_sleep_until(void *ctx, int64_t t_ns)
{
    fake_time *f = ctx;
    f->sleeps++;
    if (f->interrupt) {
        f->interrupt = 0;
        return -EINTR;
    }
    if (t_ns > f->now) {
        f->now = t_ns;
    }
    f->now += f->oversleep;
    f->oversleep = 0;
    return 0;
}

static lat_histogram hist; /* large: keep it off the test's stack */

static clk_state make(fake_time *f, clk_mode mode, clk_overrun_policy policy, bool first_at_start)
{
    clk_state c;
    const clk_config cfg = {mode, policy, 10 * MS, 100, first_at_start};
    lat_init(&hist);
    assert_int_equal(clk_init(&c, &cfg, (clk_time){fake_now, fake_sleep_until, f}, &hist), 0);
    clk_start(&c);
    return c;
}

static void rejects_bad_config(void **state)
{
    (void)state;
    fake_time f = {0};
    clk_state c;
    const clk_time t = {fake_now, fake_sleep_until, &f};
    assert_int_equal(clk_init(&c, &(clk_config){CLK_REALTIME, CLK_OVERRUN_SKIP, 0, 1, false}, t, NULL), -EINVAL);
    assert_int_equal(clk_init(&c, &(clk_config){(clk_mode)9, CLK_OVERRUN_SKIP, MS, 1, false}, t, NULL), -EINVAL);
    assert_int_equal(
        clk_init(&c, &(clk_config){CLK_REALTIME, CLK_OVERRUN_SKIP, MS, 1, false}, (clk_time){fake_now, NULL, &f}, NULL),
        -EINVAL);
}

static void deadlines_are_absolute(void **state)
{
    (void)state;
    fake_time f = {.now = 1000 * MS};
    clk_state c = make(&f, CLK_REALTIME, CLK_OVERRUN_CATCH_UP, false);
    assert_int_equal(clk_deadline(&c), 1010 * MS);
    for (int i = 1; i <= 3; i++) {
        assert_int_equal(clk_sleep(&c), 0);
        f.now += 3 * MS; /* late wake-up: the grid does not drift with it */
        const clk_tick t = clk_wake(&c);
        assert_int_equal(t.late_ns, 3 * MS);
        assert_int_equal(t.periods, 1);
        assert_int_equal(t.missed, 0);
        assert_int_equal(clk_deadline(&c), (1010 + 10 * i) * MS);
    }
    assert_int_equal(hist.count, 3);
    assert_int_equal(lat_percentile_ns(&hist, 1.0), 3 * MS);
    assert_int_equal(c.overruns, 0);
}

static void first_deadline_at_start(void **state)
{
    (void)state;
    fake_time f = {.now = 50 * MS};
    clk_state c = make(&f, CLK_REALTIME, CLK_OVERRUN_SKIP, true);
    assert_int_equal(clk_deadline(&c), 50 * MS);
    assert_int_equal(c.start_ns, 50 * MS);
}

static void catch_up_runs_missed_periods(void **state)
{
    (void)state;
    fake_time f = {0};
    clk_state c = make(&f, CLK_REALTIME, CLK_OVERRUN_CATCH_UP, false);
    f.oversleep = 35 * MS; /* woke at 45 ms for the 10 ms deadline: 3 whole periods late */
    assert_int_equal(clk_sleep(&c), 0);
    const clk_tick t = clk_wake(&c);
    assert_int_equal(t.late_ns, 35 * MS);
    assert_int_equal(t.missed, 3);
    assert_int_equal(t.periods, 4);
    assert_int_equal(c.overruns, 3);
    assert_int_equal(clk_deadline(&c), 50 * MS); /* 10, 20, 30, 40 run; next 50 */
    assert_int_equal(clk_work_done(&c), 0);      /* no-op under catch-up */
    assert_int_equal(c.overruns, 3);
}

static void catch_up_is_bounded(void **state)
{
    (void)state;
    fake_time f = {0};
    clk_state c = make(&f, CLK_REALTIME, CLK_OVERRUN_CATCH_UP, false);
    f.oversleep = 2505 * MS; /* 250 periods late: 100 are run, 150 only counted */
    assert_int_equal(clk_sleep(&c), 0);
    const clk_tick t = clk_wake(&c);
    assert_int_equal(t.missed, 250);
    assert_int_equal(t.periods, 101);
    assert_int_equal(c.overruns, 250);
    assert_int_equal(c.caught_up, 100); /* the stall's accounting: 1 s of simulated time compressed, */
    assert_int_equal(c.skipped, 150);   /* 1.5 s lost */
    assert_int_equal(c.max_late_ns, 2505 * MS);
    assert_int_equal(clk_deadline(&c), 2520 * MS); /* back on the grid just after the wake-up */
}

static void skip_counts_and_resumes_on_the_grid(void **state)
{
    (void)state;
    fake_time f = {0};
    clk_state c = make(&f, CLK_REALTIME, CLK_OVERRUN_SKIP, true);
    assert_int_equal(clk_sleep(&c), 0);
    clk_tick t = clk_wake(&c);
    assert_int_equal(t.periods, 1);
    assert_int_equal(clk_deadline(&c), 10 * MS);
    f.now += 25 * MS; /* the work ran until 25 ms: the 10 and 20 ms deadlines passed */
    assert_int_equal(clk_work_done(&c), 2);
    assert_int_equal(c.overruns, 2);
    assert_int_equal(c.max_late_ns, 15 * MS); /* a stall during the work counts as one */
    assert_int_equal(clk_deadline(&c), 30 * MS);
    /* a long sleep is not run either: counted when the work is done */
    f.oversleep = 21 * MS;
    assert_int_equal(clk_sleep(&c), 0);
    t = clk_wake(&c);
    assert_int_equal(t.periods, 1);
    assert_int_equal(t.missed, 0);
    assert_int_equal(t.late_ns, 21 * MS);
    assert_int_equal(clk_work_done(&c), 2);
    assert_int_equal(c.overruns, 4);
    assert_int_equal(c.skipped, 4);
    assert_int_equal(c.caught_up, 0);
    assert_int_equal(c.max_late_ns, 21 * MS);
    assert_int_equal(clk_deadline(&c), 60 * MS);
}

static void skip_without_overrun_counts_nothing(void **state)
{
    (void)state;
    fake_time f = {0};
    clk_state c = make(&f, CLK_REALTIME, CLK_OVERRUN_SKIP, true);
    for (int i = 0; i < 5; i++) {
        assert_int_equal(clk_sleep(&c), 0);
        (void)clk_wake(&c);
        f.now += 9 * MS;
        assert_int_equal(clk_work_done(&c), 0);
    }
    assert_int_equal(c.overruns, 0);
    assert_int_equal(clk_deadline(&c), 50 * MS);
}

static void sleep_reports_a_signal(void **state)
{
    (void)state;
    fake_time f = {.interrupt = 1};
    clk_state c = make(&f, CLK_REALTIME, CLK_OVERRUN_CATCH_UP, false);
    assert_int_equal(clk_sleep(&c), -EINTR);
    assert_int_equal(f.now, 0);
    assert_int_equal(clk_sleep(&c), 0);
    assert_int_equal(f.now, 10 * MS);
}

static void lockstep_receive_waits_are_bounded(void **state)
{
    (void)state;
    fake_time f = {0};
    clk_state c = make(&f, CLK_LOCKSTEP, CLK_OVERRUN_CATCH_UP, false);
    clk_rx_begin(&c, 200 * MS);
    assert_int_equal(clk_rx_left_us(&c), 200000);
    f.now += 150 * MS;
    assert_int_equal(clk_rx_left_us(&c), 50000);
    f.now += 60 * MS;
    assert_int_equal(clk_rx_left_us(&c), 0);
    clk_state r = make(&f, CLK_REALTIME, CLK_OVERRUN_CATCH_UP, false);
    clk_rx_begin(&r, 200 * MS);
    assert_int_equal(clk_rx_left_us(&r), 0); /* realtime polls at its deadline */
}

static void frames_end_periods_in_lockstep_and_sync(void **state)
{
    (void)state;
    fake_time f = {0};
    const clk_mode modes[] = {CLK_LOCKSTEP, CLK_SYNC, CLK_REALTIME, CLK_FREE};
    const bool ends[] = {true, true, false, false};
    for (size_t i = 0; i < 4; i++) {
        clk_state c = make(&f, modes[i], CLK_OVERRUN_CATCH_UP, false);
        assert_int_equal(clk_frame_ends_period(&c, true), ends[i]);
        assert_false(clk_frame_ends_period(&c, false));
        assert_int_equal(clk_simulated(&c), modes[i] == CLK_LOCKSTEP || modes[i] == CLK_SYNC);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rejects_bad_config),
        cmocka_unit_test(deadlines_are_absolute),
        cmocka_unit_test(first_deadline_at_start),
        cmocka_unit_test(catch_up_runs_missed_periods),
        cmocka_unit_test(catch_up_is_bounded),
        cmocka_unit_test(skip_counts_and_resumes_on_the_grid),
        cmocka_unit_test(skip_without_overrun_counts_nothing),
        cmocka_unit_test(sleep_reports_a_signal),
        cmocka_unit_test(lockstep_receive_waits_are_bounded),
        cmocka_unit_test(frames_end_periods_in_lockstep_and_sync),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
