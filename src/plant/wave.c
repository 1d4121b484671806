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
 * at 1; plant/transport.h, shared with the axial wave of axial.c), followed by the damping
 * source. Cell sizing: with the target total of n_cells cells,
 * h0 = (L / c) / n_cells, the loop's dt is cut into m = max(1, round(dt / h0)) internal steps h = dt / m,
 * and each section gets n = floor(L_s / (c h)) cells, so an integer number of internal steps
 * fits one dt and lambda is as close to 1 as the lengths allow (plant_courant_min()).
 *
 * Boundaries (trapezoidal rule, energy-consistent): the top drive J_top w' = T_m - c_top w - tau_0
 * with the string's node speed equal to w, i.e. d_in = 2 w - u_0 and tau_0 = zeta (w - u_0); the
 * bit, an inertia j_bit with c_bit and Karnopp/Stribeck friction, u_in = 2 w_b - d_L. A light
 * bit (j_bit / h < (c_bit + zeta) / 2: an off-bottom bit of 0.001 kg.m^2 on a collar) would make
 * the trapezoidal rule's amplification factor negative, and the bit speed would alternate in sign
 * from step to step, undamped (w_{n+1} ~ 2 d_L - w_n): there the bit's speed is taken at
 * theta = 1 - j_bit / (h (c_bit + zeta)) of the step instead of its middle, the smallest weight
 * whose factor is >= 0, and the scheme's dissipation j_bit (w1 - w0)^2 (theta - 1/2) is counted
 * in numerical_j. Any heavier bit keeps theta = 1/2, the trapezoidal rule. At the
 * pipe/BHA interface speed and torque are continuous: the classic transmission/reflection
 * d_R = (2 zL dL + (zR - zL) uR)/(zL + zR), u_L = ((zL - zR) dL + 2 zR uR)/(zL + zR).
 */
#include <errno.h>
#include <math.h>

#include "plant/axial.h"
#include "plant/drag.h"
#include "plant/friction.h"
#include "plant/plant_impl.h"
#include "plant/rgd.h"
#include "plant/transport.h"
#include "plant/viscous.h"
#include "units.h"

/* One wave section: a uniform pipe of cells. */
typedef struct wave_section {
    int n;         /* cells */
    double dx;     /* m */
    double zeta;   /* characteristic impedance, N.m.s/rad */
    double lambda; /* Courant number c*h/dx, <= 1 */
    double decay;  /* damping per internal step: h * damping / (rho Ip) */
    double e_cell; /* energy per cell per unit invariant^2: zeta dx / (4 c) */
    double gj;     /* torsional stiffness G I_p = zeta c, N.m^2/rad */
    double gb;     /* internal damping beta G I_p, N.m^2.s/rad (viscous.h) */
    double *d, *u; /* down- and up-going invariants, w = (d+u)/2, tau = zeta (d-u)/2 */
    double *dw_s;  /* friction along the string, per cell: the speed changes its static and */
    double *dw_k;  /* kinetic levels make in one internal step (NULL: no friction) */
} wave_section;

#define WAVE_MAX_SECTIONS PLANT_MAX_SECTIONS

/* Private state: the sections (their cells follow this struct), the two end bodies and the
 * energy counters. */
typedef struct wave_state {
    int n_sections;
    int friction; /* friction along the string is on (some cell has a side force) */
    wave_section sec[WAVE_MAX_SECTIONS];
    double w_top, w_bit, phi_top, phi_bit, work_in_j, dissipated_j, numerical_j;
    double axial_j; /* rgdwave: the applied weight's part of work_in_j */
    int rgd_on;     /* rgdwave: the bit is rgd, its ring after the cells */
    rgd_bit rgd;    /* the Richard-Germay-Detournay bit and the BHA's axial motion */
    int hooked;     /* rgdwave on the hook: the axial wave (its cells after the ring) */
    plant_axial ax; /* the axial string, the hook and the auto-driller */
    int drag_on;    /* rgdwave on the hook in a deviated well: the wall's drag.h instead of rub() */
    int kv_on;      /* internal damping in some section: every cell in kv, top down */
    plant_kv kv;
    plant_drag drag;
    double friction_wob; /* N: the WOB the friction levels were laid for (weight+tension) */
    int gear_on;         /* the gearbox's compliance: the motor turns apart from the top (topdrive.h) */
    td_gear gear;
} wave_state;

static wave_state *wave_of(const plant *p)
{
    return (wave_state *)p->model;
}

