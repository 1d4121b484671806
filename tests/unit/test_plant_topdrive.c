/* test_plant_topdrive.c - the top drive (plant/topdrive.h) on every model with a torque command: the
 * motor torque's lag and rate limit against their closed forms, the gearbox and the reflected
 * motor inertia, the energy balance, the torque-speed envelope and TD_FbStatus LIMITED, the
 * encoder's quantised speed and the torque estimated from the motor's current; the gearbox's backlash,
 * energy and stability bound on every model that has it. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <string.h>

#include "config/preset.h"
#include "plant/plant.h"
#include "run/batch.h"
#include "sim/loop.h"
#include "tests/unit/helpers/plant_test_util.h"

/* Quill torque at the end of each of n steps after a step of the command to c. */
static void quill_response(plant_params q, double c, int n, double *out)
{
    plant *p;
    const double dt = 1e-3;
    assert_int_equal(plant_create(&q, dt, &p, NULL), 0);
    plant_input u = PLANT_INPUT_INIT;
    u.torque_motor_nm = c;
    for (int k = 0; k < n; k++) {
        assert_int_equal(plant_step(p, &u, dt), 0);
        out[k] = plant_outputs_get(p)->torque_motor_nm;
    }
    plant_free(p);
}

static void test_lag(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("field-lumped");
    sc.plant.topdrive_tau = 0.5;
    sc.plant.gear_ratio = 2.0;
    enum { N = 2000 };
    static double y[N];
    quill_response(sc.plant, 10e3, N, y);
    for (int k = 0; k < N; k++) {
        const double t = (k + 1) * 1e-3, want = 2.0 * 10e3 * (1.0 - exp(-t / 0.5));
        assert_true(fabs(y[k] - want) < 1e-8 * 2e4);
    }
}

static void test_rate_limit(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("field-lumped");
    sc.plant.topdrive_rate = 5e3;
    enum { N = 3000 };
    static double y[N];
    quill_response(sc.plant, 10e3, N, y);
    for (int k = 0; k < N; k++) {
        const double t = (k + 1) * 1e-3;
        assert_true(fabs(y[k] - fmin(5e3 * t, 10e3)) < 1e-6);
    }
    /* with a lag too: the slope never exceeds the rate, the torque is continuous and settles */
    sc.plant.topdrive_tau = 0.3;
    quill_response(sc.plant, 10e3, N, y);
    for (int k = 1; k < N; k++) {
        assert_true(y[k] - y[k - 1] <= 5e3 * 1e-3 * (1.0 + 1e-9) && y[k] >= y[k - 1]);
    }
    assert_true(fabs(y[499] - 2.5e3) < 1e-6); /* ramping until |c - T| = rate tau, at 1.7 s */
    assert_true(fabs(y[N - 1] - (10e3 - 1.5e3 * exp(-1.3 / 0.3))) < 1e-6); /* then the exponential */
}

/* Gear n and motor inertia J_m: the same plant as the top inertia j_top + n^2 J_m driven by
 * n times the command, bit for bit. */
static void test_gearbox(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("field-wave");
    plant_params a = sc.plant, b = sc.plant;
    a.gear_ratio = 2.0;
    a.motor_inertia = 100.0;
    b.j_top = a.j_top + 400.0;
    plant *pa, *pb;
    assert_int_equal(plant_create(&a, sc.dt_s, &pa, NULL), 0);
    assert_int_equal(plant_create(&b, sc.dt_s, &pb, NULL), 0);
    plant_input ua = PLANT_INPUT_INIT, ub = PLANT_INPUT_INIT;
    ua.wob_n = ub.wob_n = 100e3;
    for (int k = 0; k < 5000; k++) {
        ua.torque_motor_nm = 10e3 * sin(1e-3 * k);
        ub.torque_motor_nm = 2.0 * ua.torque_motor_nm;
        assert_int_equal(plant_step(pa, &ua, sc.dt_s), 0);
        assert_int_equal(plant_step(pb, &ub, sc.dt_s), 0);
        /* the motor turns twice as fast as the quill: the rest is the same plant */
        const plant_outputs *ya = plant_outputs_get(pa);
        plant_outputs yb = *plant_outputs_get(pb);
        assert_true(ya->phi_motor_rad == 2.0 * yb.phi_top_rad && ya->omega_motor_rad_s == 2.0 * yb.omega_top_rad_s);
        yb.phi_motor_rad = ya->phi_motor_rad;
        yb.omega_motor_rad_s = ya->omega_motor_rad_s;
        assert_memory_equal(ya, &yb, sizeof(plant_outputs));
    }
    plant_free(pa);
    plant_free(pb);
}

