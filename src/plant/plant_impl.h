/*
 * plant_impl.h - internals shared by the plant model files (not part of the public API).
 *
 * A plant is a generic part (struct plant: parameters, time, outputs, the step's input) and
 * one model's private state behind p->model, both in the one block plant_create allocates.
 * A model is a descriptor (plant_model_desc) in the table of plant.c, built from components:
 *
 *   top boundary (plant_top_law)  what drives the top: today the motor torque of plant_input.
 *   string                        the bodies between top and bit and their state: the two-body
 *                                 spring (twobody.c), the lumped chain (lumped.c), the wave
 *                                 (wave.c). It owns the state, the step and the energy.
 *   bit law (plant_bit_law)       the rock's torque on the bit: seed Coulomb, Karnopp+Stribeck,
 *                                 and the Richard-Germay-Detournay bit (rgd.h: torque and WOB
 *                                 from the depth of cut of the bit's own history).
 *
 * How to add a component:
 * - a bit law: a plant_bit_law in friction.c (validate, eval, hold_nm, sticks). eval returns
 *   the torque AND the weight on bit (plant_bit_out), so a rate-of-penetration / depth-of-cut
 *   law (RGD) that computes WOB from the axial state fills wob_n itself; today's laws pass
 *   plant_input.wob_n through. The lumped and wave strings call the law through the table;
 *   the 2-DOF models inline theirs (their own rhs, for speed), so a new law on the 2-DOF
 *   string is a new model file like twodof.c.
 * - a top boundary: a plant_top_law. An imposed speed or a hoist is a boundary that gives a
 *   speed instead of a torque: add a speed op to plant_top_law and let the string read it at
 *   its top node (lumped: node 0 becomes a constraint, wave: d_in = 2 w - u_0 with w imposed).
 *   rgd2dof's imposed speed (plant_params.omega_top) is its own top law: its torque op gives
 *   the torque the string takes.
 * - an axial string: a string whose state has axial positions and speeds next to the angles
 *   (plant_state_desc: positions, then speeds, then accumulators), a descriptor in plant.c
 *   that composes it with a bit law returning WOB and a hoist top; the integrator (ode.c) needs
 *   no change, it only reads the descriptor.
 * - a contact law along the string (the wall's friction on every cell, string.c): a
 *   plant_contact_law (validate, row). Unlike a bit law it acts on every cell of a distributed
 *   string: the string computes each cell's side force x contact radius at set-up
 *   (plant_side_profile over the survey), and after each internal step hands the law a row of
 *   cells with the changes their static and kinetic levels could make in that step; the law
 *   applies each cell's speed change to both invariants (the torque is untouched) and returns
 *   the energy it removes, which the string counts as dissipation. A descriptor names its law in .contact (NULL:
 *   the model refuses string friction, plant_validate).
 * - a model: a plant_model_desc (caps, validate, check_dt, omega_max, cost, setup, ops), one
 *   plant_model enum value before PLANT_MODEL_COUNT (plant_params.h), its name in the choices
 *   of plant.model (plant_params.c, in enum order) and its row in the table of plant.c. Code
 *   that depends on what a model has asks plant_model_has, never the model's name.
 */
#ifndef DRILLHIL_PLANT_IMPL_H
#define DRILLHIL_PLANT_IMPL_H

#include <math.h>

#include "plant/friction.h"
#include "plant/plant.h"
#include "plant/topdrive.h"

/* Operations on a created plant, from its model descriptor. */
typedef struct plant_ops {
    int (*step)(plant *p, const plant_input *u, double dt_s);
    void (*reset)(plant *p);
    plant_energy (*energy)(const plant *p);
    void (*observe)(plant *p); /* outputs from the state at p->t_s */
    /* the string's quasi-static breakaway (plant_string_breakaway); NULL: no string friction */
    int (*breakaway)(const plant *p, double *torque_nm, double *twist_rad);
} plant_ops;

