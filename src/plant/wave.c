/*
 * wave.c - torsional wave model in Riemann invariants (docs/model.md, "wave"), after the
 * Aarsnes & Shor scheme.
 *
 * Along the string (x down from the top) rho I_p w_t = -tau_x - damping w, tau_t = -G I_p w_x.
 * With zeta = I_p sqrt(G rho) and c = sqrt(G / rho) the invariants d = w + tau/zeta (travels
 * down at c) and u = w - tau/zeta (travels up) obey d_t + c d_x = u_t - c u_x = -damping w/(rho I_p).
 *
 * Discretisation: each section (pipe, then BHA) is a row of n cells of length dx; one internal
 * step h is a first-order upwind transport with Courant number lambda = c h / dx <= 1 (exact
 * at 1), followed by the damping source. Cell sizing: with the target total of n_cells cells,
 * h0 = (L / c) / n_cells, the loop's dt is cut into m = max(1, round(dt / h0)) internal steps h = dt / m,
 * and each section gets n = floor(L_s / (c h)) cells, so an integer number of internal steps
 * fits one dt and lambda is as close to 1 as the lengths allow (plant_courant_min()).
 *
 * Boundaries (trapezoidal rule, energy-consistent): the top drive J_top w' = T_m - c_top w - tau_0
 * with the string's node speed equal to w, i.e. d_in = 2 w - u_0 and tau_0 = zeta (w - u_0); the
 * bit, an inertia j_bit with c_bit and Karnopp/Stribeck friction, u_in = 2 w_b - d_L. At the
 * pipe/BHA interface speed and torque are continuous: the classic transmission/reflection
 * d_R = (2 zL dL + (zR - zL) uR)/(zL + zR), u_L = ((zL - zR) dL + 2 zR uR)/(zL + zR).
 */
#include <errno.h>
#include <math.h>

#include "plant/friction.h"
#include "plant/plant_impl.h"

/* One wave section: a uniform pipe of cells. */
typedef struct wave_section {
    int n;         /* cells */
    double dx;     /* m */
    double zeta;   /* characteristic impedance, N.m.s/rad */
    double lambda; /* Courant number c*h/dx, <= 1 */
    double decay;  /* damping per internal step: h * damping / (rho Ip) */
    double e_cell; /* energy per cell per unit invariant^2: zeta dx / (4 c) */
    double *d, *u; /* down- and up-going invariants, w = (d+u)/2, tau = zeta (d-u)/2 */
} wave_section;

#define WAVE_MAX_SECTIONS 2

/* Private state: the sections (their cells follow this struct), the two end bodies and the
 * energy counters. */
typedef struct wave_state {
    int n_sections;
    wave_section sec[WAVE_MAX_SECTIONS];
    double w_top, w_bit, phi_top, phi_bit, work_in_j, dissipated_j, numerical_j;
} wave_state;

static wave_state *wave_of(const plant *p)
{
    return (wave_state *)p->model;
}

/* Transports one row of invariants by lambda, inflow at the start; returns sum of squared jumps. */
static double transport_down(double *v, int n, double lambda, double inflow)
{
    double jumps = 0.0;
    for (int i = n - 1; i > 0; i--) {
        const double dv = v[i - 1] - v[i];
        jumps += dv * dv;
        v[i] += lambda * dv;
    }
    const double dv = inflow - v[0];
    v[0] += lambda * dv;
    return jumps + dv * dv;
}

static double transport_up(double *v, int n, double lambda, double inflow)
{
    double jumps = 0.0;
    for (int i = 0; i < n - 1; i++) {
        const double dv = v[i + 1] - v[i];
        jumps += dv * dv;
        v[i] += lambda * dv;
    }
    const double dv = inflow - v[n - 1];
    v[n - 1] += lambda * dv;
    return jumps + dv * dv;
}

/* Damping source; returns the energy removed (exact for the discrete update). */
static double damp(wave_section *s)
{
    double e = 0.0;
    for (int i = 0; i < s->n; i++) {
        const double delta = s->decay * 0.5 * (s->d[i] + s->u[i]);
        const double w = 0.5 * (s->d[i] + s->u[i]);
        s->d[i] -= delta;
        s->u[i] -= delta;
        e += 4.0 * delta * w - 2.0 * delta * delta;
    }
    return s->e_cell * e;
}

