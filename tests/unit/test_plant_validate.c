/* test_plant_validate.c - the model table, the structured refusals of plant_validate /
 * plant_create (which parameter, why, the message), the key and origin the configuration
 * shows for them, and the described state vector of the ODE models. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <string.h>

#include "config/config.h"
#include "config/preset.h"
#include "plant/plant.h"
#include "plant/plant_impl.h"   /* white box: the state descriptor */
#include "tests/unit/helpers/plant_test_util.h"

/* cfg with the keys of sc registered. */
static void register_keys(config *cfg, sim_config *sc)
{
    config_init(cfg);
    assert_int_equal(sim_config_register(cfg, sc), 0);
}

/* Every model is found by its name, in enum order, as plant.model's choices list them. */
static void test_model_table(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("seed-lab");
    config cfg;
    register_keys(&cfg, &sc);
    const config_key *key = config_find(&cfg, "plant.model");
    assert_non_null(key);
    for (int i = 0; i < PLANT_MODEL_COUNT; i++) {
        plant_model m = PLANT_MODEL_COUNT;
        const char *name = plant_model_name((plant_model)i);
        assert_int_equal(plant_model_find(name, &m), 0);
        assert_int_equal(m, i);
        assert_non_null(plant_model_desc_get(m));
        assert_string_equal(key->choices[i], name);
    }
    assert_null(key->choices[PLANT_MODEL_COUNT]);
    plant_model m = PLANT_TWODOF;
    assert_int_equal(plant_model_find("axial", &m), -ENOENT);
    assert_int_equal(plant_model_find(NULL, &m), -ENOENT);
    assert_int_equal(m, PLANT_TWODOF);
    assert_null(plant_model_desc_get(PLANT_MODEL_COUNT));
    assert_string_equal(plant_model_name(PLANT_MODEL_COUNT), "?");
}

/* Each parameter's key is a configuration key. */
static void test_param_keys(void **state)
{
    (void)state;
    sim_config sc = ptu_preset("seed-lab");
    config cfg;
    register_keys(&cfg, &sc);
    for (int i = PLANT_PARAM_NONE + 1; i < PLANT_PARAM_COUNT; i++) {
        assert_non_null(config_find(&cfg, plant_param_key((plant_param)i)));
    }
    assert_string_equal(plant_param_key(PLANT_PARAM_NONE), "");
    assert_string_equal(plant_param_key(PLANT_PARAM_COUNT), "");
    assert_string_equal(plant_param_key(PLANT_PARAM_J_TOP), "plant.j_top");
    assert_string_equal(plant_param_key(PLANT_PARAM_DT), "sim.dt");
}

typedef struct refusal {
    const char *preset;
    size_t offset;          /* of the plant_params field set to value */
    int is_int;
    double value;
    double dt_s;            /* 0: the preset's */
    int rc;
    plant_param param, other;
    plant_reason reason;
    const char *msg;        /* the whole message */
} refusal;

#define DBL_AT(f) offsetof(plant_params, f), 0
#define INT_AT(f) offsetof(plant_params, f), 1
#define NO_FIELD SIZE_MAX, 0