/* Internal damping over every cell of the string (viscous.h): the speeds' diffusion applied
 * to both invariants, as the damping source; returns the energy removed. The cell loops in SIMD
 * as the transports' (transport.c): each cell's bits as the scalar loop's, the energy summed per
 * lane; the solve between them is a serial sweep. */
static double viscous(wave_state *ws)
{
    double *w = ws->kv.w;
    for (int s = 0; s < ws->n_sections; s++) {
        const double *d = ws->sec[s].d, *u = ws->sec[s].u;
        const int n = ws->sec[s].n;
#pragma omp simd
        for (int i = 0; i < n; i++) {
            w[i] = 0.5 * (d[i] + u[i]);
        }
        w += n;
    }
    plant_kv_solve(&ws->kv);
    const double *w1 = ws->kv.w;
    double e_all = 0.0;
    for (int s = 0; s < ws->n_sections; s++) {
        double *d = ws->sec[s].d, *u = ws->sec[s].u;
        const int n = ws->sec[s].n;
        double e = 0.0;
#pragma omp simd reduction(+ : e)
        for (int i = 0; i < n; i++) {
            const double w0 = 0.5 * (d[i] + u[i]);
            const double delta = w0 - w1[i];
            d[i] -= delta;
            u[i] -= delta;
            e += 4.0 * delta * w0 - 2.0 * delta * delta;
        }
        w1 += n;
        e_all += ws->sec[s].e_cell * e;
    }
    return e_all;
}

/* The wall's friction on every cell (the contact law); returns the energy removed. */
static double rub(const plant *p, wave_section *s)
{
    const double band = p->prm.stiction_speed, f = p->prm.pack_off; /* x 1.0: the same bits */
    return s->e_cell * p->desc->contact->row(s->d, s->u, s->dw_s, s->dw_k, s->n, f, band);
}

/* The RGD bit at the bottom: the trapezoidal bit inertia with the rock's torque from the depth of
 * cut, the set-valued stick, the BHA's axial step under the applied weight, the history at the
 * new angle (time t_end). On the hook the weight is the axial string's at the BHA's trapezoidal
 * mean speed, Z_L (d_L - V_m): explicit in the BHA's step with the mass M + h Z_L / 2; the axial
 * wave then runs the step with the bottom at V_m. Returns the up-going invariant into the
 * string. */
static double rgd_boundary(plant *p, double t_end, double h, double d_arr, double zeta, double t_hold)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    rgd_bit *b = &ws->rgd;
    const double v0 = b->v;
    const double w0 = ws->hooked ? plant_axial_weight(&ws->ax, v0) : plant_wob(p);
    const double mass = ws->hooked ? q->bha_mass + 0.5 * h * plant_axial_z_bottom(&ws->ax) : q->bha_mass;
    const double a_b = 0.5 * (q->c_bit + zeta), b0 = ws->w_bit;
    /* a string that lifts the BHA frees it */
    if (b->stuck && (t_hold > plant_rgd_bit_hold_nm(q, b, w0) || w0 < 0.0)) {
        b->stuck = 0;
    }
    double b1 = 0.0, tf = t_hold, lost = 0.0;
    if (b->stuck) {
        b->f = (rgd_forces){.wob_n = w0, .torque_nm = t_hold};
    } else {
        const int held = plant_rgd_bit_forces(q, b, w0);
        tf = b->f.torque_nm;
        b1 = (b0 * (q->j_bit / h - a_b) + zeta * d_arr - tf) / (q->j_bit / h + a_b);
        lost = plant_rgd_bit_settle(q, b, w0, mass, h, held, t_hold, &b1);
        tf = b->stuck ? t_hold : tf; /* caught: the rock holds what stops it */
    }
    const double bm = 0.5 * (b0 + b1), phi0 = ws->phi_bit;
    ws->dissipated_j += h * (q->c_bit * bm * bm + tf * bm + b->f.wob_n * b->v) + lost;
    if (ws->hooked) {
        plant_axial_step(&ws->ax, q, plant_wob(p), 0.5 * (v0 + b->v), h);
    } else {
        ws->work_in_j += h * w0 * b->v;
        ws->axial_j += h * w0 * b->v;
    }
    ws->phi_bit += h * bm;
    ws->w_bit = b1;
    plant_rgd_bit_advance(q, b, t_end, ws->phi_bit, ws->phi_bit > phi0);
    p->out.torque_bit_nm = tf;
    p->out.stuck = b->stuck;
    return 2.0 * bm - d_arr;
}

