/*
 * rgd2dof.c - the lumped axial-torsional model of Richard, Germay & Detournay (2007)
 * (docs/model.md, "rgd2dof"): the top turns at the imposed omega_top, the string is the
 * torsional spring k, the BHA has inertia j_bit and mass bha_mass, and the bit is the RGD law
 * of rgd.h:
 *   I w' = k (theta0 + Omega_0 t - Phi) + c (Omega_0 - w) - T,   M V' = W_0 - W
 * with W_0 the applied weight (plant_input.wob_n) and c (plant.c) the string's dashpot, the
 * damping of the published model's one torsional mode (0 in the publication). Set-valued contact: a bit that would turn
 * backwards is stopped, and sticks (neither turns nor penetrates) while the string's torque is
 * below what the rock can hold (plant_rgd_bit_hold_nm); a bit that would stop moving down is held
 * by the wear flats while they can carry the net weight.
 *
 * Step: semi-implicit Euler (speeds from the forces at the step's start, then positions from
 * the new speeds), the depth of cut from the history at the new angle. The history for t <= 0
 * is steady drilling at the first step's weight on bit: Phi = Omega_0 t, U = V_0 t, the string
 * wound to the steady torque; at t = 0 the bit turns at rgd_kick x Omega_0.
 *
 * The hook (hook_mode PLANT_HOOK_DRILLER, hook.h): W_0 is instead the weight the axial string
 * leaves on the BHA, k_ax (z - x), from the block's travel z and the BHA's advance x at the
 * step's start; the auto-driller then moves the block for the next step. The bit starts
 * hook_height above a flat bottom, turning at rgd_kick x Omega_0 in an untwisted string, and
 * off bottom the rock does nothing (only c_bit, the BHA's viscous friction, acts; implicit, so
 * it needs no bound on the step); it tags bottom when its advance reaches hook_height.
 */
#include <errno.h>
#include <math.h>

#include "plant/hook.h"
#include "plant/plant_impl.h"
#include "plant/rgd.h"
#include "units.h"

/* The longest history plant_create allocates (3 doubles a sample). */
#define RGD_MAX_SAMPLES ((size_t)1 << 24)

typedef struct rgd2dof_state {
    rgd_bit bit;
    double phi, w; /* bit angle [rad], speed [rad/s] */
    double theta0; /* top angle at t = 0 [rad]: the steady twist */
    double work, diss;
    double axial;    /* the part of work on the axial motion */
    plant_hook hook; /* hook_mode PLANT_HOOK_DRILLER */
    int started;     /* the history has been laid (first step) */
} rgd2dof_state;

static rgd2dof_state *rgd_of(const plant *p)
{
    return (rgd2dof_state *)p->model;
}

static double top_angle(const plant *p, double t)
{
    return rgd_of(p)->theta0 + p->prm.omega_top * t;
}

/* The imposed-speed top applies whatever torque the string's spring takes. */
static double imposed_torque(const plant *p, double t)
{
    return p->prm.k * (top_angle(p, t) - rgd_of(p)->phi);
}

/* The string's dashpot c (plant.c) in parallel with the spring, at the bit speed w: the torque
 * the string adds for the twist rate Omega_0 - w. */
static double dashpot_torque(const plant *p, double w)
{
    return p->prm.c * (p->prm.omega_top - w);
}

/* Forward, and not slower than the history covers (rgd.min_rpm): the values in rpm. */
static int imposed_validate(const plant_params *q, plant_diag *diag)
{
    const double rpm = units_rpm(q->omega_top);
    if (!(q->omega_top > 0.0) || !isfinite(q->omega_top)) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_OMEGA_TOP, PLANT_REASON_NOT_POSITIVE, rpm, 0.0);
    }
    if (rpm < q->rgd_min_rpm) {
        return plant_refuse_against(diag, -EINVAL, PLANT_PARAM_OMEGA_TOP, PLANT_PARAM_RGD_MIN_RPM,
                                    PLANT_REASON_BELOW_OTHER, rpm, q->rgd_min_rpm);
    }
    return 0;
}

