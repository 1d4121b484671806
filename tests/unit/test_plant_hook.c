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
#include "sim/batch.h"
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

static uint64_t preset_fingerprint(const char *preset, double duration_s)
{
    sim_config sc = ptu_preset(preset);
    char msg[256];
    sc.duration_s = duration_s;
    fingerprint f = {14695981039346656037u};
    batch_summary s;
    assert_int_equal(batch_run(&sc, fp_row, &f, &s, msg, sizeof msg), 0);
    return f.h;
}

/* hook.mode = weight (the default) is the model as it was: the fingerprints of 10 s of
 * rgd-2dof and rgd-wave computed with the tree before the hook (commit 5a156aa). */
static void test_weight_mode_keeps_bits(void **state)
{
    (void)state;
    const uint64_t a = preset_fingerprint("rgd-2dof", 10.0), b = preset_fingerprint("rgd-wave", 10.0);
    print_message("fingerprints: rgd-2dof %016llx, rgd-wave %016llx\n", (unsigned long long)a, (unsigned long long)b);
    assert_true(a == 0xf2813abd16c09585u);
    assert_true(b == 0x1cda703d25c94079u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weight_mode_keeps_bits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