/* The bit under a friction law (theta: see the header); returns u_in of the last cell. */
static double friction_boundary(plant *p, double h, double d_arr, double zeta, double theta, double t_hold)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    const double a_bit = q->c_bit + zeta;
    const double a_old = (1.0 - theta) * a_bit, a_new = theta * a_bit;
    const double b0 = ws->w_bit;
    plant_bit_out bit;
    p->desc->bit->eval(q, p->u, b0, t_hold, NULL, &bit);
    double tf = bit.torque_nm;
    int stuck = bit.stuck;
    double b1 = 0.0;
    if (!stuck) {
        b1 = (b0 * (q->j_bit / h - a_old) + zeta * d_arr - tf) / (q->j_bit / h + a_new);
        if (((b0 > 0.0 && b1 < 0.0) || (b0 < 0.0 && b1 > 0.0)) && fabs(t_hold) <= p->desc->bit->hold_nm(q, p->u)) {
            b1 = 0.0; /* friction stops the bit within the step */
            tf = t_hold;
            stuck = 1;
        }
    }
    const double bm = theta * b1 + (1.0 - theta) * b0;
    ws->numerical_j += q->j_bit * (b1 - b0) * (b1 - b0) * (theta - 0.5);
    ws->dissipated_j += h * (q->c_bit * bm * bm + tf * bm);
    ws->phi_bit += h * bm;
    ws->w_bit = b1;
    p->out.torque_bit_nm = tf;
    p->out.stuck = stuck;
    return 2.0 * bm - d_arr;
}

static void wave_substep(plant *p, double t, double h)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    const int last = ws->n_sections - 1;
    wave_section *top = &ws->sec[0], *bot = &ws->sec[last];
    double d_in[WAVE_MAX_SECTIONS], u_in[WAVE_MAX_SECTIONS];

    /* top drive; with the gearbox's compliance the quill takes the gear's torque, the motor's
     * drives the motor */
    const double tm = p->desc->top->torque(p, t + 0.5 * h);
    double tq = tm;
    if (ws->gear_on) {
        tq = td_gear_torque(&ws->gear, ws->phi_top, ws->w_top);
        td_gear_advance(&ws->gear, tm, tq, ws->phi_top, ws->w_top, h);
    }
    const double u_arr = top->u[0];
    const double a_t = 0.5 * (q->c_top + top->zeta);
    const double w0 = ws->w_top;
    const double w1 = (w0 * (q->j_top / h - a_t) + tq + top->zeta * u_arr) / (q->j_top / h + a_t);
    const double wm = 0.5 * (w0 + w1);
    d_in[0] = 2.0 * wm - u_arr;
    p->out.torque_string_nm = top->zeta * (wm - u_arr);
    p->out.torque_motor_nm = tm;
    ws->work_in_j += h * tq * wm;
    ws->dissipated_j += h * q->c_top * wm * wm;
    ws->phi_top += h * wm;
    ws->w_top = w1;

    /* bit */
    const double d_arr = bot->d[bot->n - 1];
    const double a_bit = q->c_bit + bot->zeta;
    const double theta = fmax(0.5, 1.0 - q->j_bit / (h * a_bit));
    const double b0 = ws->w_bit;
    const double t_hold = bot->zeta * d_arr - (1.0 - theta) * a_bit * b0 + q->j_bit * b0 / h;
    u_in[last] = ws->rgd_on ? rgd_boundary(p, t + h, h, d_arr, bot->zeta, t_hold)
                            : friction_boundary(p, h, d_arr, bot->zeta, theta, t_hold);

    /* interfaces, from the invariants before the transport */
    for (int s = 0; s < last; s++) {
        plant_transport_interface(ws->sec[s].zeta, ws->sec[s + 1].zeta, ws->sec[s].d[ws->sec[s].n - 1],
                                  ws->sec[s + 1].u[0], &d_in[s + 1], &u_in[s]);
    }

    for (int s = 0; s <= last; s++) {
        wave_section *sec = &ws->sec[s];
        double damped;
        ws->numerical_j += sec->e_cell *
            plant_transport_damp_step(sec->d, sec->u, sec->n, sec->lambda, d_in[s], u_in[s], sec->decay, &damped);
        if (sec->decay > 0.0) {
            ws->dissipated_j += sec->e_cell * damped;
        }
        if (ws->friction && !ws->kv_on) {
            ws->dissipated_j += rub(p, sec);
        }
    }
    if (ws->kv_on) {
        /* the internal damping couples the sections: after all their transports, before the wall */
        ws->dissipated_j += viscous(ws);
        for (int s = 0; s <= last && ws->friction; s++) {
            ws->dissipated_j += rub(p, &ws->sec[s]);
        }
    }
    ws->dissipated_j += ws->drag_on ? drag_step(&ws->drag, q, h) : 0.0;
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
    if (ws->gear_on) {
        o->phi_motor_rad = p->prm.gear_ratio * ws->gear.theta;
        o->omega_motor_rad_s = p->prm.gear_ratio * ws->gear.omega;
    }
}

