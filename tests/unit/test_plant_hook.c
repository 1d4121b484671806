/* test_plant_hook.c - the hook, the axial string and the auto-driller of rgd2dof (hook.mode,
 * docs/model.md "The hook"): the weight mode keeps the bits of the model before the hook
 * existed; the stiff string converges to the applied-weight result; the energy balance with
 * the hook's work; tagging bottom and the auto-driller holding and following its setpoint. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config/config.h"
#include "config/preset.h"
#include "run/batch.h"
#include "tests/unit/helpers/plant_test_util.h"

/* FNV-1a over the bits of every output of every step: a change of one bit anywhere shows. */
typedef struct fingerprint {
    uint64_t h;
} fingerprint;

static void fp_add(fingerprint *f, double v)
{
    unsigned char b[sizeof v];
    memcpy(b, &v, sizeof v);
    for (size_t i = 0; i < sizeof b; i++) {
        f->h = (f->h ^ b[i]) * 1099511628211u;
    }
}

static int fp_row(void *ctx, const plant_outputs *y, uint64_t step, uint64_t steps)
{
    (void)step;
    (void)steps;
    const double v[] = {y->t_s,           y->phi_top_rad,     y->phi_bit_rad,      y->omega_top_rad_s,
                        y->omega_bit_rad_s, y->torque_motor_nm, y->torque_string_nm, y->torque_bit_nm,
                        y->wob_n,           (double)y->stuck,   y->depth_m,          y->rop_m_s,
                        y->hook_load_n};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        fp_add(ctx, v[i]);
    }
    return 0;
}

static uint64_t preset_fingerprint(const char *preset, double duration_s, double string_c)
{
    sim_config sc = ptu_preset(preset);
    char msg[256];
    sc.duration_s = duration_s;
    sc.plant.c = string_c;
    fingerprint f = {14695981039346656037u};
    batch_summary s;
    assert_int_equal(batch_run(&sc, fp_row, &f, &s, msg, sizeof msg), 0);
    return f.h;
}

/* hook.mode = weight (the default) is the model as it was: the fingerprints of 10 s of
 * rgd-2dof and rgd-wave computed with the tree before the hook (commit 5a156aa). rgd-2dof
 * without its string's dashpot (plant.c = 0, the published undamped model: the preset's
 * damping came later, issue 25); rgd-wave does not read plant.c. */
static void test_weight_mode_keeps_bits(void **state)
{
    (void)state;
    const uint64_t a = preset_fingerprint("rgd-2dof", 10.0, 0.0), b = preset_fingerprint("rgd-wave", 10.0, 0.0);
    print_message("fingerprints: rgd-2dof %016llx, rgd-wave %016llx\n", (unsigned long long)a, (unsigned long long)b);
    assert_true(a == 0xf2813abd16c09585u);
    assert_true(b == 0x1cda703d25c94079u);
}

/* Means over [t_from, t_to) of a run of sc at the setpoint wob_n, stepping to wob2_n at t_step. */
typedef struct hook_run {
    double wob, rop, torque, hook, stuck, n;
    int prev_stuck, onsets;
    double first_onset, last_onset; /* s: the stick-slip period from their mean spacing */
    double wob_off_max, hook_off_min, hook_off_max; /* while t < t_off */
    double first_contact;                            /* s: the first step with WOB > 0 */
    double depth0, first_motion; /* s: the first step the bit moves down faster than v_front */
    plant_energy e0, e;                              /* at t = 0 and at the end */
    double w_bha, w_string;
} hook_run;

typedef struct hook_plan {
    double duration, t_off, t_from, t_to;
    double wob_n, t_step, wob2_n;
    double v_front, dt; /* m/s, s: the bit's first motion faster than v_front (off: 0, 0) */
} hook_plan;

