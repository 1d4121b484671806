/* test_plant_transport.c - the wave's passes over the cells give, bit for bit, the state of the
 * scalar loops they replaced: the one pass of both transports and the damping source
 * (plant/transport.h; each transport in place in its own direction, then the source) for section
 * lengths below, at and across the pass's blocks, with and without decay, and the wall's Coulomb
 * row (plant_contact_coulomb.row, SIMD) against the per-cell law with libm's fmin and fmax,
 * signed zeros included; the energies agree to rounding. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "plant/friction.h"
#include "plant/plant_impl.h"
#include "plant/transport.h"

#define MAX_CELLS 10761 /* the 10 km string of docs/performance.md */

/* The reference: the scalar loops of the scheme as docs/model.md writes it. */
static double ref_down(double *v, int n, double lambda, double inflow)
{
    double jumps = 0.0;
    for (int i = n - 1; i > 0; i--) {
        const double dv = v[i - 1] - v[i];
        jumps += dv * dv;
        v[i] += lambda * dv;
    }
    const double dv = inflow - v[0];
    v[0] += lambda * dv;
    return jumps + dv * dv;
}

static double ref_up(double *v, int n, double lambda, double inflow)
{
    double jumps = 0.0;
    for (int i = 0; i < n - 1; i++) {
        const double dv = v[i + 1] - v[i];
        jumps += dv * dv;
        v[i] += lambda * dv;
    }
    const double dv = inflow - v[n - 1];
    v[n - 1] += lambda * dv;
    return jumps + dv * dv;
}

static double ref_damp(double *d, double *u, int n, double decay)
{
    double e = 0.0;
    for (int i = 0; i < n; i++) {
        const double delta = decay * 0.5 * (d[i] + u[i]);
        const double w = 0.5 * (d[i] + u[i]);
        d[i] -= delta;
        u[i] -= delta;
        e += 4.0 * delta * w - 2.0 * delta * delta;
    }
    return e;
}

/* A reproducible rough profile (a linear congruential sequence), so every jump differs. */
static void fill(double *d, double *u, int n, uint64_t seed)
{
    for (int i = 0; i < n; i++) {
        seed = seed * 6364136223846793005u + 1442695040888963407u;
        d[i] = (double)(seed >> 11) * 0x1p-53 - 0.5;
        seed = seed * 6364136223846793005u + 1442695040888963407u;
        u[i] = 3.0 * ((double)(seed >> 11) * 0x1p-53) - 1.0;
    }
}

static double d_ref[MAX_CELLS], u_ref[MAX_CELLS], d_new[MAX_CELLS], u_new[MAX_CELLS];

static void check_one(int n, double lambda, double decay)
{
    fill(d_ref, u_ref, n, (uint64_t)n * 7919u + 1u);
    memcpy(d_new, d_ref, (size_t)n * sizeof d_ref[0]);
    memcpy(u_new, u_ref, (size_t)n * sizeof u_ref[0]);
    const double d_in = 0.25, u_in = -0.75;
    for (int step = 0; step < 3; step++) {
        const double jumps = ref_down(d_ref, n, lambda, d_in) + ref_up(u_ref, n, lambda, u_in);
        const double num_ref = lambda * (1.0 - lambda) * jumps;
        const double removed_ref = decay > 0.0 ? ref_damp(d_ref, u_ref, n, decay) : 0.0;
        double removed = -1.0;
        const double num = plant_transport_damp_step(d_new, u_new, n, lambda, d_in, u_in, decay, &removed);
        if (memcmp(d_ref, d_new, (size_t)n * sizeof d_ref[0]) != 0 ||
            memcmp(u_ref, u_new, (size_t)n * sizeof u_ref[0]) != 0) {
            fail_msg("n=%d lambda=%g decay=%g step %d: the cells differ from the scalar loops", n, lambda, decay, step);
        }
        assert_true(fabs(num - num_ref) <= 1e-12 * fabs(num_ref));
        assert_true(fabs(removed - removed_ref) <= 1e-12 * fabs(removed_ref));
    }
}

static void test_same_bits(void **state)
{
    (void)state;
    static const int sizes[] = {1, 2, 3, 7, 8, 9, 511, 512, 513, 1023, 1025, 2500, MAX_CELLS};
    static const double lambdas[] = {1.0, 0.93};
    static const double decays[] = {0.0, 3e-4, 1.0};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        for (size_t l = 0; l < 2; l++) {
            for (size_t k = 0; k < 3; k++) {
                check_one(sizes[i], lambdas[l], decays[k]);
            }
        }
    }
}

/* The energies as transport.c defines their sum, written out: per block of 512 cells, cell k's
 * terms into lane k % 8 in order, the lanes added ((0+1)+(2+3))+((4+5)+(6+7)), the blocks in order. */
