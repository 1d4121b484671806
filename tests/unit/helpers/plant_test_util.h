/* plant_test_util.h - shared helpers of the plant unit tests. */
#ifndef DRILLHIL_PLANT_TEST_UTIL_H
#define DRILLHIL_PLANT_TEST_UTIL_H

#include <stddef.h>

#include "config/preset.h"
#include "plant/plant.h"

/* sim_config of a preset, with the test failing if the name is unknown. */
sim_config ptu_preset(const char *name);

/* Runs sc as batch_run does (aborting the test when it fails) into *e; returns the energy balance's
 * residual |work in - dissipated - stored - numerical| / work in. */
double ptu_batch_residual(const sim_config *sc, plant_energy *e);

/* Frequency [Hz] of the largest peak of |DFT(x)| (Hann window) between f_lo and f_hi,
 * x sampled every dt_s; refined by golden-section search. */
double ptu_peak_hz(const double *x, size_t n, double dt_s, double f_lo, double f_hi);

/* Root of beta tan(beta) = ratio in (0, pi/2) by bisection. */
double ptu_beta(double ratio);

#endif
