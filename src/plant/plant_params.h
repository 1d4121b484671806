/*
 * plant_params.h - what a plant is made of: the model and integrator choices, the parameters
 * (plant_params), their names (plant_param), and the one table that declares each parameter
 * once (plant_params.c): configuration key, where it lives in plant_params, type, unit,
 * default, bounds, the capability a model needs to read it or to change it during a run, and
 * a one-line doc. plant_params_default, the configuration's keys (src/config/preset.c), `drillhil
 * config`, docs/configuration.md, the diagnostics (plant_param_key) and plant_set_param all read it.
 *
 * plant.h includes this header: a user of the plant needs nothing else. The part below "For the
 * plant's components" is shared by the files of src/plant (refusals and bound checks).
 *
 * Error convention: the helpers return 0 or the negative errno they are given, and fill a
 * plant_diag (which parameter, why, the numbers) when one is given.
 */
#ifndef DRILLHIL_PLANT_PARAMS_H
#define DRILLHIL_PLANT_PARAMS_H

#include <stddef.h>

typedef enum plant_model {
    PLANT_SEED2DOF = 0,
    PLANT_TWODOF,
    PLANT_LUMPED,
    PLANT_WAVE,
    PLANT_RGD2DOF,
    PLANT_RGDWAVE,
    PLANT_MODEL_COUNT
} plant_model;

typedef enum plant_integrator {
    PLANT_RK4 = 0,    /* classic explicit 4th-order Runge-Kutta */
    PLANT_SYMPLECTIC, /* semi-implicit (symplectic) Euler: speeds first, then angles */
    PLANT_INTEGRATOR_COUNT
} plant_integrator;

#define PLANT_MAX_SECTIONS 8
#define PLANT_MAX_STATIONS 256

/** One uniform section of a string of sections (plant_params.section[], from the bit up). */
typedef struct plant_section {
    double length;         /* m */
    double polar_moment;   /* m^4 */
    double area;           /* m^2 of steel: the weight per metre is rho area g */
    double contact_radius; /* m: the arm of the wall's friction (tool joint or body od / 2) */
    double g;              /* shear modulus, Pa */
    double rho;            /* density, kg/m^3 */
    double damping;        /* distributed viscous damping, N.m.s/rad per m */
    double damping_beta;   /* s: internal (Kelvin-Voigt) damping, torque G I_p (theta' + beta w') */
} plant_section;

/** A survey station: measured depth [m], inclination and azimuth [rad]. */
typedef struct plant_station {
    double md;
    double inc;
    double azi;
} plant_station;

/** How the BHA is held (hook.mode, rgd2dof; docs/model.md "The hook"). */
typedef enum plant_hook_mode {
    PLANT_HOOK_WEIGHT = 0, /* the constant applied weight W_0 = plant_input.wob_n at the BHA */
    PLANT_HOOK_DRILLER,    /* a hook on an axial string, its block moved by the auto-driller */
    PLANT_HOOK_SPEED,      /* the same hook, its block moved at the constant hook_block_speed (tripping) */
    PLANT_HOOK_MODE_COUNT
} plant_hook_mode;

/** How the side force of the wall on the string is computed (string.side_force). */
typedef enum plant_side_force {
    PLANT_SIDE_WEIGHT = 0,     /* buoyed weight x sin(inclination) */
    PLANT_SIDE_WEIGHT_TENSION, /* Johancsik: adds tension x curvature (tension 0 at the bit) */
    PLANT_SIDE_FORCE_COUNT
} plant_side_force;

/** What TD_FB's torque is (topdrive.torque_feedback, topdrive.h). */
typedef enum plant_td_torque {
    PLANT_TD_TORQUE_STRING = 0, /* the string torque below the quill: a torque sub */
    PLANT_TD_TORQUE_MOTOR,      /* the motor's torque estimated from its current (lag, ripple) */
    PLANT_TD_TORQUE_COUNT
} plant_td_torque;

