/*
 * plant.c - the model-independent side of plant.h: the model table, defaults, the stability
 * bound, creation (the only allocation), dispatch through the descriptor's ops, and the motor
 * top boundary; plant_validate, which walks a model's components, and its one-line message.
 * The parameter table is plant_params.c, the string's geometry checks string.c.
 *
 * Stability bound (plant_dt_max): the highest natural frequency omega_max is exact for the
 * 2-DOF models, sqrt(k (1/J_top + 1/J_bit)), and a Gershgorin bound for the lumped chain,
 * sqrt(max_i 2 (k_left + k_right) / J_i); the fastest damping rate is bounded the same way
 * (row sums of the damping matrix over J_i). Explicit RK4 is stable for h omega <= 2 sqrt(2)
 * on the imaginary axis and h rate <= 2.785 on the real axis; symplectic Euler for h omega < 2
 * and h rate < 2. dt_max is the smaller of the two bounds.
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant/plant_impl.h"
#include "plant/topdrive.h"

/* The model table: the one place that maps plant_model to a model (plant_impl.h). */
/* one row a model: */
/* clang-format off */
static const plant_model_desc *const models[PLANT_MODEL_COUNT] = {
    [PLANT_SEED2DOF] = &plant_seed2dof_desc,
    [PLANT_TWODOF] = &plant_twodof_desc,
    [PLANT_LUMPED] = &plant_lumped_desc,
    [PLANT_WAVE] = &plant_wave_desc,
    [PLANT_RGD2DOF] = &plant_rgd2dof_desc,
    [PLANT_RGDWAVE] = &plant_rgdwave_desc,
};
/* clang-format on */
const plant_model_desc *plant_model_desc_get(plant_model m)
{
    return (unsigned)m < PLANT_MODEL_COUNT ? models[m] : NULL;
}

/* Nonzero when the top drive is more than an ideal torque source at the quill: plant_step then
 * holds the command over the step (a torque_fn sampled at its start). */
static int topdrive_lags(const plant_params *q)
{
    return q->topdrive_tau > 0.0 || isfinite(q->topdrive_rate);
}

static double motor_torque(const plant *p, double t)
{
    return plant_motor_torque(p, t);
}

const plant_top_law plant_top_motor = {"top-drive", td_validate, motor_torque};

double plant_omega_max(const plant_params *prm)
{
    const plant_model_desc *m = plant_model_desc_get(prm->model);
    double rate;
    return m && m->omega_max ? m->omega_max(prm, &rate) : 0.0;
}

double plant_dt_max(const plant_params *prm)
{
    const plant_model_desc *m = plant_model_desc_get(prm->model);
    if (!m || !m->omega_max) {
        return INFINITY;
    }
    const double lim_im = plant_h_omega_max(prm->integrator);
    const double lim_re = prm->integrator == PLANT_RK4 ? 2.785 : 2.0;
    double r;
    const double w = m->omega_max(prm, &r);
    double dt = INFINITY;
    if (w > 0.0) {
        dt = lim_im / w;
    }
    if (r > 0.0) {
        dt = fmin(dt, lim_re / r);
    }
    return dt;
}

/* The private state starts at the first suitably aligned byte after struct plant. */
static size_t model_offset(void)
{
    const size_t a = _Alignof(max_align_t);
    return (sizeof(struct plant) + a - 1) / a * a;
}

/* The motor's angle and speed: the quill's geared up, unless the gearbox's compliance gives the
 * motor a state of its own (the model then fills them). */
static void motor_outputs(plant *p)
{
    if (!p->td_gear) {
        p->out.phi_motor_rad = p->prm.gear_ratio * p->out.phi_top_rad;
        p->out.omega_motor_rad_s = p->prm.gear_ratio * p->out.omega_top_rad_s;
    }
}