/* The models with the motor top, each on a field string: seed2dof on field-2dof's (its Coulomb
 * torques 0 there). */
static const struct gear_model {
    const char *preset;
    plant_model model;
} gear_models[] = {{"field-wave", PLANT_WAVE},
                   {"field-2dof", PLANT_TWODOF},
                   {"field-2dof", PLANT_SEED2DOF},
                   {"field-lumped", PLANT_LUMPED}};
enum { N_GEAR_MODELS = sizeof gear_models / sizeof gear_models[0] };

static sim_config gear_preset(const struct gear_model *m)
{
    sim_config sc = ptu_preset(m->preset);
    sc.plant.model = m->model;
    return sc;
}

/* The work in is the quill's, or with the gearbox the motor's: the balance closes with the lag,
 * the rate limit and the gear ratio on every model, and with the gearbox's compliance, backlash
 * and damping (the motor's kinetic and the gear's elastic energy stored, its damper's loss). */
static void test_energy(void **state)
{
    (void)state;
    /* the wave's gear is semi-implicit Euler at its step, its own bookkeeping first order */
    const double tol[N_GEAR_MODELS][2] = {{1e-9, 1e-4}, {1e-3, 1e-3}, {1e-12, 1e-7}, {5e-3, 5e-3}};
    for (int i = 0; i < N_GEAR_MODELS; i++) {
        for (int gear = 0; gear < 2; gear++) {
            sim_config sc = gear_preset(&gear_models[i]);
            sc.plant.topdrive_tau = 0.2;
            sc.plant.topdrive_rate = 20e3;
            sc.plant.gear_ratio = 3.0;
            sc.plant.motor_inertia = 50.0;
            if (gear) {
                sc.plant.td_gear_stiffness = 5e6;
                sc.plant.td_backlash = 0.01;
                sc.plant.td_gear_damping = 2e3;
            }
            sc.drive.kp /= 3.0; /* the command is the motor's: the loop sees three times the gain */
            sc.drive.ki /= 3.0;
            sc.drive.torque_max_nm /= 3.0;
            sc.duration_s = 20.0;
            plant_energy e;
            const double res = ptu_batch_residual(&sc, &e);
            print_message("energy %s/%s gear %d: work %.6g J, residual %.3g\n", gear_models[i].preset,
                          plant_model_name(gear_models[i].model), gear, e.work_in_j, res);
            assert_true(e.work_in_j > 1e5);
            assert_true(res < tol[i][gear]);
        }
    }
}

/* Every model with a torque command takes the drive: twodof's lag against the closed form; rgd2dof
 * (an imposed speed) refuses the drive's keys, the gearbox's too, rather than ignore them. */
static void test_every_model(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("field-2dof");
    sc.plant.topdrive_tau = 0.5;
    enum { N = 1000 };
    static double y[N];
    quill_response(sc.plant, 10e3, N, y);
    for (int k = 0; k < N; k++) {
        assert_true(fabs(y[k] - 10e3 * (1.0 - exp(-(k + 1) * 1e-3 / 0.5))) < 1e-8 * 1e4);
    }
    sc = ptu_preset("rgd-2dof");
    plant_diag d;
    char msg[256];
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), 0);
    sc.plant.motor_torque_max = 1e4;
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), -EINVAL);
    plant_diag_format(&d, msg, sizeof msg);
    assert_non_null(strstr(msg, "motor.torque_max is not supported by the rgd2dof model"));
    sc.plant.motor_torque_max = HUGE_VAL;
    sc.plant.td_encoder_counts = 1024;
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), -EINVAL);
    assert_int_equal(d.param, PLANT_PARAM_TD_ENCODER_COUNTS);
    sc.plant.td_encoder_counts = 0;
    sc.plant.td_gear_stiffness = 1e6; /* no motor behind the imposed speed: no gearbox either */
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), -EINVAL);
    assert_int_equal(d.param, PLANT_PARAM_TD_GEAR_STIFFNESS);
    sc = ptu_preset("field-wave");
    sc.plant.motor_base_speed = 20.0;
    sc.plant.motor_speed_max = 10.0;
    assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), -EINVAL);
    assert_int_equal(d.param, PLANT_PARAM_MOTOR_SPEED_MAX);
}