/** Every model parameter; a model reads only the ones it needs (see docs/configuration.md). */
typedef struct plant_params {
    plant_model model;
    plant_integrator integrator; /* ODE models; the wave model has its own scheme */
    /* lumped inertias at the ends (2-DOF: the two bodies; lumped/wave: top drive, bit) */
    double j_top; /* kg.m^2 */
    double j_bit; /* kg.m^2 */
    /* 2-DOF string */
    double k; /* N.m/rad */
    double c; /* N.m.s/rad */
    /* viscous damping at the ends */
    double c_top; /* N.m.s/rad */
    double c_bit; /* N.m.s/rad */
    /* seed2dof Coulomb torques (plain sgn) */
    double t_coulomb_top; /* N.m */
    double t_coulomb_bit; /* N.m */
    /* bit friction: Karnopp + Stribeck, T_s = mu_static * WOB * r_bit */
    double r_bit; /* m */
    double mu_static;
    double mu_coulomb;
    double gamma; /* Stribeck decay, dimensionless */
    double v_f;   /* rad/s */
    double d_v;   /* rad/s, Karnopp zero-speed band */
    /* distributed string (lumped, wave) */
    double g;                             /* shear modulus, Pa */
    double rho;                           /* density, kg/m^3 */
    double pipe_od, pipe_id, pipe_length; /* m */
    double bha_od, bha_id, bha_length;    /* m (bha_length 0: no collar section) */
    double damping;                       /* distributed viscous damping, N.m.s/rad per m of string */
    double damping_beta;                  /* s, internal (Kelvin-Voigt) damping of the pipe and BHA */
    int n_segments;                       /* lumped */
    int n_cells;                          /* wave: target total number of cells */
    /* a string of sections (lumped, wave): when n_sections > 0 they replace pipe and BHA */
    int n_sections;                            /* 0: the pipe and BHA fields above */
    plant_section section[PLANT_MAX_SECTIONS]; /* section[0] is at the bit */
    /* the well: the string hangs from MD 0 at the top to its length at the bit */
    int n_stations;                           /* 0: vertical */
    plant_station survey[PLANT_MAX_STATIONS]; /* increasing md */
    double mud_density;                       /* kg/m^3, buoyancy (0 = in air) */
    /* Coulomb friction of the wall along the string (wave): 0 coefficients = none */
    plant_side_force side_force;
    double string_mu_static;  /* static level, within the stiction band */
    double string_mu_kinetic; /* kinetic level, outside it */
    double stiction_speed;    /* rad/s, the band |w| < stiction_speed */
    /* top drive (lumped, wave; the defaults are an ideal torque source at the quill) */
    double topdrive_tau;  /* s, first-order lag of the motor torque (0: none) */
    double topdrive_rate; /* N.m/s at the motor, rate limit of the motor torque (+inf: none) */
    double gear_ratio;    /* quill torque / motor torque (1: direct drive) */
    double motor_inertia; /* kg.m^2 at the motor, reflected to the quill as gear_ratio^2 x */
    /* the drive's torque-speed envelope (topdrive.h; +inf: no limit) */
    double motor_torque_max; /* N.m at the motor, rated torque */
    double motor_power_max;  /* W */
    double motor_base_speed; /* rad/s at the motor: constant power above it */
    double motor_speed_max;  /* rad/s at the motor: no motoring torque above it */
    /* the drive's estimates in TD_FB (topdrive.h, read by sim/loop.c) */
    int td_encoder_counts;              /* per motor revolution; 0: the exact top speed */
    double td_speed_tau;                /* s, the speed estimate's filter (0: none) */
    plant_td_torque td_torque_feedback; /* what TD_FB's torque is */
    double td_current_tau;              /* s, lag of the torque estimate (0: none) */
    double td_ripple;                   /* relative amplitude of the torque estimate's ripple */
    int td_ripple_per_rev;              /* ripple periods per motor revolution */
    /* the gearbox between the motor and the quill (every model with the motor top; topdrive.h) */
    double td_gear_stiffness; /* N.m/rad at the quill, the teeth in contact (+inf: rigid, no backlash) */
    double td_backlash;       /* rad at the quill, the whole dead band */
    double td_gear_damping;   /* N.m.s/rad at the quill, while in contact */
    /* Richard-Germay-Detournay bit and BHA (rgd2dof, rgd.h) */
    double omega_top;   /* rad/s, the imposed top speed (drive.speed_rpm through the configuration) */
    double bha_mass;    /* kg, axial inertia of the BHA */
    double rgd_a;       /* m, bit radius */
    double rgd_epsilon; /* Pa, intrinsic specific energy of the rock */
    double rgd_zeta;    /* ratio of the cutting forces, vertical / horizontal */
    double rgd_sigma;   /* Pa, contact stress under the wear flats */
    double rgd_l;       /* m, total length of the wear flats */
    double rgd_mu;      /* friction coefficient of the wear flats */
    double rgd_gamma;   /* bit geometry number of the frictional torque */
    double rgd_min_rpm; /* rpm: the slowest mean bit rotation the history covers (set-up size) */
    double rgd_kick;    /* initial bit speed / omega_top (1: exactly the steady state) */
    int rgd_blades;     /* N, blades of the bit */
    /* a formation change: below this measured depth of the bit the rock's strengths are these */
    double rgd_step_depth;   /* m (+inf: none) */
    double rgd_step_epsilon; /* Pa (0: rgd_epsilon) */
    double rgd_step_sigma;   /* Pa (0: rgd_sigma) */
    /* The hook (rgd2dof): in PLANT_HOOK_DRILLER the pipe (pipe_od, pipe_id, pipe_length, rho,
     * young) is an axial spring k_ax = young A / pipe_length between the block and the BHA, the
     * string's buoyed weight hangs from the hook, and the block's speed is the auto-driller's PI
     * on the WOB error (plant_input.wob_n the setpoint, the WOB the driller sees the hook's). */
    plant_hook_mode hook_mode;
    double young;          /* Pa, Young's modulus of the pipe */
    double hook_height;    /* m, the bit above the bottom at t = 0 (>= 0; 0: just touching) */
    double hook_kp;        /* m/s per N of WOB error */
    double hook_ki;        /* m/s per N.s of integrated WOB error */
    double hook_max_speed; /* m/s, the block's speed limit (both ways) */
    /* m/s, PLANT_HOOK_SPEED: the block's speed, down positive (< 0: picking up) */
    double hook_block_speed;
    /* faults a run turns on (drillhil test's fault catalogue, docs/testing.md); the defaults change nothing */
    double torque_limit; /* N.m at the motor: the drive's available torque, |T_m| clamped to it (+inf: none) */
    double pack_off;     /* the friction along the string x this factor (wave with string friction; 1: none) */
    double part_depth;   /* m below the top where the string has parted (twodof: anywhere; +inf: intact) */
} plant_params;