static void hook_tally(hook_run *m, const hook_plan *pl, const plant_outputs *y)
{
    if (y->t_s < pl->t_off) {
        m->wob_off_max = fmax(m->wob_off_max, y->wob_n);
        m->hook_off_min = fmin(m->hook_off_min, y->hook_load_n);
        m->hook_off_max = fmax(m->hook_off_max, y->hook_load_n);
    }
    if (m->first_contact < 0.0 && y->wob_n > 0.0) {
        m->first_contact = y->t_s;
    }
    if (m->first_motion < 0.0 && y->depth_m - m->depth0 > pl->v_front * pl->dt) {
        m->first_motion = y->t_s;
    }
    m->depth0 = y->depth_m;
    if (y->t_s >= pl->t_from && y->t_s < pl->t_to) {
        m->wob += y->wob_n;
        m->rop += y->rop_m_s;
        m->torque += y->torque_bit_nm;
        m->hook += y->hook_load_n;
        m->stuck += y->stuck;
        m->n += 1.0;
        if (y->stuck && !m->prev_stuck) {
            m->first_onset = m->onsets++ == 0 ? y->t_s : m->first_onset;
            m->last_onset = y->t_s;
        }
    }
    m->prev_stuck = y->stuck;
}

static hook_run run_hook(sim_config *sc, const hook_plan *pl)
{
    char msg[256];
    assert_int_equal(sim_config_resolve(NULL, sc, msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(NULL, sc, msg, sizeof msg), 0);
    plant *p;
    assert_int_equal(plant_create(&sc->plant, sc->dt_s, &p, NULL), 0);
    hook_run m = {.wob_off_max = -INFINITY, .hook_off_min = INFINITY, .hook_off_max = -INFINITY, .first_contact = -1.0};
    m.e0 = plant_energy_get(p);
    m.depth0 = plant_outputs_get(p)->depth_m;
    m.first_motion = -1.0;
    const double buoyed = 1.0 - sc->plant.mud_density / sc->plant.rho;
    const plant_params *q = &sc->plant;
    const double pipe = M_PI / 4.0 * (q->pipe_od * q->pipe_od - q->pipe_id * q->pipe_id) * q->pipe_length;
    const double bha = M_PI / 4.0 * (q->bha_od * q->bha_od - q->bha_id * q->bha_id) * q->bha_length;
    m.w_bha = q->bha_mass * 9.80665 * buoyed;
    m.w_string = q->rho * (pipe + bha) * 9.80665 * buoyed;
    plant_input u = PLANT_INPUT_INIT;
    drive d; /* the top drive's PI of rgd-wave (rgd2dof's top ignores it) */
    assert_int_equal(drive_init(&d, &sc->drive), 0);
    const long n = lround(pl->duration / sc->dt_s);
    for (long k = 0; k < n; k++) {
        u.wob_n = (double)k * sc->dt_s >= pl->t_step ? pl->wob2_n : pl->wob_n;
        const plant_outputs *y = plant_outputs_get(p);
        drive_apply(&d, y->t_s, y->omega_top_rad_s, sc->dt_s, &u);
        assert_int_equal(plant_step(p, &u, sc->dt_s), 0);
        hook_tally(&m, pl, plant_outputs_get(p));
    }
    m.e = plant_energy_get(p);
    plant_free(p);
    m.wob /= m.n;
    m.rop /= m.n;
    m.torque /= m.n;
    m.hook /= m.n;
    m.stuck /= m.n;
    return m;
}

/* The bit starts 0.25 m off bottom: no WOB and the whole buoyed weight on the hook until the
 * auto-driller, lowering at 5 cm/s, tags bottom after about 5 s; then it holds the mean WOB at
 * its 100 kN setpoint (within 1 %) through the stick-slip at 60 rpm, and the hook carries the
 * static W_s + W_b - WOB (within 0.5 %). A step of the setpoint to 130 kN at 30 s moves the mean
 * WOB over 60-90 s to it (within 1 %) and the ROP up. */
static void test_tag_bottom_and_setpoint(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("rgd-hook");
    const hook_plan hold = {60.0, 4.5, 30.0, 60.0, 100e3, INFINITY, 0.0, 0.0, 0.0};
    const hook_run a = run_hook(&sc, &hold);
    print_message("tag at %.3f s; off bottom WOB <= %g N, hook %.1f..%.1f kN (W_s + W_b %.1f kN); 30-60 s: mean WOB "
                  "%.2f kN, hook %.2f kN, ROP %.2f m/h\n",
                  a.first_contact, a.wob_off_max, a.hook_off_min / 1e3, a.hook_off_max / 1e3,
                  (a.w_string + a.w_bha) / 1e3, a.wob / 1e3, a.hook / 1e3, a.rop * 3600.0);
    assert_true(a.wob_off_max == 0.0);
    assert_true(a.first_contact > 4.5 && a.first_contact < 5.5);
    /* the block starts at max_speed at once: the BHA swings on the string, sqrt(k_ax M) v_max */
    const double swing = sqrt(3.507e5 * sc.plant.bha_mass) * sc.plant.hook_max_speed;
    assert_true(fabs(a.hook_off_min - (a.w_string + a.w_bha)) < 1.1 * swing);
    assert_true(fabs(a.hook_off_max - (a.w_string + a.w_bha)) < 1.1 * swing);
    assert_true(fabs(a.wob - 100e3) < 1e3);
    assert_true(fabs(a.hook - (a.w_string + a.w_bha - a.wob)) < 0.005 * a.hook);
    const hook_plan step = {90.0, 0.0, 60.0, 90.0, 100e3, 30.0, 130e3, 0.0, 0.0};
    sc = ptu_preset("rgd-hook");
    const hook_run b = run_hook(&sc, &step);
    print_message("setpoint 100 -> 130 kN at 30 s: 60-90 s mean WOB %.2f kN, ROP %.2f m/h\n", b.wob / 1e3,
                  b.rop * 3600.0);
    assert_true(fabs(b.wob - 130e3) < 1.3e3);
    assert_true(b.rop > 1.2 * a.rop);
}

static double period(const hook_run *m)
{
    return m->onsets > 1 ? (m->last_onset - m->first_onset) / (m->onsets - 1) : 0.0;
}

static void print_run(const char *what, const hook_run *m)
{
    print_message("%s: WOB %.2f kN, ROP %.2f m/h, bit torque %.0f N.m, stuck %.3f, period %.3f s\n", what, m->wob / 1e3,
                  m->rop * 3600.0, m->torque, m->stuck, period(m));
}

/* 60 rpm, 100 kN, over 60-120 s. A hook on a string soft against the cut (k_ax / (N a zeta
 * epsilon) = 0.2 % at E = 20 GPa, the auto-driller's gains scaled by 10 to keep its 5 s) is a
 * constant force: it gives the stick-slip of hook.mode = weight (bit torque within 1 %, ROP
 * within 5 %, stuck fraction within 0.02, period within 3 %). rgd-hook's E = 200 GPa is close;
 * a stiff string (E 1 TPa) holds the BHA to the block and changes the cycle (docs/model.md). */
static void test_soft_string_converges(void **state)
{
    (void)state;
    const hook_plan pl = {120.0, 0.0, 60.0, 120.0, 100e3, INFINITY, 0.0, 0.0, 0.0};
    sim_config w = ptu_preset("rgd-2dof");
    const hook_run ref = run_hook(&w, &pl);
    sim_config sc = ptu_preset("rgd-hook");
    sc.plant.young = 20e9;
    sc.plant.hook_kp *= 10.0;
    sc.plant.hook_ki *= 10.0;
    sc.plant.hook_max_speed = 0.5; /* 2.9 m of compression to reach 100 kN */
    sc.plant.hook_height = 0.0;
    const hook_run soft = run_hook(&sc, &pl);
    sc = ptu_preset("rgd-hook");
    const hook_run mid = run_hook(&sc, &pl);
    sc.plant.young = 1e12;
    const hook_run stiff = run_hook(&sc, &pl);
    print_run("weight          ", &ref);
    print_run("hook E  20 GPa  ", &soft);
    print_run("hook E 200 GPa  ", &mid);
    print_run("hook E   1 TPa  ", &stiff);
    assert_true(ref.onsets > 20 && soft.onsets > 20);
    assert_true(fabs(soft.wob - ref.wob) < 0.005 * ref.wob);
    assert_true(fabs(soft.torque - ref.torque) < 0.01 * ref.torque);
    assert_true(fabs(soft.rop - ref.rop) < 0.05 * ref.rop);
    assert_true(fabs(soft.stuck - ref.stuck) < 0.02);
    assert_true(fabs(period(&soft) - period(&ref)) < 0.03 * period(&ref));
}

/* (stored + dissipated - work in) over 60 s of rgd-hook, over the work in: the work of the top,
 * the hook and gravity against the rock's, the contact losses, c_bit's and the change of the
 * stored torsional, axial kinetic and the string's elastic energy. */
static double hook_residual(double dt, double *axial_share)
{
    sim_config sc = ptu_preset("rgd-hook");
    sc.dt_s = dt;
    sc.plant.c_bit = 50.0; /* the BHA's viscous friction is counted too */
    const hook_plan pl = {60.0, 0.0, 0.0, 60.0, 100e3, INFINITY, 0.0, 0.0, 0.0};
    const hook_run m = run_hook(&sc, &pl);
    const double before = m.e0.stored_j + m.e0.dissipated_j - m.e0.work_in_j;
    *axial_share = m.e.axial_work_j / m.e.work_in_j;
    return (m.e.stored_j + m.e.dissipated_j - m.e.work_in_j - before) / m.e.work_in_j;
}

static void test_energy_balance(void **state)
{
    (void)state;
    double s1, s2;
    const double r1 = hook_residual(1e-3, &s1), r2 = hook_residual(5e-4, &s2);
    print_message("rgd-hook energy residual / work in: %.3g at 1 ms, %.3g at 0.5 ms (hook and gravity: %.3g of the "
                  "work in)\n",
                  r1, r2, s1);
    assert_true(fabs(r1) < 1e-3 && fabs(r1 / r2) > 1.7);
    assert_true(s1 > 0.01);
}

/* rgd-wave-hook: the axial wave on the wave's cells. The block starts down at t = 0 and the bit
 * first moves after the axial travel time L / sqrt(E / rho) = 2500 m / 5048 m/s = 0.495 s (the
 * torsional one at G 61 GPa is 0.897 s), within 5 steps; off bottom no WOB and the string's and
 * the bit's buoyed weight on the hook (within 2.5 %: the block's start rings in the string);
 * after the tag the auto-driller holds the mean WOB over 30-60 s at 100 kN (within 3 %) and the
 * hook carries W_s + W_b - WOB (within 0.5 %). */
static void test_wave_hook(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("rgd-wave-hook");
    /* the block's step of speed enters the collars at 2 Z_pipe / (Z_pipe + Z_collar) = 0.30 of
     * itself and doubles at the bit's free end: the front's middle is 0.3 v_max */
    const hook_plan hold = {60.0, 4.5, 30.0, 60.0, 100e3, INFINITY, 0.0, 0.3 * sc.plant.hook_max_speed, sc.dt_s};
    const hook_run a = run_hook(&sc, &hold);
    const double travel = 2500.0 / sqrt(200e9 / 7850.0);
    print_message("rgd-wave-hook: first motion of the bit at %.3f s (L / c %.3f s), tag at %.3f s; off bottom WOB <= %g "
                  "N, hook %.1f..%.1f kN (W_s + W_b %.1f kN); 30-60 s: mean WOB %.2f kN, hook %.2f kN, ROP %.2f m/h\n",
                  a.first_motion, travel, a.first_contact, a.wob_off_max, a.hook_off_min / 1e3, a.hook_off_max / 1e3,
                  (a.w_string + a.w_bha) / 1e3, a.wob / 1e3, a.hook / 1e3, a.rop * 3600.0);
    assert_true(fabs(a.first_motion - travel) < 0.005);
    assert_true(a.wob_off_max == 0.0);
    /* the block's start rings in the string: reflections at the collars and the free end */
    assert_true(fabs(a.hook_off_min - (a.w_string + a.w_bha)) < 0.025 * (a.w_string + a.w_bha));
    assert_true(fabs(a.hook_off_max - (a.w_string + a.w_bha)) < 0.025 * (a.w_string + a.w_bha));
    assert_true(a.first_contact > 4.0 && a.first_contact < 6.0);
    assert_true(fabs(a.wob - 100e3) < 3e3);
    assert_true(fabs(a.hook - (a.w_string + a.w_bha - a.wob)) < 0.005 * a.hook);
}

/* rgd-wave-hook's energy: work of the top drive and the hook = dissipation (rock, contact, c_bit,
 * damping) + the upwind schemes' numerical dissipation (torsional and axial) + change of stored
 * (torsional wave, axial wave, the BHA's motion), 60 s from rest. */
static double wave_hook_residual(double dt)
{
    sim_config sc = ptu_preset("rgd-wave-hook");
    sc.dt_s = dt;
    const hook_plan pl = {60.0, 0.0, 0.0, 60.0, 100e3, INFINITY, 0.0, 0.0, 0.0};
    const hook_run m = run_hook(&sc, &pl);
    const double before = m.e0.stored_j + m.e0.dissipated_j + m.e0.numerical_j - m.e0.work_in_j;
    return (m.e.stored_j + m.e.dissipated_j + m.e.numerical_j - m.e.work_in_j - before) / m.e.work_in_j;
}

static void test_wave_hook_energy(void **state)
{
    (void)state;
    const double r1 = wave_hook_residual(1e-3), r2 = wave_hook_residual(5e-4);
    print_message("rgd-wave-hook energy residual / work in: %.3g at 1 ms, %.3g at 0.5 ms\n", r1, r2);
    assert_true(fabs(r1) < 2e-4 && fabs(r2) < fabs(r1));
}

/* hook.mode = driller: only rgd2dof, its parameters refused by key. */
static void test_hook_refusals(void **state)
{
    (void)state;
    char msg[256];
    sim_config sc = ptu_preset("field-wave");
    sc.plant.hook_mode = PLANT_HOOK_DRILLER;
    assert_int_equal(sim_config_check(NULL, &sc, msg, sizeof msg), -EINVAL);
    assert_string_equal(msg, "hook.mode is not supported by the wave model (got 1; use plant.model = rgd2dof or "
                             "rgdwave)");
    sc = ptu_preset("rgd-hook");
    config cfg;
    config_init(&cfg);
    assert_int_equal(sim_config_register(&cfg, &sc), 0);
    assert_int_equal(config_set_arg(&cfg, "hook.mode=crane", msg, sizeof msg), -EINVAL);
    assert_non_null(strstr(msg, "hook.mode"));
    assert_int_equal(config_set(&cfg, "plant.rho", "1100", "f.ini:4", msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(&cfg, &sc, msg, sizeof msg), -EINVAL);
    assert_string_equal(msg, "f.ini:4: well.mud_density must be >= 0 and < plant.rho (got 1200)");
    assert_int_equal(config_set(&cfg, "plant.rho", "7850", "f.ini:4", msg, sizeof msg), 0);
    assert_int_equal(config_set(&cfg, "hook.max_speed", "0", "f.ini:5", msg, sizeof msg), -ERANGE);
    assert_non_null(strstr(msg, "hook.max_speed"));
    /* the auto-driller's explicit loop: k_ax kp dt <= 1 */
    assert_int_equal(config_set(&cfg, "hook.kp", "0.01", "f.ini:6", msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(&cfg, &sc, msg, sizeof msg), -ERANGE);
    assert_string_equal(msg, "f.ini:6: hook.kp must be <= 0.0028516 (got 0.01)");
    assert_int_equal(config_set(&cfg, "hook.kp", "6e-7", "f.ini:6", msg, sizeof msg), 0);
    /* the string's axial spring on the BHA: h sqrt((N a zeta epsilon + k_ax) / M) < 2, 0.0527 s
     * at E = 1 TPa where the weight alone allows 0.0556 s */
    assert_int_equal(config_set(&cfg, "plant.young", "1e12", "f.ini:7", msg, sizeof msg), 0);
    assert_int_equal(config_set(&cfg, "sim.dt", "0.054", "f.ini:8", msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(&cfg, &sc, msg, sizeof msg), -ERANGE);
    assert_non_null(strstr(msg, "f.ini:8: sim.dt=0.054 s is too large for symplectic on rgd2dof"));
    assert_int_equal(config_set(&cfg, "hook.mode", "weight", "f.ini:9", msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(&cfg, &sc, msg, sizeof msg), 0);
    assert_int_equal(config_set(&cfg, "hook.mode", "driller", "f.ini:9", msg, sizeof msg), 0);
    assert_int_equal(config_set(&cfg, "sim.dt", "0.001", "f.ini:8", msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(&cfg, &sc, msg, sizeof msg), 0);
    plant_diag pd;
    sc = ptu_preset("rgd-hook");
    sc.plant.pipe_id = sc.plant.pipe_od;
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &pd), -EINVAL);
    assert_int_equal(pd.param, PLANT_PARAM_PIPE_ID);
    sc = ptu_preset("rgd-hook");
    sc.plant.hook_kp = -1.0;
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &pd), -EINVAL);
    assert_int_equal(pd.param, PLANT_PARAM_HOOK_KP);
    sc.plant.hook_kp = 0.0;
    sc.plant.hook_mode = (plant_hook_mode)7;
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &pd), -EINVAL);
    assert_int_equal(pd.param, PLANT_PARAM_HOOK_MODE);
    plant_diag_format(&pd, msg, sizeof msg);
    assert_string_equal(msg, "hook.mode: unknown mode 7");
}