/* The envelope at the motor, w_m = gear w_top at the step's start (topdrive.h). */
static double envelope(double w_m, double t)
{
    const double t_max = 20e3, p = 1e5, w_max = 20.0;
    if (t * w_m > 0.0 && fabs(w_m) > w_max) {
        return 0.0;
    }
    return fmin(t_max, p / fabs(w_m));
}

/* preset's plant behind a gear of 2 and a motor of 20 kN.m to 5 rad/s, 100 kW, 20 rad/s at most. */
static plant *envelope_plant(const char *preset, sim_config *sc)
{
    *sc = ptu_preset(preset);
    const struct {
        plant_param which;
        double value;
    } set[] = {{PLANT_PARAM_GEAR_RATIO, 2.0},
               {PLANT_PARAM_MOTOR_TORQUE_MAX, 20e3},
               {PLANT_PARAM_MOTOR_BASE_SPEED, 5.0},
               {PLANT_PARAM_MOTOR_SPEED_MAX, 20.0}};
    for (size_t k = 0; k < sizeof set / sizeof set[0]; k++) {
        *plant_param_field(&sc->plant, set[k].which) = set[k].value;
    }
    plant *p;
    assert_int_equal(plant_create(&sc->plant, sc->dt_s, &p, NULL), 0);
    return p;
}

/* Torque steps at several speeds, off bottom so that the top runs up past the maximum speed:
 * every step's quill torque is gear x the command clipped to min(T_max, P / w_m), said by
 * torque_limited exactly when it clipped; twodof, lumped and wave alike. */
static void test_envelope(void **state)
{
    (void)state;
    const char *presets[] = {"field-2dof", "field-lumped", "field-wave"};
    for (int i = 0; i < 3; i++) {
        sim_config sc;
        plant *p = envelope_plant(presets[i], &sc);
        plant_input u = PLANT_INPUT_INIT;
        const double steps[] = {40e3, 15e3, 40e3, -8e3, 40e3, 30e3};
        int clipped = 0, beyond = 0;
        const int n = (int)(60.0 / sc.dt_s);
        for (int k = 0; k < n; k++) {
            u.torque_motor_nm = steps[(k * 6) / n];
            const double w_m = 2.0 * plant_outputs_get(p)->omega_top_rad_s;
            assert_int_equal(plant_step(p, &u, sc.dt_s), 0);
            const plant_outputs *y = plant_outputs_get(p);
            const double lim = envelope(w_m, u.torque_motor_nm), c = u.torque_motor_nm;
            const double want = fabs(c) > lim ? (c > 0.0 ? lim : -lim) : c;
            assert_true(fabs(y->torque_motor_nm - 2.0 * want) <= 1e-9 * 4e4);
            assert_true(fabs(y->torque_motor_nm) <= 2.0 * fmin(20e3, 1e5 / fabs(w_m)) * (1.0 + 1e-12));
            assert_int_equal(y->torque_limited, fabs(c) > lim);
            clipped += y->torque_limited;
            beyond += fabs(w_m) > 20.0;
        }
        assert_true(clipped > n / 4);
        assert_true(beyond > 0); /* the maximum speed was reached: no motoring torque there */
        plant_free(p);
    }
}

/* A loop of 10 ms periods (10 steps) on field-2dof with one of the drive's parameters set, the
 * command a torque. */
typedef struct td_rig {
    loop l;
    plant *p;
    sim_config sc;
} td_rig;

static void rig_open(td_rig *r, plant_param which, double value)
{
    r->sc = ptu_preset("field-2dof");
    double *f = plant_param_field(&r->sc.plant, which);
    if (f) {
        *f = value;
    } else if (which == PLANT_PARAM_TD_ENCODER_COUNTS) {
        r->sc.plant.td_encoder_counts = (int)value;
    } else {
        r->sc.plant.td_torque_feedback = (plant_td_torque)value;
    }
    assert_int_equal(plant_create(&r->sc.plant, r->sc.dt_s, &r->p, NULL), 0);
    const loop_config cfg = {.steps_per_period = 10,
                             .dt_s = r->sc.dt_s,
                             .cmd_timeout_periods = 1000,
                             .wob_n = 0.0,
                             .friction_scale = 1.0,
                             .stuck_speed_rad_s = r->sc.stuck_speed_rad_s,
                             .speed_loop = r->sc.drive};
    assert_int_equal(loop_init(&r->l, &cfg, r->p, NULL), 0);
}

static const loop_report *period(loop *l, double torque)
{
    const loop_command cmd = {LOOP_MODE_TORQUE, torque, 0.0};
    loop_command_received(l, &cmd, true);
    return loop_period(l);
}

