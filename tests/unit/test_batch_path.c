/* test_batch_path.c - the lean per-step path of a batch (issue 26 item 3) keeps its guarantees:
 *   - the SSI window's values, bit for bit, against a naive recomputation (the window rescanned,
 *     the compensated sums replayed) over several wraps of its ring, through the gate, the
 *     stuck-bit branch, ties and a reset;
 *   - friction_sgn's branch-free form gives the bits of the integer (v > 0) - (v < 0);
 *   - plant_outputs_check's one-sum fast case hides no fault: a NaN, an inf or a speed beyond the
 *     limit in any output is named, a sum that overflows with finite outputs is no fault;
 *   - batch_run still stops at the step where the state left the bound, with that step in its
 *     message, and passes no row of it (the expected step found by plain stepping). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plant/friction.h"
#include "run/batch.h"
#include "sim/drive.h"
#include "sim/ssi.h"
#include "tests/unit/helpers/plant_test_util.h"

enum { WIN = 7, CAP = 16, LEN = 400 };

/* Neumaier's step as ssi.h documents it. */
static void ref_add(double *sum, double *comp, double v)
{
    const double t = *sum + v;
    *comp += fabs(*sum) >= fabs(v) ? (*sum - t) + v : (v - t) + *sum;
    *sum = t;
}

/* The window of the last WIN samples kept in order, its extremes by a full scan. */
typedef struct ref_ssi {
    double bit[LEN], top[LEN];
    int n;
    double sum, comp, top_sum, top_comp;
} ref_ssi;

static void ref_push(ref_ssi *r, double w_bit, double w_top)
{
    if (r->n >= WIN) {
        ref_add(&r->sum, &r->comp, -r->bit[r->n - WIN]);
        ref_add(&r->top_sum, &r->top_comp, -r->top[r->n - WIN]);
    }
    r->bit[r->n] = w_bit;
    r->top[r->n] = w_top;
    ref_add(&r->sum, &r->comp, w_bit);
    ref_add(&r->top_sum, &r->top_comp, w_top);
    r->n++;
}

static double ref_value(const ref_ssi *r)
{
    if (r->n < WIN) {
        return NAN;
    }
    const double top_mean = fabs((r->top_sum + r->top_comp) / (double)WIN);
    if (!(top_mean >= SSI_TOP_MIN_RAD_S)) {
        return NAN;
    }
    double mx = -INFINITY, mn = INFINITY;
    for (int j = r->n - WIN; j < r->n; j++) {
        mx = r->bit[j] > mx ? r->bit[j] : mx;
        mn = r->bit[j] < mn ? r->bit[j] : mn;
    }
    const double mean = (r->sum + r->comp) / (double)WIN;
    if (!(mean >= SSI_MEAN_MIN_RAD_S)) {
        return fmax(SSI_SEVERE, (mx - mn) / (2.0 * top_mean));
    }
    return (mx - mn) / (2.0 * mean);
}

/* A bit speed in phases: stick-slip around 1 rad/s, plateaus (ties in the deques), a bit held at
 * zero (the stuck branch), one turning backwards; the top stops for a while (the gate). */
static void sample(int i, uint32_t *r, double *w_bit, double *w_top)
{
    *r = *r * 1664525u + 1013904223u;
    const double u = (double)(*r >> 8) / 16777216.0;
    const int phase = (i / 60) % 5;
    *w_bit = phase == 0 ? 2.0 * u : phase == 1 ? floor(4.0 * u) / 2.0 : phase == 2 ? 0.0 : phase == 3 ? -u : 1e-3 * u;
    *w_top = (i / 90) % 3 == 1 ? 0.1 * u : 1.0 + u;
}

static uint64_t bits_of(double v)
{
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

static void same_bits(double a, double b, int i)
{
    if (bits_of(a) != bits_of(b)) {
        fail_msg("sample %d: ssi %.17g, naive %.17g", i, a, b);
    }
}

static void test_ssi_against_naive_bits(void **state)
{
    (void)state;
    static double ring[CAP], top[CAP];
    static size_t qa[CAP], qb[CAP];
    static ref_ssi ref;
    ssi s;
    assert_int_equal(ssi_init(&s, 0.7, 0.1, ring, top, qa, qb, CAP), 0); /* n = 7 < CAP: slots wrap at n */
    uint32_t r = 2024u;
    int seen_gate = 0, seen_severe = 0, seen_ratio = 0;
    for (int run = 0; run < 2; run++) { /* the second after a reset mid-window */
        memset(&ref, 0, sizeof ref);
        for (int i = 0; i < (run ? 103 : LEN); i++) {
            double w_bit, w_top;
            sample(i, &r, &w_bit, &w_top);
            ssi_push(&s, w_bit, w_top);
            ref_push(&ref, w_bit, w_top);
            const double v = ssi_value(&s), want = ref_value(&ref);
            same_bits(v, want, i);
            same_bits(ssi_mean(&s), (ref.sum + ref.comp) / (double)(ref.n < WIN ? ref.n : WIN), i);
            seen_gate += ref.n >= WIN && isnan(want);
            seen_severe += want >= SSI_SEVERE;
            seen_ratio += want < SSI_SEVERE;
        }
        ssi_reset(&s);
        assert_false(ssi_full(&s));
    }
    assert_true(seen_gate > 0 && seen_severe > 0 && seen_ratio > 0); /* every branch was taken */
}

static void test_sgn_bits(void **state)
{
    (void)state;
    const double v[] = {1.0, -1.0, 0.0, -0.0, DBL_MIN, -DBL_MIN, DBL_TRUE_MIN, -DBL_TRUE_MIN, DBL_MAX,
                        -DBL_MAX, INFINITY, -INFINITY, NAN, -NAN, 0.3, -1e-300};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        const double want = (double)((v[i] > 0.0) - (v[i] < 0.0)), got = friction_sgn(v[i]);
        if (bits_of(want) != bits_of(got)) {
            fail_msg("friction_sgn(%g) = %g, want %g", v[i], got, want);
        }
    }
}

