/* transport.c - see transport.h. */
#include "plant/transport.h"

void plant_transport_interface(double zl, double zr, double dl, double ur, double *d_right, double *u_left)
{
    *d_right = (2.0 * zl * dl + (zr - zl) * ur) / (zl + zr);
    *u_left = ((zl - zr) * dl + 2.0 * zr * ur) / (zl + zr);
}

/* One pass over the cells does both transports and the damping source: a cell's new invariants
 * need the old d of the cell above and the old u of the cell below, so a block's old neighbours
 * are copied first (od, ou: in L1) and every cell then updates in place, independently of the
 * others, in SIMD (omp simd, -fopenmp-simd: no OpenMP runtime). Each cell's arithmetic is the
 * scalar update's, operation for operation, so the state has the same bits at any vector width.
 * The energies are summed in 8 fixed partial sums (transport_block), so they too have the same bits
 * at any vector width.
 * On x86-64 the block is built three times (target_clones; the loader picks one by the CPU):
 * baseline SSE2 (2 doubles a vector), AVX2 (4) and AVX-512F (8). The clones run the same IEEE
 * operations on each cell and FP contraction is off, so no FMA: the state has the same bits on any
 * of them, and so have the energies. */
#define TRANSPORT_BLOCK 512 /* cells a block: 8 KiB of old neighbours */
#define TRANSPORT_LANES 8   /* the energies' partial sums: a multiple of every clone's width */

#if defined(__x86_64__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define TRANSPORT_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
#endif
#ifndef TRANSPORT_CLONES
#define TRANSPORT_CLONES
#endif

/* One cell's upwind transport by lambda from its old neighbours od (above) and ou (below);
 * returns its squared jumps. */
static inline double transport_cell(double *d, double *u, double od, double ou, double lambda)
{
    const double dd = od - *d, du = ou - *u;
    *d += lambda * dd;
    *u += lambda * du;
    return dd * dd + du * du;
}

/* One cell's damping source: decay x its speed (d + u) / 2 off both invariants; returns the
 * energy removed, 4 delta w - 2 delta^2. */
static inline double damp_cell(double *d, double *u, double decay)
{
    const double delta = decay * 0.5 * (*d + *u);
    const double w = 0.5 * (*d + *u);
    *d -= delta;
    *u -= delta;
    return 4.0 * delta * w - 2.0 * delta * delta;
}

/* The sum of a block's lanes in a fixed order. */
static inline double lanes_sum(const double *l)
{
    return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

/* The m cells of a block from their old neighbours; with decay > 0 the source after each. The
 * energies are summed in TRANSPORT_LANES fixed partial sums (cell k into lane k % 8: the block
 * starts at a multiple of 8), added lane by lane - the same operations whatever the vector width
 * of the clone the CPU runs, so the same bits on every clone. */
TRANSPORT_CLONES static void transport_block(double *restrict d, double *restrict u, const double *restrict od,
                                             const double *restrict ou, int m, double lambda, double decay,
                                             double *sums)
{
    double jumps[TRANSPORT_LANES] = {0.0}, removed[TRANSPORT_LANES] = {0.0};
    const int whole = m - m % TRANSPORT_LANES;
    if (decay > 0.0) {
        for (int k = 0; k < whole; k += TRANSPORT_LANES) {
#pragma omp simd
            for (int l = 0; l < TRANSPORT_LANES; l++) {
                jumps[l] += transport_cell(&d[k + l], &u[k + l], od[k + l], ou[k + l], lambda);
                removed[l] += damp_cell(&d[k + l], &u[k + l], decay);
            }
        }
    } else {
        for (int k = 0; k < whole; k += TRANSPORT_LANES) {
#pragma omp simd
            for (int l = 0; l < TRANSPORT_LANES; l++) {
                jumps[l] += transport_cell(&d[k + l], &u[k + l], od[k + l], ou[k + l], lambda);
            }
        }
    }
    for (int k = whole; k < m; k++) {
        jumps[k - whole] += transport_cell(&d[k], &u[k], od[k], ou[k], lambda);
        if (decay > 0.0) {
            removed[k - whole] += damp_cell(&d[k], &u[k], decay);
        }
    }
    sums[0] += lanes_sum(jumps);
    sums[1] += lanes_sum(removed);
}

static void transport_sweep(double *d, double *u, int n, double lambda, double d_in, double u_in, double decay,
                            double *sums)
{
    double od[TRANSPORT_BLOCK], ou[TRANSPORT_BLOCK];
    double d_above = d_in; /* the old d of the cell above the block */
    for (int lo = 0; lo < n; lo += TRANSPORT_BLOCK) {
        const int m = n - lo < TRANSPORT_BLOCK ? n - lo : TRANSPORT_BLOCK;
        od[0] = d_above;
#pragma omp simd
        for (int k = 1; k < m; k++) {
            od[k] = d[lo + k - 1];
            ou[k - 1] = u[lo + k];
        }
        d_above = d[lo + m - 1];
        ou[m - 1] = lo + m < n ? u[lo + m] : u_in;
        transport_block(d + lo, u + lo, od, ou, m, lambda, decay, sums);
    }
}

double plant_transport_damp_step(double *d, double *u, int n, double lambda, double d_in, double u_in, double decay,
                                 double *removed)
{
    double sums[2] = {0.0, 0.0}; /* the squared jumps, the source's energy */
    transport_sweep(d, u, n, lambda, d_in, u_in, decay, sums);
    *removed = sums[1];
    return lambda * (1.0 - lambda) * sums[0];
}

double plant_transport_step(double *d, double *u, int n, double lambda, double d_in, double u_in)
{
    double removed;
    return plant_transport_damp_step(d, u, n, lambda, d_in, u_in, 0.0, &removed);
}
