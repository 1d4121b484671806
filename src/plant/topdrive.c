/* topdrive.c - see topdrive.h. */
#include "plant/topdrive.h"

#include <errno.h>
#include <math.h>

#include "units.h"

int td_envelope_on(const plant_params *q)
{
    return isfinite(q->motor_torque_max) || isfinite(q->motor_power_max) || isfinite(q->motor_speed_max);
}

double td_envelope_nm(const plant_params *q, double w_m, double t_ref)
{
    const double w = fabs(w_m);
    if (t_ref * w_m > 0.0 && w > q->motor_speed_max) {
        return 0.0; /* no motoring torque past the maximum speed */
    }
    /* a base speed with an infinite rated torque sets no power: inf x finite stays inf */
    const double p = fmin(q->motor_power_max, q->motor_torque_max * q->motor_base_speed);
    return w > 0.0 ? fmin(q->motor_torque_max, p / w) : q->motor_torque_max;
}

double td_clip_nm(const plant_params *q, double t_ref, double w_m, int *limited)
{
    const double lim = td_envelope_nm(q, w_m, t_ref);
    if (fabs(t_ref) > lim) {
        *limited = 1;
        return t_ref > 0.0 ? lim : -lim;
    }
    return t_ref;
}

double td_lag_nm(double t0, double c, double s, double tau, double r)
{
    const double e = c - t0, sg = (double)((e > 0.0) - (e < 0.0));
    if (!(tau > 0.0)) {
        return fabs(e) <= r * s ? c : t0 + sg * r * s;
    }
    const double s1 = fabs(e) > r * tau ? (fabs(e) - r * tau) / r : 0.0;
    if (s < s1) {
        return t0 + sg * r * s;
    }
    const double left = s1 > 0.0 ? r * tau : fabs(e);
    return c - sg * left * exp(-(s - s1) / tau);
}

int td_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule rules[] = {{PLANT_PARAM_J_TOP, 1},
                                            {PLANT_PARAM_C_TOP, 0},
                                            {PLANT_PARAM_TOPDRIVE_TAU, 0},
                                            {PLANT_PARAM_TOPDRIVE_RATE, 1},
                                            {PLANT_PARAM_GEAR_RATIO, 1},
                                            {PLANT_PARAM_MOTOR_INERTIA, 0},
                                            {PLANT_PARAM_MOTOR_TORQUE_MAX, 1},
                                            {PLANT_PARAM_MOTOR_POWER_MAX, 1},
                                            {PLANT_PARAM_MOTOR_BASE_SPEED, 1},
                                            {PLANT_PARAM_MOTOR_SPEED_MAX, 1},
                                            {PLANT_PARAM_TD_SPEED_TAU, 0},
                                            {PLANT_PARAM_TD_CURRENT_TAU, 0},
                                            {PLANT_PARAM_TD_RIPPLE, 0},
                                            {PLANT_PARAM_TD_GEAR_STIFFNESS, 1},
                                            {PLANT_PARAM_TD_BACKLASH, 0},
                                            {PLANT_PARAM_TD_GEAR_DAMPING, 0}};
    const int rc = plant_check_signs(q, rules, sizeof rules / sizeof rules[0], diag);
    if (rc < 0) {
        return rc;
    }
    if (td_gear_on(q) && !(q->motor_inertia > 0.0)) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_MOTOR_INERTIA, PLANT_REASON_NOT_POSITIVE, q->motor_inertia, 0.0);
    }
    if (!td_gear_on(q) && q->td_backlash > 0.0) {
        return plant_refuse_against(diag, -EINVAL, PLANT_PARAM_TD_BACKLASH, PLANT_PARAM_TD_GEAR_STIFFNESS,
                                    PLANT_REASON_NEEDS_OTHER, q->td_backlash, HUGE_VAL);
    }
    if (q->motor_base_speed > q->motor_speed_max) {
        return plant_refuse_against(diag, -EINVAL, PLANT_PARAM_MOTOR_SPEED_MAX, PLANT_PARAM_MOTOR_BASE_SPEED,
                                    PLANT_REASON_BELOW_OTHER, q->motor_speed_max, q->motor_base_speed);
    }
    return 0;
}

int td_gear_on(const plant_params *q)
{
    return isfinite(q->td_gear_stiffness);
}

double td_gear_inertia(const plant_params *q)
{
    return q->gear_ratio * q->gear_ratio * q->motor_inertia;
}

void td_gear_init(td_gear *g, const plant_params *q)
{
    *g = (td_gear){
        .j = td_gear_inertia(q), .k = q->td_gear_stiffness, .c = q->td_gear_damping, .half_band = 0.5 * q->td_backlash};
}