/* Top boundary: the torque it applies at time t of the step in progress. */
typedef struct plant_top_law {
    const char *name;
    int (*validate)(const plant_params *prm, plant_diag *diag);
    double (*torque)(const plant *p, double t);
} plant_top_law;

/* What a bit law returns: rock torque on the bit [N.m], weight on bit [N], stick flag. */
typedef struct plant_bit_out {
    double torque_nm;
    double wob_n;
    int stuck;
} plant_bit_out;

/* Bit law: eval gives the rock's torque at bit speed w [rad/s] with t_ext the sum of every
 * other torque on the bit (string, viscous); memo is the plant's friction_memo (may be NULL).
 * hold_nm is the static limit the bit can be held by (0: the law never sticks); sticks = 1
 * asks the ODE step for the stick catch (ode.c). */
typedef struct plant_bit_law {
    const char *name;
    int (*validate)(const plant_params *prm, plant_diag *diag);
    void (*eval)(const plant_params *prm, const plant_input *u, double w, double t_ext, friction_memo *memo,
                 plant_bit_out *out);
    double (*hold_nm)(const plant_params *prm, const plant_input *u);
    int sticks;
} plant_bit_law;

/* Contact law along the string, on a row of n cells with invariants d, u (the speed
 * w = (d + u) / 2): the speed change delta [rad/s] friction makes on each cell after the step's
 * other forces, when its static and kinetic levels could change its speed by f x dw_static[i]
 * and f x dw_kinetic[i] in the step (level x h / cell inertia; f the pack-off factor); band is
 * the stiction speed. delta is taken off both invariants; returns the sum of
 * 4 delta w - 2 delta^2 (the energy removed, in units of the cell's energy per invariant^2). */
typedef struct plant_contact_law {
    const char *name;
    int (*validate)(const plant_params *prm, plant_diag *diag);
    double (*row)(double *d, double *u, const double *dw_static, const double *dw_kinetic, int n, double f,
                  double band);
} plant_contact_law;

extern const plant_contact_law plant_contact_coulomb;

/* The top of every model that takes a torque command: the drive (topdrive.h), its gearbox and the
 * motor's inertia; the 2-DOF models inline its torque (plant_motor_torque). */
extern const plant_top_law plant_top_motor;
extern const plant_bit_law plant_bit_seed;
extern const plant_bit_law plant_bit_karnopp;
/* The Richard-Germay-Detournay bit (rgd.h) keeps the bit's history and returns WOB from the
 * depth of cut: a stateful law, so its eval and hold_nm are NULL and its string (rgd2dof.c)
 * calls rgd.h itself; the table has its name and its parameters' validation. */
extern const plant_bit_law plant_bit_rgd;

/*
 * A model. Validation runs: the common checks (model, integrator, dt), top->validate, c_bit,
 * validate (the string's and the model's own), bit->validate, check_dt (the step against the
 * scheme: plant_check_dt_bound for the explicit integrators, the wave's cell layout).
 * omega_max (NULL: no explicit bound) also returns the fastest damping rate. cost: the bytes of
 * the private state after struct plant and the work of one step, checked against
 * PLANT_MAX_BYTES and PLANT_MAX_WORK_PER_STEP before anything is allocated; setup lays the state
 * out from p->model (zeroed) and sets substeps, size and courant_min. caps: the capabilities
 * (PLANT_CAP_*) the components do not already say (a contact law is PLANT_CAP_STRING_FRICTION,
 * the motor top PLANT_CAP_TOPDRIVE: plant_model_has).
 */
typedef struct plant_cost {
    size_t bytes;      /* the private state after struct plant */
    double work;       /* cell updates of one plant_step of dt_s (internal and axial steps x cells) */
    plant_param param; /* the parameter that sets them, for the refusal (NONE: none to name) */
    plant_param other; /* the one it combines with (sim.dt), or NONE */
    int index;         /* param's section from the bit, for a PLANT_PARAM_SECTION_* */
} plant_cost;