/* TD_FbStatus LIMITED while the envelope clips, OK when it does not. */
static void test_limited_status(void **state)
{
    (void)state;
    static td_rig r;
    rig_open(&r, PLANT_PARAM_MOTOR_TORQUE_MAX, 5e3);
    assert_int_equal(period(&r.l, 4e3)->fb_status, LOOP_FB_OK);
    assert_int_equal(period(&r.l, 6e3)->fb_status, LOOP_FB_LIMITED);
    assert_true(fabs(r.l.last.torque_motor_nm - 5e3) < 1e-9);
    assert_int_equal(period(&r.l, -4e3)->fb_status, LOOP_FB_OK);
    plant_free(r.p);
}

/* The encoder: every TD_FB speed is a whole number of counts over the period, 2 pi / N / T at
 * gear 1, and its mean over the run is the top's; N = 0 gives the exact speed, bit for bit. */
static void test_encoder(void **state)
{
    (void)state;
    static td_rig r;
    rig_open(&r, PLANT_PARAM_TD_ENCODER_COUNTS, 1024);
    const double quantum = 2.0 * M_PI / 1024.0 / (10.0 * r.sc.dt_s);
    double sum = 0.0, prev = 0.0;
    int distinct = 0;
    enum { N = 500 };
    for (int k = 0; k < N; k++) {
        const loop_report *rep = period(&r.l, 8e3);
        const double counts = rep->meas_speed_rad_s / quantum;
        assert_true(fabs(counts - nearbyint(counts)) < 1e-6);
        distinct += fabs(rep->meas_speed_rad_s - prev) > 0.5 * quantum;
        prev = rep->meas_speed_rad_s;
        sum += rep->meas_speed_rad_s;
    }
    assert_true(distinct > 10);
    const double mean_true = plant_outputs_get(r.p)->phi_top_rad / (N * 10.0 * r.sc.dt_s);
    assert_true(fabs(sum / N - mean_true) <= quantum / N + 1e-9);
    plant_free(r.p);
    rig_open(&r, PLANT_PARAM_TD_ENCODER_COUNTS, 0);
    for (int k = 0; k < 50; k++) {
        const loop_report *rep = period(&r.l, 8e3);
        assert_memory_equal(&rep->meas_speed_rad_s, &plant_outputs_get(r.p)->omega_top_rad_s, sizeof(double));
    }
    plant_free(r.p);
}

/* The torque from the motor's current: the quill torque through the lag, sampled per period,
 * times the ripple's 1 + a sin(n phi_motor). */
static void test_torque_estimate(void **state)
{
    (void)state;
    static td_rig r;
    rig_open(&r, PLANT_PARAM_TD_TORQUE_FEEDBACK, PLANT_TD_TORQUE_MOTOR);
    r.sc.plant.td_current_tau = 0.05;
    plant_free(r.p);
    assert_int_equal(plant_create(&r.sc.plant, r.sc.dt_s, &r.p, NULL), 0);
    assert_int_equal(loop_init(&r.l, &r.l.cfg, r.p, NULL), 0);
    for (int k = 1; k <= 30; k++) {
        const double want = 6e3 * (1.0 - exp(-k * 0.01 / 0.05));
        assert_true(fabs(period(&r.l, 6e3)->meas_torque_nm - want) < 1e-6);
    }
    plant_free(r.p);
    r.sc.plant.td_current_tau = 0.0;
    r.sc.plant.td_ripple = 0.05;
    assert_int_equal(plant_create(&r.sc.plant, r.sc.dt_s, &r.p, NULL), 0);
    assert_int_equal(loop_init(&r.l, &r.l.cfg, r.p, NULL), 0);
    for (int k = 1; k <= 100; k++) {
        const loop_report *rep = period(&r.l, 6e3);
        const double phi = plant_outputs_get(r.p)->phi_top_rad;
        assert_true(fabs(rep->meas_torque_nm - 6e3 * (1.0 + 0.05 * sin(6.0 * phi))) < 1e-6);
    }
    plant_free(r.p);
}

/* Model m off bottom behind a compliant gearbox with the dead band backlash, dampers at the quill
 * and the bit. */