int td_gear_refuse(const plant_params *q, double k_max, plant_diag *diag)
{
    if (td_gear_on(q) && !(q->td_gear_stiffness < k_max)) {
        return plant_refuse(diag, -ERANGE, PLANT_PARAM_TD_GEAR_STIFFNESS, PLANT_REASON_ABOVE, q->td_gear_stiffness,
                            k_max);
    }
    return 0;
}

int td_gear_check(const plant_params *q, double h, plant_diag *diag)
{
    if (!td_gear_on(q)) {
        return 0;
    }
    return td_gear_refuse(q, 4.0 / (h * h * (1.0 / td_gear_inertia(q) + 1.0 / q->j_top)), diag);
}

/* The twist beyond the dead band (0 inside it). */
static double dead_zone(const td_gear *g, double x)
{
    return x > g->half_band ? x - g->half_band : x < -g->half_band ? x + g->half_band : 0.0;
}

double td_gear_law(const td_gear *g, double x, double v, double *power)
{
    const double z = dead_zone(g, x);
    if (z > 0.0 || z < 0.0) {
        *power = g->c * v * v;
        return g->k * z + g->c * v;
    }
    *power = 0.0;
    return 0.0;
}

double td_gear_torque(const td_gear *g, double phi, double w)
{
    double power;
    return td_gear_law(g, g->theta - phi, g->omega - w, &power);
}

void td_gear_advance(td_gear *g, double tm, double tg, double phi, double w, double h)
{
    const double z = dead_zone(g, g->theta - phi);
    const double w0 = g->omega;
    g->omega += h * (tm - tg) / g->j;
    const double wm = 0.5 * (w0 + g->omega);
    g->work_j += h * tm * wm;
    if (z > 0.0 || z < 0.0) {
        g->dissipated_j += h * g->c * (wm - w) * (wm - w);
    }
    g->theta += h * g->omega;
}

double td_gear_stored_at(const td_gear *g, double x, double omega)
{
    const double z = dead_zone(g, x);
    return 0.5 * g->j * omega * omega + 0.5 * g->k * z * z;
}

double td_gear_stored(const td_gear *g, double phi)
{
    return td_gear_stored_at(g, g->theta - phi, g->omega);
}

int td_feedback_on(const plant_params *q)
{
    return q->td_encoder_counts > 0 || q->td_speed_tau > 0.0 || q->td_torque_feedback != PLANT_TD_TORQUE_STRING;
}

void td_feedback_init(td_feedback *f, const plant_params *q)
{
    *f = (td_feedback){.counts = (double)q->td_encoder_counts,
                       .gear = q->gear_ratio,
                       .speed_tau = q->td_speed_tau,
                       .motor_torque = q->td_torque_feedback == PLANT_TD_TORQUE_MOTOR,
                       .torque_tau = q->td_current_tau,
                       .ripple = q->td_ripple,
                       .ripple_per_rev = (double)q->td_ripple_per_rev};
}

static double encoder_count(const td_feedback *f, const plant_outputs *y)
{
    return floor(y->phi_motor_rad * f->counts / (2.0 * UNITS_PI));
}

void td_feedback_reset(td_feedback *f, const plant_outputs *y)
{
    f->t_prev = y->t_s;
    f->count_prev = f->counts > 0.0 ? encoder_count(f, y) : 0.0;
    f->speed_f = f->counts > 0.0 ? 0.0 : y->omega_top_rad_s;
    f->torque_f = f->motor_torque ? y->torque_motor_nm : y->torque_string_nm;
    f->started = 1;
}

/* A first-order filter of time constant tau [s] at prev, after x held over dt (tau 0: x). */
static double follow(double prev, double x, double dt, double tau)
{
    return tau > 0.0 ? prev - expm1(-dt / tau) * (x - prev) : x;
}

void td_feedback_sample(td_feedback *f, const plant_outputs *y, double *speed, double *torque)
{
    if (!f->started) {
        td_feedback_reset(f, y);
    }
    const double dt = y->t_s - f->t_prev;
    if (dt > 0.0) {
        double raw = y->omega_top_rad_s;
        if (f->counts > 0.0) {
            const double c = encoder_count(f, y);
            raw = (c - f->count_prev) * (2.0 * UNITS_PI) / (f->counts * f->gear * dt);
            f->count_prev = c;
        }
        f->speed_f = follow(f->speed_f, raw, dt, f->speed_tau);
        const double t = f->motor_torque ? y->torque_motor_nm : y->torque_string_nm;
        f->torque_f = follow(f->torque_f, t, dt, f->torque_tau);
        f->t_prev = y->t_s;
    }
    *speed = f->speed_f;
    *torque = f->torque_f;
    if (f->motor_torque && f->ripple > 0.0) {
        *torque *= 1.0 + f->ripple * sin(f->ripple_per_rev * y->phi_motor_rad);
    }
}
