/* fw_tune against the published numbers (physics-and-control.md, NORCE
 * Simulator4nDOF, Aarsnes & Shor Well B). */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#include "firmware-sim/core/fw.h"
#include "firmware-sim/core/fw_tune.h"
#include "firmware-sim/host/dfw_opts.h"
#include "config/preset.h"

#define PI 3.14159265358979323846

static fw_string_data five_inch(double length_m)
{
    const fw_string_data d = {
        .pipe = {.od_m = 0.127, .id_m = 0.1086, .shear_modulus_pa = 79.3e9,
                 .density_kg_m3 = 7850.0, .length_m = length_m},
        .bha_inertia_kgm2 = 259.0,
    };
    return d;
}

/* 5" drill pipe: I_p = 1.188e-5 m^4, zeta = 296.5 N m s/rad, c ~ 3180 m/s. */
static void test_five_inch_pipe(void **state)
{
    (void)state;
    const fw_string_data d = five_inch(1000.0);
    fw_string_props p;
    assert_int_equal(fw_tune_string(&d, &p, NULL), 0);
    assert_true(fabs(p.polar_moment_m4 - 1.188e-5) < 0.0005e-5);
    assert_true(fabs(p.zeta_nms_per_rad - 296.5) < 0.05);
    assert_true(fabs(p.wave_speed_m_s - 3180.0) < 5.0);
}

/* With 259 kg m^2 of BHA: f_1 = 0.29 / 0.19 / 0.15 Hz at 1000 / 2000 / 3000 m. */
static void test_first_torsional_frequency(void **state)
{
    (void)state;
    const double len[] = {1000.0, 2000.0, 3000.0};
    const double f1[] = {0.29, 0.19, 0.15};
    for (size_t i = 0; i < 3; i++) {
        const fw_string_data d = five_inch(len[i]);
        fw_string_props p;
        assert_int_equal(fw_tune_string(&d, &p, NULL), 0);
        assert_true(fabs(p.f1_hz - f1[i]) < 0.005);
        /* the root really solves beta tan(beta) = J_pipe / J_BHA */
        const double ratio = p.pipe_inertia_kgm2 / p.bha_inertia_kgm2;
        assert_true(fabs(p.beta * tan(p.beta) - ratio) < 1e-12 * (1.0 + ratio));
    }
}

static void test_beta_edges(void **state)
{
    (void)state;
    assert_true(fw_tune_beta(0.0) < 0.0);
    assert_true(fw_tune_beta(-1.0) < 0.0);
    assert_true(fw_tune_beta(NAN) < 0.0);
    assert_true(fabs(fw_tune_beta(INFINITY) - PI / 2.0) < 1e-15);
    /* small ratio: beta^2 ~ ratio (the lumped spring-inertia limit) */
    const double b = fw_tune_beta(1e-6);
    assert_true(fabs(b * b - 1e-6) < 1e-11);
    /* huge ratio: towards the quarter-wave pi/2 */
    assert_true(PI / 2.0 - fw_tune_beta(1e6) < 2e-6);
}

/* The BHA inertia from collar geometry: rho I_p L. */
static void test_bha_from_geometry(void **state)
{
    (void)state;
    fw_string_data d = five_inch(2000.0);
    d.bha_inertia_kgm2 = 0.0;
    d.bha = (fw_tube){.od_m = 0.2032, .id_m = 0.0714, .density_kg_m3 = 7850.0, .length_m = 200.0};
    fw_string_props p;
    assert_int_equal(fw_tune_string(&d, &p, NULL), 0);
    const double expect = 7850.0 * PI * (pow(0.2032, 4) - pow(0.0714, 4)) / 32.0 * 200.0;
    assert_true(fabs(p.bha_inertia_kgm2 - expect) < 1e-9 * expect);
    /* 8" x 2.8" collars, 200 m: the 259 kg m^2 of the reference, within 1 % */
    assert_true(fabs(p.bha_inertia_kgm2 - 259.0) < 2.6);
}

