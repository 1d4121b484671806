/*
 * channel.h - an emulated signal channel: delay, noise, quantisation (prefix chan_).
 *
 * A real drive sees its measurements late, noisy and quantised, and its torque
 * command reaches the motor late. A channel applies the three, in that order, to
 * one value per command period. Noise is Gaussian from a seeded generator
 * (splitmix64 + Box-Muller), so a run is reproducible bit for bit from its seed.
 * State lives in the caller's struct; processing never allocates.
 */
#ifndef DRILLHIL_SIM_CHANNEL_H
#define DRILLHIL_SIM_CHANNEL_H

#include <stdbool.h>
#include <stdint.h>

#define CHAN_MAX_DELAY 64u /* periods */

typedef struct {
    double history[CHAN_MAX_DELAY + 1u];
    unsigned delay_periods;
    unsigned head;
    bool primed;
    double noise_std; /* standard deviation, in the value's unit */
    double quantum;   /* quantisation step, in the value's unit; 0 = none */
    uint64_t seed;
    uint64_t rng;
    bool has_spare; /* Box-Muller makes two normals at a time */
    double spare;
} chan_channel;

/**
 * Sets up a channel. delay_periods <= CHAN_MAX_DELAY; noise_std >= 0 and
 * quantum >= 0, both finite. Returns 0, or -EINVAL for a value out of range
 * (the channel is then left as a pass-through).
 */
int chan_init(chan_channel *ch, unsigned delay_periods, double noise_std, double quantum, uint64_t seed);

/** Back to the state chan_init left: empty history, generator at its seed. */
void chan_reset(chan_channel *ch);

/**
 * Feeds this period's true value and returns what the far end sees: the value
 * from delay_periods ago (the first value until the history fills), plus noise,
 * rounded to the nearest multiple of the quantum.
 */
double chan_process(chan_channel *ch, double value);

#endif