static void wave_substep(plant *p, double t, double h)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    const int last = ws->n_sections - 1;
    wave_section *top = &ws->sec[0], *bot = &ws->sec[last];
    double d_in[WAVE_MAX_SECTIONS], u_in[WAVE_MAX_SECTIONS];

    /* top drive */
    const double tm = p->desc->top->torque(p, t + 0.5 * h);
    const double u_arr = top->u[0];
    const double a_t = 0.5 * (q->c_top + top->zeta);
    const double w0 = ws->w_top;
    const double w1 = (w0 * (q->j_top / h - a_t) + tm + top->zeta * u_arr) / (q->j_top / h + a_t);
    const double wm = 0.5 * (w0 + w1);
    d_in[0] = 2.0 * wm - u_arr;
    p->out.torque_string_nm = top->zeta * (wm - u_arr);
    p->out.torque_motor_nm = tm;
    ws->work_in_j += h * tm * wm;
    ws->dissipated_j += h * q->c_top * wm * wm;
    ws->phi_top += h * wm;
    ws->w_top = w1;

    /* bit */
    const double d_arr = bot->d[bot->n - 1];
    const double a_b = 0.5 * (q->c_bit + bot->zeta);
    const double b0 = ws->w_bit;
    const double t_hold = bot->zeta * d_arr - a_b * b0 + q->j_bit * b0 / h;
    plant_bit_out bit;
    p->desc->bit->eval(q, p->u, b0, t_hold, NULL, &bit);
    double tf = bit.torque_nm;
    int stuck = bit.stuck;
    double b1 = 0.0;
    if (!stuck) {
        b1 = (b0 * (q->j_bit / h - a_b) + bot->zeta * d_arr - tf) / (q->j_bit / h + a_b);
        if (((b0 > 0.0 && b1 < 0.0) || (b0 < 0.0 && b1 > 0.0)) && fabs(t_hold) <= p->desc->bit->hold_nm(q, p->u)) {
            b1 = 0.0; /* friction stops the bit within the step */
            tf = t_hold;
            stuck = 1;
        }
    }
    const double bm = 0.5 * (b0 + b1);
    u_in[last] = 2.0 * bm - d_arr;
    ws->dissipated_j += h * (q->c_bit * bm * bm + tf * bm);
    ws->phi_bit += h * bm;
    ws->w_bit = b1;
    p->out.torque_bit_nm = tf;
    p->out.stuck = stuck;

    /* interfaces, from the invariants before the transport */
    for (int s = 0; s < last; s++) {
        const double zl = ws->sec[s].zeta, zr = ws->sec[s + 1].zeta;
        const double dl = ws->sec[s].d[ws->sec[s].n - 1], ur = ws->sec[s + 1].u[0];
        d_in[s + 1] = (2.0 * zl * dl + (zr - zl) * ur) / (zl + zr);
        u_in[s] = ((zl - zr) * dl + 2.0 * zr * ur) / (zl + zr);
    }

    for (int s = 0; s <= last; s++) {
        wave_section *sec = &ws->sec[s];
        const double jumps = transport_down(sec->d, sec->n, sec->lambda, d_in[s]) +
            transport_up(sec->u, sec->n, sec->lambda, u_in[s]);
        ws->numerical_j += sec->e_cell * sec->lambda * (1.0 - sec->lambda) * jumps;
        if (sec->decay > 0.0) {
            ws->dissipated_j += damp(sec);
        }
    }
}

/* Time, angles and speeds of the boundaries into the outputs. */
static void wave_kinematics(plant *p)
{
    const wave_state *ws = wave_of(p);
    plant_outputs *o = &p->out;
    o->t_s = p->t_s;
    o->phi_top_rad = ws->phi_top;
    o->phi_bit_rad = ws->phi_bit;
    o->omega_top_rad_s = ws->w_top;
    o->omega_bit_rad_s = ws->w_bit;
}

static int wave_step(plant *p, const plant_input *u, double dt_s)
{
    if (fabs(dt_s - p->dt_s) > 1e-12 * p->dt_s) {
        return -EINVAL;
    }
    const double h = p->dt_s / (double)p->substeps;
    p->u = u;
    p->tm_hold = u->torque_motor_nm;
    for (int k = 0; k < p->substeps; k++) {
        wave_substep(p, p->t_s + (double)k * h, h);
    }
    p->t_s += dt_s;
    wave_kinematics(p);
    p->out.wob_n = u->wob_n;
    p->u = NULL;
    return 0;
}

static void wave_reset(plant *p)
{
    wave_state *ws = wave_of(p);
    for (int s = 0; s < ws->n_sections; s++) {
        for (int i = 0; i < ws->sec[s].n; i++) {
            ws->sec[s].d[i] = 0.0;
            ws->sec[s].u[i] = 0.0;
        }
    }
    ws->w_top = ws->w_bit = ws->phi_top = ws->phi_bit = 0.0;
    ws->work_in_j = ws->dissipated_j = ws->numerical_j = 0.0;
}

static plant_energy wave_energy(const plant *p)
{
    const wave_state *ws = wave_of(p);
    double e = 0.5 * p->prm.j_top * ws->w_top * ws->w_top + 0.5 * p->prm.j_bit * ws->w_bit * ws->w_bit;
    for (int s = 0; s < ws->n_sections; s++) {
        double sum = 0.0;
        for (int i = 0; i < ws->sec[s].n; i++) {
            sum += ws->sec[s].d[i] * ws->sec[s].d[i] + ws->sec[s].u[i] * ws->sec[s].u[i];
        }
        e += ws->sec[s].e_cell * sum;
    }
    plant_energy en = {e, ws->work_in_j, ws->dissipated_j, ws->numerical_j};
    return en;
}

