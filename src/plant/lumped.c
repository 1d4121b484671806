/*
 * lumped.c - N-segment lumped torsional string (docs/model.md, "lumped").
 *
 * The string (pipe, then BHA, or the sections of string.sections from the top down) is cut
 * into N segments by cumulative rounding: the boundary after section s at round(N L_cum / L),
 * at least one segment each (pipe and BHA: n_pipe = round(N L_pipe / L)). Segment s of length
 * l, polar moment I_p and its section's G, rho has stiffness k_s = G I_p / l and inertia
 * rho I_p l, split half to each end node.
 * Nodes 0..N: node 0 also carries the top drive j_top and c_top, node N the bit j_bit, c_bit
 * and the Karnopp/Stribeck friction. Distributed damping: damping * (half the adjacent lengths)
 * to ground at every node (each section's own), the lumped form of the wave model's source
 * term; internal damping: a dashpot damping_beta k_s beside each segment's spring (the
 * stiffness-proportional Rayleigh term, so mode omega gets the ratio beta omega / 2). Friction
 * along the string is the wave model's (plant_validate refuses it here).
 * With the gearbox on (topdrive.h) the motor is a node before node 0, joined to it by the gear's
 * law instead of a segment: node 0 takes the gear's torque, the motor the drive's, and both
 * integrators take it with the chain (state [theta, phi_0..phi_N, Omega, w_0..w_N, work, diss]).
 */
#include <errno.h>
#include <math.h>

#include "plant/friction.h"
#include "plant/plant_impl.h"

/* Private state: the ODE string, then per node inertia and damping to ground, per segment
 * stiffness and internal dashpot. */
typedef struct lumped_state {
    plant_ode ode;
    double *j_node, *c_node, *k_seg, *c_seg;
    int n;  /* segments; nodes 0..n */
    int kv; /* some segment has an internal dashpot */
    int m;  /* 1: the gearbox's motor is the state's first body (then gear), else 0 */
    td_gear gear;
} lumped_state;

static lumped_state *lumped_of(const plant *p)
{
    return (lumped_state *)p->model;
}

/* Segments per section, top down: cumulative rounding of n L_cum / L, at least one each
 * (pipe and BHA: n_pipe = round(n L_pipe / L)). Returns the number of sections, or -EINVAL
 * when they cannot be formed. */
static int lumped_counts(const plant_params *prm, plant_section sec[PLANT_MAX_SECTIONS], int counts[PLANT_MAX_SECTIONS])
{
    const int n = prm->n_segments;
    const int ns = plant_string_sections(prm, sec);
    double len = 0.0;
    for (int s = 0; s < ns; s++) {
        len += sec[s].length;
    }
    if (ns < 1 || n < ns || !(sec[0].length > 0.0) || !(len > 0.0)) {
        return -EINVAL;
    }
    double cum = 0.0;
    long done = 0;
    for (int s = 0; s < ns - 1; s++) {
        cum += sec[s].length;
        long b = lround((double)n * cum / len);
        b = b < done + 1 ? done + 1 : (b > n - (ns - 1 - s) ? n - (ns - 1 - s) : b);
        counts[s] = (int)(b - done);
        done = b;
    }
    counts[ns - 1] = n - (int)done;
    return ns;
}

/* The segments laid out: section of each, from the counts. */
typedef struct lumped_layout {
    plant_section sec[PLANT_MAX_SECTIONS];
    int counts[PLANT_MAX_SECTIONS];
    int ns, n;
} lumped_layout;

static int lumped_lay(const plant_params *prm, lumped_layout *lay)
{
    lay->ns = lumped_counts(prm, lay->sec, lay->counts);
    lay->n = prm->n_segments;
    return lay->ns;
}

/* Length [m] and section of segment s. */
static const plant_section *segment(const lumped_layout *lay, int s, double *l)
{
    int k = 0;
    while (k < lay->ns - 1 && s >= lay->counts[k]) {
        s -= lay->counts[k];
        k++;
    }
    *l = lay->sec[k].length / (double)lay->counts[k];
    return &lay->sec[k];
}

/* What a node is made of: inertia, damping to ground, the stiffness of its segments (sum, and
 * the one below it) and their internal dashpots (sum, and the one below it). */