typedef struct plant_model_desc {
    unsigned caps;
    const plant_top_law *top;
    const plant_bit_law *bit;
    int (*validate)(const plant_params *prm, plant_diag *diag);
    int (*check_dt)(const plant_params *prm, double dt_s, plant_diag *diag);
    double (*omega_max)(const plant_params *prm, double *rate);
    void (*cost)(const plant_params *prm, double dt_s, plant_cost *c);
    int (*setup)(plant *p, plant_diag *diag);
    plant_ops ops;
    const plant_contact_law *contact; /* friction along the string, NULL: none */
} plant_model_desc;

extern const plant_model_desc plant_seed2dof_desc;
extern const plant_model_desc plant_twodof_desc;
extern const plant_model_desc plant_lumped_desc;
extern const plant_model_desc plant_wave_desc;
extern const plant_model_desc plant_rgd2dof_desc;
extern const plant_model_desc plant_rgdwave_desc;

/* The descriptor of m, or NULL. */
const plant_model_desc *plant_model_desc_get(plant_model m);

struct plant {
    const plant_model_desc *desc;
    plant_params prm;
    double dt_s; /* as created (the wave model requires it) */
    double t_s;
    plant_outputs out;
    const plant_input *u; /* input of the step in progress (NULL between steps) */
    double tm_hold;       /* zero-order-hold torque of the step in progress */
    double tm_lag;        /* top drive: the motor torque at lag_t0 (plant_top_motor) */
    double lag_t0;        /* start of the step in progress */
    int td_lags;          /* the motor torque lags the command (topdrive.torque_tau, torque_rate) */
    int td_envelope;      /* the command is clipped to the drive's envelope (topdrive.h) */
    int td_held;          /* either: plant_step holds the command over the step */
    int td_gear;          /* the gearbox is compliant: the model fills phi/omega_motor (topdrive.h) */
    double work;          /* cell updates per step (plant_cost) */
    int substeps;         /* internal steps per dt_s */
    int size;
    double courant_min;
    void *model; /* the model's private state (same block) */
};

/* Motor torque at time t for the step in progress (the motor top boundary, inline for the
 * 2-DOF models' own RK4). */
static inline double plant_torque_at(const plant *p, double t)
{
    return (p->u && p->u->torque_fn) ? p->u->torque_fn(p->u->torque_ctx, t) : p->tm_hold;
}

/* The quill torque of the motor top at time t of the step in progress: gear_ratio times the
 * command (held and clipped by plant_step), or its lag (topdrive.h) that started at lag_t0 from
 * tm_lag. Inline for the 2-DOF models' own RK4. */
static inline double plant_motor_torque(const plant *p, double t)
{
    const plant_params *q = &p->prm;
    if (!p->td_lags) {
        return q->gear_ratio * plant_torque_at(p, t);
    }
    return q->gear_ratio *
        td_lag_nm(p->tm_lag, plant_torque_at(p, p->lag_t0), t - p->lag_t0, q->topdrive_tau, q->topdrive_rate);
}

/* Weight on bit and friction scale of the step in progress (0 and 1 between steps). */
static inline double plant_wob(const plant *p)
{
    return p->u ? p->u->wob_n : 0.0;
}

static inline double plant_friction_scale(const plant *p)
{
    return p->u ? p->u->friction_scale : 1.0;
}

/*
 * ODE strings. The state vector x is described, not known: n_pos positions, then n_pos speeds
 * (speed i is the rate of position i), then accumulators integrated with the motion (work in
 * at i_work, dissipation at i_diss, and any a later string adds), n entries in all; the bit's
 * speed is x[i_bit_speed] (the stick catch). Integrating work and dissipation with the motion
 * makes the energy balance a test of the integrator.
 */