int plant_create(const plant_params *prm, double dt_s, plant **out, plant_diag *diag)
{
    int rc = plant_validate(prm, dt_s, diag);
    if (rc < 0) {
        return rc;
    }
    const plant_model_desc *m = models[prm->model]; /* known after plant_validate */
    plant_cost cost;
    m->cost(prm, dt_s, &cost); /* within PLANT_MAX_BYTES after plant_validate */
    plant *p = calloc(1, model_offset() + cost.bytes);
    if (!p) {
        return plant_refuse(diag, -ENOMEM, PLANT_PARAM_NONE, PLANT_REASON_NO_MEMORY, 0.0, 0.0);
    }
    p->desc = m;
    p->prm = *prm;
    /* the motor's inertia as the quill sees it: from here on j_top is the whole top */
    if (!td_gear_on(prm)) { /* else the motor is a body of its own (topdrive.h) */
        p->prm.j_top = prm->j_top + prm->gear_ratio * prm->gear_ratio * prm->motor_inertia;
    }
    p->dt_s = dt_s;
    p->work = cost.work;
    p->substeps = 1;
    p->courant_min = 1.0;
    p->model = (char *)p + model_offset();
    p->td_lags = m->top == &plant_top_motor && topdrive_lags(prm);
    p->td_envelope = m->top == &plant_top_motor && td_envelope_on(prm);
    p->td_held = p->td_lags || p->td_envelope;
    p->td_gear = m->top == &plant_top_motor && td_gear_on(prm);
    if ((rc = m->setup(p, diag)) < 0) {
        plant_free(p);
        return rc;
    }
    plant_reset(p);
    *out = p;
    return 0;
}

void plant_free(plant *p)
{
    free(p);
}

void plant_reset(plant *p)
{
    p->t_s = 0.0;
    p->tm_hold = 0.0;
    p->tm_lag = 0.0;
    p->lag_t0 = 0.0;
    p->u = NULL;
    p->out.torque_limited = 0;
    p->desc->ops.reset(p);
    p->desc->ops.observe(p);
    motor_outputs(p);
}

int plant_step(plant *p, const plant_input *u, double dt_s)
{
    if (!p || !u || !(dt_s > 0.0) || !isfinite(dt_s)) {
        return -EINVAL;
    }
    const bool clamp = p->prm.torque_limit < HUGE_VAL; /* a fault's limit: it may start during a run */
    if (!p->td_held && !clamp) {
        const int rc = p->desc->ops.step(p, u, dt_s);
        motor_outputs(p);
        return rc;
    }
    /* the command of this step, held (a torque_fn sampled now), clipped to the envelope at the
     * motor's speed now and to the drive's available torque */
    const plant_params *q = &p->prm;
    plant_input held = *u;
    held.torque_fn = NULL;
    held.torque_motor_nm = u->torque_fn ? u->torque_fn(u->torque_ctx, p->t_s) : u->torque_motor_nm;
    int limited = 0;
    if (p->td_envelope) {
        held.torque_motor_nm = td_clip_nm(q, held.torque_motor_nm, p->out.omega_motor_rad_s, &limited);
    }
    if (clamp) {
        /* + 0.0: a torque clamped to a zero limit is +0, not -0 */
        held.torque_motor_nm = fmax(-q->torque_limit, fmin(q->torque_limit, held.torque_motor_nm)) + 0.0;
    }
    p->lag_t0 = p->t_s;
    const int rc = p->desc->ops.step(p, &held, dt_s);
    if (rc == 0) {
        if (p->td_lags) {
            p->tm_lag = td_lag_nm(p->tm_lag, held.torque_motor_nm, dt_s, q->topdrive_tau, q->topdrive_rate);
        }
        p->lag_t0 = p->t_s;
        p->out.torque_limited = limited;
        motor_outputs(p);
    }
    return rc;
}

const plant_outputs *plant_outputs_get(const plant *p)
{
    return &p->out;
}

const plant_params *plant_params_get(const plant *p)
{
    return &p->prm;
}

plant_energy plant_energy_get(const plant *p)
{
    return p->desc->ops.energy(p);
}

