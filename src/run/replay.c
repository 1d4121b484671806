/* replay.c - see replay.h. */
#include "run/replay.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "canbus/can_log.h"
#include "run/rig.h"
#include "sim/bus_driver.h"
#include "sim/clock.h"

typedef struct {
    batch_tally *tally;
    batch_row_fn row;
    void *ctx;
    uint64_t step, steps;
    int row_rc; /* first non-zero return of row() */
} replay_rows;

static void on_step(void *ctx, const plant_outputs *y)
{
    replay_rows *r = ctx;
    batch_tally_add(r->tally, y);
    if (r->row != NULL && r->row_rc == 0) {
        r->row_rc = r->row(r->ctx, y, r->step, r->steps);
    }
    r->step++;
}

static int row_status(void *ctx)
{
    const replay_rows *r = ctx;
    return r->row_rc;
}

/* Feeds the log to the loop through the bus driver, on the lockstep clock, until it ends, the
 * duration is reached or row() objects; the frames the emulator would send are discarded. */
static int feed(bus_driver *d, FILE *fp, const char *name, const frontend *fe, loop *lp, double duration_s,
                replay_rows *rows, char *msg, size_t msg_len)
{
    bd_log_source src;
    clk_state clock;
    (void)bd_clock_init(&clock, CLK_LOCKSTEP, CLK_OVERRUN_CATCH_UP, fe, NULL); /* period checked by the rig */
    bd_setup s = {.lp = lp,
                  .fe = fe,
                  .clock = &clock,
                  .bus = bd_port_log(&src, fp),
                  .hooks = {.poll = row_status, .ctx = rows},
                  .duration_s = duration_s};
    bd_init(d, &s);
    const int rc = bd_run(d);
    if (rc < 0 && d->fail.what == BD_FAIL_RECV) {
        can_log_diag_format(&src.diag, name, msg, msg_len);
    }
    bd_port_close(&s.bus);
    return rows->row_rc != 0 ? rows->row_rc : rc;
}

/* Large (the loop, the driver's buffers): on the heap, neither on the stack nor in .bss. */
typedef struct replay_work {
    rig rig;
    bus_driver driver;
} replay_work;

int replay_run(const sim_config *sc, const hil_config *hc, const char *dbc_path, batch_row_fn row, void *ctx,
               batch_summary *sum, char *msg, size_t msg_len)
{
    replay_work *w = calloc(1, sizeof *w);
    if (w == NULL) {
        snprintf(msg, msg_len, "out of memory");
        return -ENOMEM;
    }
    rig *r = &w->rig;
    batch_tally tally;
    int rc = rig_open(r, sc, hc, dbc_path, msg, msg_len);
    if (rc < 0 || (rc = batch_tally_init(&tally, sum, sc, msg, msg_len)) < 0) {
        rig_close(r);
        free(w);
        return rc;
    }
    FILE *fp = fopen(sc->drive.trace, "r");
    if (fp == NULL) {
        rc = -errno;
        snprintf(msg, msg_len, "drive.trace = %s: %s", sc->drive.trace, strerror(errno));
    } else {
        replay_rows rows = {&tally, row, ctx, 0, batch_steps(sc), 0};
        loop_set_step_observer(&r->lp, on_step, &rows);
        rc = feed(&w->driver, fp, sc->drive.trace, &r->fe, &r->lp, sc->duration_s, &rows, msg, msg_len); /* closes fp */
    }
    batch_tally_finish(&tally, r->plant);
    rig_close(r);
    free(w);
    return rc;
}
