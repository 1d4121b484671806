/* drag.c - torque and drag along a string that moves axially and turns (drag.h). */
#include "plant/drag.h"

#include <math.h>

#include "plant/plant_impl.h"

int drag_inclined(const plant_params *q)
{
    return plant_survey_vertical_only(q, 0, NULL) < 0;
}

void drag_setup(plant_drag *g, const plant_params *q, plant_axial *a, const plant_section sec[], double *mem)
{
    const int ns = a->n_sections < PLANT_MAX_SECTIONS ? (a->n_sections > 0 ? a->n_sections : 0) : PLANT_MAX_SECTIONS;
    double md_top[PLANT_MAX_SECTIONS], md = 0.0;
    for (int s = 0; s < ns; s++) {
        md_top[s] = md;
        md += sec[s].length;
    }
    const int tension = q->side_force == PLANT_SIDE_WEIGHT_TENSION;
    double t = a->w_bha * cos(plant_survey_at(q, md).inc); /* the BHA hangs at the bit */
    g->n_sections = ns;
    g->rubs = q->string_mu_static > 0.0 || q->string_mu_kinetic > 0.0;
    for (int s = ns - 1; s >= 0; s--) {
        drag_section *x = &g->sec[s];
        const int n = a->sec[s].n;
        const double dx = a->sec[s].dx;
        const double w = (sec[s].rho - q->mud_density) * sec[s].area * PLANT_GRAVITY;
        *x = (drag_section){.n = n,
                            .dx = dx,
                            .m_cell = sec[s].rho * sec[s].area * dx,
                            .i_cell = sec[s].rho * sec[s].polar_moment * dx,
                            .radius = sec[s].contact_radius,
                            .inv_r = sec[s].contact_radius > 0.0 ? 1.0 / sec[s].contact_radius : 0.0,
                            .z_ax = a->sec[s].z,
                            .vd = a->sec[s].d,
                            .vu = a->sec[s].u};
        x->t0 = mem;
        x->a = mem + n;
        x->b = mem + 2 * (size_t)n;
        x->c = mem + 3 * (size_t)n;
        mem += 4 * (size_t)n;
        for (int i = n - 1; i >= 0; i--) {
            const plant_hole h = plant_survey_at(q, md_top[s] + ((double)i + 0.5) * dx);
            const double sin_i = sin(h.inc), axial = w * cos(h.inc) * dx;
            x->t0[i] = t + 0.5 * axial;
            t += axial;
            x->a[i] = tension ? sin_i * h.turn : 0.0;
            x->b[i] = tension ? w * sin_i : fabs(w * sin_i);
            x->c[i] = tension ? h.build : 0.0;
        }
    }
    a->w_string = t - a->w_bha;
}

void drag_bind(plant_drag *g, int s, double *wd, double *wu)
{
    g->sec[s].wd = wd;
    g->sec[s].wu = wu;
}

/* The fractions k of the axial and the torsional speed the cell loses in the step, from the
 * impulses p_s, p_k of its side force (drag.h: stick within the band, else slip). */
static double cell_loss(const drag_section *x, double v, double w, double p_s, double p_k, double band, double *kw)
{
    const double rw = x->radius * w, speed = hypot(v, rw);
    if (!(speed >= band) || !(speed > 0.0)) {
        const double stop = hypot(x->m_cell * v, x->i_cell * w * x->inv_r);
        const double k = stop <= p_s ? 1.0 : p_s / stop;
        *kw = x->inv_r > 0.0 ? k : 0.0;
        return k;
    }
    const double k_ax = p_k / (x->m_cell * speed), k_t = p_k * x->radius * x->radius / (x->i_cell * speed);
    const double cut = fmin(1.0, 1.0 / fmax(k_ax, k_t)); /* neither component reverses */
    *kw = k_t * cut;
    return k_ax * cut;
}

double drag_step(plant_drag *g, const plant_params *q, double h)
{
    const double f = q->pack_off;
    double e = 0.0;
    for (int s = 0; s < g->n_sections && g->rubs; s++) {
        drag_section *x = &g->sec[s];
        const double band = x->radius * q->stiction_speed;
        const double per_n = f * x->dx * h; /* impulse per unit side force and friction coefficient */
        for (int i = 0; i < x->n; i++) {
            const double v = 0.5 * (x->vd[i] + x->vu[i]), w = 0.5 * (x->wd[i] + x->wu[i]);
            const double t = x->t0[i] + 0.5 * x->z_ax * (x->vu[i] - x->vd[i]);
            const double side = hypot(t * x->a[i], x->b[i] - t * x->c[i]);
            double kw = 0.0;
            const double kv = cell_loss(x, v, w, q->string_mu_static * side * per_n,
                                        q->string_mu_kinetic * side * per_n, band, &kw);
            const double dv = kv * v, dw = kw * w;
            x->vd[i] -= dv;
            x->vu[i] -= dv;
            x->wd[i] -= dw;
            x->wu[i] -= dw;
            e += x->m_cell * (dv * v - 0.5 * dv * dv) + x->i_cell * (dw * w - 0.5 * dw * dw);
        }
    }
    return e;
}
