/* test_plant_drag.c - rgdwave on the hook in a deviated well (drag.h, docs/model.md "Axial motion
 * and drag in the deviated well") and the hook's constant block speed (hook.mode = speed): the
 * energy balance with the wall's drag on both motions, the block at its speed, the refusals by key.
 * The hook loads and torques against a soft-string computation: tests/host/test_drag_softstring.py. */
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
#include "sim/drive.h"
#include "tests/unit/helpers/plant_test_util.h"

/* Well B's hole on the hook (the host test's set-up): the block at block_speed, mu 0.3. */
static sim_config wellb_hook(double block_speed)
{
    sim_config sc = ptu_preset("wellb-drilling-rgd");
    sc.plant.hook_mode = PLANT_HOOK_SPEED;
    sc.plant.hook_block_speed = block_speed;
    sc.plant.hook_height = 100.0;
    sc.plant.bha_mass = 1000.0;
    sc.plant.side_force = PLANT_SIDE_WEIGHT_TENSION;
    sc.plant.string_mu_kinetic = 0.3;
    return sc;
}

typedef struct drag_run {
    plant_energy e0, e;
    double depth0, depth, hook_max;
} drag_run;

/* duration_s of sc with its drive's PI at the top. */
static drag_run run(sim_config *sc, double duration_s)
{
    char msg[256];
    assert_int_equal(sim_config_resolve(NULL, sc, msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(NULL, sc, msg, sizeof msg), 0);
    plant *p;
    assert_int_equal(plant_create(&sc->plant, sc->dt_s, &p, NULL), 0);
    drag_run r = {.e0 = plant_energy_get(p), .depth0 = plant_outputs_get(p)->depth_m};
    plant_input u = PLANT_INPUT_INIT;
    drive d;
    assert_int_equal(drive_init(&d, &sc->drive), 0);
    const long n = lround(duration_s / sc->dt_s);
    for (long k = 0; k < n; k++) {
        const plant_outputs *y = plant_outputs_get(p);
        drive_apply(&d, y->t_s, y->omega_top_rad_s, sc->dt_s, &u);
        assert_int_equal(plant_step(p, &u, sc->dt_s), 0);
        r.hook_max = fmax(r.hook_max, plant_outputs_get(p)->hook_load_n);
    }
    r.e = plant_energy_get(p);
    r.depth = plant_outputs_get(p)->depth_m;
    plant_free(p);
    return r;
}

/* Picking up at 0.2 m/s while turning to 40 rpm, 30 s from rest: the work of the top drive and
 * the hook = the dissipation (the wall's drag on both motions counted by drag_step, damping) + the
 * upwind schemes' and the BHA's coupling (axial.c) + the change of stored energy, to rounding
 * (1e-14 measured at both steps). Without the drag's dissipation in the ledger the residual is of
 * the order of one, without the coupling's 1.5e-3. */
static void test_drag_energy(void **state)
{
    (void)state;
    double res[2];
    for (int k = 0; k < 2; k++) {
        sim_config sc = wellb_hook(-0.2);
        sc.dt_s = k == 0 ? 0.01 : 0.005;
        const drag_run r = run(&sc, 30.0);
        const double before = r.e0.stored_j + r.e0.dissipated_j + r.e0.numerical_j - r.e0.work_in_j;
        res[k] = (r.e.stored_j + r.e.dissipated_j + r.e.numerical_j - r.e.work_in_j - before) / r.e.work_in_j;
        print_message("dt %g s: work in %.4g J (hook %.4g J), dissipated %.4g J, residual / work in %.3g\n", sc.dt_s,
                      r.e.work_in_j, r.e.axial_work_j, r.e.dissipated_j, res[k]);
    }
    assert_true(fabs(res[0]) < 1e-10 && fabs(res[1]) < 1e-10);
}

/* hook.mode = speed: the block, then the bit, travel at hook.block_speed (30 s at 0.05 m/s up in
 * the vertical rgd-wave-hook: 1.5 m less the axial travel time's and the string's stretch's share,
 * within 2 %); the auto-driller's WOB setpoint is not read. */
static void test_block_speed(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("rgd-wave-hook");
    sc.plant.hook_mode = PLANT_HOOK_SPEED;
    sc.plant.hook_block_speed = -0.05;
    const drag_run r = run(&sc, 30.0);
    print_message("bit moved %.4f m in 30 s at a block speed of -0.05 m/s\n", r.depth - r.depth0);
    assert_true(fabs((r.depth - r.depth0) + 1.5) < 0.03);
}

/* hook.block_speed by key: its range, and only on a model with the axial motion. */
static void test_block_speed_refusals(void **state)
{
    (void)state;
    char msg[256];
    sim_config sc = ptu_preset("rgd-wave-hook");
    config cfg;
    config_init(&cfg);
    assert_int_equal(sim_config_register(&cfg, &sc), 0);
    assert_int_equal(config_set(&cfg, "hook.mode", "speed", "f.ini:2", msg, sizeof msg), 0);
    assert_int_equal(config_set(&cfg, "hook.block_speed", "11", "f.ini:3", msg, sizeof msg), -ERANGE);
    assert_non_null(strstr(msg, "hook.block_speed"));
    assert_int_equal(config_set(&cfg, "hook.block_speed", "-0.1", "f.ini:3", msg, sizeof msg), 0);
    assert_int_equal(sim_config_check(&cfg, &sc, msg, sizeof msg), 0);
    sc = ptu_preset("field-wave");
    sc.plant.hook_block_speed = 0.1;
    assert_int_equal(sim_config_check(NULL, &sc, msg, sizeof msg), -EINVAL);
    assert_non_null(strstr(msg, "hook.block_speed is not supported by the wave model"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_drag_energy),
        cmocka_unit_test(test_block_speed),
        cmocka_unit_test(test_block_speed_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