static const plant_top_law plant_top_imposed = {"imposed-speed", imposed_validate, imposed_torque};

static int hooked(const plant_params *q)
{
    return plant_hook_on(q);
}

static int rgd2dof_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule rules[] = {{PLANT_PARAM_J_BIT, 1}, {PLANT_PARAM_K, 1}, {PLANT_PARAM_BHA_MASS, 1}};
    int rc = plant_check_signs(q, rules, sizeof rules / sizeof rules[0], diag);
    if (rc < 0 || (rc = plant_survey_vertical_only(q, hooked(q), diag)) < 0) {
        return rc; /* the lumped string has no well around it */
    }
    return !hooked(q) ? rc : plant_hook_validate(q, diag);
}

/* Torsional sqrt(k / I) and axial sqrt((a zeta epsilon N + k_ax) / M): the regenerative cut is
 * a spring of N W_c / d on the BHA's mass, the axial string another. */
static double rgd2dof_omega_max(const plant_params *q, double *rate)
{
    *rate = 0.0;
    double axial = q->rgd_a * q->rgd_zeta * q->rgd_epsilon * (double)q->rgd_blades;
    if (hooked(q)) {
        axial += plant_hook_stiffness(q);
    }
    return sqrt(fmax(q->k / q->j_bit, axial / q->bha_mass));
}

/* Semi-implicit Euler: h omega_max < 2; and the history must fit. */
static int rgd2dof_check_dt(const plant_params *q, double dt_s, plant_diag *diag)
{
    double rate;
    const double w = rgd2dof_omega_max(q, &rate);
    if (dt_s * w >= 2.0) {
        (void)plant_refuse(diag, -ERANGE, PLANT_PARAM_DT, PLANT_REASON_DT_UNSTABLE, dt_s, 2.0 / w);
        if (diag) {
            diag->omega_max = w;
            diag->model = q->model;
            diag->integrator = PLANT_SYMPLECTIC;
        }
        return -ERANGE;
    }
    /* the auto-driller's loop on the string's spring decays at k_ax kp: explicit, it must not
     * overshoot within a step */
    if (hooked(q) && dt_s * plant_hook_stiffness(q) * q->hook_kp > 1.0) {
        return plant_refuse_against(diag, -ERANGE, PLANT_PARAM_HOOK_KP, PLANT_PARAM_DT, PLANT_REASON_ABOVE, q->hook_kp,
                                    1.0 / (dt_s * plant_hook_stiffness(q)));
    }
    if (plant_rgd_capacity(units_rad_s(q->rgd_min_rpm), q->rgd_blades, dt_s, RGD_MAX_SAMPLES) == 0) {
        return plant_refuse_against(diag, -ERANGE, PLANT_PARAM_RGD_MIN_RPM, PLANT_PARAM_DT,
                                    PLANT_REASON_HISTORY_TOO_LONG, q->rgd_min_rpm, (double)RGD_MAX_SAMPLES);
    }
    return 0;
}

/* The bit's history is the memory; a step is one body pair and an O(1) look-up in it. */
static void rgd2dof_cost(const plant_params *q, double dt_s, plant_cost *c)
{
    const size_t cap = plant_rgd_capacity(units_rad_s(q->rgd_min_rpm), q->rgd_blades, dt_s, RGD_MAX_SAMPLES);
    *c = (plant_cost){.bytes = sizeof(rgd2dof_state) + 3 * cap * sizeof(double),
                      .work = 1.0,
                      .param = PLANT_PARAM_RGD_MIN_RPM,
                      .other = PLANT_PARAM_DT};
}

static int rgd2dof_setup(plant *p, plant_diag *diag)
{
    (void)diag; /* check_dt refused a history that does not fit */
    rgd2dof_state *r = rgd_of(p);
    const size_t cap = plant_rgd_capacity(units_rad_s(p->prm.rgd_min_rpm), p->prm.rgd_blades, p->dt_s, RGD_MAX_SAMPLES);
    double *mem = (double *)(r + 1);
    plant_rgd_history_init(&r->bit.hist, mem, mem + cap, mem + 2 * cap, cap);
    p->size = 1;
    return 0;
}

