/*
 * string.c - the string in its well (plant_impl.h): the sections from the top down, the
 * survey by minimum curvature, the wall's side force along the string and the Coulomb contact
 * law of a cell (docs/model.md, "The string in a well"), and the checks of its geometry (the
 * pipe and BHA tubes or the sections: plant_tube_validate).
 *
 * Minimum curvature: between two stations the hole is the circular arc tangent to both
 * direction vectors t1, t2 (dogleg beta = angle(t1, t2)); at a fraction f of the interval its
 * direction is the spherical interpolation (sin((1 - f) beta) t1 + sin(f beta) t2) / sin(beta).
 * Above the first station the first direction holds, below the last one the last.
 *
 * Side force per metre (soft string, tension 0 at the bit: the bit off bottom or the WOB's
 * compression neglected): weight n = w_b sin(theta) with the buoyed weight
 * w_b = (rho - rho_mud) A g; weight+tension (Johancsik et al. 1984)
 * n = sqrt((T alpha' sin(theta))^2 + (w_b sin(theta) - T theta')^2), theta' and alpha' the
 * interval's build and turn rates per metre down, T the weight of the string below
 * (w_b cos(theta) summed): Johancsik's "T dtheta + W sin(theta)" with dtheta counted from the
 * bit up, so that in a build the tension lifts the string off the low side.
 */
#include <errno.h>
#include <math.h>

#include "plant/plant_impl.h"

int plant_string_sections(const plant_params *q, plant_section top_down[PLANT_MAX_SECTIONS])
{
    if (q->n_sections > 0) {
        const int n = q->n_sections < PLANT_MAX_SECTIONS ? q->n_sections : PLANT_MAX_SECTIONS; /* validated */
        for (int i = 0; i < n; i++) {
            top_down[i] = q->section[n - 1 - i];
        }
        return n;
    }
    const double od[2] = {q->pipe_od, q->bha_od}, id[2] = {q->pipe_id, q->bha_id};
    const double len[2] = {q->pipe_length, q->bha_length};
    const int n = q->bha_length > 0.0 ? 2 : 1;
    for (int i = 0; i < n; i++) {
        const plant_section s = {.length = len[i],
                                 .polar_moment = plant_polar_moment(od[i], id[i]),
                                 .area = UNITS_PI * (od[i] * od[i] - id[i] * id[i]) / 4.0,
                                 .contact_radius = od[i] / 2.0,
                                 .g = q->g,
                                 .rho = q->rho,
                                 .damping = q->damping,
                                 .damping_beta = q->damping_beta};
        top_down[i] = s;
    }
    return n;
}

double plant_string_length(const plant_params *q)
{
    plant_section s[PLANT_MAX_SECTIONS];
    const int n = plant_string_sections(q, s);
    double len = 0.0;
    for (int i = 0; i < n; i++) {
        len += s[i].length;
    }
    return len;
}

static void direction(const plant_station *s, double t[3])
{
    t[0] = sin(s->inc) * cos(s->azi);
    t[1] = sin(s->inc) * sin(s->azi);
    t[2] = cos(s->inc);
}

plant_hole plant_survey_at(const plant_params *q, double md)
{
    plant_hole h = {0.0, 0.0, 0.0};
    const int n = q->n_stations;
    if (n == 0) {
        return h;
    }
    const plant_station *sv = q->survey;
    if (md <= sv[0].md || n == 1) {
        h.inc = sv[0].inc;
        return h;
    }
    int i = 0;
    while (i < n - 1 && md > sv[i + 1].md) {
        i++;
    }
    if (i == n - 1) {
        h.inc = sv[n - 1].inc;
        return h;
    }
    const plant_station *a = &sv[i], *b = &sv[i + 1];
    const double len = b->md - a->md, f = (md - a->md) / len;
    double t1[3], t2[3], t[3], dt[3];
    direction(a, t1);
    direction(b, t2);
    const double cosb = fmax(-1.0, fmin(1.0, t1[0] * t2[0] + t1[1] * t2[1] + t1[2] * t2[2]));
    const double beta = acos(cosb);
    for (int k = 0; k < 3; k++) {
        /* the arc's direction and its derivative along the hole (curvature beta / len) */
        t[k] = beta > 1e-12 ? (sin((1.0 - f) * beta) * t1[k] + sin(f * beta) * t2[k]) / sin(beta)
                            : t1[k] + f * (t2[k] - t1[k]);
        dt[k] = beta > 1e-12 ? beta / len * (cos(f * beta) * t2[k] - cos((1.0 - f) * beta) * t1[k]) / sin(beta)
                             : (t2[k] - t1[k]) / len;
    }
    const double hz = hypot(t[0], t[1]);
    h.inc = atan2(hz, t[2]);
    if (hz > 1e-12) {
        /* the rates of the arc itself (minimum curvature), not the stations' differences over
         * the interval: inc = atan2(hz, t_z), azi = atan2(t_y, t_x) */
        const double dhz = (t[0] * dt[0] + t[1] * dt[1]) / hz;
        const double n2 = hz * hz + t[2] * t[2];
        h.build = (t[2] * dhz - hz * dt[2]) / n2;
        h.turn = (t[0] * dt[1] - t[1] * dt[0]) / (hz * hz);
    } else {
        h.build = hypot(dt[0], dt[1]); /* leaving the vertical, in whatever direction */
    }
    return h;
}

