/*
 * validate.c - plant_validate: the checks every model shares, then its components' in the
 * order of plant_impl.h; the structured diagnostic and its one-line message.
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "plant/plant_impl.h"

/* Configuration key (src/config/preset.c) and, for the double fields, where in plant_params. */
typedef struct param_info {
    const char *key;
    size_t offset; /* NO_FIELD: not a double of plant_params */
} param_info;

#define NO_FIELD SIZE_MAX
#define FIELD(f) offsetof(plant_params, f)

static const param_info params[PLANT_PARAM_COUNT] = {
    [PLANT_PARAM_NONE] = {"", NO_FIELD},
    [PLANT_PARAM_MODEL] = {"plant.model", NO_FIELD},
    [PLANT_PARAM_INTEGRATOR] = {"sim.integrator", NO_FIELD},
    [PLANT_PARAM_DT] = {"sim.dt", NO_FIELD},
    [PLANT_PARAM_J_TOP] = {"plant.j_top", FIELD(j_top)},
    [PLANT_PARAM_J_BIT] = {"plant.j_bit", FIELD(j_bit)},
    [PLANT_PARAM_K] = {"plant.k", FIELD(k)},
    [PLANT_PARAM_C] = {"plant.c", FIELD(c)},
    [PLANT_PARAM_C_TOP] = {"plant.c_top", FIELD(c_top)},
    [PLANT_PARAM_C_BIT] = {"plant.c_bit", FIELD(c_bit)},
    [PLANT_PARAM_T_COULOMB_TOP] = {"plant.t_coulomb_top", FIELD(t_coulomb_top)},
    [PLANT_PARAM_T_COULOMB_BIT] = {"plant.t_coulomb_bit", FIELD(t_coulomb_bit)},
    [PLANT_PARAM_R_BIT] = {"plant.r_bit", FIELD(r_bit)},
    [PLANT_PARAM_MU_STATIC] = {"plant.mu_static", FIELD(mu_static)},
    [PLANT_PARAM_MU_COULOMB] = {"plant.mu_coulomb", FIELD(mu_coulomb)},
    [PLANT_PARAM_GAMMA] = {"plant.gamma", FIELD(gamma)},
    [PLANT_PARAM_V_F] = {"plant.v_f", FIELD(v_f)},
    [PLANT_PARAM_D_V] = {"plant.d_v", FIELD(d_v)},
    [PLANT_PARAM_G] = {"plant.g", FIELD(g)},
    [PLANT_PARAM_RHO] = {"plant.rho", FIELD(rho)},
    [PLANT_PARAM_PIPE_OD] = {"plant.pipe_od", FIELD(pipe_od)},
    [PLANT_PARAM_PIPE_ID] = {"plant.pipe_id", FIELD(pipe_id)},
    [PLANT_PARAM_PIPE_LENGTH] = {"plant.pipe_length", FIELD(pipe_length)},
    [PLANT_PARAM_BHA_OD] = {"plant.bha_od", FIELD(bha_od)},
    [PLANT_PARAM_BHA_ID] = {"plant.bha_id", FIELD(bha_id)},
    [PLANT_PARAM_BHA_LENGTH] = {"plant.bha_length", FIELD(bha_length)},
    [PLANT_PARAM_DAMPING] = {"plant.damping", FIELD(damping)},
    [PLANT_PARAM_N_SEGMENTS] = {"plant.n_segments", NO_FIELD},
    [PLANT_PARAM_N_CELLS] = {"plant.n_cells", NO_FIELD},
    [PLANT_PARAM_SECTION_LENGTH] = {"section.*.length", NO_FIELD},
    [PLANT_PARAM_SECTION_POLAR_MOMENT] = {"section.*.polar_moment", NO_FIELD},
    [PLANT_PARAM_SECTION_AREA] = {"section.*.area", NO_FIELD},
    [PLANT_PARAM_SECTION_CONTACT_RADIUS] = {"section.*.contact_radius", NO_FIELD},
    [PLANT_PARAM_SECTION_G] = {"section.*.g", NO_FIELD},
    [PLANT_PARAM_SECTION_RHO] = {"section.*.rho", NO_FIELD},
    [PLANT_PARAM_SECTION_DAMPING] = {"section.*.damping", NO_FIELD},
    [PLANT_PARAM_N_SECTIONS] = {"string.sections", NO_FIELD},
    [PLANT_PARAM_SURVEY] = {"well.survey", NO_FIELD},
    [PLANT_PARAM_MUD_DENSITY] = {"well.mud_density", FIELD(mud_density)},
    [PLANT_PARAM_SIDE_FORCE] = {"string.side_force", NO_FIELD},
    [PLANT_PARAM_STRING_MU_STATIC] = {"string.mu_static", FIELD(string_mu_static)},
    [PLANT_PARAM_STRING_MU_KINETIC] = {"string.mu_kinetic", FIELD(string_mu_kinetic)},
    [PLANT_PARAM_STICTION_SPEED] = {"string.stiction_speed", FIELD(stiction_speed)},
    [PLANT_PARAM_TOPDRIVE_TAU] = {"topdrive.torque_tau", FIELD(topdrive_tau)},
    [PLANT_PARAM_TOPDRIVE_RATE] = {"topdrive.torque_rate", FIELD(topdrive_rate)},
    [PLANT_PARAM_GEAR_RATIO] = {"topdrive.gear_ratio", FIELD(gear_ratio)},
    [PLANT_PARAM_MOTOR_INERTIA] = {"topdrive.motor_inertia", FIELD(motor_inertia)},
    [PLANT_PARAM_OMEGA_TOP] = {"drive.speed_rpm", NO_FIELD}, /* rpm there, rad/s here */
    [PLANT_PARAM_BHA_MASS] = {"plant.bha_mass", FIELD(bha_mass)},
    [PLANT_PARAM_RGD_A] = {"rgd.a", FIELD(rgd_a)},
    [PLANT_PARAM_RGD_EPSILON] = {"rgd.epsilon", FIELD(rgd_epsilon)},
    [PLANT_PARAM_RGD_ZETA] = {"rgd.zeta", FIELD(rgd_zeta)},
    [PLANT_PARAM_RGD_SIGMA] = {"rgd.sigma", FIELD(rgd_sigma)},
    [PLANT_PARAM_RGD_L] = {"rgd.l", FIELD(rgd_l)},
    [PLANT_PARAM_RGD_MU] = {"rgd.mu", FIELD(rgd_mu)},
    [PLANT_PARAM_RGD_GAMMA] = {"rgd.gamma", FIELD(rgd_gamma)},
    [PLANT_PARAM_RGD_MIN_RPM] = {"rgd.min_rpm", FIELD(rgd_min_rpm)},
    [PLANT_PARAM_RGD_KICK] = {"rgd.kick", FIELD(rgd_kick)},
    [PLANT_PARAM_RGD_BLADES] = {"rgd.blades", NO_FIELD},
    [PLANT_PARAM_HOOK_MODE] = {"hook.mode", NO_FIELD},
    [PLANT_PARAM_YOUNG] = {"plant.young", FIELD(young)},
    [PLANT_PARAM_HOOK_HEIGHT] = {"hook.height", FIELD(hook_height)},
    [PLANT_PARAM_HOOK_KP] = {"hook.kp", FIELD(hook_kp)},
    [PLANT_PARAM_HOOK_KI] = {"hook.ki", FIELD(hook_ki)},
    [PLANT_PARAM_HOOK_MAX_SPEED] = {"hook.max_speed", FIELD(hook_max_speed)},
};

