/* test_config_limits.c - what a run may ask of a period (steps, cells, work), the stop flag inside a
 * long period, and INI lines longer than libinih's buffer. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config/config.h"
#include "config/hil.h"
#include "config/preset.h"
#include "run/rig.h"
#include "run/scenario.h"

static char msg[512];
static sim_config sc;
static hil_config hc;
static config cfg; /* the keys of both, as drillhil run registers them */

static int setup(void **state)
{
    (void)state;
    hil_config_default(&hc);
    config_init(&cfg);
    assert_int_equal(preset_apply("field-2dof", &sc), 0);
    assert_int_equal(sim_config_register(&cfg, &sc), 0);
    return hil_config_register(&cfg, &hc);
}

/* Finding 5: sim.dt = 1e-12 made round(0.01 / 1e-12) = 1e10 steps, cast to unsigned (UB). */
static void test_steps_per_period_bounded(void **state)
{
    (void)state;
    loop_config lc;
    sc.dt_s = 1e-12;
    assert_int_equal(hil_loop_config(&hc, &sc, 0.01, &lc, msg, sizeof msg), -ERANGE);
    assert_non_null(strstr(msg, "at most 100000 steps per period"));
    assert_non_null(strstr(msg, "sim.dt"));
    sc.dt_s = 1e-7; /* exactly the limit */
    assert_int_equal(hil_loop_config(&hc, &sc, 0.01, &lc, msg, sizeof msg), 0);
    assert_int_equal(lc.steps_per_period, HIL_MAX_STEPS_PER_PERIOD);
}

static void test_work_per_period_bounded(void **state)
{
    (void)state;
    assert_int_equal(hil_check_work(1000, 1e5, msg, sizeof msg), 0);
    assert_int_equal(hil_check_work(1000, 2e5, msg, sizeof msg), -ERANGE);
    assert_non_null(strstr(msg, "at most 1e+08"));
    assert_non_null(strstr(msg, "plant.n_cells"));
}

static void test_cells_bounded(void **state)
{
    (void)state;
    assert_int_equal(config_set_arg(&cfg, "plant.n_cells=10000000", msg, sizeof msg), -ERANGE);
    assert_non_null(strstr(msg, "[2, 100000]"));
    assert_int_equal(config_set_arg(&cfg, "plant.n_cells=100000", msg, sizeof msg), 0);
}

static void test_rig_refuses_costly_plant(void **state)
{
    (void)state;
    rig r;
    assert_int_equal(preset_apply("field-lumped", &sc), 0);
    sc.plant.n_segments = 100000;
    sc.dt_s = 5e-6; /* 2000 steps x 100000 nodes */
    assert_int_equal(rig_open(&r, &sc, &hc, "dbc/drillstring.dbc", msg, sizeof msg), -ERANGE);
    assert_non_null(strstr(msg, "cell updates"));
    rig_close(&r);
}

/* A stop request ends a period after the plant step under way, not after all of them. */
static void test_stop_flag_inside_period(void **state)
{
    (void)state;
    static volatile sig_atomic_t stop;
    rig r;
    assert_int_equal(rig_open(&r, &sc, &hc, "dbc/drillstring.dbc", msg, sizeof msg), 0);
    loop_set_stop_flag(&r.lp, &stop);
    const double full = loop_period(&r.lp)->t_s;
    assert_true(full > 1.5 * sc.dt_s); /* a period of several steps */
    stop = 1;
    const double cut = loop_period(&r.lp)->t_s - full;
    assert_true(cut > 0.5 * sc.dt_s && cut < 1.5 * sc.dt_s);
    rig_close(&r);
}

static void test_period_cost_measured(void **state)
{
    (void)state;
    rig r;
    assert_int_equal(rig_open(&r, &sc, &hc, "dbc/drillstring.dbc", msg, sizeof msg), 0);
    const double t0 = loop_last_report(&r.lp)->t_s;
    assert_true(rig_period_cost_ns(&r, &sc) > 0);
    assert_true(loop_last_report(&r.lp)->t_s == t0); /* the rig's plant is not touched */
    rig_close(&r);
}