static void wave_friction_setup(plant *p, const plant_section *sec, double h, double wob);

/* With the tension in the side force the levels depend on the WOB the string carries at the bit
 * (plant_input.wob_n: the applied weight, the auto-driller's setpoint on the hook): laid again,
 * O(cells), when it changes. */
static void wave_friction_follow(plant *p, double wob, double h)
{
    wave_state *ws = wave_of(p);
    if (ws->friction && p->prm.side_force == PLANT_SIDE_WEIGHT_TENSION &&
        (wob > ws->friction_wob || wob < ws->friction_wob)) {
        plant_section sec[WAVE_MAX_SECTIONS];
        (void)plant_string_sections(&p->prm, sec);
        wave_friction_setup(p, sec, h, wob);
    }
}

static int wave_step(plant *p, const plant_input *u, double dt_s)
{
    if (fabs(dt_s - p->dt_s) > 1e-12 * p->dt_s) {
        return -EINVAL;
    }
    const double h = p->dt_s / (double)p->substeps;
    p->u = u;
    p->tm_hold = u->torque_motor_nm;
    wave_friction_follow(p, u->wob_n, h);
    for (int k = 0; k < p->substeps; k++) {
        wave_substep(p, p->t_s + (double)k * h, h);
    }
    p->t_s += dt_s;
    wave_kinematics(p);
    p->out.wob_n = u->wob_n;
    const wave_state *ws = wave_of(p);
    if (ws->rgd_on) {
        const rgd_bit *b = &ws->rgd;
        p->out.wob_n = b->f.wob_n;
        p->out.depth_m = plant_string_length(&p->prm) + b->u;
        p->out.rop_m_s = fmax(b->v, 0.0);
    }
    if (ws->hooked) {
        /* lowering off bottom is not penetration */
        p->out.rop_m_s = ws->rgd.d > 0.0 ? p->out.rop_m_s : 0.0;
        p->out.hook_load_n = plant_axial_hook_load(&ws->ax);
    }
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
    ws->work_in_j = ws->dissipated_j = ws->numerical_j = ws->axial_j = 0.0;
    if (ws->gear_on) {
        td_gear_init(&ws->gear, &p->prm);
    }
    if (ws->hooked) {
        /* at rest, hanging off bottom: the string untwisted, the axial one static */
        plant_rgd_bit_lay_off(&p->prm, &ws->rgd, p->prm.hook_height, 0.0, p->dt_s / (double)p->substeps);
        plant_axial_reset(&ws->ax);
    } else if (ws->rgd_on) {
        /* at rest on a flat bottom: the string starts untwisted */
        plant_rgd_bit_lay(&p->prm, &ws->rgd, 0.0, 0.0, p->dt_s / (double)p->substeps);
    }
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
    plant_energy en = {e, ws->work_in_j, ws->dissipated_j, ws->numerical_j, ws->axial_j};
    if (ws->gear_on) { /* the work is the motor's, the quill's an exchange within */
        en.stored_j += td_gear_stored(&ws->gear, ws->phi_top);
        en.work_in_j = ws->gear.work_j;
        en.dissipated_j += ws->gear.dissipated_j;
    }
    if (ws->hooked) {
        /* the axial string's departure from static, the BHA's motion and the hook's work */
        en.stored_j += plant_axial_stored(&ws->ax) + 0.5 * p->prm.bha_mass * ws->rgd.v * ws->rgd.v;
        en.work_in_j += ws->ax.work;
        en.numerical_j += ws->ax.numerical;
        en.axial_work_j = ws->ax.work;
    }
    return en;
}

static void wave_observe(plant *p)
{
    plant_outputs *o = &p->out;
    wave_kinematics(p);
    o->torque_motor_nm = o->torque_string_nm = o->torque_bit_nm = o->wob_n = 0.0;
    o->stuck = wave_of(p)->rgd_on ? wave_of(p)->rgd.stuck : 0;
    o->depth_m = wave_of(p)->rgd_on ? plant_string_length(&p->prm) : 0.0;
    o->rop_m_s = 0.0;
    o->hook_load_n = wave_of(p)->hooked ? plant_axial_hook_load(&wave_of(p)->ax) : 0.0;
}