typedef struct lumped_node {
    double j, c, k_sum, k_right, cs_sum, cs_right;
} lumped_node;

static lumped_node node(const plant_params *prm, const lumped_layout *lay, int i)
{
    const int n = lay->n;
    lumped_node d = {0};
    double l;
    if (i > 0) {
        const plant_section *s = segment(lay, i - 1, &l);
        d.j += 0.5 * s->rho * s->polar_moment * l;
        d.c += 0.5 * s->damping * l;
        d.k_sum += s->g * s->polar_moment / l;
        d.cs_sum += s->damping_beta * s->g * s->polar_moment / l;
    }
    if (i < n) {
        const plant_section *s = segment(lay, i, &l);
        d.j += 0.5 * s->rho * s->polar_moment * l;
        d.c += 0.5 * s->damping * l;
        d.k_right = s->g * s->polar_moment / l;
        d.k_sum += d.k_right;
        d.cs_right = s->damping_beta * d.k_right;
        d.cs_sum += d.cs_right;
    }
    if (i == 0) {
        d.j += prm->j_top;
        d.c += prm->c_top;
    }
    if (i == n) {
        d.j += prm->j_bit;
        d.c += prm->c_bit;
    }
    return d;
}

/* Gershgorin bounds: omega^2 <= max 2 (k_left + k_right) / J_i, damping rate <= max (c_i +
 * 2 (cs_left + cs_right)) / J_i. */
static double lumped_omega_max(const plant_params *prm, double *rate_max)
{
    lumped_layout lay;
    double w2 = 0.0, rate = 0.0;
    if (lumped_lay(prm, &lay) < 0) {
        *rate_max = 0.0;
        return 0.0;
    }
    for (int i = 0; i <= lay.n; i++) {
        const lumped_node d = node(prm, &lay, i);
        w2 = fmax(w2, 2.0 * d.k_sum / d.j);
        rate = fmax(rate, (d.c + 2.0 * d.cs_sum) / d.j);
    }
    if (td_gear_on(prm)) { /* the gear's damper in the motor's and node 0's rows */
        const lumped_node d = node(prm, &lay, 0);
        const double cg = prm->td_gear_damping;
        rate = fmax(rate, fmax(2.0 * cg / td_gear_inertia(prm), (d.c + 2.0 * (d.cs_sum + cg)) / d.j));
    }
    *rate_max = rate;
    return sqrt(w2);
}

/* Torque in segment i (spring and, when any, internal dashpot); *diss gets the dashpot's power. */
static double seg_torque(const lumped_state *ls, int i, const double *phi, const double *w, double *diss)
{
    double tau = ls->k_seg[i] * (phi[i] - phi[i + 1]);
    if (ls->kv) {
        const double rate = w[i] - w[i + 1];
        tau += ls->c_seg[i] * rate;
        *diss += ls->c_seg[i] * rate * rate;
    }
    return tau;
}

/* The chain under the torque tq on node 0: the rates of phi and w into dphi and dw; returns the
 * power its dampers and the bit take. */
FRICTION_HOT double lumped_chain(plant *p, double tq, const double *phi, const double *w, double *dphi, double *dw)
{
    lumped_state *ls = lumped_of(p);
    const int n = ls->n;
    double diss = 0.0;
    double tau_left = tq; /* torque acting on node i from above */
    for (int i = 0; i < n; i++) {
        const double tau = seg_torque(ls, i, phi, w, &diss);
        dphi[i] = w[i];
        dw[i] = (tau_left - tau - ls->c_node[i] * w[i]) / ls->j_node[i];
        diss += ls->c_node[i] * w[i] * w[i];
        tau_left = tau;
    }
    const double t_ext = tau_left - ls->c_node[n] * w[n];
    plant_bit_out b;
    p->desc->bit->eval(&p->prm, p->u, w[n], t_ext, &ls->ode.fmemo, &b);
    dphi[n] = w[n];
    dw[n] = (t_ext - b.torque_nm) / ls->j_node[n];
    return diss + ls->c_node[n] * w[n] * w[n] + b.torque_nm * w[n];
}