/** The parameter a set-up refused; plant_param_key() gives its configuration key. */
typedef enum plant_param {
    PLANT_PARAM_NONE = 0, /* no parameter at fault (NULL prm, out of memory) */
    PLANT_PARAM_MODEL,
    PLANT_PARAM_INTEGRATOR,
    PLANT_PARAM_DT, /* the step dt_s: configuration key sim.dt */
    PLANT_PARAM_J_TOP,
    PLANT_PARAM_J_BIT,
    PLANT_PARAM_K,
    PLANT_PARAM_C,
    PLANT_PARAM_C_TOP,
    PLANT_PARAM_C_BIT,
    PLANT_PARAM_T_COULOMB_TOP,
    PLANT_PARAM_T_COULOMB_BIT,
    PLANT_PARAM_R_BIT,
    PLANT_PARAM_MU_STATIC,
    PLANT_PARAM_MU_COULOMB,
    PLANT_PARAM_GAMMA,
    PLANT_PARAM_V_F,
    PLANT_PARAM_D_V,
    PLANT_PARAM_G,
    PLANT_PARAM_RHO,
    PLANT_PARAM_PIPE_OD,
    PLANT_PARAM_PIPE_ID,
    PLANT_PARAM_PIPE_LENGTH,
    PLANT_PARAM_BHA_OD,
    PLANT_PARAM_BHA_ID,
    PLANT_PARAM_BHA_LENGTH,
    PLANT_PARAM_DAMPING,
    PLANT_PARAM_DAMPING_BETA,
    PLANT_PARAM_N_SEGMENTS,
    PLANT_PARAM_N_CELLS,
    /* a section's parameter: plant_diag.index is the section (0 at the bit) */
    PLANT_PARAM_SECTION_LENGTH,
    PLANT_PARAM_SECTION_POLAR_MOMENT,
    PLANT_PARAM_SECTION_AREA,
    PLANT_PARAM_SECTION_CONTACT_RADIUS,
    PLANT_PARAM_SECTION_G,
    PLANT_PARAM_SECTION_RHO,
    PLANT_PARAM_SECTION_DAMPING,
    PLANT_PARAM_SECTION_DAMPING_BETA,
    PLANT_PARAM_N_SECTIONS,
    PLANT_PARAM_SURVEY, /* plant_diag.index is the station */
    PLANT_PARAM_MUD_DENSITY,
    PLANT_PARAM_SIDE_FORCE,
    PLANT_PARAM_STRING_MU_STATIC,
    PLANT_PARAM_STRING_MU_KINETIC,
    PLANT_PARAM_STICTION_SPEED,
    PLANT_PARAM_TOPDRIVE_TAU,
    PLANT_PARAM_TOPDRIVE_RATE,
    PLANT_PARAM_GEAR_RATIO,
    PLANT_PARAM_MOTOR_INERTIA,
    PLANT_PARAM_OMEGA_TOP,
    PLANT_PARAM_BHA_MASS,
    PLANT_PARAM_RGD_A,
    PLANT_PARAM_RGD_EPSILON,
    PLANT_PARAM_RGD_ZETA,
    PLANT_PARAM_RGD_SIGMA,
    PLANT_PARAM_RGD_L,
    PLANT_PARAM_RGD_MU,
    PLANT_PARAM_RGD_GAMMA,
    PLANT_PARAM_RGD_MIN_RPM,
    PLANT_PARAM_RGD_KICK,
    PLANT_PARAM_RGD_BLADES,
    PLANT_PARAM_HOOK_MODE,
    PLANT_PARAM_YOUNG,
    PLANT_PARAM_HOOK_HEIGHT,
    PLANT_PARAM_HOOK_KP,
    PLANT_PARAM_HOOK_KI,
    PLANT_PARAM_HOOK_MAX_SPEED,
    PLANT_PARAM_RGD_STEP_DEPTH,
    PLANT_PARAM_RGD_STEP_EPSILON,
    PLANT_PARAM_RGD_STEP_SIGMA,
    PLANT_PARAM_TORQUE_LIMIT,
    PLANT_PARAM_PACK_OFF,
    PLANT_PARAM_PART_DEPTH,
    PLANT_PARAM_MOTOR_TORQUE_MAX,
    PLANT_PARAM_MOTOR_POWER_MAX,
    PLANT_PARAM_MOTOR_BASE_SPEED,
    PLANT_PARAM_MOTOR_SPEED_MAX,
    PLANT_PARAM_TD_ENCODER_COUNTS,
    PLANT_PARAM_TD_SPEED_TAU,
    PLANT_PARAM_TD_TORQUE_FEEDBACK,
    PLANT_PARAM_TD_CURRENT_TAU,
    PLANT_PARAM_TD_RIPPLE,
    PLANT_PARAM_TD_RIPPLE_PER_REV,
    PLANT_PARAM_TD_GEAR_STIFFNESS,
    PLANT_PARAM_TD_BACKLASH,
    PLANT_PARAM_TD_GEAR_DAMPING,
    PLANT_PARAM_HOOK_BLOCK_SPEED,
    PLANT_PARAM_COUNT
} plant_param;

