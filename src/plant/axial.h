/*
 * axial.h - the axial wave equation of the string on the wave model's grid (plant internals,
 * docs/model.md "rgdwave on the hook"; rgdwave with hook_mode = PLANT_HOOK_DRILLER).
 *
 * Along the string (x down) rho A v_t = n_x, n_t = E A v_x for the departure from the static
 * hanging string: v the axial speed (down positive), n the tension beyond the static one (the
 * static tension, the weight below, balances gravity exactly, so neither appears). With the
 * impedance Z = A sqrt(E rho) and c = sqrt(E / rho) the invariants d = v - n / Z (travels down
 * at c) and u = v + n / Z (travels up) are transported like the torsional ones (plant/transport.h), on the
 * same cells: c is sqrt(E / G) = 1.6 times the torsional speed, so each internal step of the
 * torsional wave is cut into `substeps` axial steps at Courant number c h_a / dx <= 1, the
 * upwind scheme's numerical dissipation counted in numerical_j.
 *
 * Boundaries: the top is the hook, its node moving at the block's speed (d_in = 2 v_b - u_0,
 * the tension beyond the static n_0 = Z_0 (u_0 - v_b)); the block's speed is the auto-driller's
 * (hook.h) on the WOB it sees, -n_0. The bottom is the BHA at the speed the caller gives for the
 * step (u_in = 2 V - d_L): the caller's BHA takes from the string the weight w = Z_L (d_L - V) at
 * its trapezoidal mean V (plant_axial_weight). The hook load is W_s + W_b + n_0.
 *
 * Energy: stored Z dx / (4 c) (d^2 + u^2) per cell; the hook's work -n_0 v_b per step (the static
 * weight's work and the static tension's energy cancel: only the departure is counted).
 * No allocation: the invariants are the caller's (2 doubles a cell).
 */
#ifndef DRILLHIL_AXIAL_H
#define DRILLHIL_AXIAL_H

#include <stddef.h>

#include "plant/hook.h"
#include "plant/plant.h"

typedef struct axial_section {
    int n;
    double dx, z, lambda, e_cell;
    double *d, *u;
} axial_section;

typedef struct plant_axial {
    int n_sections;
    int substeps; /* axial steps per internal step of the torsional wave */
    axial_section sec[PLANT_MAX_SECTIONS];
    plant_hook hook;        /* the block and the auto-driller (its k_ax unused) */
    double w_string, w_bha; /* N, buoyed, on the hook at rest (in a deviated well their axial part: drag.h) */
    double work, numerical; /* J: the hook's, the upwind scheme's */
} plant_axial;

/** Axial steps per internal step h over the sections (top down) of cells[] cells each: the
 * smallest that keeps every Courant number <= 1. */
int plant_axial_substeps(const plant_params *q, const plant_section sec[], const int cells[], int ns, double h);

/** Lays out a over mem (2 doubles a cell) for the sections (top down) at internal step h. */
void plant_axial_setup(plant_axial *a, const plant_params *q, const plant_section sec[], const int cells[], int ns,
                       double h, double *mem);

/** The string hanging at rest off bottom, the block at rest, the counters zero. */
void plant_axial_reset(plant_axial *a);

/** Impedance at the bottom Z_L [N.s/m] and the invariant arriving there d_L [m/s]. */
double plant_axial_z_bottom(const plant_axial *a);
double plant_axial_arriving(const plant_axial *a);

/** The weight the string puts on a bottom moving at v_mean [N]: Z_L (d_L - v_mean). */
double plant_axial_weight(const plant_axial *a, double v_mean);

/** One internal step h: the auto-driller at the setpoint [N] moves the block, then `substeps`
 * transports with the bottom at v_bottom [m/s]. */
void plant_axial_step(plant_axial *a, const plant_params *q, double setpoint_n, double v_bottom, double h);

/** The force at the hook [N]: W_s + W_b + n_0. */
double plant_axial_hook_load(const plant_axial *a);

/** Elastic and kinetic energy of the departure from the static string [J]. */
double plant_axial_stored(const plant_axial *a);

#endif
