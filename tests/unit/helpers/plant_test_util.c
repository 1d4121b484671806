/* plant_test_util.c - see plant_test_util.h. */
#include "tests/unit/helpers/plant_test_util.h"

#include <math.h>
#include <stdlib.h>

#include "run/batch.h"

sim_config ptu_preset(const char *name)
{
    sim_config sc;
    if (preset_apply(name, &sc) < 0) {
        abort();
    }
    return sc;
}

double ptu_batch_residual(const sim_config *sc, plant_energy *e)
{
    batch_summary s;
    char msg[256];
    if (batch_run(sc, NULL, NULL, &s, msg, sizeof msg) != 0) {
        abort();
    }
    *e = s.energy;
    return fabs(e->work_in_j - e->dissipated_j - e->stored_j - e->numerical_j) / e->work_in_j;
}

static double dft_mag(const double *x, size_t n, double dt_s, double f)
{
    double re = 0.0, im = 0.0;
    for (size_t i = 0; i < n; i++) {
        const double w = 0.5 - 0.5 * cos(2.0 * M_PI * (double)i / (double)(n - 1));
        const double ph = 2.0 * M_PI * f * (double)i * dt_s;
        re += w * x[i] * cos(ph);
        im -= w * x[i] * sin(ph);
    }
    return sqrt(re * re + im * im);
}

double ptu_peak_hz(const double *x, size_t n, double dt_s, double f_lo, double f_hi)
{
    enum { GRID = 400 };
    double best_f = f_lo, best = -1.0;
    const double step = (f_hi - f_lo) / GRID;
    for (int k = 0; k <= GRID; k++) {
        const double f = f_lo + step * k;
        const double m = dft_mag(x, n, dt_s, f);
        if (m > best) {
            best = m;
            best_f = f;
        }
    }
    double a = best_f - step, b = best_f + step;
    const double g = (sqrt(5.0) - 1.0) / 2.0;
    for (int it = 0; it < 60; it++) {
        const double c = b - g * (b - a), d = a + g * (b - a);
        if (dft_mag(x, n, dt_s, c) > dft_mag(x, n, dt_s, d)) {
            b = d;
        } else {
            a = c;
        }
    }
    return 0.5 * (a + b);
}

double ptu_beta(double ratio)
{
    double lo = 0.0, hi = M_PI / 2.0 - 1e-12;
    for (int i = 0; i < 200; i++) {
        const double mid = 0.5 * (lo + hi);
        if (mid * tan(mid) > ratio) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    return 0.5 * (lo + hi);
}