/** Why it was refused; the fields of plant_diag each reason uses are listed. */
typedef enum plant_reason {
    PLANT_REASON_NONE = 0,
    PLANT_REASON_NO_PARAMS,        /* prm is NULL */
    PLANT_REASON_UNKNOWN,          /* model/integrator/hook mode not one of the enum (value) */
    PLANT_REASON_NOT_POSITIVE,     /* must be > 0 (value) */
    PLANT_REASON_NOT_POSITIVE_FOR, /* must be > 0 for diag.model (value) */
    PLANT_REASON_NEGATIVE,         /* must be >= 0 (value) */
    PLANT_REASON_BELOW_OTHER,      /* must be >= diag.other (value, limit = other's value) */
    PLANT_REASON_OUTSIDE,          /* must be in (0, limit) m (value) */
    PLANT_REASON_NOT_BELOW_OTHER,  /* must be >= 0 and < diag.other (value) */
    PLANT_REASON_TOO_FEW,          /* count must be >= limit (value) */
    PLANT_REASON_DT_UNSTABLE,      /* -ERANGE: dt value > limit (omega_max, model, integrator) */
    PLANT_REASON_TOO_MANY_CELLS,   /* -ERANGE: n_cells value at dt limit: too many cells/steps */
    PLANT_REASON_CELLS_MISFIT,     /* -ERANGE: the cells do not fit dt (other = PLANT_PARAM_DT) */
    PLANT_REASON_NOT_INCREASING,   /* survey: station index's md (value) <= the previous (limit) */
    PLANT_REASON_ABOVE,            /* must be <= limit (value) */
    PLANT_REASON_NOT_FOR_MODEL,    /* not supported by diag.model (value) */
    PLANT_REASON_NO_MEMORY,        /* -ENOMEM */
    PLANT_REASON_NOT_RUNTIME,      /* plant_set_param: cannot change during a run on diag.model (value) */
    PLANT_REASON_HISTORY_TOO_LONG, /* -ERANGE: value with diag.other needs more than limit samples */
    PLANT_REASON_TOO_MUCH_WORK,    /* -ERANGE: need cell updates per step > limit (value, other: with it) */
    PLANT_REASON_TOO_MUCH_MEMORY,  /* -ERANGE: need bytes > limit (value, other: with it) */
    PLANT_REASON_VERTICAL_ONLY,    /* survey station index inclined (value deg): diag.model's axial string
                                    * hangs vertically (other = PLANT_PARAM_HOOK_MODE: on the hook) */
    PLANT_REASON_NEEDS_OTHER,      /* value needs diag.other to be set (finite) */
    PLANT_REASON_ZERO_OR_AT_LEAST  /* must be 0 (its default meaning) or >= limit (value) */
} plant_reason;

