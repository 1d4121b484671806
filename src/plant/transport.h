/*
 * transport.h - the upwind transport of Riemann invariants shared by the torsional wave
 * (wave.c) and the axial wave (axial.c) on the same cells (plant internals, prefix
 * plant_transport_; docs/model.md "wave").
 *
 * A section is a row of n cells holding two invariants each: d travels down (from d[0] towards
 * d[n-1]), u travels up. One step moves both by the Courant number lambda = c h / dx <= 1 with
 * first-order upwinding (exact at lambda = 1), taking d_in into d[0] and u_in into u[n-1]. At
 * an interface of impedances zl above and zr below speed and force are continuous: the classic
 * transmission/reflection of the arriving invariants.
 *
 * Pure arithmetic on the caller's arrays (and 8 KiB of stack): no allocation, no state, no error.
 */
#ifndef DRILLHIL_PLANT_TRANSPORT_H
#define DRILLHIL_PLANT_TRANSPORT_H

/** One transport of a section's n cells by lambda; returns the energy the scheme dissipates, in
 * units of the cell's energy per invariant^2: lambda (1 - lambda) x the sum of the squared jumps
 * (summed in one partial sum per SIMD lane: its last bits follow the vector width of the clone the
 * CPU runs, transport.c; d and u are the same bits at any width). */
double plant_transport_step(double *d, double *u, int n, double lambda, double d_in, double u_in);

/** plant_transport_step, then with decay > 0 the damping source on each cell: delta = decay x its
 * speed (d + u) / 2 off both invariants, in the same pass over the cells (each cell's bits as the
 * two in turn). *removed: the energy the source takes, in the same units, sum of
 * 4 delta w - 2 delta^2 (exact for the discrete update; 0 with decay <= 0). */
double plant_transport_damp_step(double *d, double *u, int n, double lambda, double d_in, double u_in, double decay,
                                 double *removed);

/** The invariants into the section below (*d_right) and above (*u_left) from the ones arriving
 * at an interface (dl from above, ur from below): d_R = (2 zL dL + (zR - zL) uR) / (zL + zR),
 * u_L = ((zL - zR) dL + 2 zR uR) / (zL + zR). */
void plant_transport_interface(double zl, double zr, double dl, double ur, double *d_right, double *u_left);

#endif
