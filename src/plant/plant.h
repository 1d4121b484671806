/*
 * plant.h - the drill-string plant models behind one small interface.
 *
 * Life cycle (allocation only in plant_create):
 *
 *     plant_params prm;  plant_params_default(&prm);   ...fill in...
 *     plant *p;  plant_diag d;
 *     if (plant_create(&prm, dt_s, &p, &d) < 0) { ...plant_diag_format(&d, msg, n)... }
 *     plant_input u = PLANT_INPUT_INIT;           (friction_scale = 1)
 *     for (;;) { u.torque_motor_nm = ...; plant_step(p, &u, dt_s);
 *                const plant_outputs *y = plant_outputs_get(p); ... }
 *     plant_free(p);
 *
 * Models (plant_params.model):
 *   PLANT_SEED2DOF  the seed's 2-DOF model: viscous + Coulomb with plain sgn(), no stick state.
 *   PLANT_TWODOF    2-DOF with a Karnopp stick-slip bit and Stribeck friction, WOB as input.
 *   PLANT_LUMPED    N torsional segments built from pipe and BHA geometry, same bit friction.
 *   PLANT_WAVE      torsional wave equation in Riemann invariants (first-order upwind),
 *                   pipe and BHA sections, top-drive and bit inertias at the boundaries.
 *   PLANT_RGD2DOF   Richard-Germay-Detournay (2007): the top turns at the imposed omega_top,
 *                   the string is the torsional spring k, the BHA (j_bit, bha_mass) turns and
 *                   penetrates, the applied weight is plant_input.wob_n, and the rock's forces
 *                   come from the depth of cut of the bit's own history (rgd.h). Its own
 *                   semi-implicit Euler step (sim.integrator does not apply). With
 *                   hook_mode PLANT_HOOK_DRILLER the BHA hangs from a hook on an axial
 *                   string instead: it starts hook_height off bottom, the auto-driller lowers
 *                   the block, the bit tags bottom and drills; hook_load_n is the hook's force.
 *   PLANT_RGDWAVE   the wave string with the RGD bit at the bottom and the BHA's axial motion
 *                   under the applied weight: the bit starts at rest on a flat bottom. With
 *                   PLANT_HOOK_DRILLER the axial wave equation on the same cells instead, the
 *                   hook and its auto-driller at the top, the bit at rest hook_height off bottom;
 *                   in an inclined survey the axial weight along the hole and the wall's drag
 *                   on both motions (drag.h). PLANT_HOOK_SPEED (both models): the same hook, its
 *                   block at the constant hook_block_speed (tripping).
 * All quantities are SI inside (rad, rad/s, N.m, N, s, J); plant_rpm() converts.
 *
 * Time step. The ODE models (seed2dof, twodof, lumped) accept any dt_s in plant_step up to the
 * stability bound checked by plant_create (plant_dt_max). The wave model's internal step is
 * fixed by its cells: plant_create(dt_s) picks m = plant_substeps() internal steps per dt_s and
 * sizes the cells so that the Courant number c*(dt_s/m)/dx is <= 1 in every section; its
 * plant_step then requires exactly that dt_s (anything else returns -EINVAL).
 *
 * Motor torque. plant_input.torque_motor_nm is held constant over the step (zero-order hold),
 * unless plant_input.torque_fn is set: then the torque is torque_fn(torque_ctx, t) at the
 * integrator's own stage times (t, t+h/2, t+h/2, t+h for RK4), as the seed's sine forcing was.
 * The callback must not allocate or block. Top drive (every model that takes the torque command:
 * seed2dof, twodof, lumped, wave, rgdwave; topdrive.h): the command is the motor's torque; it is
 * clipped to the drive's torque-speed envelope (motor.*) at the motor's speed at the step's start
 * (plant_outputs.torque_limited says so), the motor follows it through a first-order lag
 * topdrive_tau with the rate limit topdrive_rate (exact within the step for the command held over
 * it: with any of these a torque_fn is sampled at the step's start), and the quill gets gear_ratio
 * times it, the motor inertia reflected as gear_ratio^2 motor_inertia on top of j_top (with the
 * gearbox's compliance, topdrive.gear_stiffness finite, the motor is a body of its own: topdrive.h).
 * plant_outputs.torque_motor_nm and the work in are the quill's. The defaults (+inf limits, 0,
 * +inf, 1, 0) are the ideal torque source, bit for bit. rgd2dof (an imposed speed) refuses them.
 *
 * Energy bookkeeping (plant_energy_get): stored (kinetic + elastic), cumulative work of the
 * motor torque and cumulative dissipation (viscous, friction, and the kinetic energy removed
 * when the bit is caught by the stick condition). The ODE models integrate work and dissipation
 * as extra states of the same integrator, so stored + dissipated - work_in - stored0 is the
 * integrator's own error. The wave model also counts the upwind scheme's numerical dissipation
 * (zero at Courant number 1) in plant_energy.numerical_j.
 *
 * Error codes: -EINVAL (bad parameter, unknown model/integrator, dt not as created, NULL),
 * -ERANGE (dt_s too large for the integrator at the model's highest natural frequency, the
 * wave model's cells do not fit dt_s, or the model would cost more than PLANT_MAX_BYTES or
 * PLANT_MAX_WORK_PER_STEP), -ENOMEM (allocation at set-up). plant_validate and
 * plant_create also fill a plant_diag: which parameter was refused (plant_param), why
 * (plant_reason) and the numbers; plant_param_key names the configuration key and
 * plant_diag_format writes the one-line message. Nothing needs to parse the message.
 */