static sim_config gear_rig(const struct gear_model *m, double backlash)
{
    sim_config sc = gear_preset(m);
    sc.plant.motor_inertia = 100.0;
    sc.plant.td_gear_stiffness = 1e6;
    sc.plant.td_gear_damping = 2e3;
    sc.plant.td_backlash = backlash;
    sc.plant.c_top = 160.0; /* about the pipe's impedance: the string's ringing leaves at the top */
    sc.plant.c_bit = 5e3;   /* and the load: the bit turning in mud */
    return sc;
}

/* x = motor angle - quill angle at the end of each phase of a speed reversal (+2 then -2 rad/s,
 * a P speed loop on the motor's speed) on gear_rig; the energy balance's residual over the
 * dissipation. */
static void reversal(const struct gear_model *m, double backlash, double *x_fwd, double *x_rev, double *residual)
{
    sim_config sc = gear_rig(m, backlash);
    plant *p;
    assert_int_equal(plant_create(&sc.plant, sc.dt_s, &p, NULL), 0);
    plant_input u = PLANT_INPUT_INIT;
    const int n = (int)(20.0 / sc.dt_s);
    for (int k = 0; k < 2 * n; k++) {
        const plant_outputs *y = plant_outputs_get(p);
        u.torque_motor_nm = 2e4 * ((k < n ? 2.0 : -2.0) - y->omega_motor_rad_s);
        assert_int_equal(plant_step(p, &u, sc.dt_s), 0);
        y = plant_outputs_get(p);
        if (k == n - 1) {
            *x_fwd = y->phi_motor_rad - y->phi_top_rad;
        }
        *x_rev = y->phi_motor_rad - y->phi_top_rad;
    }
    const plant_energy e = plant_energy_get(p);
    *residual = (e.work_in_j - e.dissipated_j - e.stored_j - e.numerical_j) / e.dissipated_j;
    plant_free(p);
}

/* A speed reversal through the backlash, on every model with the gearbox: the motor's angle leads
 * the string's by half the dead band going forward and trails it by half going back (plus the
 * teeth's small deflection); a rigid-band gearbox swings by its deflection alone. */
static void test_backlash(void **state)
{
    (void)state;
    const double b = 0.05;
    for (int i = 0; i < N_GEAR_MODELS; i++) {
        double f = 0.0, r = 0.0, f0 = 0.0, r0 = 0.0, res = 0.0, res0 = 0.0;
        reversal(&gear_models[i], b, &f, &r, &res);
        reversal(&gear_models[i], 0.0, &f0, &r0, &res0);
        print_message("backlash %s/%s: x %.6f -> %.6f rad (rigid band %.6f -> %.6f), energy residual %.3g, %.3g\n",
                      gear_models[i].preset, plant_model_name(gear_models[i].model), f, r, f0, r0, res, res0);
        assert_true(f > 0.5 * b && r < -0.5 * b);
        assert_true(fabs((f - r) - (f0 - r0) - b) < 1e-3 * b);
        assert_true(f0 - r0 > 0.0 && f0 - r0 < 0.5 * b);
        assert_true(fabs(res) < 0.05 && fabs(res0) < 0.05);
    }
}

/* The encoder's angle is the motor's, at the motor: with a gear ratio of 2 in steady rotation the
 * motor turns twice as fast as the quill, its angle twice the quill's plus the band and the teeth's
 * deflection, on every model. */
static void test_gear_motor_angle(void **state)
{
    (void)state;
    for (int i = 0; i < N_GEAR_MODELS; i++) {
        sim_config sc = gear_rig(&gear_models[i], 0.05);
        sc.plant.gear_ratio = 2.0;
        sc.plant.motor_inertia = 25.0; /* the same J at the quill */
        plant *p;
        assert_int_equal(plant_create(&sc.plant, sc.dt_s, &p, NULL), 0);
        plant_input u = PLANT_INPUT_INIT;
        for (int k = 0; k < (int)(20.0 / sc.dt_s); k++) {
            u.torque_motor_nm = 1e4 * (4.0 - plant_outputs_get(p)->omega_motor_rad_s);
            assert_int_equal(plant_step(p, &u, sc.dt_s), 0);
        }
        const plant_outputs *y = plant_outputs_get(p);
        const double x = 0.5 * y->phi_motor_rad - y->phi_top_rad;
        print_message("motor angle %s/%s: w_m / w_top %.9f, theta - phi %.6f rad\n", gear_models[i].preset,
                      plant_model_name(gear_models[i].model), y->omega_motor_rad_s / y->omega_top_rad_s, x);
        assert_true(fabs(y->omega_motor_rad_s - 2.0 * y->omega_top_rad_s) < 1e-3 * y->omega_motor_rad_s);
        assert_true(x > 0.025 && x < 0.025 + 0.01);
        plant_free(p);
    }
}