/* Nonzero when every output of y is finite and the speeds are within the limit, in one pass
 * without branches per quantity: a sum is finite only when each term is (a NaN stays NaN, an inf
 * stays inf or makes a NaN with an inf of the other sign); a sum that overflows with finite terms
 * only sends the check to the itemised pass, which then finds nothing. */
static int outputs_sound(const plant_outputs *y)
{
    const double sum = y->omega_top_rad_s + y->omega_bit_rad_s + y->phi_top_rad + y->phi_bit_rad + y->torque_motor_nm +
        y->torque_string_nm + y->torque_bit_nm + y->wob_n + y->depth_m + y->rop_m_s + y->hook_load_n;
    return isfinite(sum) && fabs(y->omega_top_rad_s) <= PLANT_OMEGA_LIMIT &&
        fabs(y->omega_bit_rad_s) <= PLANT_OMEGA_LIMIT;
}

int plant_outputs_check(const plant_outputs *y, plant_fault *f)
{
    if (outputs_sound(y)) {
        return 0;
    }
    const struct {
        const char *name;
        double value, limit;
    } q[] = {
        {"omega_top_rad_s", y->omega_top_rad_s, PLANT_OMEGA_LIMIT},
        {"omega_bit_rad_s", y->omega_bit_rad_s, PLANT_OMEGA_LIMIT},
        {"phi_top_rad", y->phi_top_rad, INFINITY},
        {"phi_bit_rad", y->phi_bit_rad, INFINITY},
        {"torque_motor_nm", y->torque_motor_nm, INFINITY},
        {"torque_string_nm", y->torque_string_nm, INFINITY},
        {"torque_bit_nm", y->torque_bit_nm, INFINITY},
        {"wob_n", y->wob_n, INFINITY},
        {"depth_m", y->depth_m, INFINITY},
        {"rop_m_s", y->rop_m_s, INFINITY},
        {"hook_load_n", y->hook_load_n, INFINITY},
    };
    for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) {
        if (!isfinite(q[i].value) || fabs(q[i].value) > q[i].limit) {
            *f = (plant_fault){q[i].name, q[i].value, q[i].limit, y->t_s};
            return -EDOM;
        }
    }
    return 0;
}

const char *plant_fault_format(const plant_fault *f, char *buf, size_t len)
{
    if (!isfinite(f->value)) {
        snprintf(buf, len, "%s = %g (not finite) at t = %.9g s", f->quantity, f->value, f->t_s);
    } else {
        snprintf(buf, len, "%s = %g beyond +-%g at t = %.9g s", f->quantity, f->value, f->limit, f->t_s);
    }
    return buf;
}

int plant_string_breakaway(const plant *p, double *torque_nm, double *twist_rad)
{
    if (!p->desc->ops.breakaway) {
        return -ENOTSUP;
    }
    return p->desc->ops.breakaway(p, torque_nm, twist_rad);
}

double plant_work(const plant *p)
{
    return p->work;
}

int plant_substeps(const plant *p)
{
    return p->substeps;
}

int plant_size(const plant *p)
{
    return p->size;
}

double plant_courant_min(const plant *p)
{
    return p->courant_min;
}

int plant_model_has(plant_model m, unsigned caps)
{
    const plant_model_desc *d = plant_model_desc_get(m);
    if (!d) {
        return 0;
    }
    /* what the components already say is not written twice in the descriptor */
    const unsigned have = d->caps | (d->contact ? PLANT_CAP_STRING_FRICTION : 0u) |
        (d->top == &plant_top_motor ? PLANT_CAP_TOPDRIVE : 0u);
    return (have & caps) == caps;
}

int plant_param_runtime(plant_model m, plant_param which)
{
    const plant_param_info *r = plant_param_info_get(which);
    return r && r->runtime != 0u && plant_model_has(m, r->runtime);
}

