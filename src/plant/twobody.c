/*
 * twobody.c - the two-body string that seed2dof and twodof share: top and bit joined by a
 * spring k and a damper c. State [phi_top, phi_bit, w_top, w_bit, work in, dissipated]; each
 * model brings its own rhs (with its bit law inlined) and RK4.
 *
 * With the gearbox on (topdrive.h) the motor is a third body behind the quill, and its angle and
 * speed are positions and speeds of the state like the others, so that both integrators (RK4,
 * symplectic Euler) take all three bodies in one step: the model's rhs, written for a given quill
 * torque, runs on the string's entries with the gear's torque at the quill, and the motor takes
 * the rest. The gear-off state and RK4 stay as they were (a separate rhs chosen at set-up).
 */
#include <errno.h>
#include <math.h>

#include "plant/plant_impl.h"

static const plant_state_desc twobody_state = {
    .n_pos = 2, .i_work = 4, .i_diss = 5, .i_bit_speed = 3, .n = PLANT_TWOBODY_STATE};

/* The three bodies' state: where each entry of the gear's layout is. */
enum { G_PHI_TOP, G_PHI_BIT, G_THETA, G_W_TOP, G_W_BIT, G_OMEGA, G_WORK, G_DISS };
static const plant_state_desc gear_state = {
    .n_pos = 3, .i_work = G_WORK, .i_diss = G_DISS, .i_bit_speed = G_W_BIT, .n = PLANT_TWOBODY_GEAR_STATE};

/* The gear's private state: the ODE string and the gearbox's constants (its angle and speed are
 * in the ODE state). */
typedef struct twobody_gear {
    plant_ode ode;
    td_gear gear;
} twobody_gear;

static const td_gear *gear_of(const plant *p)
{
    return &((const twobody_gear *)p->model)->gear;
}

int plant_twobody_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule rules[] = {{PLANT_PARAM_J_BIT, 1}, {PLANT_PARAM_K, 1}, {PLANT_PARAM_C, 0}};
    return plant_check_signs(q, rules, sizeof rules / sizeof rules[0], diag);
}

/* Exact: sqrt(k (1/J_top + 1/J_bit)); the damping rate from the row sums over J (with the gearbox,
 * its damper in the motor's and the quill's rows; its stiffness is plant_twobody_check_dt's). */
double plant_twobody_omega_max(const plant_params *q, double *rate)
{
    *rate = fmax((2.0 * q->c + q->c_top) / q->j_top, (2.0 * q->c + q->c_bit) / q->j_bit);
    if (td_gear_on(q)) {
        const double jm = td_gear_inertia(q);
        *rate = fmax(
            *rate, fmax(2.0 * q->td_gear_damping / jm, (2.0 * q->c + q->c_top + 2.0 * q->td_gear_damping) / q->j_top));
    }
    return sqrt(q->k * (1.0 / q->j_top + 1.0 / q->j_bit));
}

/* The chain motor - quill - bit, free at both ends, has omega = 0 and the two roots of
 * omega^4 - (k_g A + k B) omega^2 + k_g k C = 0 (A = 1/J + 1/j_top, B = 1/j_top + 1/j_bit,
 * C = (J + j_top + j_bit) / (J j_top j_bit)); the largest equals W = h_omega_max / h at
 * k_g = W^2 (W^2 - k B) / (A W^2 - k C), which is positive once the string alone is stable. */
int plant_twobody_check_dt(const plant_params *q, double dt_s, plant_diag *diag)
{
    const int rc = plant_check_dt_bound(q, dt_s, diag);
    if (rc < 0 || !td_gear_on(q)) {
        return rc;
    }
    const double jm = td_gear_inertia(q), jt = q->j_top, jb = q->j_bit;
    const double a = 1.0 / jm + 1.0 / jt, b = 1.0 / jt + 1.0 / jb, c = (jm + jt + jb) / (jm * jt * jb);
    const double w = plant_h_omega_max(q->integrator) / dt_s, w2 = w * w;
    return td_gear_refuse(q, w2 * (w2 - q->k * b) / (a * w2 - q->k * c), diag);
}

void plant_twobody_cost(const plant_params *prm, double dt_s, plant_cost *c)
{
    (void)dt_s;
    const size_t bytes = td_gear_on(prm)
        ? sizeof(twobody_gear) + plant_ode_doubles(PLANT_TWOBODY_GEAR_STATE) * sizeof(double)
        : sizeof(plant_ode) + plant_ode_doubles(PLANT_TWOBODY_STATE) * sizeof(double);
    *c = (plant_cost){.bytes = bytes, .work = 1.0};
}

