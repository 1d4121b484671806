/* hook.c - the hook, the axial string and the auto-driller (hook.h). */
#include "plant/hook.h"

#include <errno.h>
#include <math.h>

#include "plant/plant_impl.h"

static double steel_area(const plant_params *q)
{
    return 0.25 * UNITS_PI * (q->pipe_od * q->pipe_od - q->pipe_id * q->pipe_id);
}

int plant_hook_validate_driller(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule rules[] = {{PLANT_PARAM_RHO, 1},           {PLANT_PARAM_YOUNG, 1},
                                            {PLANT_PARAM_MUD_DENSITY, 0},   {PLANT_PARAM_HOOK_HEIGHT, 0},
                                            {PLANT_PARAM_HOOK_KP, 0},       {PLANT_PARAM_HOOK_KI, 0},
                                            {PLANT_PARAM_HOOK_MAX_SPEED, 1}};
    const int rc = plant_check_signs(q, rules, sizeof rules / sizeof rules[0], diag);
    if (rc < 0) {
        return rc;
    }
    if (!(q->mud_density < q->rho)) {
        /* the string would float: no weight to drill with */
        return plant_refuse_against(diag, -EINVAL, PLANT_PARAM_MUD_DENSITY, PLANT_PARAM_RHO,
                                    PLANT_REASON_NOT_BELOW_OTHER, q->mud_density, q->rho);
    }
    if (!isfinite(q->young) || !isfinite(q->hook_height) || !isfinite(q->hook_kp) || !isfinite(q->hook_ki) ||
        !isfinite(q->hook_max_speed)) {
        const plant_param p = !isfinite(q->young) ? PLANT_PARAM_YOUNG
            : !isfinite(q->hook_height)           ? PLANT_PARAM_HOOK_HEIGHT
            : !isfinite(q->hook_kp)               ? PLANT_PARAM_HOOK_KP
            : !isfinite(q->hook_ki)               ? PLANT_PARAM_HOOK_KI
                                                  : PLANT_PARAM_HOOK_MAX_SPEED;
        return plant_refuse(diag, -EINVAL, p, PLANT_REASON_ABOVE, INFINITY, 1e300);
    }
    return 0;
}

int plant_hook_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule rules[] = {
        {PLANT_PARAM_PIPE_OD, 1}, {PLANT_PARAM_PIPE_ID, 0}, {PLANT_PARAM_PIPE_LENGTH, 1}};
    const int rc = plant_check_signs(q, rules, sizeof rules / sizeof rules[0], diag);
    if (rc < 0) {
        return rc;
    }
    if (!(q->pipe_id < q->pipe_od)) {
        return plant_refuse_against(diag, -EINVAL, PLANT_PARAM_PIPE_ID, PLANT_PARAM_PIPE_OD,
                                    PLANT_REASON_NOT_BELOW_OTHER, q->pipe_id, q->pipe_od);
    }
    return plant_hook_validate_driller(q, diag);
}

double plant_hook_stiffness(const plant_params *q)
{
    return q->young * steel_area(q) / q->pipe_length;
}

void plant_hook_init(plant_hook *k, const plant_params *q)
{
    const double buoyed = 1.0 - q->mud_density / q->rho;
    *k = (plant_hook){.k_ax = plant_hook_stiffness(q),
                      .w_bha = q->bha_mass * PLANT_GRAVITY * buoyed,
                      .w_string = q->rho * steel_area(q) * q->pipe_length * PLANT_GRAVITY * buoyed};
}

double plant_hook_applied(const plant_hook *k, double x)
{
    return k->k_ax * (k->z - x);
}

static double string_force(const plant_hook *k, double x)
{
    return k->w_bha - plant_hook_applied(k, x);
}

double plant_hook_load(const plant_hook *k, double x)
{
    return k->w_string + string_force(k, x);
}

double plant_hook_stored(const plant_hook *k, double x)
{
    const double f = string_force(k, x);
    return 0.5 * f * f / k->k_ax;
}

double plant_hook_driller(plant_hook *k, const plant_params *q, double setpoint_n, double seen_n, double h)
{
    if (q->hook_mode == PLANT_HOOK_SPEED) {
        k->v_block = q->hook_block_speed;
        k->z += k->v_block * h;
        return k->v_block;
    }
    const double e = setpoint_n - seen_n;
    const double vmax = q->hook_max_speed;
    const double cmd = q->hook_kp * e + q->hook_ki * k->integral;
    const double v = fmin(fmax(cmd, -vmax), vmax);
    /* conditional integration: the integral does not wind up against the speed limit */
    if (!(fabs(cmd) > vmax) || (cmd > vmax && e < 0.0) || (cmd < -vmax && e > 0.0)) {
        k->integral += e * h;
    }
    k->v_block = v;
    k->z += v * h;
    return v;
}

double plant_hook_drive(plant_hook *k, const plant_params *q, double setpoint_n, double x, double h)
{
    const double f = string_force(k, x);
    return -f * plant_hook_driller(k, q, setpoint_n, plant_hook_applied(k, x), h) * h;
}