/** Structured result of plant_validate / plant_create (all zero when they return 0). */
typedef struct plant_diag {
    plant_param param; /* the refused parameter */
    plant_param other; /* the parameter it was checked against, or PLANT_PARAM_NONE */
    plant_reason reason;
    double value;     /* the refused value (counts as doubles) */
    double limit;     /* the bound it broke (see plant_reason) */
    double omega_max; /* PLANT_REASON_DT_UNSTABLE: highest natural frequency, rad/s */
    plant_model model;
    plant_integrator integrator;
    int index;   /* the section or survey station of a PLANT_PARAM_SECTION_* / SURVEY refusal */
    double need; /* PLANT_REASON_TOO_MUCH_*: what the model would need (cell updates per step, bytes) */
} plant_diag;

/*
 * Model capabilities (plant_model_desc.caps in plant.c, plant_model_has): what code asks of a
 * model instead of its name. The PLANT_CAP_RT_* say which parameters the model reads from its
 * parameters at every step, so that plant_set_param may change them between steps.
 */
#define PLANT_CAP_AXIAL 0x001u           /* the BHA's axial motion: WOB, ROP, depth; it may hang from the hook */
#define PLANT_CAP_SECTIONS 0x002u        /* a distributed string of pipe/BHA tubes or [section.NAME]s */
#define PLANT_CAP_STRING_FRICTION 0x004u /* Coulomb friction of the wall along the string (a contact law) */
#define PLANT_CAP_TOPDRIVE 0x008u        /* the top drive: envelope, lag, rate limit, motor inertia, estimates */
#define PLANT_CAP_RT_BIT_MU 0x010u       /* run time: the bit's friction coefficients */
#define PLANT_CAP_RT_COULOMB 0x020u      /* run time: the seed's Coulomb torques */
#define PLANT_CAP_RT_STRING_C 0x040u     /* run time: the 2-DOF string's damping plant.c */
#define PLANT_CAP_RT_END_DAMPERS 0x080u  /* run time: the viscous dampers at the top and the bit */
#define PLANT_CAP_RT_TORQUE_LIMIT 0x100u /* run time: the drive's torque limit (a motor torque input) */
#define PLANT_CAP_RT_PACK_OFF 0x200u     /* run time: the factor on the friction along the string */
#define PLANT_CAP_RT_PART 0x400u         /* run time: the string parts (twist-off) */
#define PLANT_CAP_GEARBOX 0x800u         /* the gearbox's compliance and backlash: the motor a body of its own */