const double *plant_twobody_x(const plant *p, double buf[PLANT_TWOBODY_STATE])
{
    const double *x = plant_ode_of(p)->x;
    if (!p->td_gear) {
        return x;
    }
    const double s[PLANT_TWOBODY_STATE] = {x[G_PHI_TOP], x[G_PHI_BIT], x[G_W_TOP], x[G_W_BIT], x[G_WORK], x[G_DISS]};
    for (int i = 0; i < PLANT_TWOBODY_STATE; i++) {
        buf[i] = s[i];
    }
    return buf;
}

plant_energy plant_twobody_energy(const plant *p)
{
    const plant_params *q = &p->prm;
    double buf[PLANT_TWOBODY_STATE];
    const double *x = plant_twobody_x(p, buf);
    const double tw = x[0] - x[1];
    double e = 0.5 * q->j_top * x[2] * x[2] + 0.5 * q->j_bit * x[3] * x[3] + 0.5 * q->k * tw * tw;
    if (p->td_gear) {
        const double *g = plant_ode_of(p)->x;
        e += td_gear_stored_at(gear_of(p), g[G_THETA] - g[G_PHI_TOP], g[G_OMEGA]);
    }
    return plant_ode_energy(p, e);
}

void plant_twobody_observe(plant *p, double string_nm, double bit_nm, int stuck)
{
    double buf[PLANT_TWOBODY_STATE];
    const double *x = plant_twobody_x(p, buf);
    plant_outputs *o = &p->out;
    o->t_s = p->t_s;
    o->phi_top_rad = x[0];
    o->phi_bit_rad = x[1];
    o->omega_top_rad_s = x[2];
    o->omega_bit_rad_s = x[3];
    o->torque_motor_nm = plant_motor_torque(p, p->t_s);
    o->torque_string_nm = string_nm;
    o->torque_bit_nm = bit_nm;
    o->wob_n = plant_wob(p);
    o->stuck = stuck;
    if (p->td_gear) {
        const double *g = plant_ode_of(p)->x;
        o->phi_motor_rad = p->prm.gear_ratio * g[G_THETA];
        o->omega_motor_rad_s = p->prm.gear_ratio * g[G_OMEGA];
    }
}

/* J Omega' = gear_ratio T_m - T_g; the work in is the motor's, the gear's damper dissipates. */
void plant_twobody_gear_rhs(plant *p, double t, const double *x, double *dx, plant_twobody_core core)
{
    const td_gear *g = gear_of(p);
    double power;
    const double tg = td_gear_law(g, x[G_THETA] - x[G_PHI_TOP], x[G_OMEGA] - x[G_W_TOP], &power);
    const double tm = plant_motor_torque(p, t);
    const double s[PLANT_TWOBODY_STATE] = {x[G_PHI_TOP], x[G_PHI_BIT], x[G_W_TOP], x[G_W_BIT], x[G_WORK], x[G_DISS]};
    double ds[PLANT_TWOBODY_STATE];
    core(p, tg, s, ds);
    dx[G_PHI_TOP] = ds[0];
    dx[G_PHI_BIT] = ds[1];
    dx[G_THETA] = x[G_OMEGA];
    dx[G_W_TOP] = ds[2];
    dx[G_W_BIT] = ds[3];
    dx[G_OMEGA] = (tm - tg) / g->j;
    dx[G_WORK] = tm * x[G_OMEGA]; /* ds[4], the gear's work on the quill, stays inside */
    dx[G_DISS] = ds[5] + power;
}

int plant_twobody_setup(plant *p, plant_diag *diag, plant_rhs_fn rhs, void (*rk4)(plant *p, double h),
                        plant_rhs_fn gear_rhs)
{
    (void)diag; /* nothing to refuse after validation: the state has a fixed size */
    plant_ode *o = plant_ode_of(p);
    if (p->td_gear) {
        twobody_gear *tg = (twobody_gear *)p->model;
        plant_ode_init(p, (double *)(tg + 1), &gear_state, gear_rhs);
        td_gear_init(&tg->gear, &p->prm);
    } else {
        plant_ode_init(p, (double *)(o + 1), &twobody_state, rhs);
        if (p->prm.integrator == PLANT_RK4) {
            o->advance = rk4;
        }
    }
    if (p->desc->bit->sticks) {
        o->j_catch = p->prm.j_bit;
    }
    p->size = 1;
    return 0;
}