/* Cells per section and internal steps per dt; returns the number of sections or -ERANGE. */
static int wave_layout(const plant_params *prm, double dt_s, int *substeps, int cells[])
{
    plant_section sec[WAVE_MAX_SECTIONS];
    const int ns = plant_string_sections(prm, sec);
    double travel = 0.0; /* s, top to bit */
    for (int s = 0; s < ns; s++) {
        travel += sec[s].length / sqrt(sec[s].g / sec[s].rho);
    }
    const double h0 = travel / (double)prm->n_cells;
    const double m = fmax(1.0, floor(dt_s / h0 + 0.5));
    if (!(m >= 1.0) || m > 1e7) {
        return -ERANGE;
    }
    const double h = dt_s / m;
    *substeps = (int)m;
    for (int s = 0; s < ns; s++) {
        const double n = floor(sec[s].length / (sqrt(sec[s].g / sec[s].rho) * h) + 1e-9);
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
            diag->model = q->model;
        }
        return rc;
    }
    if (q->n_cells < 2) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_N_CELLS, PLANT_REASON_TOO_FEW, (double)q->n_cells, 2.0);
    }
    return plant_tube_validate(q, diag);
}

/* The damping source is explicit: a cell's speed is multiplied by 1 - decay each internal step,
 * decay = h damping / (rho I_p), which overshoots zero beyond 1 and grows without bound beyond 2
 * (plant.damping = 500 on field-wave once ran to -1e17 rad/s). Refused above 1, where the source
 * at most stops a cell within a step: damping <= rho I_p / h, named by its key. */
static int damping_check(const plant_params *q, double h, plant_diag *diag)
{
    plant_section sec[WAVE_MAX_SECTIONS];
    const int ns = plant_string_sections(q, sec);
    for (int s = 0; s < ns; s++) {
        const double limit = sec[s].rho * sec[s].polar_moment / h;
        if (h * sec[s].damping / (sec[s].rho * sec[s].polar_moment) > 1.0) {
            const int rc = plant_refuse(diag, -ERANGE,
                                        q->n_sections > 0 ? PLANT_PARAM_SECTION_DAMPING : PLANT_PARAM_DAMPING,
                                        PLANT_REASON_ABOVE, sec[s].damping, limit);
            if (diag) {
                diag->index = ns - 1 - s; /* counted from the bit */
            }
            return rc;
        }
    }
    return 0;
}

static int wave_check_dt(const plant_params *q, double dt_s, plant_diag *diag)
{
    int m, cells[WAVE_MAX_SECTIONS];
    if (wave_layout(q, dt_s, &m, cells) < 0) {
        return plant_refuse_against(diag, -ERANGE, PLANT_PARAM_N_CELLS, PLANT_PARAM_DT, PLANT_REASON_TOO_MANY_CELLS,
                                    (double)q->n_cells, dt_s);
    }
    const int rc = damping_check(q, dt_s / (double)m, diag);
    return rc < 0 ? rc : td_gear_check(q, dt_s / (double)m, diag);
}

/* The RGD bit's history: samples of the internal step for rgd.min_rpm (0: too many). */
#define RGD_MAX_SAMPLES ((size_t)1 << 24)
static size_t rgd_capacity(const plant_params *q, double h)
{
    return plant_rgd_capacity(units_rad_s(q->rgd_min_rpm), q->rgd_blades, h, RGD_MAX_SAMPLES);
}

/* What sets the cells' work: the target (n_cells) when it cuts dt, else the slowest material
 * (plant.g, or a section's); on the hook the shortest cell's length when the axial substeps
 * dominate. sec is top down, a section's index is counted from the bit. */
static void wave_cost_param(const plant_params *q, const plant_section *sec, const int *cells, int ns, int m, int axial,
                            plant_cost *c)
{
    int most = 0, shortest = 0;
    for (int s = 1; s < ns; s++) {
        most = (double)cells[s] / sec[s].length > (double)cells[most] / sec[most].length ? s : most;
        shortest = sec[s].length / (double)cells[s] < sec[shortest].length / (double)cells[shortest] ? s : shortest;
    }
    const int s = axial ? shortest : most;
    c->other = axial ? PLANT_PARAM_YOUNG : PLANT_PARAM_DT;
    c->index = ns - 1 - s;
    if (!axial && m > 1) {
        c->param = PLANT_PARAM_N_CELLS;
    } else if (q->n_sections > 0) {
        c->param = axial ? PLANT_PARAM_SECTION_LENGTH : PLANT_PARAM_SECTION_G;
    } else {
        c->param = !axial ? PLANT_PARAM_G : s == 0 ? PLANT_PARAM_PIPE_LENGTH : PLANT_PARAM_BHA_LENGTH;
    }
}

