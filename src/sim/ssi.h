/*
 * ssi.h - stick-slip severity over a sliding window (NORCE Simulator4nDOF definition):
 *
 *     SSI = (w_max - w_min) / (2 w_mean)   over the last n = round(window / dt) bit speeds,
 *
 * gated as Simulator4nDOF gates it, on the top drive: the SSI is not available (NaN, "n/a" in
 * every report) while the window is not full, and while the top drive's mean speed over the
 * window is below SSI_TOP_MIN_RAD_S (a string that is not rotated has no stick-slip to measure:
 * the ratio of a bit creeping at 0.3 rpm read 115). Full stick-slip (speed from 0 to 2x the
 * mean) gives about 1. When the top drive turns but the bit's window mean is below
 * SSI_MEAN_MIN_RAD_S (a bit held still for the whole window while the string winds up, or one
 * turning backwards on average), the bit's mean cannot normalise: the range is normalised by the
 * top drive's mean instead, (max - min) / (2 |top mean|), and the value is at least SSI_SEVERE,
 * so that a stuck bit reads as severe stick-slip, never as smooth drilling, and never explodes.
 * ssi_mean() lets the caller tell that case apart.
 *
 * Memory: ssi_capacity() samples of double for each of the two rings (bit and top speeds) and
 * of size_t for each of the two monotonic deques (running max and min, O(1) amortised, at most n
 * work per push), either the caller's (ssi_init: no allocation at all) or taken once by
 * ssi_alloc at set-up and released by ssi_free; nothing after set-up allocates. Deterministic:
 * the running sums are compensated (Neumaier).
 *
 * Errors: -EINVAL (window or dt not > 0 and finite, NULL buffers, capacity too small);
 * ssi_alloc: -ERANGE (a window of more than SSI_MAX_SAMPLES samples, or not > 0 and finite),
 * -ENOMEM.
 */
#ifndef DRILLHIL_SSI_H
#define DRILLHIL_SSI_H

#include <stddef.h>
#include <stdint.h>

/** Window mean below which the bit counts as not turning [rad/s] (0.0955 rpm). */
#define SSI_MEAN_MIN_RAD_S 0.01
/** The top drive's window mean below which the SSI is not available [rad/s] (4.8 rpm; NORCE's
 * Simulator4nDOF gates at a top-drive speed of 2 pi in its rpm: 6.3 rpm). */
#define SSI_TOP_MIN_RAD_S 0.5
/** The SSI of a bit that did not turn over the window: severe (twice full stick-slip). */
#define SSI_SEVERE 2.0

typedef struct ssi {
    size_t n;            /* window length in samples */
    uint64_t pushed;     /* samples seen */
    size_t slot;         /* the ring slot of the next sample (pushed mod n) */
    double *ring;        /* n bit speeds */
    double *top;         /* n top-drive speeds */
    size_t *qmax, *qmin; /* ring of n sample indices (mod n) */
    size_t max_head, max_len, min_head, min_len;
    double sum, comp;         /* Neumaier sum of the window's bit speeds */
    double top_sum, top_comp; /* and of its top-drive speeds */
} ssi;

/** The longest window, in samples. */
#define SSI_MAX_SAMPLES 1e9

/** Samples of a window_s window at dt_s (0 if the arguments are not > 0 and finite, or more than
 * SSI_MAX_SAMPLES). */
size_t ssi_capacity(double window_s, double dt_s);

/** Sets up s on caller memory with room for cap samples in each buffer (cap >= ssi_capacity).
 * 0 or -EINVAL. */
int ssi_init(ssi *s, double window_s, double dt_s, double *ring, double *top, size_t *qmax, size_t *qmin, size_t cap);

/**
 * As ssi_init on memory of its own for ssi_capacity(window_s, dt_s) samples. 0, -ERANGE (no
 * capacity: see ssi_capacity) or -ENOMEM. On error s owns nothing; ssi_free is safe on it.
 */
int ssi_alloc(ssi *s, double window_s, double dt_s);

/** Releases what ssi_alloc took and zeroes s; safe on a zeroed s or after a failed ssi_alloc. */
void ssi_free(ssi *s);

/** Empties the window. */
void ssi_reset(ssi *s);

/** Adds one sample: the bit's and the top drive's speed [rad/s]. */
void ssi_push(ssi *s, double omega_bit, double omega_top);

/** SSI of the current window; NaN (not available) while not full or while the top drive's mean is
 * below SSI_TOP_MIN_RAD_S; at least SSI_SEVERE when the bit did not turn. */
double ssi_value(const ssi *s);

/** Mean bit speed of the window [rad/s] (of the samples so far while not full). */
double ssi_mean(const ssi *s);

/** 1 once the window holds n samples. */
int ssi_full(const ssi *s);

#endif
