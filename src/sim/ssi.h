/*
 * ssi.h - stick-slip severity over a sliding window (NORCE Simulator4nDOF definition):
 *
 *     SSI = (w_max - w_min) / (2 w_mean)   over the last n = round(window / dt) bit speeds.
 *
 * 0 until the window is full. When the window mean is <= 0 (a bit held still for the whole
 * window, or turning backwards on average) the ratio has no meaning and ssi_value returns 0;
 * ssi_mean() lets the caller tell that case apart. Full stick-slip (speed from 0 to 2x the
 * mean) gives about 1.
 *
 * Memory is the caller's (no allocation at all): ssi_capacity() samples of double for the ring
 * and of size_t for each of the two monotonic deques (running max and min, O(1) amortised,
 * at most n work per push). Deterministic: the running sum is compensated (Neumaier).
 *
 * Errors: -EINVAL (window or dt not > 0 and finite, NULL buffers, capacity too small).
 */
#ifndef DRILLHIL_SSI_H
#define DRILLHIL_SSI_H

#include <stddef.h>
#include <stdint.h>

typedef struct ssi {
    size_t n;            /* window length in samples */
    uint64_t pushed;     /* samples seen */
    double *ring;        /* n values */
    size_t *qmax, *qmin; /* ring of n sample indices (mod n) */
    size_t max_head, max_len, min_head, min_len;
    double sum, comp; /* Neumaier sum of the window */
} ssi;

/** Samples of a window_s window at dt_s (0 if the arguments are not > 0 and finite). */
size_t ssi_capacity(double window_s, double dt_s);

/** Sets up s on caller memory with room for cap samples (cap >= ssi_capacity). 0 or -EINVAL. */
int ssi_init(ssi *s, double window_s, double dt_s, double *ring, size_t *qmax, size_t *qmin, size_t cap);

/** Empties the window. */
void ssi_reset(ssi *s);

/** Adds one bit speed [rad/s]. */
void ssi_push(ssi *s, double omega_bit);

/** SSI of the current window (0 while not full or when the mean is <= 0). */
double ssi_value(const ssi *s);

/** Mean bit speed of the window [rad/s] (of the samples so far while not full). */
double ssi_mean(const ssi *s);

/** 1 once the window holds n samples. */
int ssi_full(const ssi *s);

#endif
