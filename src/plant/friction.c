/* friction.c - the bit laws (components, plant_impl.h) over the friction of friction.h. */
#include <errno.h>

#include "plant/friction.h"
#include "plant/plant_impl.h"

/* Seed: Coulomb torque t_coulomb_bit sgn(w) (the viscous c_bit is the string's), no stick. */
static int seed_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule rule = {PLANT_PARAM_T_COULOMB_BIT, 0};
    return plant_check_signs(q, &rule, 1, diag);
}

static void seed_eval(const plant_params *q, const plant_input *u, double w, double t_ext, friction_memo *memo,
                      plant_bit_out *out)
{
    (void)t_ext;
    (void)memo;
    out->torque_nm = q->t_coulomb_bit * friction_sgn(w);
    out->wob_n = u ? u->wob_n : 0.0;
    out->stuck = 0;
}

static double seed_hold(const plant_params *q, const plant_input *u)
{
    (void)q;
    (void)u;
    return 0.0;
}

const plant_bit_law plant_bit_seed = {"seed-coulomb", seed_validate, seed_eval, seed_hold, 0};

/* Karnopp + Stribeck (friction.h). */
static int karnopp_validate(const plant_params *q, plant_diag *diag)
{
    static const plant_sign_rule before[] = {{PLANT_PARAM_R_BIT, 1}, {PLANT_PARAM_MU_COULOMB, 0}};
    static const plant_sign_rule after[] = {{PLANT_PARAM_GAMMA, 0}, {PLANT_PARAM_V_F, 1}, {PLANT_PARAM_D_V, 1}};
    const int rc = plant_check_signs(q, before, sizeof before / sizeof before[0], diag);
    if (rc < 0) {
        return rc;
    }
    if (!(q->mu_static >= q->mu_coulomb)) {
        return plant_refuse_against(diag, -EINVAL, PLANT_PARAM_MU_STATIC, PLANT_PARAM_MU_COULOMB,
                                    PLANT_REASON_BELOW_OTHER, q->mu_static, q->mu_coulomb);
    }
    return plant_check_signs(q, after, sizeof after / sizeof after[0], diag);
}

static void karnopp_eval(const plant_params *q, const plant_input *u, double w, double t_ext, friction_memo *memo,
                         plant_bit_out *out)
{
    out->wob_n = u ? u->wob_n : 0.0;
    out->torque_nm = friction_karnopp_nm(q, w, t_ext, out->wob_n, u ? u->friction_scale : 1.0, &out->stuck, memo);
}

static double karnopp_hold(const plant_params *q, const plant_input *u)
{
    return friction_static_nm(q, u ? u->wob_n : 0.0, u ? u->friction_scale : 1.0);
}

const plant_bit_law plant_bit_karnopp = {"karnopp-stribeck", karnopp_validate, karnopp_eval, karnopp_hold, 1};
