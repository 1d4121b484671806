/* test_control.c - drillhil run --control (run/control.h): requests over a socketpair, applied between
 * periods of a real loop, answered; sets checked by the configuration's rules; counted faults. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "config/hil.h"
#include "config/preset.h"
#include "dbc/dbc.h"
#include "run/control.h"
#include "sim/loop.h"

#define SSI_CAP 256u

typedef struct {
    sim_config sc;
    hil_config hc;
    config cfg;
    dbc_db db;
    plant *p;
    struct {
        ssi meter;
        double ring[SSI_CAP], top[SSI_CAP];
        size_t qmax[SSI_CAP], qmin[SSI_CAP];
    } w; /* the loop's SSI window */
    loop l;
    bus_fault faults; /* where the channel's silences, drops and corruptions go */
    control_chan c;
    int peer; /* the client's end of the socketpair */
} fixture;

static int setup(void **state)
{
    fixture *fx = calloc(1, sizeof *fx);
    assert_non_null(fx);
    assert_int_equal(preset_apply("field-2dof", &fx->sc), 0);
    hil_config_default(&fx->hc);
    config_init(&fx->cfg);
    assert_int_equal(sim_config_register(&fx->cfg, &fx->sc), 0);
    assert_int_equal(hil_config_register(&fx->cfg, &fx->hc), 0);
    assert_int_equal(dbc_load_file(&fx->db, "dbc/drillstring.dbc", NULL), 0);
    assert_int_equal(plant_create(&fx->sc.plant, fx->sc.dt_s, &fx->p, NULL), 0);
    assert_int_equal(ssi_init(&fx->w.meter, 1.0, 0.01, fx->w.ring, fx->w.top, fx->w.qmax, fx->w.qmin, SSI_CAP), 0);
    const loop_config lc = {.steps_per_period = 10,
                            .dt_s = fx->sc.dt_s,
                            .cmd_timeout_periods = 1000,
                            .wob_n = 100e3,
                            .friction_scale = 1.0,
                            .stuck_speed_rad_s = fx->sc.stuck_speed_rad_s,
                            .speed_loop = fx->sc.drive};
    assert_int_equal(loop_init(&fx->l, &lc, fx->p, &fx->w.meter), 0);
    int sv[2];
    assert_int_equal(socketpair(AF_UNIX, SOCK_DGRAM, 0, sv), 0);
    fx->peer = sv[0];
    char spec[16], msg[256];
    snprintf(spec, sizeof spec, "%d", sv[1]);
    const dbc_message *fb = dbc_message_by_name(&fx->db, "TD_FB");
    const bf_config fc = bf_config_of(fb->id, 0.01, 1);
    assert_int_equal(bf_init(&fx->faults, &fc), 0);
    const control_target to = {&fx->db, &fx->cfg, fx->sc.plant.model, &fx->l, fx->p, &fx->faults};
    assert_int_equal(control_open(&fx->c, spec, &to, msg, sizeof msg), 0);
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture *fx = *state;
    control_close(&fx->c);
    close(fx->peer);
    plant_free(fx->p);
    dbc_free(&fx->db);
    free(fx);
    return 0;
}

/* Sends line, polls once, returns the answer ("" when none came). */
static const char *ask(fixture *fx, const char *line)
{
    static char answer[512];
    assert_int_equal(send(fx->peer, line, strlen(line), 0), (ssize_t)strlen(line));
    control_poll(&fx->c);
    const ssize_t n = recv(fx->peer, answer, sizeof answer - 1, MSG_DONTWAIT);
    answer[n > 0 ? n : 0] = '\0';
    return answer;
}

static void periods(fixture *fx, int n)
{
    for (int i = 0; i < n; i++) {
        control_poll(&fx->c);
        (void)loop_period(&fx->l);
    }
}

static void test_sets_by_the_configuration_rules(void **state)
{
    fixture *fx = *state;
    assert_string_equal(ask(fx, "time"), "ok t=0");
    assert_string_equal(ask(fx, "set plant.mu_static 0.9"), "ok t=0");
    double v;
    assert_int_equal(plant_get_param(fx->p, PLANT_PARAM_MU_STATIC, &v), 0);
    assert_true(v == 0.9);
    assert_non_null(strstr(ask(fx, "set plant.k 10"), "error plant.k cannot change during a run on twodof"));
    assert_non_null(strstr(ask(fx, "set plant.nope 1"), "error plant.nope: unknown key"));
    assert_non_null(strstr(ask(fx, "set bit.wob -5"), "error bit.wob:"));
    assert_non_null(strstr(ask(fx, "set bit.wob"), "error unknown request"));
    assert_non_null(strstr(ask(fx, "jump"), "error unknown request 'jump'"));
    assert_int_equal(fx->c.refused, 5);
    assert_string_equal(ask(fx, "set bit.wob 150000"), "ok t=0");
    const loop_report *r = loop_period(&fx->l);
    assert_true(r->wob_n == 150000.0);
}