static void test_rejects_bad_data(void **state)
{
    (void)state;
    fw_string_props p;
    enum fw_tune_param bad = FW_TUNE_PARAM_NONE;
    fw_string_data d = five_inch(1000.0);
    d.pipe.id_m = 0.2;
    assert_int_equal(fw_tune_string(&d, &p, &bad), -FW_EINVAL);
    assert_int_equal(bad, FW_TUNE_PARAM_PIPE_ID);
    d = five_inch(1000.0);
    d.pipe.shear_modulus_pa = NAN;
    assert_int_equal(fw_tune_string(&d, &p, &bad), -FW_EINVAL);
    assert_int_equal(bad, FW_TUNE_PARAM_PIPE_G);
    d = five_inch(-5.0);
    assert_int_equal(fw_tune_string(&d, &p, &bad), -FW_EINVAL);
    assert_int_equal(bad, FW_TUNE_PARAM_PIPE_LENGTH);
    d = five_inch(1000.0);
    d.bha_inertia_kgm2 = -1.0;
    assert_int_equal(fw_tune_string(&d, &p, &bad), -FW_EINVAL);
    assert_int_equal(bad, FW_TUNE_PARAM_BHA_INERTIA);
    d.bha_inertia_kgm2 = 0.0; /* then the collar geometry is needed */
    assert_int_equal(fw_tune_string(&d, &p, &bad), -FW_EINVAL);
    assert_int_equal(bad, FW_TUNE_PARAM_BHA_OD);
    assert_int_equal(fw_tune_string(NULL, &p, NULL), -FW_EFAULT);
    assert_int_equal(fw_tune_lumped(0.0, 400.0, &p), -FW_EINVAL);
    assert_int_equal(fw_tune_lumped(800.0, NAN, &p), -FW_EINVAL);
}

/* NORCE Simulator4nDOF gains (TopdriveController.cs). */
static void test_gains(void **state)
{
    (void)state;
    fw_string_props p = {.zeta_nms_per_rad = 296.5, .f1_hz = 0.19};
    fw_config c;
    assert_int_equal(fw_config_defaults(&c), 0);
    c.j_td_kgm2 = 2900.0;
    assert_int_equal(fw_tune_gains(FW_LAW_PI, &p, 0.0, &c), 0);
    assert_true(fabs(c.kp_nms_per_rad - 50.0 * 296.5) < 1e-9);
    assert_true(fabs(c.ki_nm_per_rad - 5.0 * 2900.0) < 1e-9);
    assert_int_equal(c.law, FW_LAW_PI);
    assert_int_equal(fw_tune_gains(FW_LAW_ZTORQUE, &p, 0.0, &c), 0);
    assert_true(fabs(c.kp_nms_per_rad - 50.0 * 296.5) < 1e-9);
    c.j_comp_kgm2 = 900.0;
    assert_int_equal(fw_tune_gains(FW_LAW_SOFTTORQUE, &p, 0.0, &c), 0);
    assert_true(fabs(c.kp_nms_per_rad - 4.0 * 296.5) < 1e-9);
    const double w = 2.0 * PI * 0.19;
    assert_true(fabs(c.ki_nm_per_rad - w * w * 2000.0) < 1e-9);
    /* an explicit tuning frequency wins over f_1 */
    assert_int_equal(fw_tune_gains(FW_LAW_SOFTTORQUE, &p, 0.2, &c), 0);
    assert_true(fabs(c.ki_nm_per_rad - pow(2.0 * PI * 0.2, 2) * 2000.0) < 1e-9);
    fw_state s;
    assert_int_equal(fw_init(&s, &c, NULL), 0);
    c.j_comp_kgm2 = 2900.0;
    assert_int_equal(fw_tune_gains(FW_LAW_SOFTTORQUE, &p, 0.0, &c), -FW_EINVAL);
    c.j_comp_kgm2 = 0.0;
    assert_int_equal(fw_tune_gains((enum fw_law)5, &p, 0.0, &c), -FW_EINVAL);
    assert_int_equal(fw_tune_gains(FW_LAW_PI, &p, -1.0, &c), -FW_EINVAL);
}

/* Aarsnes & Shor Well B as published (parameters_WellB.m, its four collar sections): closed
 * forms recomputed here. drive-fw's well-b preset is the emulator's Well B instead (below). */
