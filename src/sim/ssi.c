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

static inline void sum_add(double *sum, double *comp, double v)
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

/* One of the two monotonic deques of ring slots (oldest first), copied into locals for a push:
 * through the struct, each store to the queue or the ring would make the compiler reload the rest. */
typedef struct deque_view {
    size_t *q;
    size_t head, len;
} deque_view;

/* The deque's step for the sample v now in slot: the sample it overwrote leaves the window (if it
 * is still in the deque it is the front, the oldest), then the entries v dominates leave the back.
 * Inline: with want_max a constant, each of the two calls is its own loop without the choice. */
static inline void deque_push(deque_view *d, const double *ring, size_t n, size_t slot, double v, int want_max)
{
    if (d->len > 0 && d->q[d->head] == slot) {
        d->head = wrap(d->head + 1, n);
        d->len--;
    }
    size_t len = d->len;
    while (len > 0) {
        const double back = ring[d->q[wrap(d->head + len - 1, n)]];
        if (want_max ? back > v : back < v) {
            break;
        }
        len--;
    }
    d->q[wrap(d->head + len, n)] = slot;
    d->len = len + 1;
}

void ssi_push(ssi *s, double omega_bit, double omega_top)
{
    const size_t n = s->n, slot = s->slot;
    double sum = s->sum, comp = s->comp, top_sum = s->top_sum, top_comp = s->top_comp;
    if (s->pushed >= n) {
        sum_add(&sum, &comp, -s->ring[slot]);
        sum_add(&top_sum, &top_comp, -s->top[slot]);
    }
    s->ring[slot] = omega_bit;
    s->top[slot] = omega_top;
    sum_add(&sum, &comp, omega_bit);
    sum_add(&top_sum, &top_comp, omega_top);
    deque_view mx = {s->qmax, s->max_head, s->max_len}, mn = {s->qmin, s->min_head, s->min_len};
    deque_push(&mx, s->ring, n, slot, omega_bit, 1);
    deque_push(&mn, s->ring, n, slot, omega_bit, 0);
    s->max_head = mx.head;
    s->max_len = mx.len;
    s->min_head = mn.head;
    s->min_len = mn.len;
    s->sum = sum;
    s->comp = comp;
    s->top_sum = top_sum;
    s->top_comp = top_comp;
    s->slot = wrap(slot + 1, n);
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