static const refusal refusals[] = {
    {"field-2dof", DBL_AT(j_top), -1.0, 0, -EINVAL, PLANT_PARAM_J_TOP, PLANT_PARAM_NONE,
     PLANT_REASON_NOT_POSITIVE, "plant.j_top must be > 0 (got -1)"},
    {"field-2dof", DBL_AT(c_top), -2.0, 0, -EINVAL, PLANT_PARAM_C_TOP, PLANT_PARAM_NONE,
     PLANT_REASON_NEGATIVE, "plant.c_top must be >= 0 (got -2)"},
    {"field-lumped", DBL_AT(c_bit), -2.0, 0, -EINVAL, PLANT_PARAM_C_BIT, PLANT_PARAM_NONE,
     PLANT_REASON_NEGATIVE, "plant.c_bit must be >= 0 (got -2)"},
    {"field-2dof", DBL_AT(k), 0.0, 0, -EINVAL, PLANT_PARAM_K, PLANT_PARAM_NONE,
     PLANT_REASON_NOT_POSITIVE, "plant.k must be > 0 (got 0)"},
    {"seed-lab", DBL_AT(c), -1e-3, 0, -EINVAL, PLANT_PARAM_C, PLANT_PARAM_NONE,
     PLANT_REASON_NEGATIVE, "plant.c must be >= 0 (got -0.001)"},
    {"seed-lab", DBL_AT(t_coulomb_top), -0.5, 0, -EINVAL, PLANT_PARAM_T_COULOMB_TOP,
     PLANT_PARAM_NONE, PLANT_REASON_NEGATIVE, "plant.t_coulomb_top must be >= 0 (got -0.5)"},
    {"seed-lab", DBL_AT(t_coulomb_bit), -0.5, 0, -EINVAL, PLANT_PARAM_T_COULOMB_BIT,
     PLANT_PARAM_NONE, PLANT_REASON_NEGATIVE, "plant.t_coulomb_bit must be >= 0 (got -0.5)"},
    {"field-lumped", DBL_AT(j_bit), -1.0, 0, -EINVAL, PLANT_PARAM_J_BIT, PLANT_PARAM_NONE,
     PLANT_REASON_NEGATIVE, "plant.j_bit must be >= 0 (got -1)"},
    {"field-wave", DBL_AT(j_bit), 0.0, 0, -EINVAL, PLANT_PARAM_J_BIT, PLANT_PARAM_NONE,
     PLANT_REASON_NOT_POSITIVE_FOR, "plant.j_bit must be > 0 for the wave model (got 0)"},
    {"field-2dof", DBL_AT(mu_static), 0.1, 0, -EINVAL, PLANT_PARAM_MU_STATIC,
     PLANT_PARAM_MU_COULOMB, PLANT_REASON_BELOW_OTHER,
     "plant.mu_static (0.1) must be >= plant.mu_coulomb (0.5)"},
    {"field-wave", DBL_AT(v_f), 0.0, 0, -EINVAL, PLANT_PARAM_V_F, PLANT_PARAM_NONE,
     PLANT_REASON_NOT_POSITIVE, "plant.v_f must be > 0 (got 0)"},
    {"field-lumped", DBL_AT(gamma), -1.0, 0, -EINVAL, PLANT_PARAM_GAMMA, PLANT_PARAM_NONE,
     PLANT_REASON_NEGATIVE, "plant.gamma must be >= 0 (got -1)"},
    {"field-wave", DBL_AT(rho), 0.0, 0, -EINVAL, PLANT_PARAM_RHO, PLANT_PARAM_NONE,
     PLANT_REASON_NOT_POSITIVE, "plant.rho must be > 0 (got 0)"},
    {"field-lumped", DBL_AT(damping), -1.0, 0, -EINVAL, PLANT_PARAM_DAMPING, PLANT_PARAM_NONE,
     PLANT_REASON_NEGATIVE, "plant.damping must be >= 0 (got -1)"},
    {"field-wave", DBL_AT(pipe_od), 3.0, 0, -EINVAL, PLANT_PARAM_PIPE_OD, PLANT_PARAM_NONE,
     PLANT_REASON_OUTSIDE, "plant.pipe_od must be in (0, 2) m (got 3)"},
    {"field-lumped", DBL_AT(bha_id), 0.3, 0, -EINVAL, PLANT_PARAM_BHA_ID, PLANT_PARAM_BHA_OD,
     PLANT_REASON_NOT_BELOW_OTHER, "plant.bha_id must be >= 0 and < plant.bha_od (got 0.3)"},
    {"field-wave", DBL_AT(pipe_length), 0.0, 0, -EINVAL, PLANT_PARAM_PIPE_LENGTH,
     PLANT_PARAM_NONE, PLANT_REASON_NOT_POSITIVE, "plant.pipe_length must be > 0 (got 0)"},
    {"field-lumped", DBL_AT(bha_length), -1.0, 0, -EINVAL, PLANT_PARAM_BHA_LENGTH,
     PLANT_PARAM_NONE, PLANT_REASON_NEGATIVE, "plant.bha_length must be >= 0 (got -1)"},
    {"field-lumped", INT_AT(n_segments), 1.0, 0, -EINVAL, PLANT_PARAM_N_SEGMENTS,
     PLANT_PARAM_NONE, PLANT_REASON_TOO_FEW, "plant.n_segments must be >= 2 (got 1)"},
    {"field-wave", INT_AT(n_cells), 1.0, 0, -EINVAL, PLANT_PARAM_N_CELLS, PLANT_PARAM_NONE,
     PLANT_REASON_TOO_FEW, "plant.n_cells must be >= 2 (got 1)"},
    {"field-wave", INT_AT(n_cells), 1e7, 10.0, -ERANGE, PLANT_PARAM_N_CELLS, PLANT_PARAM_DT,
     PLANT_REASON_TOO_MANY_CELLS,
     "plant.n_cells=10000000 and sim.dt=10 need too many cells or steps"},
    {"field-2dof", INT_AT(model), (double)PLANT_MODEL_COUNT, 0, -EINVAL, PLANT_PARAM_MODEL,
     PLANT_PARAM_NONE, PLANT_REASON_UNKNOWN, "plant.model: unknown model 6"},
    {"field-2dof", INT_AT(integrator), 7.0, 0, -EINVAL, PLANT_PARAM_INTEGRATOR, PLANT_PARAM_NONE,
     PLANT_REASON_UNKNOWN, "sim.integrator: unknown integrator"},
    {"field-2dof", NO_FIELD, 0.0, -1.0, -EINVAL, PLANT_PARAM_DT, PLANT_PARAM_NONE,
     PLANT_REASON_NOT_POSITIVE, "sim.dt must be > 0 (got -1)"},
    {"rgd-2dof", DBL_AT(rgd_step_epsilon), 1e-300, 0, -EINVAL, PLANT_PARAM_RGD_STEP_EPSILON, PLANT_PARAM_NONE,
     PLANT_REASON_ZERO_OR_AT_LEAST, "rgd.step_epsilon must be 0 or >= 100000 (got 1e-300)"},
    {"seed-lab", NO_FIELD, 0.0, 10.0, -ERANGE, PLANT_PARAM_DT, PLANT_PARAM_NONE,
     PLANT_REASON_DT_UNSTABLE, "sim.dt=10 s is too large for rk4 on seed2dof: highest natural"
                               " frequency about 1.561 rad/s, stable up to 1.812 s"},
};