static void test_well_b_published(void **state)
{
    (void)state;
    const double od = 0.146529, id = 0.123024, g = 61e9, rho = 7850.0;
    /* BHA: the script's collar table, I_p averaged over its sections, over
     * its 230 m (the script's own average carries an extra factor pi). */
    const double cl[] = {48.7, 114.8, 56.7, 38.88};
    const double cod[] = {0.150473, 0.187322, 0.209550, 0.247280};
    const double cid[] = {0.096207, 0.098912, 0.071438, 0.123391};
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < 4; i++) {
        num += cl[i] * fw_tune_polar_moment(cod[i], cid[i]);
        den += cl[i];
    }
    fw_string_data d = {
        .pipe = {.od_m = od, .id_m = id, .shear_modulus_pa = g, .density_kg_m3 = rho,
                 .length_m = 2500.0 - 230.0},
        .bha_inertia_kgm2 = rho * num / den * 230.0,
    };
    assert_true(fabs(d.bha_inertia_kgm2 - 270.5) < 0.05);
    fw_string_props p;
    assert_int_equal(fw_tune_string(&d, &p, NULL), 0);
    const double ip = PI / 32.0 * (pow(od, 4) - pow(id, 4));
    assert_true(fabs(p.zeta_nms_per_rad - ip * sqrt(g * rho)) < 1e-9);
    assert_true(fabs(p.zeta_nms_per_rad - 498.3) < 0.1);
    assert_true(fabs(p.wave_speed_m_s - 2787.6) < 0.1);
    assert_true(fabs(p.f1_hz - 0.1931) < 0.0001);
    fw_config c;
    assert_int_equal(fw_config_defaults(&c), 0);
    c.j_td_kgm2 = 2900.0;
    assert_int_equal(fw_tune_gains(FW_LAW_PI, &p, 0.0, &c), 0);
    assert_true(fabs(c.kp_nms_per_rad - 24912.8) < 0.1 && fabs(c.ki_nm_per_rad - 14500.0) < 1e-9);
    assert_int_equal(fw_tune_gains(FW_LAW_SOFTTORQUE, &p, 0.0, &c), 0);
    assert_true(fabs(c.kp_nms_per_rad - 1993.0) < 0.1 && fabs(c.ki_nm_per_rad - 4271.0) < 0.1);
}

/* drive-fw's --string well-b is the string the emulator's field-lumped / field-wave presets
 * build (config/wells.h): same pipe and material, and as lumped BHA what the plant has below
 * the pipe, rho I_p L of the collars plus the bit. */
static void test_well_b_is_the_plant(void **state)
{
    (void)state;
    static const char *const presets[] = {"field-wave", "field-lumped"};
    fw_string_data d;
    assert_int_equal(dfw_opts_string_data(DFW_STRING_WELL_B, &d), 0);
    for (size_t i = 0; i < 2; i++) {
        sim_config sc;
        assert_int_equal(preset_apply(presets[i], &sc), 0);
        const plant_params *p = &sc.plant;
        assert_true(d.pipe.od_m == p->pipe_od && d.pipe.id_m == p->pipe_id);
        assert_true(d.pipe.length_m == p->pipe_length);
        assert_true(d.pipe.shear_modulus_pa == p->g && d.pipe.density_kg_m3 == p->rho);
        assert_true(d.bha_inertia_kgm2 ==
                    p->rho * fw_tune_polar_moment(p->bha_od, p->bha_id) * p->bha_length + p->j_bit);
    }
    assert_true(fabs(d.bha_inertia_kgm2 - 317.6) < 0.05);
    /* the tuning drive-fw derives from it (docs/firmware.md), J_TD = plant.j_top */
    char *argv[] = {"drive-fw", "--iface", "vcan0", "--law", "softtorque", "--speed-rpm", "80",
                    "--string", "well-b", NULL};
    dfw_opts o;
    assert_int_equal(dfw_opts_parse(&o, 9, argv, stdout, stderr), DFW_PARSE_OK);
    fw_config c;
    fw_string_props p;
    assert_int_equal(dfw_opts_config(&o, 0.01, &c, &p, stderr), 0);
    assert_true(c.j_td_kgm2 == 2900.0);
    assert_true(fabs(p.zeta_nms_per_rad - 497.9) < 0.05);
    assert_true(fabs(p.f1_hz - 0.1832) < 0.00005);
    assert_true(fabs(c.kp_nms_per_rad - 1991.4) < 0.05 && fabs(c.ki_nm_per_rad - 3842.9) < 0.05);
    argv[4] = "pi";
    assert_int_equal(dfw_opts_parse(&o, 9, argv, stdout, stderr), DFW_PARSE_OK);
    assert_int_equal(dfw_opts_config(&o, 0.01, &c, &p, stderr), 0);
    assert_true(fabs(c.kp_nms_per_rad - 24892.8) < 0.05 && c.ki_nm_per_rad == 5.0 * 2900.0);
    assert_int_equal(dfw_opts_string_data(DFW_STRING_FIELD_2DOF, &d), -EINVAL);
}