#ifndef DRILLHIL_PLANT_H
#define DRILLHIL_PLANT_H

#include <stddef.h>

#include "plant/plant_params.h"
#include "units.h"

typedef double (*plant_torque_fn)(void *ctx, double t_s);

typedef struct plant_input {
    double torque_motor_nm;    /* at the top; zero-order hold over the step */
    double wob_n;              /* weight on bit, >= 0 */
    double friction_scale;     /* multiplies both bit friction coefficients; 1 = nominal */
    plant_torque_fn torque_fn; /* optional: time-varying motor torque (see above) */
    void *torque_ctx;
} plant_input;

#define PLANT_INPUT_INIT \
    { \
        0.0, 0.0, 1.0, NULL, NULL \
    }

typedef struct plant_outputs {
    double t_s;
    double phi_top_rad, phi_bit_rad;
    double omega_top_rad_s, omega_bit_rad_s;
    double torque_motor_nm;  /* applied over the last step (at its end for torque_fn) */
    double torque_string_nm; /* string torque just below the top: what a torque sub reads */
    double torque_bit_nm;    /* friction torque of the rock on the bit */
    double wob_n;
    int stuck; /* 1 while the bit is held by static friction */
    /* Axial motion (issue 17): 0 in the models without an axial degree of freedom. */
    double depth_m;           /* bit depth, measured along the hole */
    double rop_m_s;           /* rate of penetration, >= 0 */
    double hook_load_n;       /* what the hook carries: the force in the string at the hook (0: no hook) */
    int torque_limited;       /* 1 when the drive's envelope clipped the command of the last step (topdrive.h) */
    double phi_motor_rad;     /* the motor's angle and speed at the motor: gear_ratio x the top's, */
    double omega_motor_rad_s; /* unless the gearbox's compliance lets them differ (topdrive.h) */
} plant_outputs;

typedef struct plant_energy {
    double stored_j;     /* kinetic + elastic now */
    double work_in_j;    /* cumulative work of the motor torque */
    double dissipated_j; /* cumulative viscous + friction dissipation */
    double numerical_j;  /* wave only: cumulative numerical dissipation of the scheme */
    /* rgd2dof: the part of work_in_j done on the axial motion (the applied weight's; with the
     * hook, the hook's and gravity's on the BHA); the rest of work_in_j is the top's */
    double axial_work_j;
} plant_energy;

typedef struct plant plant;

/** Checks prm and dt_s (> 0, within the stability bound). 0 or -EINVAL/-ERANGE with diag filled
 * (diag may be NULL). */
int plant_validate(const plant_params *prm, double dt_s, plant_diag *diag);

/** The one-line message of diag ("plant.j_top must be > 0 (got -1)") into buf, NUL-terminated. */
void plant_diag_format(const plant_diag *diag, char *buf, size_t len);

/** The same with the parameter's name given (the configuration names a section "section.bha.od"). */
void plant_diag_format_as(const plant_diag *diag, const char *key, char *buf, size_t len);

/** Largest stable dt [s] for prm's model and integrator (wave: no limit, returns +inf). */
double plant_dt_max(const plant_params *prm);

/** Highest natural frequency estimate [rad/s] used by plant_dt_max (0 for wave). */
double plant_omega_max(const plant_params *prm);

/** Validates, allocates and resets a plant. 0 or -EINVAL/-ERANGE/-ENOMEM with diag filled (diag
 * may be NULL). */
int plant_create(const plant_params *prm, double dt_s, plant **out, plant_diag *diag);

/** Frees a plant from plant_create (NULL is fine). */
void plant_free(plant *p);

/** Back to the initial state (all angles and speeds zero, t = 0, energy counters zero). */
void plant_reset(plant *p);

/** Advances one step of dt_s. No allocation. 0, or -EINVAL (NULL, dt_s <= 0, wave dt mismatch). */
int plant_step(plant *p, const plant_input *u, double dt_s);

/** Outputs after the last step (or the initial state). Valid until the next step/reset/free. */
const plant_outputs *plant_outputs_get(const plant *p);

/** The parameters in force (j_top includes the reflected motor inertia, plant_create). */
const plant_params *plant_params_get(const plant *p);

/** Energy bookkeeping now. */
plant_energy plant_energy_get(const plant *p);

