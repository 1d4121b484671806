/* ssi.c - see ssi.h. */
#include "sim/ssi.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

size_t ssi_capacity(double window_s, double dt_s)
{
    if (!(window_s > 0.0) || !(dt_s > 0.0) || !isfinite(window_s) || !isfinite(dt_s)) {
        return 0;
    }
    const double n = floor(window_s / dt_s + 0.5);
    return n < 1.0 ? 1 : (n > SSI_MAX_SAMPLES ? 0 : (size_t)n);
}

int ssi_init(ssi *s, double window_s, double dt_s, double *ring, double *top, size_t *qmax, size_t *qmin, size_t cap)
{
    const size_t n = ssi_capacity(window_s, dt_s);
    if (!s || !ring || !top || !qmax || !qmin || n == 0 || cap < n) {
        return -EINVAL;
    }
    s->n = n;
    s->ring = ring;
    s->top = top;
    s->qmax = qmax;
    s->qmin = qmin;
    ssi_reset(s);
    return 0;
}

int ssi_alloc(ssi *s, double window_s, double dt_s)
{
    *s = (ssi){0};
    const size_t cap = ssi_capacity(window_s, dt_s);
    if (cap == 0) {
        return -ERANGE;
    }
    double *ring = calloc(cap, sizeof *ring), *top = calloc(cap, sizeof *top);
    size_t *qmax = calloc(cap, sizeof *qmax), *qmin = calloc(cap, sizeof *qmin);
    const int rc = ring != NULL && top != NULL && qmax != NULL && qmin != NULL
        ? ssi_init(s, window_s, dt_s, ring, top, qmax, qmin, cap)
        : -ENOMEM;
    if (rc < 0) {
        free(ring);
        free(top);
        free(qmax);
        free(qmin);
        *s = (ssi){0};
    }
    return rc;
}

void ssi_free(ssi *s)
{
    free(s->ring);
    free(s->top);
    free(s->qmax);
    free(s->qmin);
    *s = (ssi){0};
}

void ssi_reset(ssi *s)
{
    s->pushed = 0;
    s->slot = 0;
    s->max_head = s->max_len = s->min_head = s->min_len = 0;
    s->sum = s->comp = 0.0;
    s->top_sum = s->top_comp = 0.0;
}

static void sum_add(double *sum, double *comp, double v)
{
    const double t = *sum + v;
    *comp += fabs(*sum) >= fabs(v) ? (*sum - t) + v : (v - t) + *sum;
    *sum = t;
}

/* i mod n for i < 2 n: a ring index without a division per sample (head < n, len <= n). */
static size_t wrap(size_t i, size_t n)
{
    return i >= n ? i - n : i;
}

/* Monotonic deque of ring slots (oldest first): drops the dominated back entries. Inline: with
 * want_max a constant, each of the two calls of a push is its own loop without the choice. */
static inline void deque_push(const ssi *s, size_t *q, const size_t *head, size_t *len, size_t slot, int want_max)
{
    const double v = s->ring[slot];
    while (*len > 0) {
        const double back = s->ring[q[wrap(*head + *len - 1, s->n)]];
        if (want_max ? back > v : back < v) {
            break;
        }
        (*len)--;
    }
    q[wrap(*head + *len, s->n)] = slot;
    (*len)++;
}

void ssi_push(ssi *s, double omega_bit, double omega_top)
{
    const size_t slot = s->slot;
    if (s->pushed >= s->n) {
        sum_add(&s->sum, &s->comp, -s->ring[slot]);
        sum_add(&s->top_sum, &s->top_comp, -s->top[slot]);
    }
    /* the sample in this slot leaves the window: if it is a deque's front (the oldest), drop it */
    if (s->max_len > 0 && s->qmax[s->max_head] == slot) {
        s->max_head = wrap(s->max_head + 1, s->n);
        s->max_len--;
    }
    if (s->min_len > 0 && s->qmin[s->min_head] == slot) {
        s->min_head = wrap(s->min_head + 1, s->n);
        s->min_len--;
    }
    s->ring[slot] = omega_bit;
    s->top[slot] = omega_top;
    sum_add(&s->sum, &s->comp, omega_bit);
    sum_add(&s->top_sum, &s->top_comp, omega_top);
    deque_push(s, s->qmax, &s->max_head, &s->max_len, slot, 1);
    deque_push(s, s->qmin, &s->min_head, &s->min_len, slot, 0);
    s->slot = wrap(slot + 1, s->n);
    s->pushed++;
}

int ssi_full(const ssi *s)
{
    return s->pushed >= s->n;
}

double ssi_mean(const ssi *s)
{
    const uint64_t k = s->pushed < s->n ? s->pushed : s->n;
    return k ? (s->sum + s->comp) / (double)k : 0.0;
}

double ssi_value(const ssi *s)
{
    if (!ssi_full(s)) {
        return NAN;
    }
    const double top_mean = fabs((s->top_sum + s->top_comp) / (double)s->n);
    if (!(top_mean >= SSI_TOP_MIN_RAD_S)) { /* the string is not rotated: nothing to measure */
        return NAN;
    }
    const double mean = ssi_mean(s);
    const double wmax = s->ring[s->qmax[s->max_head]];
    const double wmin = s->ring[s->qmin[s->min_head]];
    if (!(mean >= SSI_MEAN_MIN_RAD_S)) { /* the bit did not turn while the top did */
        return fmax(SSI_SEVERE, (wmax - wmin) / (2.0 * top_mean));
    }
    return (wmax - wmin) / (2.0 * mean);
}