static void apply(plant_params *q, const refusal *r)
{
    if (r->offset == SIZE_MAX) {
        return;
    }
    char *field = (char *)q + r->offset;
    if (r->is_int) {
        const int v = (int)r->value;
        memcpy(field, &v, sizeof v);
    } else {
        memcpy(field, &r->value, sizeof r->value);
    }
}

/* One refusal per check: the right parameter, reason, code and message from both entries. */
static void test_refusals(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof refusals / sizeof refusals[0]; i++) {
        const refusal *r = &refusals[i];
        sim_config sc = ptu_preset(r->preset);
        const double dt = r->dt_s != 0.0 ? r->dt_s : sc.dt_s;
        plant_diag d;
        char msg[256];
        plant *p = NULL;
        assert_int_equal(plant_validate(&sc.plant, r->dt_s != 0.0 ? sc.dt_s : dt, &d), 0);
        apply(&sc.plant, r);
        assert_int_equal(plant_validate(&sc.plant, dt, &d), r->rc);
        assert_int_equal(d.param, r->param);
        assert_int_equal(d.other, r->other);
        assert_int_equal(d.reason, r->reason);
        plant_diag_format(&d, msg, sizeof msg);
        assert_string_equal(msg, r->msg);
        memset(&d, 0, sizeof d);
        assert_int_equal(plant_create(&sc.plant, dt, &p, &d), r->rc);
        assert_null(p);
        assert_int_equal(d.param, r->param);
        assert_int_equal(plant_validate(&sc.plant, dt, NULL), r->rc);
    }
    plant_diag d;
    char msg[64];
    assert_int_equal(plant_validate(NULL, 1e-3, &d), -EINVAL);
    assert_int_equal(d.param, PLANT_PARAM_NONE);
    plant_diag_format(&d, msg, sizeof msg);
    assert_string_equal(msg, "no parameters");
}