static void lumped_rhs(plant *p, double t, const double *x, double *dx)
{
    const int n = lumped_of(p)->n;
    const double tm = p->desc->top->torque(p, t);
    dx[2 * n + 3] = lumped_chain(p, tm, x, x + n + 1, dx, dx + n + 1);
    dx[2 * n + 2] = tm * x[n + 1];
}

/* The motor (theta = x[0], Omega = x[n + 2]) drives node 0 through the gear; the work in is the
 * motor's, the gear's damper dissipates. */
static void lumped_gear_rhs(plant *p, double t, const double *x, double *dx)
{
    lumped_state *ls = lumped_of(p);
    const int n = ls->n;
    const double *phi = x + 1, *w = x + n + 3;
    double power;
    const double tg = td_gear_law(&ls->gear, x[0] - phi[0], x[n + 2] - w[0], &power);
    const double tm = p->desc->top->torque(p, t);
    dx[0] = x[n + 2];
    dx[n + 2] = (tm - tg) / ls->gear.j;
    dx[2 * n + 5] = lumped_chain(p, tg, phi, w, dx + 1, dx + n + 3) + power;
    dx[2 * n + 4] = tm * x[n + 2];
}

/* The chain's angles and speeds in the state (after the motor's with the gearbox). */
static const double *lumped_phi(const lumped_state *ls)
{
    return ls->ode.x + ls->m;
}

static const double *lumped_w(const lumped_state *ls)
{
    return ls->ode.x + ls->n + 1 + 2 * (ptrdiff_t)ls->m;
}

static plant_energy lumped_energy(const plant *p)
{
    const lumped_state *ls = lumped_of(p);
    const int n = ls->n;
    const double *phi = lumped_phi(ls), *w = lumped_w(ls);
    double e = 0.0;
    for (int i = 0; i <= n; i++) {
        e += 0.5 * ls->j_node[i] * w[i] * w[i];
        if (i < n) {
            const double tw = phi[i] - phi[i + 1];
            e += 0.5 * ls->k_seg[i] * tw * tw;
        }
    }
    if (ls->m) {
        e += td_gear_stored_at(&ls->gear, ls->ode.x[0] - phi[0], ls->ode.x[n + 2]);
    }
    return plant_ode_energy(p, e);
}

static void lumped_observe(plant *p)
{
    lumped_state *ls = lumped_of(p);
    const int n = ls->n;
    const double *phi = lumped_phi(ls), *w = lumped_w(ls);
    plant_outputs *o = &p->out;
    double unused = 0.0;
    const double t_ext = seg_torque(ls, n - 1, phi, w, &unused) - ls->c_node[n] * w[n];
    plant_bit_out b;
    p->desc->bit->eval(&p->prm, p->u, w[n], t_ext, &ls->ode.fmemo, &b);
    o->t_s = p->t_s;
    o->phi_top_rad = phi[0];
    o->phi_bit_rad = phi[n];
    o->omega_top_rad_s = w[0];
    o->omega_bit_rad_s = w[n];
    o->torque_motor_nm = p->desc->top->torque(p, p->t_s);
    o->torque_string_nm = seg_torque(ls, 0, phi, w, &unused);
    o->wob_n = b.wob_n;
    o->torque_bit_nm = b.torque_nm;
    o->stuck = b.stuck;
    if (ls->m) {
        o->phi_motor_rad = p->prm.gear_ratio * ls->ode.x[0];
        o->omega_motor_rad_s = p->prm.gear_ratio * ls->ode.x[n + 2];
    }
}

static int lumped_validate(const plant_params *q, plant_diag *diag)
{
    plant_section sec[PLANT_MAX_SECTIONS];
    const int min_segments = plant_string_sections(q, sec);
    static const plant_sign_rule j_bit = {PLANT_PARAM_J_BIT, 0};
    if (plant_check_signs(q, &j_bit, 1, diag) < 0) {
        return -EINVAL;
    }
    if (q->n_segments < min_segments) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_N_SEGMENTS, PLANT_REASON_TOO_FEW, (double)q->n_segments,
                            (double)min_segments);
    }
    return plant_tube_validate(q, diag);
}

/* Nodes 0..n_segments (and the motor with the gearbox): the ODE state (angles, speeds, work,
 * dissipation), then j, c per node and k, c per segment (one more than needed, for a simple
 * layout). */
