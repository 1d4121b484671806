/*
 * batch.h - an offline run: a plant driven by an internal drive source (drive.h), the settings
 * of a sim_config, one callback per step. What `drillhil batch` and the validation tests use.
 *
 * The run makes batch_steps(sc) = round(duration / dt) + 1 steps (the seed's loop convention)
 * and calls row() with the outputs after each one; a non-zero return from row() stops the run
 * and is returned. Each step is what one period of the HIL loop (sim/loop.h) in free mode does
 * with the drive source of sc as its internal drive (drive_apply, the plant step under sc's weight
 * on bit and friction scale, the divergence check), stepped directly: the loop's report, channels
 * and watchdog, which a batch does not read, are not run (test_batch_loop.c: the same bits as
 * loop_period after every step). Allocation: the plant and the SSI window, at the start; freed at
 * the end.
 *
 * Errors: those of sim_config_check/plant_create (-EINVAL, -ERANGE, -ENOMEM) with msg, and
 * -EDOM when the plant's state diverges (loop_plant_fault: msg names the step, the quantity and
 * its value; the step's row is not passed to row()).
 */
#ifndef DRILLHIL_RUN_BATCH_H
#define DRILLHIL_RUN_BATCH_H

#include <stddef.h>
#include <stdint.h>

#include "config/preset.h"
#include "sim/ssi.h"
#include "sim/stuck.h"

typedef struct batch_summary {
    uint64_t steps;
    double omega_top_max, omega_top_min; /* rad/s */
    double omega_bit_max, omega_bit_min; /* rad/s */
    double ssi_end;                      /* SSI of the last window; NaN: not available (sim/ssi.h) */
    double ssi_max;                      /* largest SSI over the run; NaN: never available */
    double stuck_fraction;               /* share of steps with the bit stuck (sim/stuck.h) */
    double stuck_time_max_s;             /* the longest continuous time stuck [s] */
    plant_energy energy;                 /* at the end */
    int cells;                           /* plant_size */
    int substeps;                        /* plant_substeps */
} batch_summary;

/*
 * The running summary of a run, shared by batch_run and the trace replay (run/replay.h):
 * batch_tally_init allocates its SSI window (one sample per step), batch_tally_add takes the
 * outputs after each step, batch_tally_finish completes *sum and frees the window.
 */
typedef struct batch_tally {
    batch_summary *sum;
    ssi window;               /* ssi_alloc'ed; zeroed when not (or no longer) set up */
    double stuck_speed_rad_s; /* sim.stuck_speed */
    stuck_meter stuck;        /* one sample per step */
    uint64_t steps;
} batch_tally;

/** 0, or -ERANGE (sim.ssi_window too many sim.dt steps) / -ENOMEM with msg; *t is then safe to
 * pass to batch_tally_finish. */
int batch_tally_init(batch_tally *t, batch_summary *sum, const sim_config *sc, char *msg, size_t msg_len);
void batch_tally_add(batch_tally *t, const plant_outputs *y);
/** Fills the rest of *sum from t and p (p may be NULL after a failed set-up) and frees t. */
void batch_tally_finish(batch_tally *t, const plant *p);

typedef int (*batch_row_fn)(void *ctx, const plant_outputs *y, uint64_t step, uint64_t steps);

/** Nonzero for a model with an axial degree of freedom (rgd2dof, rgdwave): its depth and ROP
 * are outputs (plant_outputs), a batch CSV has their columns. */
int batch_axial(const sim_config *sc);

/** Nonzero when sc models a hook (an axial model with hook.mode = driller or speed): only then is
 * plant_outputs.hook_load_n a hook load (elsewhere 0, not a measurement), and only then does a
 * batch CSV have a hook_load_n column (docs/traces.md, "Units"). */
int batch_hooked(const sim_config *sc);

/** Number of steps of a run. */
uint64_t batch_steps(const sim_config *sc);

/** Runs sc; row may be NULL. 0, a negative error (msg filled), or row()'s non-zero value. */
int batch_run(const sim_config *sc, batch_row_fn row, void *ctx, batch_summary *sum, char *msg, size_t msg_len);

#endif
