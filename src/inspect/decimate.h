/*
 * decimate.h - one signal's samples reduced to what a plot can show: at most one min/max
 * pair per time bucket, the buckets no wider than a pixel column, so a spike of one sample
 * stays visible however long the trace. Single pass, constant memory (2 x columns buckets),
 * the time range need not be known in advance: buckets start 1 us wide and double (merging
 * neighbours) whenever a sample falls beyond the last one, so the final width is the
 * smallest power-of-two multiple of 1 us that fits the range into 2 x columns buckets,
 * i.e. between one half and one pixel column per bucket.
 *
 * Gaps: a sample more than gap_ns after its predecessor starts a new line (gap_before);
 * a gap shorter than the final bucket width cannot show and is dropped when buckets merge.
 *
 * Error codes: -EINVAL (NULL, 0 columns), -ENOMEM (init), -ERANGE (a sample before t0_ns:
 * not kept).
 */
#ifndef DRILLHIL_DECIMATE_H
#define DRILLHIL_DECIMATE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint32_t n; /* samples; 0 = empty */
    bool gap_before;
    int64_t t_min_ns, t_max_ns; /* times of the minimum and the maximum */
    double v_min, v_max;
} decim_bucket;

typedef struct {
    decim_bucket *b;
    size_t cap; /* 2 x columns */
    int64_t t0_ns, width_ns, gap_ns;
    int64_t last_ns; /* latest sample, for the gaps */
    bool have_last;
    uint64_t samples;
} decim_series;

/** Buckets for `columns` pixel columns from t0_ns; gap_ns <= 0: never break the line. 0,
 * -EINVAL, -ENOMEM. */
int decim_init(decim_series *s, size_t columns, int64_t t0_ns, int64_t gap_ns);

void decim_free(decim_series *s);

/** Add one sample. 0, -EINVAL, -ERANGE (before t0). Bounded time: one merge pass of the
 * buckets per doubling. */
int decim_add(decim_series *s, int64_t t_ns, double v);

/** One plotted point: time from the origin (s), value, and whether the line breaks before it. */
typedef void (*decim_emit_fn)(void *ctx, double t_s, double v, bool gap_before);

/** The points in time order, times from origin_ns: per bucket the min and the max in the order
 * they occurred (one point when they coincide). Returns the number of points. */
size_t decim_points(const decim_series *s, int64_t origin_ns, decim_emit_fn emit, void *ctx);

#endif
