/*
 * seed2dof.c - the seed's 2-DOF model (docs/model.md, "seed2dof"): the two-body string with
 * viscous + Coulomb friction (plain sign function) at both ends, no stick state.
 *   J_r w_r' = T_m - c (w_r - w_b) - k (phi_r - phi_b) - c_r w_r - T_cr sgn(w_r)
 *   J_b w_b' =       c (w_r - w_b) + k (phi_r - phi_b) - c_b w_b - T_cb sgn(w_b)
 * The bit law is the seed Coulomb one (friction.c), inlined here in the seed's own grouping
 * c_b w_b + T_cb sgn(w_b); the Coulomb torque at the top is this model's own parameter.
 */
#include <errno.h>

#include "plant/friction.h"
#include "plant/plant_impl.h"

/* The rhs under the quill torque tm: the motor's (seed_rhs) or the gearbox's (seed_gear_rhs). */
FRICTION_HOT void seed_rhs_at(plant *p, double tm, const double *x, double *dx)
{
    const plant_params *q = &p->prm;
    const double ts = q->k * (x[0] - x[1]) + q->c * (x[2] - x[3]);
    const double fr = friction_seed_nm(q->c_top, q->t_coulomb_top, x[2]);
    const double fb = friction_seed_nm(q->c_bit, q->t_coulomb_bit, x[3]);
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = (tm - ts - fr) / q->j_top;
    dx[3] = (ts - fb) / q->j_bit;
    dx[4] = tm * x[2];
    dx[5] = q->c * (x[2] - x[3]) * (x[2] - x[3]) + fr * x[2] + fb * x[3];
}

FRICTION_HOT void seed_rhs(plant *p, double t, const double *x, double *dx)
{
    seed_rhs_at(p, plant_motor_torque(p, t), x, dx);
}

static void seed_gear_rhs(plant *p, double t, const double *x, double *dx)
{
    plant_twobody_gear_rhs(p, t, x, dx, seed_rhs_at);
}

/* RK4 with the state size and rhs known here, so both are inlined (plant_impl.h). */
static void seed_rk4(plant *p, double h)
{
    double k[5 * PLANT_TWOBODY_STATE];
    plant_rk4(p, plant_ode_of(p)->x, h, PLANT_TWOBODY_STATE, seed_rhs, k);
}

static void seed_observe(plant *p)
{
    const plant_params *q = &p->prm;
    double buf[PLANT_TWOBODY_STATE];
    const double *x = plant_twobody_x(p, buf);
    plant_twobody_observe(p, q->k * (x[0] - x[1]) + q->c * (x[2] - x[3]),
                          friction_seed_nm(q->c_bit, q->t_coulomb_bit, x[3]), 0);
}

static int seed_setup(plant *p, plant_diag *diag)
{
    return plant_twobody_setup(p, diag, seed_rhs, seed_rk4, seed_gear_rhs);
}

/* The two-body string's checks, then the seed's Coulomb torque at the top. */
static int seed_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule coulomb_top = {PLANT_PARAM_T_COULOMB_TOP, 0};
    const int rc = plant_twobody_validate(q, diag);
    return rc < 0 ? rc : plant_check_signs(q, &coulomb_top, 1, diag);
}

const plant_model_desc plant_seed2dof_desc = {
    PLANT_CAP_RT_COULOMB | PLANT_CAP_RT_STRING_C | PLANT_CAP_RT_END_DAMPERS | PLANT_CAP_RT_TORQUE_LIMIT |
        PLANT_CAP_GEARBOX,
    &plant_top_motor,
    &plant_bit_seed,
    seed_validate,
    plant_twobody_check_dt,
    plant_twobody_omega_max,
    plant_twobody_cost,
    seed_setup,
    {plant_ode_run, plant_ode_reset, plant_twobody_energy, seed_observe, NULL},
    NULL};
