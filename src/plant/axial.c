/* axial.c - the axial wave equation of the string (axial.h). */
#include "plant/axial.h"

#include <math.h>

#include "plant/plant_impl.h"
#include "plant/transport.h"

int plant_axial_substeps(const plant_params *q, const plant_section sec[], const int cells[], int ns, double h)
{
    double most = 0.0;
    for (int s = 0; s < ns; s++) {
        const double dx = sec[s].length / (double)cells[s];
        most = fmax(most, sqrt(q->young / sec[s].rho) * h / dx);
    }
    const double k = ceil(most - 1e-9);
    return k < 1.0 ? 1 : (int)k;
}

void plant_axial_setup(plant_axial *a, const plant_params *q, const plant_section sec[], const int cells[], int ns,
                       double h, double *mem)
{
    a->n_sections = ns;
    a->substeps = plant_axial_substeps(q, sec, cells, ns, h);
    const double ha = h / (double)a->substeps;
    a->w_string = 0.0;
    for (int s = 0; s < ns; s++) {
        axial_section *x = &a->sec[s];
        const double c = sqrt(q->young / sec[s].rho);
        x->n = cells[s];
        x->dx = sec[s].length / (double)cells[s];
        x->z = sec[s].area * sqrt(q->young * sec[s].rho);
        x->lambda = fmin(1.0, c * ha / x->dx);
        x->e_cell = x->z * x->dx / (4.0 * c);
        x->d = mem;
        x->u = mem + cells[s];
        mem += 2 * (size_t)cells[s];
        a->w_string += (sec[s].rho - q->mud_density) * sec[s].area * sec[s].length * PLANT_GRAVITY;
    }
    a->w_bha = q->bha_mass * PLANT_GRAVITY * (1.0 - q->mud_density / q->rho);
}

void plant_axial_reset(plant_axial *a)
{
    for (int s = 0; s < a->n_sections; s++) {
        for (int i = 0; i < a->sec[s].n; i++) {
            a->sec[s].d[i] = a->sec[s].u[i] = 0.0;
        }
    }
    a->hook = (plant_hook){.k_ax = 0.0};
    a->work = a->numerical = 0.0;
}

double plant_axial_z_bottom(const plant_axial *a)
{
    return a->sec[a->n_sections - 1].z;
}

double plant_axial_arriving(const plant_axial *a)
{
    const axial_section *b = &a->sec[a->n_sections - 1];
    return b->d[b->n - 1];
}

double plant_axial_weight(const plant_axial *a, double v_mean)
{
    return plant_axial_z_bottom(a) * (plant_axial_arriving(a) - v_mean);
}

/* The tension beyond the static one in the top cell. */
static double top_tension(const plant_axial *a)
{
    const axial_section *t = &a->sec[0];
    return 0.5 * t->z * (t->u[0] - t->d[0]);
}

/* One transport of h_a with the block at v_b and the bottom at v_bottom. The BHA took the weight
 * of the invariant d_0 arriving at the step's start for the whole step (plant_axial_weight): what
 * the wave gives the bottom beyond it as d_L changes over the substeps, Z_L (d_L - d_0) v_bottom
 * h_a, is the coupling's loss, counted with the upwind scheme's. */
static void transport(plant_axial *a, double v_b, double v_bottom, double d_0, double ha)
{
    double d_in[PLANT_MAX_SECTIONS], u_in[PLANT_MAX_SECTIONS];
    const int last = a->n_sections - 1;
    axial_section *top = &a->sec[0];
    const double u0 = top->u[0];
    d_in[0] = 2.0 * v_b - u0;
    a->work -= top->z * (u0 - v_b) * v_b * ha;
    u_in[last] = 2.0 * v_bottom - plant_axial_arriving(a);
    a->numerical += plant_axial_z_bottom(a) * (plant_axial_arriving(a) - d_0) * v_bottom * ha;
    for (int s = 0; s < last; s++) {
        plant_transport_interface(a->sec[s].z, a->sec[s + 1].z, a->sec[s].d[a->sec[s].n - 1], a->sec[s + 1].u[0],
                                  &d_in[s + 1], &u_in[s]);
    }
    for (int s = 0; s <= last; s++) {
        axial_section *x = &a->sec[s];
        a->numerical += x->e_cell * plant_transport_step(x->d, x->u, x->n, x->lambda, d_in[s], u_in[s]);
    }
}

void plant_axial_step(plant_axial *a, const plant_params *q, double setpoint_n, double v_bottom, double h)
{
    const double v_b = plant_hook_driller(&a->hook, q, setpoint_n, -top_tension(a), h);
    const double ha = h / (double)a->substeps, d_0 = plant_axial_arriving(a);
    for (int k = 0; k < a->substeps; k++) {
        transport(a, v_b, v_bottom, d_0, ha);
    }
}

double plant_axial_hook_load(const plant_axial *a)
{
    return a->w_string + a->w_bha + top_tension(a);
}

double plant_axial_stored(const plant_axial *a)
{
    double e = 0.0;
    for (int s = 0; s < a->n_sections; s++) {
        double sum = 0.0;
        for (int i = 0; i < a->sec[s].n; i++) {
            sum += a->sec[s].d[i] * a->sec[s].d[i] + a->sec[s].u[i] * a->sec[s].u[i];
        }
        e += a->sec[s].e_cell * sum;
    }
    return e;
}