/* Internal damping in some section (viscous.h). */
static int has_kv(const plant_params *q)
{
    plant_section sec[WAVE_MAX_SECTIONS];
    const int ns = plant_string_sections(q, sec);
    int on = 0;
    for (int s = 0; s < ns; s++) {
        on |= sec[s].damping_beta > 0.0;
    }
    return on;
}

/* The struct, then the down- and up-going invariants of every cell, then with friction along
 * the string its two levels per cell, then with internal damping its system (4 a cell), then
 * the RGD bit's ring (rgdwave), then on the hook the axial invariants (2 a cell) and in a deviated
 * well the drag's (4 a cell). The work: every cell at every internal step (twice with internal
 * damping), on the hook again at every axial substep and in a deviated well once more (drag). */
static void wave_cost(const plant_params *q, double dt_s, plant_cost *c)
{
    int m = 1, cells[WAVE_MAX_SECTIONS];
    int ns = wave_layout(q, dt_s, &m, cells);
    ns = ns < 0 ? 0 : ns; /* check_dt refused that layout before the cost is asked */
    const size_t per_cell = plant_string_has_friction(q) ? 4 : 2;
    size_t n = 0;
    for (int s = 0; s < ns; s++) {
        n += per_cell * (size_t)cells[s];
    }
    if (plant_model_has(q->model, PLANT_CAP_AXIAL)) {
        n += 3 * rgd_capacity(q, dt_s / m);
    }
    double all = 0.0;
    for (int s = 0; s < ns; s++) {
        all += (double)cells[s];
    }
    if (has_kv(q)) {
        n += plant_kv_doubles((int)all);
    }
    *c = (plant_cost){.work = (double)m * all * (has_kv(q) ? 2.0 : 1.0)};
    plant_section sec[WAVE_MAX_SECTIONS];
    (void)plant_string_sections(q, sec);
    int axial = 0;
    if (plant_model_has(q->model, PLANT_CAP_AXIAL) && plant_hook_on(q)) {
        n += 2 * (size_t)all;
        const double k = (double)plant_axial_substeps(q, sec, cells, ns, dt_s / (double)m);
        n += drag_inclined(q) ? drag_doubles((size_t)all) : 0;
        c->work += (double)m * (k + (double)drag_inclined(q)) * all;
        axial = k > 1.0;
    }
    c->bytes = sizeof(wave_state) + n * sizeof(double);
    wave_cost_param(q, sec, cells, ns, m, axial, c);
}

/* Friction levels of every cell from the side-force profile (tension summed from the bit up,
 * from -wob at the bit: the string on bottom is in compression there); friction stays off when
 * no cell touches the wall. */
static void wave_friction_setup(plant *p, const plant_section *sec, double h, double wob)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    double md_top[WAVE_MAX_SECTIONS] = {0.0}, md = 0.0, tension = -wob;
    ws->friction_wob = wob;
    for (int s = 0; s < ws->n_sections; s++) {
        md_top[s] = md;
        md += sec[s].length;
    }
    ws->friction = 0;
    for (int s = ws->n_sections - 1; s >= 0; s--) {
        wave_section *ss = &ws->sec[s];
        plant_side_profile(q, &sec[s], md_top[s], ss->n, ss->dx, &tension, ss->dw_s);
        const double per_inertia = h / (4.0 * ss->e_cell); /* the cell's inertia is rho I_p dx */
        for (int i = 0; i < ss->n; i++) {
            const double nr = ss->dw_s[i];
            ss->dw_s[i] = q->string_mu_static * nr * per_inertia;
            ss->dw_k[i] = q->string_mu_kinetic * nr * per_inertia;
            ws->friction |= ss->dw_s[i] > 0.0 || ss->dw_k[i] > 0.0;
        }
    }
}

/* The internal damping's system over every cell, top down: the cell's inertia rho I_p dx = 4 e_cell
 * and its conductance to the next (across an interface, the two half cells in series). */
static void wave_kv_setup(wave_state *ws, double h)
{
    int k = 0;
    for (int s = 0; s < ws->n_sections; s++) {
        const wave_section *a = &ws->sec[s];
        const wave_section *next = s + 1 < ws->n_sections ? &ws->sec[s + 1] : a;
        for (int i = 0; i < a->n; i++) {
            const wave_section *b = i + 1 < a->n ? a : next;
            plant_kv_cell(&ws->kv, k++, 4.0 * a->e_cell, plant_kv_conductance(a->dx, a->gb, b->dx, b->gb));
        }
    }
    plant_kv_factor(&ws->kv, h);
}