/* A gear too stiff for the step is refused by name on every model; the ODE models' bound at
 * 0.9 and 1.1 of the stiffness they accept. */
static void test_gear_too_stiff(void **state)
{
    (void)state;
    for (int i = 0; i < N_GEAR_MODELS; i++) {
        sim_config sc = gear_preset(&gear_models[i]);
        sc.plant.motor_inertia = 1.0;
        sc.plant.td_gear_stiffness = 1e12;
        plant_diag d;
        char msg[256];
        assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), -ERANGE);
        assert_int_equal(d.param, PLANT_PARAM_TD_GEAR_STIFFNESS);
        plant_diag_format(&d, msg, sizeof msg);
        assert_non_null(strstr(msg, "topdrive.gear_stiffness"));
        const double k_max = d.limit;
        assert_true(k_max > 0.0 && k_max < 1e12);
        sc.plant.td_gear_stiffness = 1.1 * k_max;
        assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), -ERANGE);
        sc.plant.td_gear_stiffness = 0.9 * k_max;
        assert_int_equal(plant_validate(&sc.plant, sc.dt_s, &d), 0);
    }
}

/* The stored energy after a torque pulse and n free steps of h, over the energy after the pulse,
 * of q (no damping anywhere: the modes keep what they get unless the scheme adds or takes). */
static double free_growth(const plant_params *q, double dt, double h, int n)
{
    plant *p;
    assert_int_equal(plant_create(q, dt, &p, NULL), 0);
    plant_input u = PLANT_INPUT_INIT;
    u.torque_motor_nm = 1e4;
    assert_int_equal(plant_step(p, &u, h), 0);
    const double e0 = plant_energy_get(p).stored_j;
    u.torque_motor_nm = 0.0;
    for (int k = 0; k < n; k++) {
        assert_int_equal(plant_step(p, &u, h), 0);
    }
    const double e = plant_energy_get(p).stored_j;
    plant_free(p);
    return e / e0;
}

/* The limit the ODE models refuse the gear's stiffness at is the scheme's own: on seed2dof (the
 * three bodies, linear) the motion at that stiffness is stable at 0.98 of the step and grows at
 * 1.02, for RK4 and symplectic Euler; on lumped (a Gershgorin bound) it is stable at the step. */
static void test_gear_bound(void **state)
{
    (void)state;
    for (int i = 2; i < N_GEAR_MODELS; i++) {
        for (int integ = 0; integ < 2; integ++) {
            sim_config sc = gear_preset(&gear_models[i]);
            plant_params *q = &sc.plant;
            q->integrator = integ ? PLANT_SYMPLECTIC : PLANT_RK4;
            q->c = q->c_top = q->c_bit = q->damping = 0.0;
            q->motor_inertia = 1.0;
            q->td_gear_stiffness = 1e12;
            plant_diag d;
            assert_int_equal(plant_validate(q, sc.dt_s, &d), -ERANGE);
            q->td_gear_stiffness = 0.999 * d.limit;
            const double stable = free_growth(q, sc.dt_s, (q->model == PLANT_LUMPED ? 1.0 : 0.98) * sc.dt_s, 5000);
            print_message("gear bound %s/%s %s: k_max %.6g N.m/rad at %g s, energy x %.3g after 5000 steps\n",
                          gear_models[i].preset, plant_model_name(q->model), plant_integrator_name(q->integrator),
                          d.limit, sc.dt_s, stable);
            assert_true(stable < 100.0); /* symplectic Euler's energy swings near its bound */
            if (q->model == PLANT_SEED2DOF) {
                const double grows = free_growth(q, sc.dt_s, 1.02 * sc.dt_s, 1000);
                print_message("  at 1.02 x the step: energy x %.3g\n", grows);
                assert_true(grows > 1e6);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lag),
        cmocka_unit_test(test_rate_limit),
        cmocka_unit_test(test_gearbox),
        cmocka_unit_test(test_energy),
        cmocka_unit_test(test_every_model),
        cmocka_unit_test(test_envelope),
        cmocka_unit_test(test_limited_status),
        cmocka_unit_test(test_encoder),
        cmocka_unit_test(test_torque_estimate),
        cmocka_unit_test(test_backlash),
        cmocka_unit_test(test_gear_motor_angle),
        cmocka_unit_test(test_gear_too_stiff),
        cmocka_unit_test(test_gear_bound),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