int plant_set_param(plant *p, plant_param which, double value, plant_diag *diag)
{
    if (!p) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_NONE, PLANT_REASON_NO_PARAMS, 0.0, 0.0);
    }
    if (!plant_param_runtime(p->prm.model, which)) {
        const int rc = plant_refuse(diag, -EINVAL, which, PLANT_REASON_NOT_RUNTIME, value, 0.0);
        if (diag) {
            diag->model = p->prm.model;
        }
        return rc;
    }
    /* the rules of plant_validate on the parameters as they would be; a copy, not the plant */
    plant_params q = p->prm;
    *plant_param_field(&q, which) = value;
    const int rc = plant_validate(&q, p->dt_s, diag);
    if (rc == 0) {
        *plant_param_field(&p->prm, which) = value;
    }
    return rc;
}

int plant_get_param(const plant *p, plant_param which, double *value)
{
    const double *f = plant_param_field((plant_params *)&p->prm, which);
    if (!f) {
        return -EINVAL;
    }
    *value = *f;
    return 0;
}

/* A value other than the default of a parameter that the model has no use for (its row's needs). */
static int refuse_unsupported(const plant_params *q, plant_param param, double value, plant_diag *diag)
{
    const int rc = plant_refuse(diag, -EINVAL, param, PLANT_REASON_NOT_FOR_MODEL, value, 0.0);
    if (diag) {
        diag->model = q->model;
    }
    return rc;
}

/* The fault parameters (torque limit, pack-off, parting) away from their defaults only on a model
 * that reads them. */
static int validate_faults(const plant_params *q, plant_diag *diag)
{
    const struct {
        plant_param param;
        double value;
        bool neutral;
    } f[] = {
        {PLANT_PARAM_TORQUE_LIMIT, q->torque_limit, !(q->torque_limit < HUGE_VAL)},
        {PLANT_PARAM_PACK_OFF, q->pack_off, !(q->pack_off < 1.0 || q->pack_off > 1.0)},
        {PLANT_PARAM_PART_DEPTH, q->part_depth, !(q->part_depth < HUGE_VAL)},
    };
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        if (!f[i].neutral && !plant_model_has(q->model, plant_param_info_get(f[i].param)->runtime)) {
            return refuse_unsupported(q, f[i].param, f[i].value, diag);
        }
    }
    return 0;
}

/* Nonzero when row r's field in q holds the row's default. */
static int at_default(const plant_params *q, const plant_param_info *r)
{
    const char *field = (const char *)q + r->offset;
    if (r->type == PLANT_VALUE_DOUBLE) {
        double v;
        memcpy(&v, field, sizeof v);
        return !(v < r->def || v > r->def);
    }
    int v;
    memcpy(&v, field, sizeof v);
    return v == (int)r->def;
}

/* The drive's keys on a model without the motor top (rgd2dof's imposed speed) or the gearbox:
 * refused unless at their defaults, rather than ignored. */
static int validate_needs_topdrive(const plant_params *q, plant_diag *diag)
{
    const unsigned drive = PLANT_CAP_TOPDRIVE | PLANT_CAP_GEARBOX;
    for (int i = 0; i < PLANT_PARAM_COUNT; i++) {
        const plant_param_info *r = plant_param_info_get((plant_param)i);
        if ((r->needs & drive) && !plant_model_has(q->model, r->needs & drive) && r->offset != PLANT_NO_FIELD &&
            !at_default(q, r)) {
            const double *f = plant_param_field((plant_params *)q, (plant_param)i);
            return refuse_unsupported(q, (plant_param)i, f ? *f : 0.0, diag);
        }
    }
    return 0;
}