/* --string field-2dof is the emulator's field-2dof preset: k, the BHA and the table inertia. */
static void test_field_2dof_is_the_plant(void **state)
{
    (void)state;
    sim_config sc;
    assert_int_equal(preset_apply("field-2dof", &sc), 0);
    char *argv[] = {"drive-fw", "--iface", "vcan0", "--law", "pi", "--speed-rpm", "60", "--string",
                    "field-2dof", NULL};
    dfw_opts o;
    assert_int_equal(dfw_opts_parse(&o, 9, argv, stdout, stderr), DFW_PARSE_OK);
    fw_config c;
    fw_string_props p, q;
    assert_int_equal(dfw_opts_config(&o, 0.01, &c, &p, stderr), 0);
    assert_int_equal(fw_tune_lumped(sc.plant.k, sc.plant.j_bit, &q), 0);
    assert_true(p.f1_hz == q.f1_hz && p.zeta_nms_per_rad == q.zeta_nms_per_rad);
    assert_true(p.bha_inertia_kgm2 == sc.plant.j_bit && c.j_td_kgm2 == sc.plant.j_top);
}

/* Lumped 2-DOF: f_1 = sqrt(k/J_b) / 2 pi; zeta_eq = sqrt(k J_b). */
static void test_lumped(void **state)
{
    (void)state;
    fw_string_props p;
    assert_int_equal(fw_tune_lumped(861.5336, 471.9698, &p), 0);
    assert_true(fabs(p.f1_hz - 0.2150) < 0.0005);
    assert_true(fabs(p.zeta_nms_per_rad - sqrt(861.5336 * 471.9698)) < 1e-9);
    /* the field 2-DOF with J_r = 2122 kg m^2 as the top drive */
    fw_config c;
    assert_int_equal(fw_config_defaults(&c), 0);
    c.j_td_kgm2 = 2122.0;
    assert_int_equal(fw_tune_gains(FW_LAW_PI, &p, 0.0, &c), 0);
    assert_true(fabs(c.kp_nms_per_rad - 31883.3) < 0.1 && fabs(c.ki_nm_per_rad - 10610.0) < 1e-9);
    assert_int_equal(fw_tune_gains(FW_LAW_SOFTTORQUE, &p, 0.0, &c), 0);
    assert_true(fabs(c.kp_nms_per_rad - 2550.7) < 0.1 && fabs(c.ki_nm_per_rad - 3873.5) < 0.1);
    /* for a uniform pipe, sqrt(k J_pipe) is its zeta */
    const fw_string_data d = five_inch(1500.0);
    fw_string_props q;
    assert_int_equal(fw_tune_string(&d, &q, NULL), 0);
    const double k = d.pipe.shear_modulus_pa * q.polar_moment_m4 / d.pipe.length_m;
    assert_true(fabs(sqrt(k * q.pipe_inertia_kgm2) - q.zeta_nms_per_rad) < 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_five_inch_pipe),
        cmocka_unit_test(test_first_torsional_frequency),
        cmocka_unit_test(test_beta_edges),
        cmocka_unit_test(test_bha_from_geometry),
        cmocka_unit_test(test_rejects_bad_data),
        cmocka_unit_test(test_gains),
        cmocka_unit_test(test_well_b_published),
        cmocka_unit_test(test_well_b_is_the_plant),
        cmocka_unit_test(test_field_2dof_is_the_plant),
        cmocka_unit_test(test_lumped),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