const char *plant_param_key(plant_param param)
{
    return (unsigned)param < PLANT_PARAM_COUNT ? params[param].key : "";
}

double *plant_param_field(plant_params *q, plant_param param)
{
    if ((unsigned)param >= PLANT_PARAM_COUNT || params[param].offset == NO_FIELD) {
        return NULL;
    }
    return (double *)(void *)((char *)q + params[param].offset);
}

int plant_check_signs(const plant_params *q, const plant_sign_rule *rules, size_t n, plant_diag *diag)
{
    for (size_t i = 0; i < n; i++) {
        double v;
        memcpy(&v, (const char *)q + params[rules[i].param].offset, sizeof v);
        if (rules[i].strict ? !(v > 0.0) : !(v >= 0.0)) {
            return plant_refuse(diag, -EINVAL, rules[i].param,
                                rules[i].strict ? PLANT_REASON_NOT_POSITIVE : PLANT_REASON_NEGATIVE, v, 0.0);
        }
    }
    return 0;
}

int plant_refuse(plant_diag *diag, int rc, plant_param param, plant_reason reason, double value, double limit)
{
    if (diag) {
        memset(diag, 0, sizeof *diag);
        diag->param = param;
        diag->reason = reason;
        diag->value = value;
        diag->limit = limit;
    }
    return rc;
}