/* Model, integrator and dt: what every model needs before its descriptor is looked at. */
static int validate_common(const plant_params *prm, double dt_s, plant_diag *diag)
{
    if (prm == NULL) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_NONE, PLANT_REASON_NO_PARAMS, 0.0, 0.0);
    }
    if (plant_model_desc_get(prm->model) == NULL) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_MODEL, PLANT_REASON_UNKNOWN, (double)prm->model, 0.0);
    }
    if ((unsigned)prm->integrator >= PLANT_INTEGRATOR_COUNT) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_INTEGRATOR, PLANT_REASON_UNKNOWN, (double)prm->integrator, 0.0);
    }
    if (!(isfinite(dt_s) && dt_s > 0.0)) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_DT, PLANT_REASON_NOT_POSITIVE, dt_s, 0.0);
    }
    if ((unsigned)prm->hook_mode >= PLANT_HOOK_MODE_COUNT) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_HOOK_MODE, PLANT_REASON_UNKNOWN, (double)prm->hook_mode, 0.0);
    }
    if (prm->hook_mode != PLANT_HOOK_WEIGHT && !plant_model_has(prm->model, PLANT_CAP_AXIAL)) {
        return refuse_unsupported(prm, PLANT_PARAM_HOOK_MODE, (double)prm->hook_mode, diag);
    }
    if ((prm->damping_beta > 0.0 || prm->damping_beta < 0.0) && !plant_model_has(prm->model, PLANT_CAP_SECTIONS)) {
        return refuse_unsupported(prm, PLANT_PARAM_DAMPING_BETA, prm->damping_beta, diag);
    }
    if (!plant_model_has(prm->model, PLANT_CAP_AXIAL)) {
        if (prm->hook_block_speed < 0.0 || prm->hook_block_speed > 0.0) {
            return refuse_unsupported(prm, PLANT_PARAM_HOOK_BLOCK_SPEED, prm->hook_block_speed, diag);
        }
        /* the formation change is the RGD bit's */
        if (isfinite(prm->rgd_step_depth)) {
            return refuse_unsupported(prm, PLANT_PARAM_RGD_STEP_DEPTH, prm->rgd_step_depth, diag);
        }
        if (prm->rgd_step_epsilon > 0.0 || prm->rgd_step_sigma > 0.0) {
            return refuse_unsupported(
                prm, prm->rgd_step_epsilon > 0.0 ? PLANT_PARAM_RGD_STEP_EPSILON : PLANT_PARAM_RGD_STEP_SIGMA,
                fmax(prm->rgd_step_epsilon, prm->rgd_step_sigma), diag);
        }
    }
    /* the rock below the step as the one above: the same floor as rgd.epsilon's (ROP ~ 1/epsilon) */
    const double epsilon_min = plant_param_info_get(PLANT_PARAM_RGD_EPSILON)->min;
    if (prm->rgd_step_epsilon > 0.0 && prm->rgd_step_epsilon < epsilon_min) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_RGD_STEP_EPSILON, PLANT_REASON_ZERO_OR_AT_LEAST,
                            prm->rgd_step_epsilon, epsilon_min);
    }
    if ((unsigned)prm->td_torque_feedback >= PLANT_TD_TORQUE_COUNT) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_TD_TORQUE_FEEDBACK, PLANT_REASON_UNKNOWN,
                            (double)prm->td_torque_feedback, 0.0);
    }
    const int rc = validate_faults(prm, diag);
    return rc < 0 ? rc : validate_needs_topdrive(prm, diag);
}

/* Survey stations: md >= 0 and increasing, inclination in [0, pi], azimuth finite. */
static int validate_survey(const plant_params *q, plant_diag *diag)
{
    int rc = 0;
    if (q->n_stations < 0 || q->n_stations > PLANT_MAX_STATIONS) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_SURVEY, PLANT_REASON_ABOVE, (double)q->n_stations,
                            (double)PLANT_MAX_STATIONS);
    }
    for (int i = 0; i < q->n_stations && rc == 0; i++) {
        const plant_station *s = &q->survey[i];
        if (!(s->md >= 0.0 && isfinite(s->md))) {
            rc = plant_refuse(diag, -EINVAL, PLANT_PARAM_SURVEY, PLANT_REASON_NEGATIVE, s->md, 0.0);
        } else if (i > 0 && !(s->md > q->survey[i - 1].md)) {
            rc = plant_refuse(diag, -EINVAL, PLANT_PARAM_SURVEY, PLANT_REASON_NOT_INCREASING, s->md,
                              q->survey[i - 1].md);
        } else if (!(s->inc >= 0.0 && s->inc <= UNITS_PI) || !isfinite(s->azi)) {
            rc = plant_refuse(diag, -EINVAL, PLANT_PARAM_SURVEY, PLANT_REASON_ABOVE, s->inc, UNITS_PI);
        }
        if (rc < 0 && diag) {
            diag->index = i;
        }
    }
    return rc;
}

