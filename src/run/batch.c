/* batch.c - see batch.h. */
#include "run/batch.h"

#include "plant/hook.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "sim/drive.h"

int batch_axial(const sim_config *sc)
{
    return plant_model_has(sc->plant.model, PLANT_CAP_AXIAL);
}

int batch_hooked(const sim_config *sc)
{
    return batch_axial(sc) && plant_hook_on(&sc->plant);
}

uint64_t batch_steps(const sim_config *sc)
{
    return (uint64_t)llround(sc->duration_s / sc->dt_s) + 1u;
}

int batch_tally_init(batch_tally *t, batch_summary *sum, const sim_config *sc, char *msg, size_t msg_len)
{
    *t = (batch_tally){.sum = sum, .stuck_speed_rad_s = sc->stuck_speed_rad_s};
    stuck_meter_init(&t->stuck, sc->dt_s);
    sum->omega_top_max = sum->omega_bit_max = -INFINITY;
    sum->omega_top_min = sum->omega_bit_min = INFINITY;
    sum->ssi_max = NAN;
    const int rc = ssi_alloc(&t->window, sc->ssi_window_s, sc->dt_s);
    if (rc == -ERANGE) {
        snprintf(msg, msg_len, "sim.ssi_window = %g s is %.3g steps of sim.dt = %g s, at most %.3g", sc->ssi_window_s,
                 sc->ssi_window_s / sc->dt_s, sc->dt_s, SSI_MAX_SAMPLES);
    } else if (rc < 0) {
        snprintf(msg, msg_len, "out of memory for the SSI window (sim.ssi_window / sim.dt = %.3g steps)",
                 sc->ssi_window_s / sc->dt_s);
    }
    return rc;
}

void batch_tally_add(batch_tally *t, const plant_outputs *y)
{
    batch_summary *sum = t->sum;
    sum->omega_top_max = fmax(sum->omega_top_max, y->omega_top_rad_s);
    sum->omega_top_min = fmin(sum->omega_top_min, y->omega_top_rad_s);
    sum->omega_bit_max = fmax(sum->omega_bit_max, y->omega_bit_rad_s);
    sum->omega_bit_min = fmin(sum->omega_bit_min, y->omega_bit_rad_s);
    stuck_meter_push(&t->stuck, stuck_below(y->omega_bit_rad_s, t->stuck_speed_rad_s));
    t->steps++;
    ssi_push(&t->window, y->omega_bit_rad_s, y->omega_top_rad_s);
    sum->ssi_max = fmax(sum->ssi_max, ssi_value(&t->window)); /* fmax: a NaN (n/a) operand is ignored */
}

void batch_tally_finish(batch_tally *t, const plant *p)
{
    batch_summary *sum = t->sum;
    sum->steps = t->steps;
    sum->ssi_end = t->window.n > 0 ? ssi_value(&t->window) : (double)NAN; /* n = 0: never set up */
    sum->stuck_fraction = stuck_meter_fraction(&t->stuck);
    sum->stuck_time_max_s = stuck_meter_time_max(&t->stuck);
    if (p != NULL) {
        sum->energy = plant_energy_get(p);
        sum->cells = plant_size(p);
        sum->substeps = plant_substeps(p);
    }
    ssi_free(&t->window);
}

/* The run's steps: the plant turned by drive d, one step per row. What loop_period does for a batch
 * run (the internal drive's torque, the bit's weight and friction scale, the divergence check) and
 * no more: the loop's report, channels, watchdog and SSI, which nobody reads here, cost a third of
 * a seed2dof step. 0, -EDOM (the plant diverged, msg), or row()'s value. */
static int batch_steps_run(plant *p, drive *d, const sim_config *sc, batch_tally *tally, batch_row_fn row, void *ctx,
                           char *msg, size_t msg_len)
{
    plant_input u = PLANT_INPUT_INIT;
    u.wob_n = sc->wob_n;
    u.friction_scale = sc->friction_scale;
    const uint64_t steps = batch_steps(sc);
    for (uint64_t k = 0; k < steps; k++) {
        const plant_outputs *y = plant_outputs_get(p);
        drive_apply(d, y->t_s, y->omega_top_rad_s, sc->dt_s, &u);
        (void)plant_step(p, &u, sc->dt_s); /* dt fixed at creation: cannot fail */
        y = plant_outputs_get(p);
        plant_fault f;
        if (plant_outputs_check(y, &f) != 0) {
            char what[160];
            snprintf(msg, msg_len, "the plant diverged at step %llu of %llu: %s", (unsigned long long)k + 1u,
                     (unsigned long long)steps, plant_fault_format(&f, what, sizeof what));
            return -EDOM;
        }
        batch_tally_add(tally, y);
        int rc;
        if (row && (rc = row(ctx, y, k, steps)) != 0) {
            return rc;
        }
    }
    return 0;
}

int batch_run(const sim_config *sc, batch_row_fn row, void *ctx, batch_summary *sum, char *msg, size_t msg_len)
{
    int rc = sim_config_check(NULL, sc, msg, msg_len);
    if (rc < 0) {
        return rc;
    }
    plant *p;
    plant_diag pd;
    rc = plant_create(&sc->plant, sc->dt_s, &p, &pd);
    if (rc < 0) {
        plant_diag_format(&pd, msg, msg_len);
        return rc;
    }
    batch_tally tally;
    if ((rc = batch_tally_init(&tally, sum, sc, msg, msg_len)) < 0) {
        plant_free(p);
        return rc;
    }
    drive d;
    (void)drive_init(&d, &sc->drive); /* checked by sim_config_check */
    if (!(sc->wob_n >= 0.0) || !isfinite(sc->wob_n) || !(sc->friction_scale >= 0.0) || !isfinite(sc->friction_scale)) {
        snprintf(msg, msg_len, "bit.wob = %g N and bit.friction_scale = %g must be finite and >= 0", sc->wob_n,
                 sc->friction_scale);
        rc = -EINVAL;
    } else {
        plant_reset(p); /* as the loop's start did */
        rc = batch_steps_run(p, &d, sc, &tally, row, ctx, msg, msg_len);
    }
    batch_tally_finish(&tally, p);
    plant_free(p);
    return rc;
}