/* rgd2dof's axial spring has no axial weight or drag of a deviated well: an inclined survey on
 * it is refused, naming the station (issue 25 item 2); a vertical one, the torsional wave with
 * the weight applied, and the axial wave on the hook (drag.h) are accepted. */
static void test_survey_refused_on_hook(void **state)
{
    (void)state;
    const plant_station inclined[3] = {{0.0, 0.0, 0.0}, {500.0, 0.0, 0.0}, {1600.0, 60.0 * M_PI / 180.0, 0.0}};
    sim_config sc = ptu_preset("rgd-hook");
    plant_diag d;
    sc.plant.n_stations = 2;
    memcpy(sc.plant.survey, inclined, sizeof inclined);
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), 0);
    sc.plant.n_stations = 3;
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), -EINVAL);
    assert_int_equal(d.param, PLANT_PARAM_SURVEY);
    assert_int_equal(d.reason, PLANT_REASON_VERTICAL_ONLY);
    assert_int_equal(d.index, 2);
    char msg[256];
    plant_diag_format(&d, msg, sizeof msg);
    assert_non_null(strstr(msg, "well.survey station 3 at 60 deg is not supported"));
    sc = ptu_preset("rgd-wave-hook");
    sc.plant.n_stations = 3;
    memcpy(sc.plant.survey, inclined, sizeof inclined);
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, NULL), 0);
    sc = ptu_preset("rgd-wave");
    sc.plant.n_stations = 3;
    memcpy(sc.plant.survey, inclined, sizeof inclined);
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, NULL), 0);
    sc = ptu_preset("rgd-2dof");
    sc.plant.n_stations = 3;
    memcpy(sc.plant.survey, inclined, sizeof inclined);
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, NULL), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weight_mode_keeps_bits),  cmocka_unit_test(test_tag_bottom_and_setpoint),
        cmocka_unit_test(test_soft_string_converges), cmocka_unit_test(test_energy_balance),
        cmocka_unit_test(test_hook_refusals),           cmocka_unit_test(test_wave_hook),
        cmocka_unit_test(test_wave_hook_energy),        cmocka_unit_test(test_survey_refused_on_hook),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
