/*
 * latency.h - wake-up latency histogram for the realtime clock (prefix lat_).
 *
 * The realtime loop records, once per period, how late it woke up after its
 * absolute deadline (the cyclictest measure: now - deadline). The histogram is
 * a fixed-size struct the caller owns: recording is O(1), never allocates, and
 * can run inside the real-time path.
 *
 * Resolution: 1 us bins from 0 to 1 ms, 100 us bins from 1 ms to 100 ms, one
 * overflow bin beyond. Minimum and maximum are kept exactly; percentiles are
 * reported as the upper edge of the bin that holds them (so they never
 * understate the latency), clamped to the exact maximum.
 */
#ifndef DRILLHIL_SIM_LATENCY_H
#define DRILLHIL_SIM_LATENCY_H

#include <stdint.h>

#define LAT_FINE_BINS 1000u                             /* 1 us each: [0, 1 ms) */
#define LAT_COARSE_BINS 990u                            /* 100 us each: [1 ms, 100 ms) */
#define LAT_BINS (LAT_FINE_BINS + LAT_COARSE_BINS + 1u) /* + overflow */

typedef struct {
    uint64_t count;
    int64_t min_ns;
    int64_t max_ns;
    uint64_t bins[LAT_BINS];
} lat_histogram;

/** Empties the histogram. */
void lat_init(lat_histogram *h);

/** Records one wake-up latency [ns]; a negative value (early wake-up) counts as 0. */
void lat_record(lat_histogram *h, int64_t latency_ns);

/**
 * The p-quantile (0 <= p <= 1) [ns]: p = 0 gives the exact minimum, p = 1 the
 * exact maximum, others the upper edge of the bin holding the quantile.
 * Returns 0 for an empty histogram.
 */
int64_t lat_percentile_ns(const lat_histogram *h, double p);

#endif