typedef struct plant_state_desc {
    size_t n_pos;
    size_t i_work;
    size_t i_diss;
    size_t i_bit_speed;
    size_t n;
} plant_state_desc;

typedef void (*plant_rhs_fn)(plant *p, double t, const double *x, double *dx);

/* Private state of an ODE string; a string with more state embeds it as its first member. */
typedef struct plant_ode {
    plant_state_desc sd;
    double *x;       /* sd.n */
    double *scratch; /* 5 sd.n */
    plant_rhs_fn rhs;
    void (*advance)(plant *p, double h); /* one step: plant_ode_step or the model's own */
    double j_catch;                      /* bit inertia for the stick catch (bit law that sticks) */
    friction_memo fmemo;                 /* last Stribeck factor (friction.h) */
} plant_ode;

static inline plant_ode *plant_ode_of(const plant *p)
{
    return (plant_ode *)p->model;
}

/* Doubles an ODE string of n_state entries needs for x and scratch. */
static inline size_t plant_ode_doubles(size_t n_state)
{
    return 6 * n_state;
}

/* Lays out x and scratch from mem (right after the model's private struct) for the state sd. */
void plant_ode_init(plant *p, double *mem, const plant_state_desc *sd, plant_rhs_fn rhs);

/*
 * Classic RK4 on the n-entry state x with rhs, k: 5 n doubles of scratch. The stages see
 * t, t+h/2, t+h/2, t+h as in the seed's listing. Inline so that a model with a fixed state
 * size can call it with a constant n and its own static rhs: the compiler then unrolls the
 * loops and inlines the rhs (no indirect call per stage) with the very same arithmetic, so
 * the results are bit-identical to the generic path (tests/unit/test_plant_models.c).
 */
static inline void plant_rk4(plant *p, double *x, double h, size_t n, plant_rhs_fn rhs, double *k)
{
    double *xt = k + 4 * n;
    const double t = p->t_s;
    const double h2 = h / 2.0;
    const double t_stage[4] = {t, t + h2, t + h2, t + h};
    const double h_next[3] = {h2, h2, h}; /* stage s+1 starts at x + h_next[s] k_s */
    const double *xs = x;
    /* One call site in a loop rather than four: the inliner then takes a model's rhs; with a
     * constant n the unrolled stages keep the state in registers. */
#pragma GCC unroll 4
    for (size_t s = 0; s < 4; s++) {
        const double *ks = k + s * n;
        rhs(p, t_stage[s], xs, k + s * n);
        if (s < 3) {
#pragma GCC unroll 8
            for (size_t i = 0; i < n; i++) {
                xt[i] = x[i] + h_next[s] * ks[i];
            }
            xs = xt;
        }
    }
#pragma GCC unroll 8
    for (size_t i = 0; i < n; i++) {
        x[i] += h / 6.0 * (k[i] + 2.0 * k[n + i] + 2.0 * k[2 * n + i] + k[3 * n + i]);
    }
}

/* The explicit integrators' stable h omega on the imaginary axis (plant.c, plant_dt_max): RK4
 * 2 sqrt(2), symplectic Euler 2. */
static inline double plant_h_omega_max(plant_integrator integrator)
{
    return integrator == PLANT_RK4 ? 2.0 * sqrt(2.0) : 2.0;
}

/* ode.c: one step of the ODE state with its rhs and p->prm.integrator. */
void plant_ode_step(plant *p, double h);
/* ode.c: the ops shared by the ODE strings (step with the stick catch, reset, energy). */
int plant_ode_run(plant *p, const plant_input *u, double dt_s);
void plant_ode_reset(plant *p);
/* The stored energy is the string's (stored); work and dissipation are the accumulators. */
plant_energy plant_ode_energy(const plant *p, double stored_j);
/* check_dt of the explicit integrators: dt_s against plant_dt_max. */
int plant_check_dt_bound(const plant_params *prm, double dt_s, plant_diag *diag);

