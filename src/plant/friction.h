/*
 * friction.h - bit-rock friction: Karnopp stick/slip switch with a Stribeck coefficient.
 *
 *   T_s = s mu_static WOB r_bit                         (static limit)
 *   mu(w) = mu_coulomb + (mu_static - mu_coulomb) exp(-gamma |w| / v_f)
 *   stick     |w| < d_v and |T_ext| <= T_s  ->  T = T_ext      (the bit stays put)
 *   breakaway |w| < d_v and |T_ext| >  T_s  ->  T = T_s sgn(T_ext)
 *   slip      otherwise                     ->  T = s WOB r_bit mu(w) sgn(w)
 * T_ext is every other torque acting on the bit (string, viscous); s the friction scale.
 * No state but the caller's optional friction_memo, no allocation.
 *
 * Inline, with two exact shortcuts, because the 2-DOF RK4 is bound by the latency of the chain
 * stage -> exp() -> division by J_bit -> next stage (docs/performance.md): a division by
 * v_f = 1 is skipped (y / 1 is y, bit for bit), and a memo returns the exp() of the last speed
 * seen, which is the speed the next RK4 step starts from after the outputs were evaluated.
 */
#ifndef DRILLHIL_FRICTION_H
#define DRILLHIL_FRICTION_H

#include "plant/plant.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Forced inlining for the few functions on the 2-DOF RK4's hot path: GCC's size heuristics
 * otherwise keep them out of line (a call per stage, ~25 % of the step). */
#if defined(__GNUC__)
#define FRICTION_HOT __attribute__((always_inline)) static inline
#else
#define FRICTION_HOT static inline
#endif

/** One-entry memo of the Stribeck factor exp(-gamma |w| / v_f), keyed by the bits of w (one
 * memo per plant: the parameters are fixed at creation). All zero = empty. */
typedef struct friction_memo {
    uint64_t w_bits;
    double decay;
    int full;
} friction_memo;

/* sgn(v): 1, -1, or +0 for +-0 and NaN, as the integer (v > 0) - (v < 0) converted. Written as
 * the sum of two compare masks, which GCC keeps branch-free in SSE registers (the conversion took
 * twice the instructions, and a difference of the two becomes a branch on the sign of a speed
 * that changes sign with every slip: ten sign calls a seed2dof step). */
static inline double friction_sgn(double v)
{
    return (v > 0.0 ? 1.0 : 0.0) + (v < 0.0 ? -1.0 : 0.0);
}

/** Static friction limit T_s [N.m]. */
static inline double friction_static_nm(const plant_params *prm, double wob_n, double scale)
{
    return scale * prm->mu_static * wob_n * prm->r_bit;
}

/** Stribeck factor exp(-gamma |w| / v_f); memo may be NULL. */
FRICTION_HOT double friction_decay(const plant_params *prm, double w, friction_memo *memo)
{
    uint64_t bits;
    memcpy(&bits, &w, sizeof bits);
    if (memo && memo->full && memo->w_bits == bits) {
        return memo->decay;
    }
    const double y = -prm->gamma * fabs(w);
    const int v_f_one = prm->v_f >= 1.0 && prm->v_f <= 1.0; /* == 1 without -Wfloat-equal */
    const double decay = exp(v_f_one ? y : y / prm->v_f);
    if (memo) {
        memo->w_bits = bits;
        memo->decay = decay;
        memo->full = 1;
    }
    return decay;
}

/** Karnopp friction torque [N.m] on a bit turning at w [rad/s]; *stuck = 1 in stick.
 * exp() is only evaluated in slip: the stick and breakaway branches do not need mu(w).
 * memo: the caller's friction_memo or NULL. */
FRICTION_HOT double friction_karnopp_nm(const plant_params *prm, double w, double t_ext_nm, double wob_n, double scale,
                                        int *stuck, friction_memo *memo)
{
    if (fabs(w) < prm->d_v) {
        const double ts = friction_static_nm(prm, wob_n, scale);
        if (fabs(t_ext_nm) <= ts) {
            *stuck = 1;
            return t_ext_nm;
        }
        *stuck = 0;
        return ts * friction_sgn(t_ext_nm);
    }
    *stuck = 0;
    const double mu = prm->mu_coulomb + (prm->mu_static - prm->mu_coulomb) * friction_decay(prm, w, memo);
    return scale * wob_n * prm->r_bit * mu * friction_sgn(w);
}

/** Seed model friction: c w + t_c sgn(w), plain sign (sgn(0) = 0). */
FRICTION_HOT double friction_seed_nm(double c, double t_c, double w)
{
    return c * w + t_c * friction_sgn(w);
}

#endif