/** The fastest a drill string's ends may turn [rad/s] (about 95 000 rpm): beyond it the state
 * has diverged, whatever the configuration. */
#define PLANT_OMEGA_LIMIT 1e4

/** Why a state counts as diverged (plant_outputs_check). */
typedef struct plant_fault {
    const char *quantity; /* the output's name: "omega_top_rad_s", "torque_bit_nm", ... */
    double value;         /* its value (NaN, +-inf, or beyond limit) */
    double limit;         /* the bound it left (+inf for a value that is only required finite) */
    double t_s;           /* simulated time of the outputs */
} plant_fault;

/**
 * 0 while every output of y is finite and the two speeds are within +-PLANT_OMEGA_LIMIT;
 * -EDOM with *f filled otherwise. O(1): the ends only, which an instability inside a
 * distributed string reaches within one travel time; the common case (all sound) is one sum and
 * two compares, cheap enough for every step of a batch.
 */
int plant_outputs_check(const plant_outputs *y, plant_fault *f);

/** "omega_top_rad_s = -9.7e+16 beyond +-10000 at t = 0.012 s" into buf; returns buf. */
const char *plant_fault_format(const plant_fault *f, char *buf, size_t len);

/** Torque at the top [N.m] and twist top-to-bit [rad] that free the whole string from the
 * wall's static friction, summed over the model's own cells (wave). 0, or -ENOTSUP for a model
 * without friction along the string. */
int plant_string_breakaway(const plant *p, double *torque_nm, double *twist_rad);

/*
 * Run-time parameter changes (a formation change, a change of mud): between two plant_step
 * calls, plant_set_param changes one parameter of a created plant, checked by plant_validate's
 * own rules on the parameters with the new value (the stability bound of dt included); no
 * allocation, the state is kept. Only the parameters the model reads from its parameters at
 * every step can change: a row of the table (plant_params.c) names the capability a model needs
 * for it (plant_param_info.runtime, PLANT_CAP_RT_*), the model's descriptor says which it has:
 *   plant.mu_static, plant.mu_coulomb  the bit's friction coefficients (twodof, lumped, wave);
 *   plant.t_coulomb_top, plant.t_coulomb_bit  the seed's Coulomb torques (seed2dof);
 *   plant.c                            the string's damping (seed2dof, twodof);
 *   plant.c_top, plant.c_bit           the end dampers (seed2dof, twodof, wave).
 * The others cannot: the geometry, material and n_cells/n_segments size the grid and its
 * impedances; the lumped chain folds c_top, c_bit and the distributed damping into its node
 * constants, the wave its damping into a per-cell decay and the friction along the string
 * into per-cell levels at set-up; gamma and v_f key the Stribeck memo (friction.h); the
 * inertias, r_bit, d_v and the top drive's constants are the machine, not the well.
 * The weight on bit and the friction scale are inputs (plant_input), not parameters.
 */

/** Nonzero when which can change at run time on the model m (its row's runtime capability). */
int plant_param_runtime(plant_model m, plant_param which);

/** Sets which to value between steps. 0; -EINVAL with diag (reason PLANT_REASON_NOT_RUNTIME:
 * not a run-time parameter of this model; else plant_validate's refusal) or -ERANGE (the step
 * is no longer stable); on an error nothing changes. diag may be NULL. */
int plant_set_param(plant *p, plant_param which, double value, plant_diag *diag);

/** The value in force of a double parameter (the motor inertia is folded into j_top at
 * creation). 0, or -EINVAL when which is not a double of plant_params. */
int plant_get_param(const plant *p, plant_param which, double *value);

/*
 * What a plant may cost, checked by plant_validate from the parameters before plant_create
 * allocates anything (-ERANGE, PLANT_REASON_TOO_MUCH_MEMORY / _WORK naming the parameter that
 * sets the cost): the bytes of its state (the wave's cells, the RGD bit's history) and the cell
 * updates of one plant_step (the wave's internal steps x cells, on the hook again x the axial
 * substeps; about 1 s of a core at the bound).
 */
#define PLANT_MAX_BYTES 536870912.0 /* 512 MiB */
#define PLANT_MAX_WORK_PER_STEP 1e8

/** Cell updates of one plant_step (the work the two bounds above are about). */
double plant_work(const plant *p);

/** Wave: internal steps per dt_s (1 for the ODE models). */
int plant_substeps(const plant *p);

/** Wave: actual number of cells (sum over sections); lumped: segments; 2-DOF: 1. */
int plant_size(const plant *p);

/** Lowest Courant number over the wave sections (1 for the other models). */
double plant_courant_min(const plant *p);

/** Nonzero when the model m has every capability of caps (PLANT_CAP_*, plant_params.h); 0 for an
 * unknown model. */
int plant_model_has(plant_model m, unsigned caps);

static inline double plant_rpm(double omega_rad_s)
{
    return units_rpm(omega_rad_s);
}
static inline double plant_rad_s(double rpm)
{
    return units_rad_s(rpm);
}

#endif