/* rgdwave: the bit's ring, on the hook the axial string and the drag, from mem on (wave_cost). */
static void rgd_setup(plant *p, const plant_section *sec, const int *cells, double h, double *mem)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    ws->rgd_on = plant_model_has(q->model, PLANT_CAP_AXIAL);
    ws->hooked = ws->rgd_on && plant_hook_on(q);
    if (ws->rgd_on) {
        const size_t cap = rgd_capacity(q, h);
        plant_rgd_history_init(&ws->rgd.hist, mem, mem + cap, mem + 2 * cap, cap);
        mem += 3 * cap;
    }
    if (ws->hooked) {
        plant_axial_setup(&ws->ax, q, sec, cells, ws->n_sections, h, mem);
    }
    ws->drag_on = ws->hooked && drag_inclined(q);
    if (ws->drag_on) {
        /* the wall's friction on both motions (drag.h), not rub()'s torsional levels */
        drag_setup(&ws->drag, q, &ws->ax, sec, mem + 2 * (size_t)p->size);
        for (int s = 0; s < ws->n_sections; s++) {
            drag_bind(&ws->drag, s, ws->sec[s].d, ws->sec[s].u);
        }
        ws->friction = 0;
    }
}

static int wave_setup(plant *p, plant_diag *diag)
{
    const plant_params *q = &p->prm;
    wave_state *ws = wave_of(p);
    plant_section sec[WAVE_MAX_SECTIONS];
    int cells[WAVE_MAX_SECTIONS];
    const int ns = plant_string_sections(q, sec);
    if (wave_layout(q, p->dt_s, &p->substeps, cells) != ns) {
        return plant_refuse_against(diag, -ERANGE, PLANT_PARAM_N_CELLS, PLANT_PARAM_DT, PLANT_REASON_CELLS_MISFIT,
                                    (double)q->n_cells, p->dt_s);
    }
    const int friction = plant_string_has_friction(q);
    const double h = p->dt_s / (double)p->substeps;
    ws->n_sections = ns;
    ws->gear_on = td_gear_on(q);
    p->size = 0;
    double *cell_mem = (double *)(ws + 1); /* per cell 2 (+ 2 with friction), wave_cost */
    p->courant_min = 1.0;
    for (int s = 0; s < ns; s++) {
        wave_section *w = &ws->sec[s];
        const double c = sqrt(sec[s].g / sec[s].rho);
        w->n = cells[s];
        w->d = cell_mem;
        w->u = cell_mem + cells[s];
        cell_mem += 2 * (size_t)cells[s];
        if (friction) {
            w->dw_s = cell_mem;
            w->dw_k = cell_mem + cells[s];
            cell_mem += 2 * (size_t)cells[s];
        }
        w->dx = sec[s].length / (double)cells[s];
        w->zeta = sec[s].polar_moment * sqrt(sec[s].g * sec[s].rho);
        w->lambda = fmin(1.0, c * h / w->dx);
        w->decay = h * sec[s].damping / (sec[s].rho * sec[s].polar_moment);
        w->e_cell = w->zeta * w->dx / (4.0 * c);
        w->gj = w->zeta * c;
        w->gb = sec[s].damping_beta * w->gj;
        p->size += cells[s];
        p->courant_min = fmin(p->courant_min, w->lambda);
    }
    if (friction) {
        wave_friction_setup(p, sec, h, 0.0);
    }
    ws->kv_on = has_kv(q);
    if (ws->kv_on) {
        plant_kv_init(&ws->kv, cell_mem, p->size);
        cell_mem += plant_kv_doubles(p->size);
        wave_kv_setup(ws, h);
    }
    rgd_setup(p, sec, cells, h, cell_mem);
    return 0;
}

/* Quasi-static breakaway of the model's own cells: every cell at its static level, the torque
 * at each cell's middle the sum of the levels below plus half its own. */
static int wave_breakaway(const plant *p, double *torque_nm, double *twist_rad)
{
    const wave_state *ws = wave_of(p);
    const double h = p->dt_s / (double)p->substeps;
    double below = 0.0, twist = 0.0;
    for (int s = ws->n_sections - 1; s >= 0 && ws->friction; s--) {
        const wave_section *w = &ws->sec[s];
        for (int i = w->n - 1; i >= 0; i--) {
            const double level = w->dw_s[i] * 4.0 * w->e_cell / h;
            twist += (below + 0.5 * level) * w->dx / w->gj;
            below += level;
        }
    }
    *torque_nm = below;
    *twist_rad = twist;
    return 0;
}

