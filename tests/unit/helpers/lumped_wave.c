/* lumped_wave.c - see lumped_wave.h. */
#include "tests/unit/helpers/lumped_wave.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

#include "config/preset.h"
#include "tests/unit/helpers/plant_test_util.h"

int lw_run(plant_model model, int n_segments, int n_cells, double duration_s, lw_trace *t)
{
    sim_config sc;
    plant *p;
    const int rc_preset = preset_apply(model == PLANT_WAVE ? "field-wave" : "field-lumped", &sc);
    if (rc_preset < 0) {
        return rc_preset;
    }
    sc.plant.n_segments = n_segments;
    sc.plant.n_cells = n_cells;
    const int rc = plant_create(&sc.plant, LW_DT_S, &p, NULL);
    if (rc < 0) {
        return rc;
    }
    t->n = (size_t)lround(duration_s / LW_DT_S);
    t->omega_bit = malloc(t->n * sizeof(double));
    t->twist_rate = malloc(t->n * sizeof(double));
    if (!t->omega_bit || !t->twist_rate) {
        lw_free(t);
        plant_free(p);
        return -ENOMEM;
    }
    plant_input u = PLANT_INPUT_INIT;   /* WOB 0: no bit friction */
    const size_t pulse = (size_t)lround(LW_PULSE_S / LW_DT_S);
    for (size_t k = 0; k < t->n; k++) {
        u.torque_motor_nm = k < pulse ? LW_TORQUE_NM : 0.0;
        (void)plant_step(p, &u, LW_DT_S);
        const plant_outputs *y = plant_outputs_get(p);
        t->omega_bit[k] = y->omega_bit_rad_s;
        t->twist_rate[k] = y->omega_bit_rad_s - y->omega_top_rad_s;
    }
    plant_free(p);
    t->f1_hz = ptu_peak_hz(t->twist_rate, t->n, LW_DT_S, LW_F_LO_HZ, LW_F_HI_HZ);
    return 0;
}

double lw_rms_diff(const lw_trace *a, const lw_trace *b)
{
    const size_t n = a->n < b->n ? a->n : b->n;
    double s = 0.0;
    for (size_t k = 0; k < n; k++) {
        const double d = a->omega_bit[k] - b->omega_bit[k];
        s += d * d;
    }
    return sqrt(s / (double)n);
}

double lw_rms(const lw_trace *t)
{
    double s = 0.0;
    for (size_t k = 0; k < t->n; k++) {
        s += t->omega_bit[k] * t->omega_bit[k];
    }
    return sqrt(s / (double)t->n);
}

void lw_free(lw_trace *t)
{
    free(t->omega_bit);
    free(t->twist_rate);
    t->omega_bit = t->twist_rate = NULL;
}