int plant_refuse_against(plant_diag *diag, int rc, plant_param param, plant_param other, plant_reason reason,
                         double value, double limit)
{
    (void)plant_refuse(diag, rc, param, reason, value, limit);
    if (diag) {
        diag->other = other;
    }
    return rc;
}

void plant_diag_format(const plant_diag *d, char *buf, size_t len)
{
    char key[64];
    if (d->param >= PLANT_PARAM_SECTION_LENGTH && d->param <= PLANT_PARAM_SECTION_DAMPING) {
        snprintf(key, sizeof key, "%s of section %d from the bit", plant_param_key(d->param), d->index + 1);
    } else if (d->param == PLANT_PARAM_SURVEY) {
        snprintf(key, sizeof key, "%s station %d", plant_param_key(d->param), d->index + 1);
    } else {
        snprintf(key, sizeof key, "%s", plant_param_key(d->param));
    }
    plant_diag_format_as(d, key, buf, len);
}

void plant_diag_format_as(const plant_diag *d, const char *key, char *buf, size_t len)
{
    const char *other = plant_param_key(d->other);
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
    case PLANT_REASON_DT_UNSTABLE:
        snprintf(buf, len,
                 "%s=%g s is too large for %s on %s: highest natural frequency about %.4g rad/s,"
                 " stable up to %.4g s",
                 key, d->value, plant_integrator_name(d->integrator), plant_model_name(d->model), d->omega_max,
                 d->limit);
        break;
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
    case PLANT_REASON_NOT_FOR_MODEL:
        snprintf(buf, len, "%s is not supported by the %s model (got %g; use plant.model = %s)", key,
                 plant_model_name(d->model), d->value,
                 d->param == PLANT_PARAM_HOOK_MODE ? "rgd2dof or rgdwave" : "wave");
        break;
    case PLANT_REASON_NOT_RUNTIME:
        snprintf(buf, len, "%s cannot change during a run of the %s model (got %g)", key, plant_model_name(d->model),
                 d->value);
        break;
    case PLANT_REASON_HISTORY_TOO_LONG:
        snprintf(buf, len, "%s=%g with %s needs more than %g history samples: raise %s or %s", key, d->value, other,
                 d->limit, key, other);
        break;
    case PLANT_REASON_NO_MEMORY:
    default:
        snprintf(buf, len, "out of memory");
        break;
    }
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
    if (prm->hook_mode != PLANT_HOOK_WEIGHT && prm->model != PLANT_RGD2DOF && prm->model != PLANT_RGDWAVE) {
        /* only the models with the RGD bit's axial motion hang from the hook */
        const int rc = plant_refuse(diag, -EINVAL, PLANT_PARAM_HOOK_MODE, PLANT_REASON_NOT_FOR_MODEL,
                                    (double)prm->hook_mode, 0.0);
        if (diag) {
            diag->model = prm->model;
        }
        return rc;
    }
    return 0;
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
        rc = plant_refuse(diag, -EINVAL, p, PLANT_REASON_NOT_FOR_MODEL, fmax(q->string_mu_static, q->string_mu_kinetic),
                          0.0);
        if (diag) {
            diag->model = q->model;
        }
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
    const plant_model_desc *m = plant_model_desc_get(prm->model);
    if ((rc = m->top->validate(prm, diag)) < 0 || (rc = plant_check_signs(prm, &c_bit, 1, diag)) < 0 ||
        (rc = m->validate(prm, diag)) < 0 || (rc = validate_well(prm, m, diag)) < 0 ||
        (rc = m->bit->validate(prm, diag)) < 0 || (rc = m->check_dt(prm, dt_s, diag)) < 0) {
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

_Static_assert(PLANT_PARAM_PIPE_ID == PLANT_PARAM_PIPE_OD + 1 && PLANT_PARAM_PIPE_LENGTH == PLANT_PARAM_PIPE_OD + 2 &&
                   PLANT_PARAM_BHA_ID == PLANT_PARAM_BHA_OD + 1 && PLANT_PARAM_BHA_LENGTH == PLANT_PARAM_BHA_OD + 2,
               "a tube's od, id and length are consecutive");

/* od in (0, 2) m, id in [0, od), length > 0 (od, id, length are consecutive plant_params). */
static int validate_tube(plant_param p_od, double od, double id, double len, plant_diag *diag)
{
    if (!(od > 0.0 && od < 2.0)) {
        return plant_refuse(diag, -EINVAL, p_od, PLANT_REASON_OUTSIDE, od, 2.0);
    }
    if (!(id >= 0.0 && id < od)) {
        return plant_refuse_against(diag, -EINVAL, p_od + 1, p_od, PLANT_REASON_NOT_BELOW_OTHER, id, od);
    }
    if (!(len > 0.0)) {
        return plant_refuse(diag, -EINVAL, p_od + 2, PLANT_REASON_NOT_POSITIVE, len, 0.0);
    }
    return 0;
}

/* A section's value v of parameter p must be > 0 (strict) or >= 0. */
static int section_sign(int index, plant_param p, double v, int strict, plant_diag *diag)
{
    if (strict ? v > 0.0 : v >= 0.0) {
        return 0;
    }
    const int rc = plant_refuse(diag, -EINVAL, p, strict ? PLANT_REASON_NOT_POSITIVE : PLANT_REASON_NEGATIVE, v, 0.0);
    if (diag) {
        diag->index = index;
    }
    return rc;
}

static int validate_sections(const plant_params *q, plant_diag *diag)
{
    if (q->n_sections > PLANT_MAX_SECTIONS) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_N_SECTIONS, PLANT_REASON_ABOVE, (double)q->n_sections,
                            (double)PLANT_MAX_SECTIONS);
    }
    int rc = 0;
    for (int i = 0; i < q->n_sections && rc == 0; i++) {
        const plant_section *s = &q->section[i];
        if ((rc = section_sign(i, PLANT_PARAM_SECTION_LENGTH, s->length, 1, diag)) < 0 ||
            (rc = section_sign(i, PLANT_PARAM_SECTION_POLAR_MOMENT, s->polar_moment, 1, diag)) < 0 ||
            (rc = section_sign(i, PLANT_PARAM_SECTION_AREA, s->area, 0, diag)) < 0 ||
            (rc = section_sign(i, PLANT_PARAM_SECTION_CONTACT_RADIUS, s->contact_radius, 0, diag)) < 0 ||
            (rc = section_sign(i, PLANT_PARAM_SECTION_G, s->g, 1, diag)) < 0 ||
            (rc = section_sign(i, PLANT_PARAM_SECTION_RHO, s->rho, 1, diag)) < 0 ||
            (rc = section_sign(i, PLANT_PARAM_SECTION_DAMPING, s->damping, 0, diag)) < 0) {
            break;
        }
    }
    return rc;
}

int plant_tube_validate(const plant_params *q, plant_diag *diag)
{
    if (q->n_sections != 0) {
        return q->n_sections < 0
            ? plant_refuse(diag, -EINVAL, PLANT_PARAM_N_SECTIONS, PLANT_REASON_NEGATIVE, (double)q->n_sections, 0.0)
            : validate_sections(q, diag);
    }
    static const plant_sign_rule rules[] = {
        {PLANT_PARAM_G, 1}, {PLANT_PARAM_RHO, 1}, {PLANT_PARAM_DAMPING, 0}, {PLANT_PARAM_BHA_LENGTH, 0}};
    int rc = plant_check_signs(q, rules, sizeof rules / sizeof rules[0], diag);
    if (rc < 0) {
        return rc;
    }
    rc = validate_tube(PLANT_PARAM_PIPE_OD, q->pipe_od, q->pipe_id, q->pipe_length, diag);
    if (rc < 0 || !(q->bha_length > 0.0)) {
        return rc;
    }
    return validate_tube(PLANT_PARAM_BHA_OD, q->bha_od, q->bha_id, q->bha_length, diag);
}
