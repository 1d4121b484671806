/*
 * hook.h - the hook, the axial string and the driller's auto-driller (plant internals,
 * docs/model.md "The hook"; plant_params.hook_mode = PLANT_HOOK_DRILLER).
 *
 * The string is one axial spring k_ax = E A / L (the pipe's steel area A, length L, Young's
 * modulus E) between the block and the BHA, without mass: its buoyed weight W_s hangs from the
 * hook. With z the block's travel down and x the BHA's advance since t = 0 (both m, down
 * positive), the string at t = 0 carries the BHA's buoyed weight W_b off bottom, so the force
 * in it at the BHA is F = W_b + k_ax (x - z) and the weight it leaves on the BHA is
 * W_b - F = k_ax (z - x) (negative: the string lifts the BHA). The hook carries W_s + F: in the
 * static case on bottom, W_s + W_b - WOB.
 *
 * The auto-driller sees what a driller sees: the WOB from the hook load, W_s + W_b - hook load
 * = k_ax (z - x), and sets the block's speed by a PI on the error to its setpoint,
 * v = kp e + ki integral(e), within +-max_speed, integrating only while not saturated (or
 * while the error pulls back out of the limit). Off bottom the error is the whole setpoint:
 * the block lowers at max_speed until the bit tags bottom and the string is compressed.
 *
 * Energy: the stored elastic energy is F^2 / (2 k_ax); the work on the axial motion is the
 * hook's -(W_s + F) v_block plus gravity on the string W_s v_block (the massless string moves
 * with the block) and on the BHA W_b x'.
 *
 * Tripping (hook_mode PLANT_HOOK_SPEED): the same hook, the block moved at the constant
 * hook_block_speed instead of the auto-driller's (pick-up < 0, slack-off > 0, down positive).
 *
 * Buoyancy: weights are (rho - mud_density) / rho of the steel's (well.mud_density).
 * No allocation, no hidden state: the caller owns plant_hook.
 */
#ifndef DRILLHIL_HOOK_H
#define DRILLHIL_HOOK_H

#include "plant/plant.h"

typedef struct plant_hook {
    double k_ax;       /* N/m */
    double w_bha;      /* N, the BHA's buoyed weight */
    double w_string;   /* N, the string's buoyed weight */
    double z, v_block; /* the block's travel down [m] and speed [m/s] */
    double integral;   /* the PI's integral of the WOB error [N.s] */
} plant_hook;

/** The BHA hangs on the hook (hook_mode driller or speed), not under the applied weight. */
static inline int plant_hook_on(const plant_params *q)
{
    return q->hook_mode == PLANT_HOOK_DRILLER || q->hook_mode == PLANT_HOOK_SPEED;
}

/** The checks of the hook's parameters (hook_mode PLANT_HOOK_DRILLER): the pipe's geometry, then
 * plant_hook_validate_driller's. 0 or -EINVAL with diag. */
int plant_hook_validate(const plant_params *q, plant_diag *diag);

/** rho and young > 0, mud below rho, hook_height, kp, ki >= 0 and max_speed > 0, all finite. */
int plant_hook_validate_driller(const plant_params *q, plant_diag *diag);

/** The axial stiffness E A / L of the pipe [N/m] (the highest axial frequency's spring). */
double plant_hook_stiffness(const plant_params *q);

/** The hook at t = 0: the string carries the BHA off bottom, the block at rest. */
void plant_hook_init(plant_hook *k, const plant_params *q);

/** The weight the string leaves on the BHA at its advance x [m]: k_ax (z - x) [N]. */
double plant_hook_applied(const plant_hook *k, double x);

/** The force in the string at the hook [N] with the BHA at x. */
double plant_hook_load(const plant_hook *k, double x);

/** The elastic energy in the string [J] with the BHA at x. */
double plant_hook_stored(const plant_hook *k, double x);

/** The auto-driller's step h: the block's speed [m/s] from the PI on setpoint - seen_n (the WOB
 * the driller sees at the hook [N]), or hook_block_speed in PLANT_HOOK_SPEED, then its travel;
 * returns the speed. */
double plant_hook_driller(plant_hook *k, const plant_params *q, double setpoint_n, double seen_n, double h);

/** One step h of the auto-driller at the WOB setpoint [N] with the BHA at x at the step's start:
 * the block's speed, then its travel. Returns the work on the axial motion the hook and the
 * string's weight do over the step, -F v_block h [J]. */
double plant_hook_drive(plant_hook *k, const plant_params *q, double setpoint_n, double x, double h);

#endif