/* The bus faults' messages follow the rig's protocol: the DBC's TD_FB and BIT_STATE, then a CiA 402
 * node's TPDO1, heartbeat and RPDOs. */
static void test_rig_fault_messages(void **state)
{
    (void)state;
    rig r;
    assert_int_equal(preset_apply("seed-lab", &sc), 0);
    assert_int_equal(rig_open(&r, &sc, &hc, "dbc/drillstring.dbc", msg, sizeof msg), 0);
    bf_config c = rig_fault_config(&r, 7);
    assert_int_equal(c.fb_id, 0x181);
    assert_int_equal(c.mute_id, 0x201);
    assert_int_equal(c.rx_loss_id[0], UINT32_MAX);
    assert_true(c.period_s == r.map.period_s && c.seed == 7);
    assert_int_equal(rig_use_cia402(&r, &sc, &hc, 5, true, msg, sizeof msg), 0);
    c = rig_fault_config(&r, 7);
    assert_int_equal(c.fb_id, 0x185);
    assert_int_equal(c.mute_id, 0x705);
    const uint32_t rpdo[] = {0x205, 0x305, 0x405, 0x505};
    for (size_t i = 0; i < BF_RX_LOSS_IDS; i++) {
        assert_int_equal(c.rx_loss_id[i], rpdo[i]);
    }
    rig_close(&r);
}

/* A file holding text; its path in path (mkstemp under TMPDIR or /tmp). */
static void write_file(char *path, size_t len, const char *text)
{
    const char *dir = getenv("TMPDIR");
    snprintf(path, len, "%s/cfglimXXXXXX", dir != NULL ? dir : "/tmp");
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* "# " + 197 x: 199 characters, libinih's limit; with a tail, the tail used to be a setting. */
static void comment_line(char *buf, size_t len, const char *tail)
{
    char xs[198];
    memset(xs, 'x', sizeof xs - 1);
    xs[sizeof xs - 1] = '\0';
    snprintf(buf, len, "[sim]\n# %s%s\nduration = 24\n", xs, tail);
}

/* Finding 6: the tail of an over-long comment was applied as sim.duration = 0.5. */
static void test_ini_long_line_refused(void **state)
{
    (void)state;
    char text[400], path[256];
    comment_line(text, sizeof text, "duration = 0.5");
    write_file(path, sizeof path, text);
    assert_int_equal(config_load_file(&cfg, path, msg, sizeof msg), -EINVAL);
    assert_non_null(strstr(msg, ":2: line longer than 199 characters"));
    unlink(path);
    comment_line(text, sizeof text, "");
    write_file(path, sizeof path, text);
    assert_int_equal(config_load_file(&cfg, path, msg, sizeof msg), 0);
    assert_true(sc.duration_s == 24.0);
    unlink(path);
}

static void test_scenario_long_line_refused(void **state)
{
    (void)state;
    static scenario s;
    scn_diag d;
    char text[400], path[256];
    comment_line(text, sizeof text, "duration = 0.5");
    write_file(path, sizeof path, text);
    assert_int_equal(scn_load(&s, path, &d), -EINVAL);
    assert_int_equal(d.line, 2);
    assert_non_null(strstr(scn_diag_format(&d, msg, sizeof msg), "line longer than 199 characters"));
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_steps_per_period_bounded, setup),
        cmocka_unit_test_setup(test_work_per_period_bounded, setup),
        cmocka_unit_test_setup(test_cells_bounded, setup),
        cmocka_unit_test_setup(test_rig_refuses_costly_plant, setup),
        cmocka_unit_test_setup(test_stop_flag_inside_period, setup),
        cmocka_unit_test_setup(test_period_cost_measured, setup),
        cmocka_unit_test_setup(test_rig_fault_messages, setup),
        cmocka_unit_test_setup(test_ini_long_line_refused, setup),
        cmocka_unit_test_setup(test_scenario_long_line_refused, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