/* The well and the friction along the string: the model's contact law, or none at all. */
static int validate_well(const plant_params *q, const plant_model_desc *m, plant_diag *diag)
{
    int rc = validate_survey(q, diag);
    if (rc < 0) {
        return rc;
    }
    if (m->contact) {
        return m->contact->validate(q, diag);
    }
    if (plant_string_has_friction(q)) {
        const plant_param p = q->string_mu_static > 0.0 ? PLANT_PARAM_STRING_MU_STATIC : PLANT_PARAM_STRING_MU_KINETIC;
        rc = refuse_unsupported(q, p, fmax(q->string_mu_static, q->string_mu_kinetic), diag);
    }
    return rc;
}

/* The value of a parameter the cost names (a section's, an int's, or the double field). */
static double cost_value(const plant_params *q, const plant_cost *c)
{
    const plant_section *s = &q->section[c->index < 0 ? 0 : c->index];
    const double *f = plant_param_field((plant_params *)q, c->param);
    return c->param == PLANT_PARAM_SECTION_LENGTH ? s->length
        : c->param == PLANT_PARAM_SECTION_G       ? s->g
        : c->param == PLANT_PARAM_N_CELLS         ? (double)q->n_cells
        : c->param == PLANT_PARAM_N_SEGMENTS      ? (double)q->n_segments
        : f                                       ? *f
                                                  : 0.0;
}

/* The model's memory and the work of one step against the bounds, before anything is allocated. */
static int check_cost(const plant_params *q, const plant_model_desc *m, double dt_s, plant_diag *diag)
{
    plant_cost c;
    m->cost(q, dt_s, &c);
    const int memory = (double)c.bytes > PLANT_MAX_BYTES;
    if (!memory && !(c.work > PLANT_MAX_WORK_PER_STEP)) {
        return 0;
    }
    const int rc = plant_refuse_against(diag, -ERANGE, c.param, c.other,
                                        memory ? PLANT_REASON_TOO_MUCH_MEMORY : PLANT_REASON_TOO_MUCH_WORK,
                                        cost_value(q, &c), memory ? PLANT_MAX_BYTES : PLANT_MAX_WORK_PER_STEP);
    if (diag) {
        diag->need = memory ? (double)c.bytes : c.work;
        diag->model = q->model;
        diag->index = c.index;
    }
    return rc;
}

int plant_validate(const plant_params *prm, double dt_s, plant_diag *diag)
{
    int rc = validate_common(prm, dt_s, diag);
    if (rc < 0) {
        return rc;
    }
    /* the viscous damper at the bit belongs to no component: every string has one */
    static const plant_sign_rule c_bit = {PLANT_PARAM_C_BIT, 0};
    const plant_model_desc *m = models[prm->model]; /* known after validate_common */
    if ((rc = m->top->validate(prm, diag)) < 0 || (rc = plant_check_signs(prm, &c_bit, 1, diag)) < 0 ||
        (rc = m->validate(prm, diag)) < 0 || (rc = validate_well(prm, m, diag)) < 0 ||
        (rc = m->bit->validate(prm, diag)) < 0 || (rc = m->check_dt(prm, dt_s, diag)) < 0 ||
        (rc = check_cost(prm, m, dt_s, diag)) < 0) {
        return rc;
    }
    return plant_refuse(diag, 0, PLANT_PARAM_NONE, PLANT_REASON_NONE, 0.0, 0.0);
}

