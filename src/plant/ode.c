/*
 * ode.c - fixed-step integrators and the step wrapper shared by the ODE strings.
 *
 * The integrators read only the state descriptor (plant_state_desc): n_pos positions, their
 * n_pos speeds, then accumulators. RK4 evaluates the right-hand side at t, t+h/2, t+h/2, t+h
 * exactly as the seed's listing did (the motor torque callback sees those times). The
 * symplectic Euler updates each speed from the forces at the start of the step, then its
 * position from the new speed; the accumulators take the explicit Euler step.
 *
 * Stick catch (bit laws that stick): with a fixed step the bit speed jumps over the band
 * |w| < d_v when it decelerates, so the Karnopp switch alone would chatter around zero. After
 * each step, if the bit speed changed sign or landed in the band and the stick condition holds
 * with the bit at rest, the speed is set to zero; the kinetic energy removed (friction's
 * impulse) is added to the dissipation so the energy balance stays closed.
 */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "plant/plant_impl.h"

void plant_ode_init(plant *p, double *mem, const plant_state_desc *sd, plant_rhs_fn rhs)
{
    plant_ode *o = plant_ode_of(p);
    o->sd = *sd;
    o->x = mem;
    o->scratch = o->x + sd->n;
    o->rhs = rhs;
    o->advance = plant_ode_step;
    o->j_catch = 0.0;
}

void plant_ode_step(plant *p, double h)
{
    plant_ode *o = plant_ode_of(p);
    const plant_state_desc *sd = &o->sd;
    double *x = o->x;
    double *k1 = o->scratch;

    switch (p->prm.integrator) {
    case PLANT_SYMPLECTIC:
        o->rhs(p, p->t_s, x, k1);
        for (size_t i = 0; i < sd->n_pos; i++) {
            x[sd->n_pos + i] += h * k1[sd->n_pos + i];
            x[i] += h * x[sd->n_pos + i];
        }
        for (size_t i = 2 * sd->n_pos; i < sd->n; i++) {
            x[i] += h * k1[i];
        }
        break;
    case PLANT_RK4:
    case PLANT_INTEGRATOR_COUNT:
    default:
        plant_rk4(p, x, h, sd->n, o->rhs, o->scratch);
        break;
    }
}

int plant_ode_run(plant *p, const plant_input *u, double dt_s)
{
    plant_ode *o = plant_ode_of(p);
    double *wb = &o->x[o->sd.i_bit_speed];
    const double wb_old = *wb;

    p->u = u;
    p->tm_hold = u->torque_motor_nm;
    o->advance(p, dt_s);
    p->t_s += dt_s;
    if (o->j_catch > 0.0 && fabs(*wb) > 0.0 &&
        ((wb_old > 0.0 && *wb < 0.0) || (wb_old < 0.0 && *wb > 0.0) || fabs(*wb) < p->prm.d_v)) {
        const double w = *wb;
        *wb = 0.0;
        p->desc->ops.observe(p);
        if (p->out.stuck) {
            o->x[o->sd.i_diss] += 0.5 * o->j_catch * w * w;
        } else {
            *wb = w;
        }
    }
    p->desc->ops.observe(p);
    p->u = NULL;
    return 0;
}

void plant_ode_reset(plant *p)
{
    plant_ode *o = plant_ode_of(p);
    memset(o->x, 0, o->sd.n * sizeof o->x[0]);
}

plant_energy plant_ode_energy(const plant *p, double stored_j)
{
    const plant_ode *o = plant_ode_of(p);
    plant_energy e;
    e.stored_j = stored_j;
    e.work_in_j = o->x[o->sd.i_work];
    e.dissipated_j = o->x[o->sd.i_diss];
    e.numerical_j = 0.0;
    e.axial_work_j = 0.0; /* no axial motion */
    return e;
}