int plant_survey_vertical_only(const plant_params *q, int hook, plant_diag *diag)
{
    for (int i = 0; i < q->n_stations; i++) {
        if (q->survey[i].inc > 0.0) {
            const int rc = plant_refuse_against(diag, -EINVAL, PLANT_PARAM_SURVEY,
                                                hook ? PLANT_PARAM_HOOK_MODE : PLANT_PARAM_NONE,
                                                PLANT_REASON_VERTICAL_ONLY, q->survey[i].inc * 180.0 / UNITS_PI, 0.0);
            if (diag) {
                diag->index = i;
                diag->model = q->model;
            }
            return rc;
        }
    }
    return 0;
}

void plant_side_profile(const plant_params *q, const plant_section *s, double md_top, int n, double dx, double *tension,
                        double *nr)
{
    const double w_b = (s->rho - q->mud_density) * s->area * PLANT_GRAVITY;
    for (int i = n - 1; i >= 0; i--) {
        const plant_hole h = plant_survey_at(q, md_top + ((double)i + 0.5) * dx);
        const double sin_i = sin(h.inc), cos_i = cos(h.inc);
        double side = fabs(w_b * sin_i);
        if (q->side_force == PLANT_SIDE_WEIGHT_TENSION) {
            const double t_mid = *tension + 0.5 * w_b * cos_i * dx;
            side = hypot(t_mid * h.turn * sin_i, w_b * sin_i - t_mid * h.build);
        }
        *tension += w_b * cos_i * dx;
        nr[i] = side * dx * s->contact_radius;
    }
}

/* Within the band the cell takes whatever stops it, up to the static level; outside it the
 * kinetic level, never reversing the cell. fmin and fmax written as the comparisons x86-64's
 * minsd and maxsd make, which is what they return for these operands (levels >= +0, so no
 * -0 against +0 where the two could differ; a NaN speed gives 0 either way), so that the row
 * vectorises with the bits of the libm calls it had. */
static inline double coulomb_dw(double w, double dw_static, double dw_kinetic, double band)
{
    const double aw = fabs(w);
    const double held = dw_static < w ? dw_static : w;
    const double stopped = -dw_static > held ? -dw_static : held;
    const double slip = aw < dw_kinetic ? aw : dw_kinetic;
    const double slip_signed = w > 0.0 ? slip : (w < 0.0 ? -slip : 0.0);
    return aw < band ? stopped : slip_signed;
}

static double coulomb_row(double *d, double *u, const double *dw_static, const double *dw_kinetic, int n, double f,
                          double band)
{
    double e = 0.0;
#pragma omp simd reduction(+ : e)
    for (int i = 0; i < n; i++) {
        const double w = 0.5 * (d[i] + u[i]);
        const double delta = coulomb_dw(w, f * dw_static[i], f * dw_kinetic[i], band);
        d[i] -= delta;
        u[i] -= delta;
        e += 4.0 * delta * w - 2.0 * delta * delta;
    }
    return e;
}

static int coulomb_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule rules[] = {
        {PLANT_PARAM_MUD_DENSITY, 0}, {PLANT_PARAM_STRING_MU_STATIC, 0}, {PLANT_PARAM_STRING_MU_KINETIC, 0}};
    int rc = plant_check_signs(q, rules, sizeof rules / sizeof rules[0], diag);
    if (rc < 0) {
        return rc;
    }
    if ((unsigned)q->side_force >= PLANT_SIDE_FORCE_COUNT) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_SIDE_FORCE, PLANT_REASON_UNKNOWN, (double)q->side_force, 0.0);
    }
    if (q->string_mu_kinetic > q->string_mu_static) {
        return plant_refuse_against(diag, -EINVAL, PLANT_PARAM_STRING_MU_STATIC, PLANT_PARAM_STRING_MU_KINETIC,
                                    PLANT_REASON_BELOW_OTHER, q->string_mu_static, q->string_mu_kinetic);
    }
    if (q->string_mu_static > 0.0 && !(q->stiction_speed > 0.0)) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_STICTION_SPEED, PLANT_REASON_NOT_POSITIVE, q->stiction_speed,
                            0.0);
    }
    return 0;
}

const plant_contact_law plant_contact_coulomb = {"coulomb", coulomb_validate, coulomb_row};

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
            (rc = section_sign(i, PLANT_PARAM_SECTION_DAMPING, s->damping, 0, diag)) < 0 ||
            (rc = section_sign(i, PLANT_PARAM_SECTION_DAMPING_BETA, s->damping_beta, 0, diag)) < 0) {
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
    static const plant_sign_rule rules[] = {{PLANT_PARAM_G, 1},
                                            {PLANT_PARAM_RHO, 1},
                                            {PLANT_PARAM_DAMPING, 0},
                                            {PLANT_PARAM_DAMPING_BETA, 0},
                                            {PLANT_PARAM_BHA_LENGTH, 0}};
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