static void rgd2dof_reset(plant *p)
{
    rgd2dof_state *r = rgd_of(p);
    const rgd_history h = r->bit.hist;
    *r = (rgd2dof_state){.w = p->prm.rgd_kick * p->prm.omega_top};
    r->bit.hist = h;
    r->bit.hist.count = 0;
    if (hooked(&p->prm)) {
        plant_hook_init(&r->hook, &p->prm);
    }
}

/* The dashpot's work at the top, c (Omega_0 - w) Omega_0, and what it dissipates, c (Omega_0 - w)^2,
 * at the step's new bit speed (implicit). */
static void dashpot_ledger(plant *p, double h)
{
    rgd2dof_state *r = rgd_of(p);
    const double tc = dashpot_torque(p, r->w);
    r->work += h * tc * p->prm.omega_top;
    r->diss += h * tc * (p->prm.omega_top - r->w);
}

/* One step of a bit that is not stuck (or has just broken away): explicit in the forces. */
static void slip_step(plant *p, double w0, double h, double ts)
{
    rgd2dof_state *r = rgd_of(p);
    const plant_params *q = &p->prm;
    const int held = plant_rgd_bit_forces(q, &r->bit, w0);
    /* c_bit implicit: exactly the explicit update when it is 0 */
    double w = (r->w + h * (ts - r->bit.f.torque_nm) / q->j_bit) / (1.0 + h * q->c_bit / q->j_bit);
    if (q->c > 0.0) {
        /* then the string's dashpot, implicit towards the top's speed (split: steady drilling at
         * Omega_0 stays exactly there) */
        w = q->omega_top + (w - q->omega_top) / (1.0 + h * q->c / q->j_bit);
    }
    const double lost = plant_rgd_bit_settle(q, &r->bit, w0, q->bha_mass, h, held, ts + dashpot_torque(p, 0.0), &w);
    r->w = w;
    r->phi += h * w;
    r->diss += h * (r->bit.f.torque_nm * w + r->bit.f.wob_n * r->bit.v) + lost;
    r->diss += h * q->c_bit * w * w;
    dashpot_ledger(p, h);
    const double aw = h * w0 * r->bit.v;
    r->work += aw;
    r->axial += aw;
}

/* The first step: the history for t <= 0 (steady drilling at W_0, or off bottom on the hook). */
static void rgd2dof_start(plant *p, double w0, double dt_s)
{
    rgd2dof_state *r = rgd_of(p);
    const plant_params *q = &p->prm;
    if (hooked(q)) {
        plant_rgd_bit_lay_off(q, &r->bit, q->hook_height, q->omega_top, dt_s);
    } else {
        /* steady drilling for t <= 0, the string wound to its torque */
        plant_rgd_bit_lay(q, &r->bit, w0, q->omega_top, dt_s);
        r->theta0 = plant_rgd_steady_torque(q, w0) / q->k;
    }
    r->started = 1;
}

/* After the bit's step from x0: the string's force did work on the BHA beyond the W_0 x' that
 * slip_step counted (W_0 = W_b - F), and the auto-driller moves the block. */
static void hook_step(plant *p, double setpoint_n, double x0, double w0, double h)
{
    rgd2dof_state *r = rgd_of(p);
    const double aw = h * (r->hook.w_bha - w0) * r->bit.v + plant_hook_drive(&r->hook, &p->prm, setpoint_n, x0, h);
    r->work += aw;
    r->axial += aw;
}