static void test_at_holds_a_request_until_its_time(void **state)
{
    fixture *fx = *state;
    assert_string_equal(ask(fx, "set bit.friction_scale 1.5 at=0.05"), ""); /* held: no answer yet */
    periods(fx, 4);
    assert_true(loop_last_report(&fx->l)->friction_scale == 1.0);
    char answer[64] = "";
    control_poll(&fx->c); /* t = 0.04 */
    assert_int_equal(recv(fx->peer, answer, sizeof answer, MSG_DONTWAIT), -1);
    (void)loop_period(&fx->l);
    control_poll(&fx->c); /* t = 0.05: applied before the period that starts there */
    const ssize_t n = recv(fx->peer, answer, sizeof answer - 1, MSG_DONTWAIT);
    answer[n > 0 ? n : 0] = '\0';
    assert_string_equal(answer, "ok t=0.05");
    assert_true(loop_period(&fx->l)->friction_scale == 1.5);
    assert_non_null(strstr(ask(fx, "set bit.wob 1 at=x"), "error at=x"));
}

static void test_counted_faults_and_silence(void **state)
{
    fixture *fx = *state;
    const dbc_message *fb = dbc_message_by_name(&fx->db, "TD_FB");
    const dbc_message *bit = dbc_message_by_name(&fx->db, "BIT_STATE");
    assert_string_equal(ask(fx, "drop TD_FB 2"), "ok t=0");
    assert_string_equal(ask(fx, "corrupt BIT_STATE 1"), "ok t=0");
    assert_non_null(strstr(ask(fx, "drop NOPE 2"), "no message NOPE"));
    assert_non_null(strstr(ask(fx, "drop TD_FB 0"), "error usage"));
    /* the bus fault module carries them out, as the bus driver hands it a period's frames */
    const loop_report *r = loop_period(&fx->l);
    can_msg f[2] = {{.id = fb->id, .len = 8}, {.id = bit->id, .len = 8}};
    f[1].data[0] = 0x5A;
    assert_int_equal(bf_outgoing(&fx->faults, r->t_s, f, 2), 1); /* TD_FB dropped, BIT_STATE corrupted */
    assert_int_equal(fx->faults.out[0].id, bit->id);
    assert_int_equal(fx->faults.out[0].data[0], 0xA5);
    can_msg g[2] = {{.id = fb->id, .len = 8}, {.id = bit->id, .len = 8}};
    assert_int_equal(bf_outgoing(&fx->faults, r->t_s, g, 2), 1); /* the second and last drop */
    assert_int_equal(fx->faults.out[0].data[0], 0x00);
    can_msg h[1] = {{.id = fb->id, .len = 8}};
    assert_int_equal(bf_outgoing(&fx->faults, r->t_s, h, 1), 1);
    assert_string_equal(ask(fx, "silence 0.02"), "ok t=0.01");
    r = loop_period(&fx->l); /* 0.02: silent */
    assert_int_equal(bf_outgoing(&fx->faults, r->t_s, h, 1), 0);
    r = loop_period(&fx->l); /* 0.03: the end of the silence */
    assert_int_equal(bf_outgoing(&fx->faults, r->t_s, h, 1), 1);
    assert_true(fx->db.n_messages >= BF_MAX_COUNTED);
    for (int k = 0; k < (int)BF_MAX_COUNTED; k++) { /* as many as the module counts, then no more */
        char req[64];
        snprintf(req, sizeof req, "corrupt %s %d", fx->db.messages[k].name, 5);
        assert_string_equal(ask(fx, req), "ok t=0.03");
    }
    char last[64];
    snprintf(last, sizeof last, "drop %s 1", fx->db.messages[0].name); /* the same message, the other kind */
    assert_non_null(strstr(ask(fx, last), "error more than 8 counted faults in force"));
    assert_non_null(strstr(ask(fx, "silence -1"), "error silence -1"));
}

static void test_open_refusals(void **state)
{
    (void)state;
    control_chan c;
    char msg[256];
    const control_target none = {.model = PLANT_TWODOF};
    assert_int_equal(control_open(&c, "987654", &none, msg, sizeof msg), -EINVAL);
    assert_non_null(strstr(msg, "not an open datagram socket"));
    assert_int_equal(control_open(&c, "", &none, msg, sizeof msg), -EINVAL);
    assert_int_equal(control_open(&c, NULL, &none, msg, sizeof msg), 0);
    control_poll(&c); /* no channel: nothing */
    control_close(&c);
    char path[64];
    snprintf(path, sizeof path, "/tmp/test_control_%d.sock", (int)getpid());
    assert_int_equal(control_open(&c, path, &none, msg, sizeof msg), 0);
    control_chan again;
    assert_int_equal(control_open(&again, path, &none, msg, sizeof msg), -EADDRINUSE);
    control_close(&c);
    assert_int_equal(access(path, F_OK), -1); /* removed at close */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_sets_by_the_configuration_rules, setup, teardown),
        cmocka_unit_test_setup_teardown(test_at_holds_a_request_until_its_time, setup, teardown),
        cmocka_unit_test_setup_teardown(test_counted_faults_and_silence, setup, teardown),
        cmocka_unit_test(test_open_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