const plant_model_desc plant_wave_desc = {PLANT_CAP_SECTIONS | PLANT_CAP_GEARBOX | PLANT_CAP_RT_BIT_MU |
                                              PLANT_CAP_RT_END_DAMPERS | PLANT_CAP_RT_TORQUE_LIMIT |
                                              PLANT_CAP_RT_PACK_OFF,
                                          &plant_top_motor,
                                          &plant_bit_karnopp,
                                          wave_validate,
                                          wave_check_dt,
                                          NULL,
                                          wave_cost,
                                          wave_setup,
                                          {wave_step, wave_reset, wave_energy, wave_observe, wave_breakaway},
                                          &plant_contact_coulomb};

/* rgdwave: the wave's checks, then the BHA's mass. */
static int rgdwave_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule mass = {PLANT_PARAM_BHA_MASS, 1};
    int rc = wave_validate(q, diag);
    if (rc < 0 || (rc = plant_check_signs(q, &mass, 1, diag)) < 0 || !plant_hook_on(q) ||
        (rc = plant_hook_validate_driller(q, diag)) < 0) {
        return rc;
    }
    /* the axial string's impedance and weight come from the steel's area */
    plant_section sec[WAVE_MAX_SECTIONS];
    const int ns = plant_string_sections(q, sec);
    for (int s = 0; s < ns; s++) {
        if (!(sec[s].area > 0.0)) {
            rc = plant_refuse(diag, -EINVAL, PLANT_PARAM_SECTION_AREA, PLANT_REASON_NOT_POSITIVE, sec[s].area, 0.0);
            if (diag) {
                diag->index = ns - 1 - s; /* counted from the bit */
            }
            return rc;
        }
    }
    return 0;
}

/* The auto-driller sees the block's own speed through the top's impedance at once (the WOB seen
 * is Z_0 (v_b - u_0)): explicit, its loop needs kp Z_0 < 1. */
static int hook_check(const plant_params *q, plant_diag *diag)
{
    plant_section sec[WAVE_MAX_SECTIONS];
    (void)plant_string_sections(q, sec);
    const double z0 = sec[0].area * sqrt(q->young * sec[0].rho);
    if (!(q->hook_kp * z0 < 1.0)) {
        return plant_refuse(diag, -ERANGE, PLANT_PARAM_HOOK_KP, PLANT_REASON_ABOVE, q->hook_kp, 1.0 / z0);
    }
    return 0;
}

/* The cells, then the BHA's axial step on the cut's stiffness (semi-implicit: h w < 2) and the
 * history's size, at the internal step. */
static int rgdwave_check_dt(const plant_params *q, double dt_s, plant_diag *diag)
{
    int m = 1, cells[WAVE_MAX_SECTIONS];
    int rc = wave_check_dt(q, dt_s, diag);
    if (rc < 0 || (rc = wave_layout(q, dt_s, &m, cells)) < 0) {
        return rc; /* wave_check_dt refused a layout that does not fit */
    }
    const double h = dt_s / (double)m;
    const double w = sqrt(q->rgd_a * q->rgd_zeta * q->rgd_epsilon * (double)q->rgd_blades / q->bha_mass);
    if (h * w >= 2.0) {
        rc = plant_refuse(diag, -ERANGE, PLANT_PARAM_DT, PLANT_REASON_DT_UNSTABLE, dt_s, 2.0 / w * (double)m);
        if (diag) {
            diag->omega_max = w;
            diag->model = q->model;
            diag->integrator = PLANT_SYMPLECTIC;
        }
        return rc;
    }
    if (rgd_capacity(q, h) == 0) {
        return plant_refuse_against(diag, -ERANGE, PLANT_PARAM_RGD_MIN_RPM, PLANT_PARAM_DT,
                                    PLANT_REASON_HISTORY_TOO_LONG, q->rgd_min_rpm, (double)RGD_MAX_SAMPLES);
    }
    return plant_hook_on(q) ? hook_check(q, diag) : 0;
}

const plant_model_desc plant_rgdwave_desc = {PLANT_CAP_AXIAL | PLANT_CAP_SECTIONS | PLANT_CAP_GEARBOX |
                                                 PLANT_CAP_RT_TORQUE_LIMIT,
                                             &plant_top_motor,
                                             &plant_bit_rgd,
                                             rgdwave_validate,
                                             rgdwave_check_dt,
                                             NULL,
                                             wave_cost,
                                             wave_setup,
                                             {wave_step, wave_reset, wave_energy, wave_observe, wave_breakaway},
                                             &plant_contact_coulomb};