/* How a parameter's value is held. */
typedef enum plant_value_type {
    PLANT_VALUE_NONE = 0, /* PLANT_PARAM_NONE only */
    PLANT_VALUE_DOUBLE,
    PLANT_VALUE_INT,
    PLANT_VALUE_CHOICE, /* an enum stored as int: choices[value] names it */
    PLANT_VALUE_TEXT    /* held as text by the configuration (the well, the sections), resolved into plant_params */
} plant_value_type;

/* Bounds flags, the values of the configuration's (config.h CONFIG_MIN_OPEN, CONFIG_INF_OK). */
#define PLANT_BOUND_MIN_OPEN 1u /* the value must be > min (not >=) */
#define PLANT_BOUND_INF_OK 2u   /* +inf is admitted besides [min, max] */

#define PLANT_NO_FIELD ((size_t)-1) /* plant_param_info.offset: not a field of plant_params */

/** One parameter, declared once (the table of plant_params.c). */
typedef struct plant_param_info {
    const char *key; /* configuration key ("plant.j_top"; "section.*.g" for a section's) */
    plant_value_type type;
    size_t offset;              /* of its field in plant_params; PLANT_NO_FIELD: the configuration holds it */
    const char *unit;           /* SI unit as configured; "1" for a pure number, "" for a choice or text */
    double def;                 /* default (a choice's index); text: empty */
    double min, max;            /* DOUBLE, INT: [min, max], or (min, max] with PLANT_BOUND_MIN_OPEN: what the
                                 * configuration admits; the model's own rules may ask more (j_bit > 0) */
    unsigned flags;             /* PLANT_BOUND_* */
    unsigned needs;             /* PLANT_CAP_*: a model without it refuses a value other than the default */
    unsigned runtime;           /* PLANT_CAP_RT_*: a model with it can change the value during a run; 0: never */
    const char *const *choices; /* CHOICE: NULL-terminated names, index = value */
    const char *rule;           /* a bound beyond min/max that the plant checks (the stability bound), or "" */
    const char *doc;            /* one line */
} plant_param_info;

/** The row of param (every plant_param has one, PLANT_PARAM_NONE's key is ""), or NULL past the end. */
const plant_param_info *plant_param_info_get(plant_param param);

/** Fills prm with every row's default: the seed-lab values (seed2dof, RK4) and neutral ones elsewhere. */
void plant_params_default(plant_params *prm);

/** Configuration key of a parameter ("plant.j_top", "sim.dt"; "" for PLANT_PARAM_NONE). */
const char *plant_param_key(plant_param param);

/** The names of the models ("seed2dof", ...: the choices of plant.model) and integrators. */
const char *plant_model_name(plant_model m);
/** The model named name ("seed2dof", "twodof", "lumped", "wave", "rgd2dof", "rgdwave"): 0, or -ENOENT. */
int plant_model_find(const char *name, plant_model *m);
const char *plant_integrator_name(plant_integrator i);

/** Nonzero when a coefficient of friction along the string is set. */
static inline int plant_string_has_friction(const plant_params *q)
{
    return q->string_mu_static > 0.0 || q->string_mu_kinetic > 0.0;
}

/* ---- For the plant's components (src/plant) ---- */

/** The double field of q that param names, or NULL (not a double of plant_params). */
double *plant_param_field(plant_params *q, plant_param param);

/** A sign rule: the double parameter param must be > 0 (strict) or >= 0 (a model's own rule,
 * stricter than the table's bounds where the model needs it, e.g. j_bit > 0 for the wave). */
typedef struct plant_sign_rule {
    plant_param param;
    int strict;
} plant_sign_rule;

/** Applies the rules in order: 0, or -EINVAL with diag at the first parameter refused. */
int plant_check_signs(const plant_params *q, const plant_sign_rule *rules, size_t n, plant_diag *diag);

/** Fills diag (may be NULL) and returns rc. */
int plant_refuse(plant_diag *diag, int rc, plant_param param, plant_reason reason, double value, double limit);
/** The same for a check of param against other (diag->other). */
int plant_refuse_against(plant_diag *diag, int rc, plant_param param, plant_param other, plant_reason reason,
                         double value, double limit);

#endif
