/*
 * topdrive.h - the top drive as a drive (docs/model.md, "The top drive as a drive"): what stands
 * between the controller's torque command and the quill, and between the quill and TD_FB. Pure
 * functions of plant_params and a caller-owned state: no allocation, no global state, no I/O.
 *
 * Command side (plant_step, on every model whose top boundary is the motor: seed2dof, twodof,
 * lumped, wave, rgdwave):
 *   envelope  the torque the controller asks, T_ref [N.m at the motor], is clipped to
 *             |T_ref| <= T_env(w_m) at the motor's speed w_m = gear_ratio w_top at the step's
 *             start (zero-order hold over the step):
 *               T_env = min(T_max, P / |w_m|),  P = min(power_max, T_max base_speed),
 *             rated torque up to the base speed, constant power above; a motoring torque
 *             (T_ref w_m > 0) is 0 beyond speed_max, a braking one keeps T_env. All four
 *             limits +inf by default: no clip, today's bits.
 *   lag       T' = (T_ref - T) / tau with |T'| <= rate (td_lag_nm), solved exactly in the step.
 *   gearbox   (every model above; td_gear) topdrive.gear_stiffness finite: the motor is a body of
 *             its own, J = gear_ratio^2 motor_inertia at the quill, angle theta and speed Omega (at
 *             the quill), joined to the quill (phi, w) by a contact stiffness k with a dead band b
 *             (topdrive.backlash) and a contact damping c:
 *               x = theta - phi,  dz(x) = x - b/2 sgn(x) for |x| > b/2, else 0,
 *               T_g = k dz(x) + c (Omega - w) while in contact (dz != 0), else 0,
 *               J Omega' = gear_ratio T_m - T_g,   the quill takes T_g instead of gear_ratio T_m;
 *             wave, rgdwave: semi-implicit Euler at the wave's internal step h, T_g from the start
 *             of the step (stable for h sqrt(k (1/J + 1/j_top)) < 2, refused otherwise); the ODE
 *             models (seed2dof, twodof, lumped): theta and Omega are one more body of their state,
 *             integrated with it by the model's integrator (td_gear_law; the bound is the model's,
 *             docs/model.md).
 * Feedback side (sim/loop.c, once per command period, td_feedback):
 *   speed     from an encoder of N counts per motor revolution: the count is
 *             floor(phi_m N / 2 pi), phi_m the motor's angle (plant_outputs.phi_motor_rad:
 *             gear_ratio phi_top without the gearbox's compliance), and the speed at the quill
 *             (count_k - count_k-1) 2 pi / (N gear_ratio dt_k), dt_k the time since the last
 *             sample, then a first-order filter of time constant speed_filter_tau (exact for the
 *             value held over the sample). N = 0: the plant's exact top speed.
 *   torque    topdrive.torque_feedback = motor: the motor's torque estimated from its current,
 *             the quill torque through a first-order lag current_tau with a ripple
 *             T_est = T_f (1 + ripple sin(ripple_per_rev phi_m)); string (the default): the
 *             string torque below the quill (a torque sub), as before.
 * Both then pass the loop's own delay, noise and quantisation channels (sim/channel.h).
 */
#ifndef DRILLHIL_TOPDRIVE_H
#define DRILLHIL_TOPDRIVE_H

#include "plant/plant.h"

/** Nonzero when the envelope can clip (some motor limit is finite). */
int td_envelope_on(const plant_params *q);

/** The largest torque [N.m at the motor] the envelope lets the motor give in the direction of
 * sign(t_ref) at the motor speed w_m [rad/s]: T_env, or 0 when motoring beyond speed_max. */
double td_envelope_nm(const plant_params *q, double w_m, double t_ref);

/** t_ref clipped to the envelope at w_m; *limited = 1 when it was clipped (else unchanged). */
double td_clip_nm(const plant_params *q, double t_ref, double w_m, int *limited);

/** The motor torque s seconds into a step that started at t0 [N.m] with the reference c held:
 * the lag of time constant tau [s] (0: none) with the slope limit r [N.m/s] (+inf: none), exact:
 * a ramp at r while |c - T| > r tau, then the exponential. */