static void wave_observe(plant *p)
{
    plant_outputs *o = &p->out;
    wave_kinematics(p);
    o->torque_motor_nm = o->torque_string_nm = o->torque_bit_nm = o->wob_n = 0.0;
    o->stuck = 0;
}

/* Section lengths and polar moments; returns the number of sections. */
static int wave_sections(const plant_params *q, double len[], double ip[])
{
    int n = 0;
    len[n] = q->pipe_length;
    ip[n++] = plant_polar_moment(q->pipe_od, q->pipe_id);
    if (q->bha_length > 0.0) {
        len[n] = q->bha_length;
        ip[n++] = plant_polar_moment(q->bha_od, q->bha_id);
    }
    return n;
}

/* Cells per section and internal steps per dt; returns the number of sections or -ERANGE. */
static int wave_layout(const plant_params *prm, double dt_s, int *substeps, int cells[])
{
    double len[WAVE_MAX_SECTIONS], ip[WAVE_MAX_SECTIONS];
    const int ns = wave_sections(prm, len, ip);
    const double c = sqrt(prm->g / prm->rho);
    const double h0 = (prm->pipe_length + prm->bha_length) / c / (double)prm->n_cells;
    const double m = fmax(1.0, floor(dt_s / h0 + 0.5));
    if (!(m >= 1.0) || m > 1e7) {
        return -ERANGE;
    }
    const double h = dt_s / m;
    *substeps = (int)m;
    for (int s = 0; s < ns; s++) {
        const double n = floor(len[s] / (c * h) + 1e-9);
        if (n > 1e8) {
            return -ERANGE;
        }
        cells[s] = n < 1.0 ? 1 : (int)n;
    }
    return ns;
}

static int wave_validate(const plant_params *q, plant_diag *diag)
{
    if (!(q->j_bit > 0.0)) {
        const int rc = plant_refuse(diag, -EINVAL, PLANT_PARAM_J_BIT, PLANT_REASON_NOT_POSITIVE_FOR, q->j_bit, 0.0);
        if (diag) {
            diag->model = PLANT_WAVE;
        }
        return rc;
    }
    if (q->n_cells < 2) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_N_CELLS, PLANT_REASON_TOO_FEW, (double)q->n_cells, 2.0);
    }
    return plant_tube_validate(q, diag);
}

static int wave_check_dt(const plant_params *q, double dt_s, plant_diag *diag)
{
    int m, cells[WAVE_MAX_SECTIONS];
    if (wave_layout(q, dt_s, &m, cells) < 0) {
        return plant_refuse_against(diag, -ERANGE, PLANT_PARAM_N_CELLS, PLANT_PARAM_DT, PLANT_REASON_TOO_MANY_CELLS,
                                    (double)q->n_cells, dt_s);
    }
    return 0;
}

/* The struct, then the down- and up-going invariants of every cell. */
static size_t wave_memory(const plant_params *q, double dt_s)
{
    int m, cells[WAVE_MAX_SECTIONS];
    const int ns = wave_layout(q, dt_s, &m, cells);
    size_t n = 0;
    for (int s = 0; s < ns; s++) {
        n += 2 * (size_t)cells[s];
    }
    return sizeof(wave_state) + n * sizeof(double);
}

static int wave_setup(plant *p, plant_diag *diag)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    double len[WAVE_MAX_SECTIONS], ip[WAVE_MAX_SECTIONS];
    int cells[WAVE_MAX_SECTIONS];
    const int ns = wave_sections(q, len, ip);
    if (wave_layout(q, p->dt_s, &p->substeps, cells) != ns) {
        return plant_refuse_against(diag, -ERANGE, PLANT_PARAM_N_CELLS, PLANT_PARAM_DT, PLANT_REASON_CELLS_MISFIT,
                                    (double)q->n_cells, p->dt_s);
    }
    const double c = sqrt(q->g / q->rho);
    const double h = p->dt_s / (double)p->substeps;
    ws->n_sections = ns;
    p->size = 0;
    double *cell_mem = (double *)(ws + 1); /* 2 * total cells (wave_memory) */
    p->courant_min = 1.0;
    for (int s = 0; s < ns; s++) {
        wave_section *sec = &ws->sec[s];
        sec->n = cells[s];
        sec->d = cell_mem;
        sec->u = cell_mem + cells[s];
        cell_mem += 2 * (size_t)cells[s];
        sec->dx = len[s] / (double)cells[s];
        sec->zeta = ip[s] * sqrt(q->g * q->rho);
        sec->lambda = fmin(1.0, c * h / sec->dx);
        sec->decay = h * q->damping / (q->rho * ip[s]);
        sec->e_cell = sec->zeta * sec->dx / (4.0 * c);
        p->size += cells[s];
        p->courant_min = fmin(p->courant_min, sec->lambda);
    }
    return 0;
}

const plant_model_desc plant_wave_desc = {
    "wave",        &plant_top_motor, &plant_bit_karnopp,
    wave_validate, wave_check_dt,    NULL,
    wave_memory,   wave_setup,       {wave_step, wave_reset, wave_energy, wave_observe}};