/* twobody.c: the two-body string of seed2dof and twodof (angles, speeds, work, dissipation).
 * With the gearbox on (td_gear_on) the motor is a third body: the state is [phi_top, phi_bit,
 * theta, w_top, w_bit, Omega, work in, dissipated] (PLANT_TWOBODY_GEAR_STATE) and the model's
 * rhs is wrapped by plant_twobody_gear_rhs (the generic integrator of ode.c). */
#define PLANT_TWOBODY_STATE 6
#define PLANT_TWOBODY_GEAR_STATE 8
int plant_twobody_validate(const plant_params *q, plant_diag *diag);
double plant_twobody_omega_max(const plant_params *q, double *rate);
/* plant_check_dt_bound, then the gear's stiffness against the exact bound of the three bodies. */
int plant_twobody_check_dt(const plant_params *q, double dt_s, plant_diag *diag);
void plant_twobody_cost(const plant_params *prm, double dt_s, plant_cost *c);
plant_energy plant_twobody_energy(const plant *p);
/* The state in the two-body layout: the state itself, or with the gearbox its string's entries
 * copied into buf. */
const double *plant_twobody_x(const plant *p, double buf[PLANT_TWOBODY_STATE]);
void plant_twobody_observe(plant *p, double string_nm, double bit_nm, int stuck);
/* A two-body rhs with the quill torque tq [N.m] given (x, dx in the two-body layout). */
typedef void (*plant_twobody_core)(plant *p, double tq, const double *x, double *dx);
/* The gear's state from the string's under the core law: the quill takes the gear's torque. */
void plant_twobody_gear_rhs(plant *p, double t, const double *x, double *dx, plant_twobody_core core);
/* Lays out the state, the rhs and the model's own RK4 (used when prm.integrator is rk4); with the
 * gearbox on, gear_rhs and the generic integrator. */
int plant_twobody_setup(plant *p, plant_diag *diag, plant_rhs_fn rhs, void (*rk4)(plant *p, double h),
                        plant_rhs_fn gear_rhs);

/* string.c: common checks of the distributed strings (lumped, wave): g, rho, damping, the tubes
 * or the sections. */
int plant_tube_validate(const plant_params *q, plant_diag *diag);

/* string.c: the sections from the top down (the pipe and BHA fields, or section[] reversed);
 * returns their number. */
int plant_string_sections(const plant_params *q, plant_section top_down[PLANT_MAX_SECTIONS]);
/* Total length of the string [m] (= the bit's measured depth). */
double plant_string_length(const plant_params *q);

/* The hole at a measured depth: inclination [rad], and the build and turn rates [rad/m] of the
 * minimum-curvature arc there (its curvature is sqrt(build^2 + (turn sin inc)^2) = dogleg / length). */
typedef struct plant_hole {
    double inc;
    double build;
    double turn;
} plant_hole;
plant_hole plant_survey_at(const plant_params *q, double md);

/* Side force x contact radius [N.m] of the n cells of length dx of section s whose top is at
 * md_top, into nr[0..n-1] (top first). *tension: the tension at the section's bottom on entry,
 * at its top on return (the weight of the string below). */
void plant_side_profile(const plant_params *q, const plant_section *s, double md_top, int n, double dx, double *tension,
                        double *nr);

/* A model whose axial string hangs vertically (no axial weight or drag along a deviated well):
 * 0, or -EINVAL at the first inclined station (PLANT_REASON_VERTICAL_ONLY; hook: on the hook). */
int plant_survey_vertical_only(const plant_params *q, int hook, plant_diag *diag);

/* Standard gravity [m/s^2]: the weights of the string and the BHA. */
#define PLANT_GRAVITY 9.80665

/* Polar moment of an annulus [m^4]. */
static inline double plant_polar_moment(double od, double id)
{
    return UNITS_PI * (od * od * od * od - id * id * id * id) / 32.0;
}

#endif