/* The configuration names where the refused key was set, or the key it was checked against. */
static void test_origin(void **state)
{
    (void)state;
    static const struct {
        const char *set;
        const char *want;
    } cases[] = {
        {"plant.mu_static=0.1", "--set plant.mu_static=0.1: plant.mu_static (0.1) must be >="},
        {"plant.mu_coulomb=0.9", "--set plant.mu_coulomb=0.9: plant.mu_static (0.8) must be >="},
        {"sim.dt=5", "--set sim.dt=5: sim.dt=5 s is too large for rk4 on twodof"},
        {"plant.c_top=1e9", "--set plant.c_top=1e9: sim.dt=0.001 s is too large"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sim_config sc = ptu_preset("field-2dof");
        config cfg;
        char msg[256];
        register_keys(&cfg, &sc);
        assert_int_equal(config_set_arg(&cfg, cases[i].set, msg, sizeof msg), 0);
        assert_true(sim_config_check(&cfg, &sc, msg, sizeof msg) < 0);
        if (i < 3) {
            assert_non_null(strstr(msg, cases[i].want));
        } else {   /* a damping rate past the bound: the dt's origin is unset, no origin shown */
            assert_null(strstr(msg, "--set"));
            assert_non_null(strstr(msg, "sim.dt=0.001 s is too large"));
        }
    }
}

/* The ODE models' state is what their descriptor says: the energy counters, the bit speed and
 * the top speed sit at the described indices, and the counters close the energy balance. */
static void test_described_state(void **state)
{
    (void)state;
    static const char *const names[] = {"seed-lab", "field-2dof", "field-lumped"};
    static const int sticks[] = {0, 1, 1};
    static const double balance[] = {1e-2, 1e-9, 1e-9};   /* seed: Coulomb chatter at h = 10 ms */
    for (size_t m = 0; m < 3; m++) {
        sim_config sc = ptu_preset(names[m]);
        plant *p;
        assert_int_equal(plant_create(&sc.plant, sc.dt_s, &p, NULL), 0);
        const plant_ode *o = plant_ode_of(p);
        const plant_state_desc *sd = &o->sd;
        assert_int_equal(sd->n, 2 * sd->n_pos + 2);
        assert_int_equal(sd->i_bit_speed, 2 * sd->n_pos - 1);
        assert_int_equal(o->j_catch > 0.0, sticks[m]);
        assert_int_equal(p->desc->bit->sticks, sticks[m]);
        plant_input u = PLANT_INPUT_INIT;
        u.wob_n = sc.wob_n;
        u.torque_motor_nm = m == 0 ? 1.2 : 30e3;
        for (int k = 0; k < 2000; k++) {
            assert_int_equal(plant_step(p, &u, sc.dt_s), 0);
        }
        const plant_energy e = plant_energy_get(p);
        const plant_outputs *y = plant_outputs_get(p);
        assert_memory_equal(&e.work_in_j, &o->x[sd->i_work], sizeof(double));
        assert_memory_equal(&e.dissipated_j, &o->x[sd->i_diss], sizeof(double));
        assert_memory_equal(&y->omega_bit_rad_s, &o->x[sd->i_bit_speed], sizeof(double));
        assert_memory_equal(&y->omega_top_rad_s, &o->x[sd->n_pos], sizeof(double));
        assert_memory_equal(&y->phi_bit_rad, &o->x[sd->n_pos - 1], sizeof(double));
        assert_true(e.work_in_j > 0.0 && e.dissipated_j > 0.0);
        assert_true(fabs(e.work_in_j - e.dissipated_j - e.stored_j) < balance[m] * e.work_in_j);
        plant_reset(p);
        const plant_energy e0 = plant_energy_get(p);
        assert_true(e0.work_in_j <= 0.0 && e0.dissipated_j <= 0.0);
        plant_free(p);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_table), cmocka_unit_test(test_param_keys),
        cmocka_unit_test(test_refusals),    cmocka_unit_test(test_origin),
        cmocka_unit_test(test_described_state),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