int plant_check_dt_bound(const plant_params *prm, double dt_s, plant_diag *diag)
{
    const double dt_max = plant_dt_max(prm);
    if (dt_s > dt_max) {
        (void)plant_refuse(diag, -ERANGE, PLANT_PARAM_DT, PLANT_REASON_DT_UNSTABLE, dt_s, dt_max);
        if (diag) {
            diag->omega_max = plant_omega_max(prm);
            diag->model = prm->model;
            diag->integrator = prm->integrator;
        }
        return -ERANGE;
    }
    return 0;
}

/* "a, b or c": the models with every capability of caps. */
static void models_with(unsigned caps, char *buf, size_t len)
{
    int n = 0, used = 0;
    for (unsigned i = 0; i < PLANT_MODEL_COUNT; i++) {
        n += plant_model_has((plant_model)i, caps);
    }
    buf[0] = '\0';
    for (unsigned i = 0, k = 0; i < PLANT_MODEL_COUNT && used >= 0 && (size_t)used < len; i++) {
        if (plant_model_has((plant_model)i, caps)) {
            k++;
            used += snprintf(buf + used, len - (size_t)used, "%s%s",
                             k == 1            ? ""
                                 : (int)k == n ? " or "
                                               : ", ",
                             plant_model_name((plant_model)i));
        }
    }
}

void plant_diag_format(const plant_diag *d, char *buf, size_t len)
{
    char key[64];
    if (d->param >= PLANT_PARAM_SECTION_LENGTH && d->param <= PLANT_PARAM_SECTION_DAMPING_BETA) {
        snprintf(key, sizeof key, "%s of section %d from the bit", plant_param_key(d->param), d->index + 1);
    } else if (d->param == PLANT_PARAM_SURVEY) {
        snprintf(key, sizeof key, "%s station %d", plant_param_key(d->param), d->index + 1);
    } else {
        snprintf(key, sizeof key, "%s", plant_param_key(d->param));
    }
    plant_diag_format_as(d, key, buf, len);
}

/* The reasons that name the model or another parameter: 1 when d->reason is one of them. */
static int format_model_reason(const plant_diag *d, const char *key, char *buf, size_t len)
{
    const char *other = plant_param_key(d->other), *model = plant_model_name(d->model);
    char names[96];
    if (d->reason == PLANT_REASON_NOT_FOR_MODEL) {
        models_with(plant_param_info_get(d->param)->needs, names, sizeof names);
        snprintf(buf, len, "%s is not supported by the %s model (got %g; use plant.model = %s)", key, model, d->value,
                 names);
    } else if (d->reason == PLANT_REASON_VERTICAL_ONLY) {
        snprintf(buf, len,
                 "%s at %g deg is not supported by the %s model%s: its axial string hangs vertically (no axial "
                 "weight or drag along a deviated well)",
                 key, d->value, model, d->other == PLANT_PARAM_HOOK_MODE ? " on the hook" : "");
    } else if (d->reason == PLANT_REASON_NOT_RUNTIME) {
        snprintf(buf, len, "%s cannot change during a run of the %s model (got %g)", key, model, d->value);
    } else if (d->reason == PLANT_REASON_DT_UNSTABLE) {
        snprintf(buf, len,
                 "%s=%g s is too large for %s on %s: highest natural frequency about %.4g rad/s,"
                 " stable up to %.4g s",
                 key, d->value, plant_integrator_name(d->integrator), model, d->omega_max, d->limit);
    } else if (d->reason == PLANT_REASON_HISTORY_TOO_LONG) {
        snprintf(buf, len, "%s=%g with %s needs more than %g history samples: raise %s or %s", key, d->value, other,
                 d->limit, key, other);
    } else if (d->reason == PLANT_REASON_TOO_MUCH_WORK || d->reason == PLANT_REASON_TOO_MUCH_MEMORY) {
        snprintf(buf, len, "%s=%g%s%s: the %s model would need %.3g %s, at most %.3g", key, d->value,
                 other[0] ? " with " : "", other, model, d->need,
                 d->reason == PLANT_REASON_TOO_MUCH_WORK ? "cell updates per step" : "bytes", d->limit);
    } else {
        return 0;
    }
    return 1;
}

