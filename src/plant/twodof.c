/*
 * twodof.c - 2-DOF torsional model with a Karnopp stick-slip bit and Stribeck friction
 * (Navarro-Lopez style; docs/model.md, "twodof"): the two-body string with the
 * Karnopp + Stribeck bit law inlined (friction.h):
 *   J_r w_r' = T_m - c_r w_r - c (w_r - w_b) - k (phi_r - phi_b)
 *   J_b w_b' = c (w_r - w_b) + k (phi_r - phi_b) - c_b w_b - T_b
 * T_b from friction_karnopp_nm with T_ext = c (w_r - w_b) + k (phi_r - phi_b) - c_b w_b.
 */
#include "plant/friction.h"
#include "plant/plant_impl.h"

/* State-dependent torques, shared by the rhs and the outputs. */
typedef struct twodof_torques {
    double string_nm, bit_nm;
    int stuck;
} twodof_torques;

FRICTION_HOT twodof_torques twodof_eval(plant *p, const double *x)
{
    const plant_params *q = &p->prm;
    twodof_torques r;
    /* parted (a twist-off): the one spring carries nothing, the bit is lost to the top */
    r.string_nm = q->part_depth < HUGE_VAL ? 0.0 : q->k * (x[0] - x[1]) + q->c * (x[2] - x[3]);
    r.bit_nm = friction_karnopp_nm(q, x[3], r.string_nm - q->c_bit * x[3], plant_wob(p), plant_friction_scale(p),
                                   &r.stuck, &plant_ode_of(p)->fmemo);
    return r;
}

/* The rhs under the quill torque tm: the motor's (twodof_rhs) or the gearbox's (twodof_gear_rhs). */
FRICTION_HOT void twodof_rhs_at(plant *p, double tm, const double *x, double *dx)
{
    const plant_params *q = &p->prm;
    const twodof_torques r = twodof_eval(p, x);
    const double dw = x[2] - x[3];
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = (tm - q->c_top * x[2] - r.string_nm) / q->j_top;
    dx[3] = (r.string_nm - q->c_bit * x[3] - r.bit_nm) / q->j_bit;
    dx[4] = tm * x[2];
    dx[5] = q->c_top * x[2] * x[2] + q->c * dw * dw + q->c_bit * x[3] * x[3] + r.bit_nm * x[3];
}

FRICTION_HOT void twodof_rhs(plant *p, double t, const double *x, double *dx)
{
    twodof_rhs_at(p, plant_motor_torque(p, t), x, dx);
}

static void twodof_gear_rhs(plant *p, double t, const double *x, double *dx)
{
    plant_twobody_gear_rhs(p, t, x, dx, twodof_rhs_at);
}

/* RK4 with the state size, the rhs and the friction law inlined (plant_impl.h): about twice
 * the generic path's speed, same bits. */
static void twodof_rk4(plant *p, double h)
{
    double k[5 * PLANT_TWOBODY_STATE];
    plant_rk4(p, plant_ode_of(p)->x, h, PLANT_TWOBODY_STATE, twodof_rhs, k);
}

static void twodof_observe(plant *p)
{
    double buf[PLANT_TWOBODY_STATE];
    const twodof_torques r = twodof_eval(p, plant_twobody_x(p, buf));
    plant_twobody_observe(p, r.string_nm, r.bit_nm, r.stuck);
}

static int twodof_setup(plant *p, plant_diag *diag)
{
    return plant_twobody_setup(p, diag, twodof_rhs, twodof_rk4, twodof_gear_rhs);
}

const plant_model_desc plant_twodof_desc = {
    PLANT_CAP_RT_BIT_MU | PLANT_CAP_RT_STRING_C | PLANT_CAP_RT_END_DAMPERS | PLANT_CAP_RT_TORQUE_LIMIT |
        PLANT_CAP_RT_PART | PLANT_CAP_GEARBOX,
    &plant_top_motor,
    &plant_bit_karnopp,
    plant_twobody_validate,
    plant_twobody_check_dt,
    plant_twobody_omega_max,
    plant_twobody_cost,
    twodof_setup,
    {plant_ode_run, plant_ode_reset, plant_twobody_energy, twodof_observe, NULL},
    NULL};