static size_t lumped_state_n(const plant_params *q)
{
    return 2 * ((size_t)q->n_segments + 1 + (td_gear_on(q) ? 1u : 0u)) + 2;
}

/* plant_check_dt_bound, then the gear's stiffness against the same Gershgorin bound with the
 * motor's row, 2 k_g / J, and node 0's, 2 (k_g + k_0) / j_0: k_g <= min(W^2 J / 2,
 * W^2 j_0 / 2 - k_0), W = h_omega_max / dt. */
static int lumped_check_dt(const plant_params *q, double dt_s, plant_diag *diag)
{
    const int rc = plant_check_dt_bound(q, dt_s, diag);
    lumped_layout lay;
    if (rc < 0 || !td_gear_on(q) || lumped_lay(q, &lay) < 0) {
        return rc;
    }
    const lumped_node d = node(q, &lay, 0);
    const double w = plant_h_omega_max(q->integrator) / dt_s, w2 = w * w;
    return td_gear_refuse(q, fmin(0.5 * w2 * td_gear_inertia(q), 0.5 * w2 * d.j - d.k_sum), diag);
}

static void lumped_cost(const plant_params *q, double dt_s, plant_cost *c)
{
    (void)dt_s;
    const size_t nodes = (size_t)q->n_segments + 1;
    *c = (plant_cost){.bytes = sizeof(lumped_state) +
                          (plant_ode_doubles(lumped_state_n(q)) + 4 * nodes) * sizeof(double),
                      .work = (double)q->n_segments, /* a segment's spring and its node, as plant_size counts them */
                      .param = PLANT_PARAM_N_SEGMENTS};
}

static int lumped_setup(plant *p, plant_diag *diag)
{
    lumped_state *ls = lumped_of(p);
    lumped_layout lay;
    if (lumped_lay(&p->prm, &lay) < 0) {
        return plant_refuse(diag, -EINVAL, PLANT_PARAM_N_SEGMENTS, PLANT_REASON_TOO_FEW, (double)p->prm.n_segments,
                            2.0);
    }
    const int n = lay.n;
    const size_t m = p->td_gear ? 1u : 0u;
    const plant_state_desc sd = {.n_pos = (size_t)n + 1 + m,
                                 .i_work = 2 * (size_t)n + 2 + 2 * m,
                                 .i_diss = 2 * (size_t)n + 3 + 2 * m,
                                 .i_bit_speed = 2 * (size_t)n + 1 + 2 * m,
                                 .n = lumped_state_n(&p->prm)};
    plant_ode_init(p, (double *)(ls + 1), &sd, m ? lumped_gear_rhs : lumped_rhs);
    ls->n = n;
    ls->m = (int)m;
    td_gear_init(&ls->gear, &p->prm);
    ls->j_node = ls->ode.scratch + 5 * sd.n;
    ls->c_node = ls->j_node + n + 1;
    ls->k_seg = ls->c_node + n + 1;
    ls->c_seg = ls->k_seg + n + 1;
    ls->kv = 0;
    for (int i = 0; i <= n; i++) {
        const lumped_node d = node(&p->prm, &lay, i);
        ls->j_node[i] = d.j;
        ls->c_node[i] = d.c;
        ls->k_seg[i] = d.k_right; /* 0 past the bit: unused */
        ls->c_seg[i] = d.cs_right;
        ls->kv |= d.cs_right > 0.0;
    }
    if (p->desc->bit->sticks) {
        ls->ode.j_catch = ls->j_node[n];
    }
    p->size = n;
    return 0;
}

const plant_model_desc plant_lumped_desc = {PLANT_CAP_SECTIONS | PLANT_CAP_GEARBOX | PLANT_CAP_RT_BIT_MU |
                                                PLANT_CAP_RT_TORQUE_LIMIT,
                                            &plant_top_motor,
                                            &plant_bit_karnopp,
                                            lumped_validate,
                                            lumped_check_dt,
                                            lumped_omega_max,
                                            lumped_cost,
                                            lumped_setup,
                                            {plant_ode_run, plant_ode_reset, lumped_energy, lumped_observe, NULL},
                                            NULL};
