/*
 * decimate.c - per-column min/max decimation with doubling buckets (see decimate.h).
 */
#include "inspect/decimate.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#define START_WIDTH_NS 1000

int decim_init(decim_series *s, size_t columns, int64_t t0_ns, int64_t gap_ns)
{
    if (s == NULL || columns == 0) {
        return -EINVAL;
    }
    *s = (decim_series){
        .cap = 2u * columns, .t0_ns = t0_ns, .width_ns = START_WIDTH_NS, .gap_ns = gap_ns > 0 ? gap_ns : INT64_MAX};
    s->b = calloc(s->cap, sizeof *s->b);
    return s->b != NULL ? 0 : -ENOMEM;
}

void decim_free(decim_series *s)
{
    if (s != NULL) {
        free(s->b);
        s->b = NULL;
    }
}

static void merge_into(decim_bucket *dst, const decim_bucket *src)
{
    if (src->n == 0) {
        return;
    }
    if (dst->n == 0) {
        *dst = *src;
        return;
    }
    if (src->v_min < dst->v_min) {
        dst->v_min = src->v_min;
        dst->t_min_ns = src->t_min_ns;
    }
    if (src->v_max > dst->v_max) {
        dst->v_max = src->v_max;
        dst->t_max_ns = src->t_max_ns;
    }
    dst->n += src->n;
}

/* Double the bucket width: bucket i takes old buckets 2i and 2i + 1. */
static void halve(decim_series *s)
{
    for (size_t i = 0; i < s->cap / 2u; i++) {
        decim_bucket a = s->b[2u * i];
        merge_into(&a, &s->b[2u * i + 1u]);
        s->b[i] = a;
    }
    memset(&s->b[s->cap / 2u], 0, (s->cap - s->cap / 2u) * sizeof *s->b);
    s->width_ns *= 2;
}

int decim_add(decim_series *s, int64_t t_ns, double v)
{
    if (s == NULL || s->b == NULL) {
        return -EINVAL;
    }
    if (t_ns < s->t0_ns) {
        return -ERANGE;
    }
    const int64_t dt = t_ns - s->t0_ns;
    while (dt / s->width_ns >= (int64_t)s->cap) { /* at most 63 doublings in all */
        halve(s);
    }
    decim_bucket *b = &s->b[dt / s->width_ns];
    const bool gap = s->have_last && t_ns - s->last_ns > s->gap_ns;
    if (b->n == 0) {
        *b = (decim_bucket){.n = 1, .gap_before = gap, .t_min_ns = t_ns, .t_max_ns = t_ns, .v_min = v, .v_max = v};
    } else {
        const decim_bucket one = {.n = 1, .t_min_ns = t_ns, .t_max_ns = t_ns, .v_min = v, .v_max = v};
        merge_into(b, &one);
    }
    if (!s->have_last || t_ns > s->last_ns) {
        s->last_ns = t_ns;
    }
    s->have_last = true;
    s->samples++;
    return 0;
}

size_t decim_points(const decim_series *s, int64_t origin_ns, decim_emit_fn emit, void *ctx)
{
    size_t n = 0;
    for (size_t i = 0; s != NULL && s->b != NULL && i < s->cap; i++) {
        const decim_bucket *b = &s->b[i];
        if (b->n == 0) {
            continue;
        }
        const bool min_first = b->t_min_ns <= b->t_max_ns;
        const int64_t t1 = min_first ? b->t_min_ns : b->t_max_ns;
        const int64_t t2 = min_first ? b->t_max_ns : b->t_min_ns;
        emit(ctx, (double)(t1 - origin_ns) * 1e-9, min_first ? b->v_min : b->v_max, b->gap_before);
        n++;
        if (b->n > 1 && (t1 != t2 || b->v_min < b->v_max)) {
            emit(ctx, (double)(t2 - origin_ns) * 1e-9, min_first ? b->v_max : b->v_min, false);
            n++;
        }
    }
    return n;
}