static double ref_lanes(const double *d_old, const double *u_old, int n, double lambda, double d_in, double u_in,
                        double decay, double *removed)
{
    double jumps_total = 0.0, removed_total = 0.0;
    for (int lo = 0; lo < n; lo += 512) {
        double j[8] = {0.0}, r[8] = {0.0};
        for (int k = 0; lo + k < n && k < 512; k++) {
            const int i = lo + k;
            const double od = i > 0 ? d_old[i - 1] : d_in, ou = i < n - 1 ? u_old[i + 1] : u_in;
            const double dd = od - d_old[i], du = ou - u_old[i];
            j[k % 8] += dd * dd + du * du;
            const double d = d_old[i] + lambda * dd, u = u_old[i] + lambda * du;
            const double delta = decay * 0.5 * (d + u), w = 0.5 * (d + u);
            if (decay > 0.0) {
                r[k % 8] += 4.0 * delta * w - 2.0 * delta * delta;
            }
        }
        jumps_total += ((j[0] + j[1]) + (j[2] + j[3])) + ((j[4] + j[5]) + (j[6] + j[7]));
        removed_total += ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    }
    *removed = removed_total;
    return lambda * (1.0 - lambda) * jumps_total;
}

static uint64_t bits_of(double v)
{
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

/* The energies' bits do not depend on the vector width of the clone this CPU runs (SSE2, AVX2 or
 * AVX-512F): they equal the fixed-lane sum above, which is defined without one. */
static void test_energy_bits_fixed(void **state)
{
    (void)state;
    static const int sizes[] = {1, 7, 8, 9, 511, 512, 513, 1025, MAX_CELLS};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        const int n = sizes[i];
        fill(d_ref, u_ref, n, (uint64_t)n + 99u);
        memcpy(d_new, d_ref, (size_t)n * sizeof d_ref[0]);
        memcpy(u_new, u_ref, (size_t)n * sizeof u_ref[0]);
        double removed_ref, removed;
        const double num_ref = ref_lanes(d_ref, u_ref, n, 0.93, 0.25, -0.75, 3e-4, &removed_ref);
        const double num = plant_transport_damp_step(d_new, u_new, n, 0.93, 0.25, -0.75, 3e-4, &removed);
        assert_true(bits_of(num) == bits_of(num_ref));
        assert_true(bits_of(removed) == bits_of(removed_ref));
    }
}

/* plant_transport_step is the pass without the source: the axial wave's cells as before. */
static void test_step_without_source(void **state)
{
    (void)state;
    const int n = 1030;
    fill(d_ref, u_ref, n, 42u);
    memcpy(d_new, d_ref, (size_t)n * sizeof d_ref[0]);
    memcpy(u_new, u_ref, (size_t)n * sizeof u_ref[0]);
    const double num_ref = 0.9 * 0.1 * (ref_down(d_ref, n, 0.9, 1.0) + ref_up(u_ref, n, 0.9, -1.0));
    const double num = plant_transport_step(d_new, u_new, n, 0.9, 1.0, -1.0);
    assert_memory_equal(d_ref, d_new, (size_t)n * sizeof d_ref[0]);
    assert_memory_equal(u_ref, u_new, (size_t)n * sizeof u_ref[0]);
    assert_true(fabs(num - num_ref) <= 1e-12 * num_ref);
}

/* The contact law as it was: one call per cell, libm's fmin and fmax. */
static double ref_coulomb_dw(double w, double dw_static, double dw_kinetic, double band)
{
    if (fabs(w) < band) {
        return fmax(-dw_static, fmin(dw_static, w));
    }
    return friction_sgn(w) * fmin(fabs(w), dw_kinetic);
}

/* One cell as wave.c rubbed it: the speed change off both invariants, the energy removed. */
static double ref_rub_cell(double *d, double *u, double dw_static, double dw_kinetic, double band)
{
    const double w = 0.5 * (*d + *u);
    const double delta = ref_coulomb_dw(w, dw_static, dw_kinetic, band);
    *d -= delta;
    *u -= delta;
    return 4.0 * delta * w - 2.0 * delta * delta;
}

static void test_contact_row(void **state)
{
    (void)state;
    enum { N = 1037 };
    static double ls[N], lk[N];
    fill(d_ref, u_ref, N, 7u);
    fill(ls, lk, N, 11u);
    for (int i = 0; i < N; i++) {
        ls[i] = i % 5 == 0 ? 0.0 : 0.02 * (ls[i] + 0.5); /* some cells without contact */
        lk[i] = 0.8 * ls[i];
        if (i % 7 == 0) { /* speeds at zero, both signs, and in and out of the band */
            d_ref[i] = i % 14 == 0 ? 0.0 : -0.0;
            u_ref[i] = d_ref[i];
        }
    }
    memcpy(d_new, d_ref, N * sizeof d_ref[0]);
    memcpy(u_new, u_ref, N * sizeof u_ref[0]);
    const double f = 1.5, band = 0.05;
    double e_ref = 0.0;
    for (int i = 0; i < N; i++) {
        e_ref += ref_rub_cell(&d_ref[i], &u_ref[i], f * ls[i], f * lk[i], band);
    }
    const double e = plant_contact_coulomb.row(d_new, u_new, ls, lk, N, f, band);
    assert_memory_equal(d_ref, d_new, N * sizeof d_ref[0]);
    assert_memory_equal(u_ref, u_new, N * sizeof u_ref[0]);
    assert_true(fabs(e - e_ref) <= 1e-12 * fabs(e_ref));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_bits),
        cmocka_unit_test(test_step_without_source),
        cmocka_unit_test(test_energy_bits_fixed),
        cmocka_unit_test(test_contact_row),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