static plant_outputs sound_outputs(void)
{
    return (plant_outputs){.t_s = 1.0, .omega_top_rad_s = 5.0, .omega_bit_rad_s = -3.0, .torque_motor_nm = 1e3};
}

static void test_check_names_every_fault(void **state)
{
    (void)state;
    static const struct {
        const char *name;
        size_t offset;
    } q[] = {
        {"omega_top_rad_s", offsetof(plant_outputs, omega_top_rad_s)},
        {"omega_bit_rad_s", offsetof(plant_outputs, omega_bit_rad_s)},
        {"phi_top_rad", offsetof(plant_outputs, phi_top_rad)},
        {"phi_bit_rad", offsetof(plant_outputs, phi_bit_rad)},
        {"torque_motor_nm", offsetof(plant_outputs, torque_motor_nm)},
        {"torque_string_nm", offsetof(plant_outputs, torque_string_nm)},
        {"torque_bit_nm", offsetof(plant_outputs, torque_bit_nm)},
        {"wob_n", offsetof(plant_outputs, wob_n)},
        {"depth_m", offsetof(plant_outputs, depth_m)},
        {"rop_m_s", offsetof(plant_outputs, rop_m_s)},
        {"hook_load_n", offsetof(plant_outputs, hook_load_n)},
    };
    const double bad[] = {NAN, INFINITY, -INFINITY};
    plant_fault f;
    plant_outputs y = sound_outputs();
    assert_int_equal(plant_outputs_check(&y, &f), 0);
    for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) {
        for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
            y = sound_outputs();
            memcpy((char *)&y + q[i].offset, &bad[b], sizeof bad[b]);
            assert_int_equal(plant_outputs_check(&y, &f), -EDOM);
            assert_string_equal(f.quantity, q[i].name);
            assert_true(f.t_s == 1.0);
        }
    }
    y = sound_outputs();
    y.omega_bit_rad_s = -1.0001 * PLANT_OMEGA_LIMIT;
    assert_int_equal(plant_outputs_check(&y, &f), -EDOM);
    assert_string_equal(f.quantity, "omega_bit_rad_s");
    y = sound_outputs(); /* finite outputs whose sum overflows: no fault */
    y.torque_string_nm = DBL_MAX;
    y.torque_bit_nm = DBL_MAX;
    assert_int_equal(plant_outputs_check(&y, &f), 0);
}

static int count_rows(void *ctx, const plant_outputs *y, uint64_t k, uint64_t steps)
{
    (void)y;
    (void)steps;
    uint64_t *rows = ctx;
    assert_true(k == *rows); /* in order, none skipped */
    (*rows)++;
    return 0;
}

/* The first step whose outputs leave the bound, by plain stepping and an itemised scan. */
static uint64_t naive_divergence_step(const sim_config *sc)
{
    plant *p;
    assert_int_equal(plant_create(&sc->plant, sc->dt_s, &p, NULL), 0);
    drive d;
    assert_int_equal(drive_init(&d, &sc->drive), 0);
    plant_input u = PLANT_INPUT_INIT;
    u.wob_n = sc->wob_n;
    u.friction_scale = sc->friction_scale;
    uint64_t step = 0;
    for (uint64_t k = 0; k < batch_steps(sc) && step == 0; k++) {
        const plant_outputs *y = plant_outputs_get(p);
        drive_apply(&d, y->t_s, y->omega_top_rad_s, sc->dt_s, &u);
        assert_int_equal(plant_step(p, &u, sc->dt_s), 0);
        const double w[] = {y->omega_top_rad_s, y->omega_bit_rad_s};
        const double v[] = {y->phi_top_rad, y->phi_bit_rad, y->torque_motor_nm, y->torque_string_nm, y->torque_bit_nm};
        for (size_t i = 0; i < 2; i++) {
            step = !(fabs(w[i]) <= PLANT_OMEGA_LIMIT) ? k + 1u : step;
        }
        for (size_t i = 0; i < 5; i++) {
            step = !isfinite(v[i]) ? k + 1u : step;
        }
    }
    plant_free(p);
    return step;
}

static void test_divergence_keeps_its_step(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("seed-lab");
    sc.duration_s = 1.0;
    sc.drive.amplitude_nm = 1e5; /* leaves PLANT_OMEGA_LIMIT after some 0.2 s */
    const uint64_t want = naive_divergence_step(&sc);
    assert_true(want > 2u && want < batch_steps(&sc));
    uint64_t rows = 0;
    batch_summary s;
    char msg[256], expect[64];
    assert_int_equal(batch_run(&sc, count_rows, &rows, &s, msg, sizeof msg), -EDOM);
    snprintf(expect, sizeof expect, "at step %llu of %llu: omega_top_rad_s = ", (unsigned long long)want,
             (unsigned long long)batch_steps(&sc));
    if (strstr(msg, expect) == NULL) {
        fail_msg("\"%s\" does not say \"%s\"", msg, expect);
    }
    assert_true(rows == want - 1u); /* every row before the diverged step, not that one */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ssi_against_naive_bits),
        cmocka_unit_test(test_sgn_bits),
        cmocka_unit_test(test_check_names_every_fault),
        cmocka_unit_test(test_divergence_keeps_its_step),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