double td_lag_nm(double t0, double c, double s, double tau, double r);

/** The top drive's own rules (signs, base_speed <= speed_max): 0, or -EINVAL with diag. */
int td_validate(const plant_params *q, plant_diag *diag);

/** The gearbox's compliance and backlash (above). */
typedef struct td_gear {
    double j;         /* kg.m^2, the motor at the quill */
    double k, c;      /* N.m/rad, N.m.s/rad */
    double half_band; /* rad, b / 2 */
    double theta;     /* rad, the motor's angle at the quill (gear_ratio theta at the motor) */
    double omega;     /* rad/s, its speed */
    double work_j;    /* the motor's work, cumulative */
    double dissipated_j;
} td_gear;

/** Nonzero when the gearbox is compliant (topdrive.gear_stiffness finite). */
int td_gear_on(const plant_params *q);

/** The motor's inertia at the quill, J = gear_ratio^2 motor_inertia [kg.m^2]. */
double td_gear_inertia(const plant_params *q);

/** At rest, untwisted, in the middle of the dead band. */
void td_gear_init(td_gear *g, const plant_params *q);

/** With the gearbox on, topdrive.gear_stiffness against the stable limit k_max [N.m/rad] of the
 * model's scheme: 0, or -ERANGE with diag (PLANT_REASON_ABOVE, the limit k_max). */
int td_gear_refuse(const plant_params *q, double k_max, plant_diag *diag);

/** The gearbox's stiffness against the internal step h [s] of q's model (semi-implicit Euler):
 * td_gear_refuse with k_max = 4 / (h^2 (1/J + 1/j_top)). */
int td_gear_check(const plant_params *q, double h, plant_diag *diag);

/** The law: the gear's torque on the quill [N.m] at the twist x = theta - phi [rad] and the slip
 * v = Omega - w [rad/s]; *power [W] gets what its damper takes, c v^2 (0 in the dead band). */
double td_gear_law(const td_gear *g, double x, double v, double *power);

/** The gear's torque on the quill at angle phi [rad] turning at w [rad/s] (td_gear_law). */
double td_gear_torque(const td_gear *g, double phi, double w);

/** Advances the motor by h under its quill torque tm and the gear's tg (semi-implicit Euler). */
void td_gear_advance(td_gear *g, double tm, double tg, double phi, double w, double h);

/** Kinetic energy of the motor and elastic energy of the gear now [J] (the quill at phi). */
double td_gear_stored(const td_gear *g, double phi);

/** The same for the motor at the twist x [rad] turning at omega [rad/s] (a state kept elsewhere). */
double td_gear_stored_at(const td_gear *g, double x, double omega);

/** The drive's estimates of the top's speed and torque (feedback side above). */
typedef struct td_feedback {
    double counts;     /* encoder counts per motor revolution, 0: exact speed */
    double gear;       /* gear_ratio */
    double speed_tau;  /* s */
    int motor_torque;  /* 1: the torque from the motor's current */
    double torque_tau; /* s */
    double ripple, ripple_per_rev;
    double t_prev;     /* s, time of the last sample */
    double count_prev; /* the encoder's count then */
    double speed_f;    /* rad/s, the filtered speed */
    double torque_f;   /* N.m, the lagged torque */
    int started;
} td_feedback;

/** Nonzero when TD_FB carries an estimate rather than the plant's exact values. */
int td_feedback_on(const plant_params *q);

/** From the plant's parameters (plant_params_get). */
void td_feedback_init(td_feedback *f, const plant_params *q);

/** Back to the state of a plant at rest at y (its first outputs). */
void td_feedback_reset(td_feedback *f, const plant_outputs *y);

/** Samples y: *speed [rad/s at the quill] and *torque [N.m at the quill] as the drive reports
 * them. A sample at the time of the one before (no step in between) repeats its values. */
void td_feedback_sample(td_feedback *f, const plant_outputs *y, double *speed, double *torque);

#endif