static int rgd2dof_step(plant *p, const plant_input *u, double dt_s)
{
    if (!(dt_s >= p->dt_s && dt_s <= p->dt_s)) {
        return -EINVAL; /* the history is laid out for the step it was created with */
    }
    rgd2dof_state *r = rgd_of(p);
    const plant_params *q = &p->prm;
    const double x0 = r->bit.u;
    const double w0 = hooked(q) ? plant_hook_applied(&r->hook, x0) : u->wob_n;
    if (!r->started) {
        rgd2dof_start(p, w0, dt_s);
    }
    p->u = u;
    const double ts0 = imposed_torque(p, p->t_s);
    const double rest = ts0 + dashpot_torque(p, 0.0); /* what the string puts on a bit at rest */
    const double phi0 = r->phi;
    /* a string that lifts the BHA frees it */
    if (r->bit.stuck && (rest > plant_rgd_bit_hold_nm(q, &r->bit, w0) || w0 < 0.0)) {
        r->bit.stuck = 0;
    }
    if (r->bit.stuck) {
        r->bit.f = (rgd_forces){.wob_n = w0, .torque_nm = rest};
        dashpot_ledger(p, dt_s);
    } else {
        slip_step(p, w0, dt_s, ts0);
    }
    if (hooked(q)) {
        hook_step(p, u->wob_n, x0, w0, dt_s);
    }
    p->t_s += dt_s;
    /* the top's work at the imposed speed, the torque linear over the step in phi */
    r->work += 0.5 * (ts0 + imposed_torque(p, p->t_s)) * q->omega_top * dt_s;
    plant_rgd_bit_advance(q, &r->bit, p->t_s, r->phi, r->phi > phi0);
    p->desc->ops.observe(p);
    p->u = NULL;
    return 0;
}

static plant_energy rgd2dof_energy(const plant *p)
{
    const rgd2dof_state *r = rgd_of(p);
    const plant_params *q = &p->prm;
    const double tw = top_angle(p, p->t_s) - r->phi;
    plant_energy e = {0};
    e.stored_j = 0.5 * q->j_bit * r->w * r->w + 0.5 * q->bha_mass * r->bit.v * r->bit.v + 0.5 * q->k * tw * tw;
    if (hooked(q)) {
        e.stored_j += plant_hook_stored(&r->hook, r->bit.u);
    }
    e.work_in_j = r->work;
    e.dissipated_j = r->diss;
    e.axial_work_j = r->axial;
    return e;
}

static void rgd2dof_observe(plant *p)
{
    const rgd2dof_state *r = rgd_of(p);
    plant_outputs *o = &p->out;
    const double ts = imposed_torque(p, p->t_s) + dashpot_torque(p, r->w);
    o->t_s = p->t_s;
    o->phi_top_rad = top_angle(p, p->t_s);
    o->phi_bit_rad = r->phi;
    o->omega_top_rad_s = p->prm.omega_top;
    o->omega_bit_rad_s = r->w;
    o->torque_motor_nm = ts;
    o->torque_string_nm = ts;
    o->torque_bit_nm = r->bit.stuck ? ts : r->bit.f.torque_nm;
    o->wob_n = r->bit.f.wob_n;
    o->stuck = r->bit.stuck;
    o->depth_m = plant_string_length(&p->prm) + r->bit.u;
    o->rop_m_s = fmax(r->bit.v, 0.0);
    o->hook_load_n = 0.0; /* no hook: the weight W_0 is applied at the BHA */
    if (hooked(&p->prm)) {
        /* lowering off bottom is not penetration */
        o->rop_m_s = r->bit.d > 0.0 ? o->rop_m_s : 0.0;
        o->hook_load_n = plant_hook_load(&r->hook, r->bit.u);
    }
}

const plant_model_desc plant_rgd2dof_desc = {PLANT_CAP_AXIAL,
                                             &plant_top_imposed,
                                             &plant_bit_rgd,
                                             rgd2dof_validate,
                                             rgd2dof_check_dt,
                                             rgd2dof_omega_max,
                                             rgd2dof_cost,
                                             rgd2dof_setup,
                                             {rgd2dof_step, rgd2dof_reset, rgd2dof_energy, rgd2dof_observe, NULL},
                                             NULL};