void plant_diag_format_as(const plant_diag *d, const char *key, char *buf, size_t len)
{
    const char *other = plant_param_key(d->other);
    if (format_model_reason(d, key, buf, len)) {
        return;
    }
    switch (d->reason) {
    case PLANT_REASON_NONE:
        snprintf(buf, len, "ok");
        break;
    case PLANT_REASON_NO_PARAMS:
        snprintf(buf, len, "no parameters");
        break;
    case PLANT_REASON_UNKNOWN:
        if (d->param == PLANT_PARAM_MODEL || d->param == PLANT_PARAM_HOOK_MODE) {
            snprintf(buf, len, "%s: unknown %s %d", key, d->param == PLANT_PARAM_MODEL ? "model" : "mode",
                     (int)d->value);
        } else {
            snprintf(buf, len, "%s: unknown integrator", key);
        }
        break;
    case PLANT_REASON_NOT_POSITIVE:
        snprintf(buf, len, "%s must be > 0 (got %g)", key, d->value);
        break;
    case PLANT_REASON_NOT_POSITIVE_FOR:
        snprintf(buf, len, "%s must be > 0 for the %s model (got %g)", key, plant_model_name(d->model), d->value);
        break;
    case PLANT_REASON_NEGATIVE:
        snprintf(buf, len, "%s must be >= 0 (got %g)", key, d->value);
        break;
    case PLANT_REASON_BELOW_OTHER:
        snprintf(buf, len, "%s (%g) must be >= %s (%g)", key, d->value, other, d->limit);
        break;
    case PLANT_REASON_OUTSIDE:
        snprintf(buf, len, "%s must be in (0, %g) m (got %g)", key, d->limit, d->value);
        break;
    case PLANT_REASON_NOT_BELOW_OTHER:
        snprintf(buf, len, "%s must be >= 0 and < %s (got %g)", key, other, d->value);
        break;
    case PLANT_REASON_TOO_FEW:
        snprintf(buf, len, "%s must be >= %d (got %d)", key, (int)d->limit, (int)d->value);
        break;
    case PLANT_REASON_NOT_FOR_MODEL:
    case PLANT_REASON_VERTICAL_ONLY:
    case PLANT_REASON_NOT_RUNTIME:
    case PLANT_REASON_DT_UNSTABLE:
    case PLANT_REASON_HISTORY_TOO_LONG:
    case PLANT_REASON_TOO_MUCH_WORK:
    case PLANT_REASON_TOO_MUCH_MEMORY:
        break; /* format_model_reason */
    case PLANT_REASON_TOO_MANY_CELLS:
        snprintf(buf, len, "%s=%d and %s=%g need too many cells or steps", key, (int)d->value, other, d->limit);
        break;
    case PLANT_REASON_CELLS_MISFIT:
        snprintf(buf, len, "%s: cannot fit the cells to %s", key, other);
        break;
    case PLANT_REASON_NOT_INCREASING:
        snprintf(buf, len, "%s: measured depth %g is not below the previous station's %g", key, d->value, d->limit);
        break;
    case PLANT_REASON_ABOVE:
        snprintf(buf, len, "%s must be <= %g (got %g)", key, d->limit, d->value);
        break;
    case PLANT_REASON_ZERO_OR_AT_LEAST:
        snprintf(buf, len, "%s must be 0 or >= %g (got %g)", key, d->limit, d->value);
        break;
    case PLANT_REASON_NEEDS_OTHER:
        snprintf(buf, len, "%s=%g needs a finite %s", key, d->value, other);
        break;
    case PLANT_REASON_NO_MEMORY:
    default:
        snprintf(buf, len, "out of memory");
        break;
    }
}
