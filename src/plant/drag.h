/*
 * drag.h - torque and drag of the wall along a string that moves axially and turns (plant
 * internals; docs/model.md "Axial motion and drag in the deviated well"): rgdwave on the hook
 * with a survey and friction along the string.
 *
 * Soft string (Johancsik et al. 1984; Aadnoy, Mechanics of Drilling, 2006): every cell of
 * length dx rests on the wall with the side force per metre
 *   N = sqrt((T sin(inc) turn')^2 + (w sin(inc) - T build')^2)   (string.side_force weight+tension)
 *   N = |w sin(inc)|                                             (string.side_force weight)
 * with w the buoyed weight per metre and T the cell's tension now: the static tension T_0 (the
 * axial weight w cos(inc) summed from the bit up, from the BHA's W_b cos(inc) at the bit) plus the
 * axial wave's departure, so that the drag's own tension raises the side force as in the
 * soft-string recursion. The Coulomb force mu N dx acts against the contact velocity
 * (v, r omega) of the cell (v its axial speed down, r the contact radius): its axial share is
 * mu N v / sqrt(v^2 + (r omega)^2) and its torque mu N r (r omega) / sqrt(v^2 + (r omega)^2), so
 * that rotating reduces the drag and tripping reduces the torque.
 *
 * Applied after each internal step as the torsional friction along the string (string.c's
 * Coulomb law): with the impulses P_s = mu_s N dx h and P_k = mu_k N dx h of the step,
 *   stick (|c| < r stiction_speed): the cell takes the impulse that stops it, (m v, I omega / r),
 *     up to P_s in magnitude (scaled along itself beyond);
 *   slip: P_k along -c, cut so that no component of the cell's velocity reverses.
 * Both speeds change on both invariants (the force on a cell is a source); the energy removed
 * is returned as dissipation. In one dimension (v = 0) it is string.c's law exactly.
 *
 * No allocation, bounded loops: the per-cell coefficients live in the caller's memory
 * (drag_doubles), the invariants are the strings' own.
 */
#ifndef DRILLHIL_DRAG_H
#define DRILLHIL_DRAG_H

#include <stddef.h>

#include "plant/axial.h"
#include "plant/plant.h"

/* One section's cells: the invariants of both waves and the wall's coefficients. */
typedef struct drag_section {
    int n;
    double dx;
    double m_cell, i_cell; /* kg and kg.m^2 of a cell: rho A dx, rho I_p dx */
    double radius, inv_r;  /* the contact radius [m] and 1 / it (0 without contact radius) */
    double z_ax;           /* axial impedance: the departure tension is z_ax (u - d) / 2 */
    double *wd, *wu;       /* torsional invariants w +- tau / zeta */
    double *vd, *vu;       /* axial invariants */
    double *t0;            /* static tension at the cell's middle [N] */
    double *a, *b, *c;     /* N = hypot(T a, b - T c) [N/m] */
} drag_section;

typedef struct plant_drag {
    int n_sections;
    int rubs; /* some friction coefficient is > 0 (else only the axial weight along the hole) */
    drag_section sec[PLANT_MAX_SECTIONS];
} plant_drag;

/** Doubles of the caller's memory for `cells` cells. */
static inline size_t drag_doubles(size_t cells)
{
    return 4 * cells;
}

/** The survey turns the drag on: some station is inclined. */
int drag_inclined(const plant_params *q);

/** Lays g out over mem (drag_doubles of the cells) on the axial string a (set up on the sections
 * sec, top down: its cells and invariants), the static tension from the BHA's buoyed weight
 * a->w_bha along the hole at the bit; a->w_string becomes the string's axial weight, so that
 * plant_axial_hook_load is the hook's load in the deviated well. The torsional invariants are
 * bound after with drag_bind. */
void drag_setup(plant_drag *g, const plant_params *q, plant_axial *a, const plant_section sec[], double *mem);

/** Section s's torsional invariants wd, wu (its cells). */
void drag_bind(plant_drag *g, int s, double *wd, double *wu);

/** One internal step h of the wall's friction on every cell; returns the energy removed [J]. */
double drag_step(plant_drag *g, const plant_params *q, double h);

#endif
