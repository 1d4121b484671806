/*
 * plant_params.c - the parameter table (plant_params.h): every plant parameter once, as the
 * CANopen object dictionary declares its objects (src/canopen/co_od.c). Then the defaults, the
 * names, and the refusals and bound checks the components share.
 */
#include "plant/plant_params.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

/* The values of plant.model, sim.integrator, string.side_force and hook.mode, in enum order. */
static const char *const model_choices[] = {"seed2dof", "twodof", "lumped", "wave", "rgd2dof", "rgdwave", NULL};
static const char *const integrator_choices[] = {"rk4", "symplectic", NULL};
static const char *const side_force_choices[] = {"weight", "weight+tension", NULL};
static const char *const hook_choices[] = {"weight", "driller", "speed", NULL};
static const char *const td_torque_choices[] = {"string", "motor", NULL};
_Static_assert(sizeof model_choices / sizeof model_choices[0] == PLANT_MODEL_COUNT + 1, "a name per model");
_Static_assert(sizeof integrator_choices / sizeof integrator_choices[0] == PLANT_INTEGRATOR_COUNT + 1,
               "a name per integrator");
_Static_assert(sizeof side_force_choices / sizeof side_force_choices[0] == PLANT_SIDE_FORCE_COUNT + 1,
               "a name per side-force law");
_Static_assert(sizeof hook_choices / sizeof hook_choices[0] == PLANT_HOOK_MODE_COUNT + 1, "a name per hook mode");
_Static_assert(sizeof td_torque_choices / sizeof td_torque_choices[0] == PLANT_TD_TORQUE_COUNT + 1,
               "a name per torque feedback");

/* clang-format would turn the braced row of each macro into a block: */
/* clang-format off */
#define F(field) offsetof(plant_params, field)
#define ROW(k, t, off, u, d, lo, hi, fl, nd, rt, ch, rl, dc) \
    {.key = (k), .type = (t), .offset = (off), .unit = (u), .def = (d), .min = (lo), .max = (hi), .flags = (fl), \
     .needs = (nd), .runtime = (rt), .choices = (ch), .rule = (rl), .doc = (dc)}
/* a double field of plant_params */
#define DBL(k, u, field, d, lo, hi, fl, dc) ROW(k, PLANT_VALUE_DOUBLE, F(field), u, d, lo, hi, fl, 0, 0, NULL, "", dc)
/* the same, that a model with the capability rt can change during a run */
#define DBL_RT(k, u, field, d, lo, hi, rt, dc) \
    ROW(k, PLANT_VALUE_DOUBLE, F(field), u, d, lo, hi, 0, 0, rt, NULL, "", dc)
/* the same, that only a model with the capability nd reads (the others refuse another value) */
#define DBL_NEEDS(k, u, field, d, lo, hi, fl, nd, dc) \
    ROW(k, PLANT_VALUE_DOUBLE, F(field), u, d, lo, hi, fl, nd, 0, NULL, "", dc)
#define INT_NEEDS(k, field, d, lo, hi, nd, dc) \
    ROW(k, PLANT_VALUE_INT, F(field), "1", d, lo, hi, 0, nd, 0, NULL, "", dc)
#define INT(k, field, d, lo, hi, dc) ROW(k, PLANT_VALUE_INT, F(field), "1", d, lo, hi, 0, 0, 0, NULL, "", dc)
#define CHOICE(k, field, ch, nd, dc) ROW(k, PLANT_VALUE_CHOICE, F(field), "", 0, 0, 0, 0, nd, 0, ch, "", dc)
/* a parameter the configuration holds outside plant_params (sim.dt, the well's text, a section's) */
#define HELD(k, t, u, d, lo, hi, fl, rl, dc) ROW(k, t, PLANT_NO_FIELD, u, d, lo, hi, fl, 0, 0, NULL, rl, dc)
#define SECTION(k, u, hi, dc) HELD(k, PLANT_VALUE_DOUBLE, u, 0.0, 0.0, hi, 0, "", dc)
/* clang-format on */
#define BIG 1e12
#define OPEN PLANT_BOUND_MIN_OPEN
#define LIMIT (PLANT_BOUND_MIN_OPEN | PLANT_BOUND_INF_OK)
#define RT_MU PLANT_CAP_RT_BIT_MU
#define RT_ENDS PLANT_CAP_RT_END_DAMPERS
#define TOPDRIVE PLANT_CAP_TOPDRIVE
#define GEARBOX PLANT_CAP_GEARBOX

static const plant_param_info params[PLANT_PARAM_COUNT] = {
    [PLANT_PARAM_NONE] = ROW("", PLANT_VALUE_NONE, PLANT_NO_FIELD, "", 0, 0, 0, 0, 0, 0, NULL, "", ""),
    [PLANT_PARAM_MODEL] = CHOICE("plant.model", model, model_choices, 0, "Plant model (docs/model.md)."),
    [PLANT_PARAM_INTEGRATOR] = CHOICE("sim.integrator", integrator, integrator_choices, 0,
                                      "ODE integrator of seed2dof/twodof/lumped: rk4 (classic Runge-Kutta) or "
                                      "symplectic (semi-implicit Euler). The wave model has its own scheme and "
                                      "ignores it."),
    [PLANT_PARAM_DT] = HELD("sim.dt", PLANT_VALUE_DOUBLE, "s", 0.01, 0.0, 10.0, OPEN,
                            "and within the model's stability bound",
                            "Fixed time step. Refused above the integrator's stability bound at the model's highest "
                            "natural frequency (see docs/model.md). The wave model fits an integer number of internal "
                            "steps into it."),
    [PLANT_PARAM_J_TOP] = DBL("plant.j_top", "kg.m^2", j_top, 0.518, 0.0, BIG, OPEN,
                              "Top inertia: rotary table (2-DOF models) or top drive (lumped, wave)."),
    [PLANT_PARAM_J_BIT] = DBL("plant.j_bit", "kg.m^2", j_bit, 0.0318, 0.0, BIG, 0,
                              "Bit inertia: the BHA in the 2-DOF models; a lumped bit inertia added at the bottom of "
                              "lumped (may be 0) and wave (must be > 0)."),
    [PLANT_PARAM_K] = DBL("plant.k", "N.m/rad", k, 0.073, 0.0, BIG, OPEN, "String torsional stiffness (2-DOF models)."),
    [PLANT_PARAM_C] = DBL_RT("plant.c", "N.m.s/rad", c, 0.0001, 0.0, BIG, PLANT_CAP_RT_STRING_C,
                             "String torsional damping (2-DOF models; rgd2dof: a dashpot beside the spring, on the "
                             "twist rate omega_top - w_bit)."),
    [PLANT_PARAM_C_TOP] = DBL_RT("plant.c_top", "N.m.s/rad", c_top, 0.18, 0.0, BIG, RT_ENDS,
                                 "Viscous damping at the top."),
    [PLANT_PARAM_C_BIT] = DBL_RT("plant.c_bit", "N.m.s/rad", c_bit, 0.03, 0.0, BIG, RT_ENDS,
                                 "Viscous damping at the bit."),
    [PLANT_PARAM_T_COULOMB_TOP] = DBL_RT("plant.t_coulomb_top", "N.m", t_coulomb_top, 0.7, 0.0, BIG,
                                         PLANT_CAP_RT_COULOMB, "seed2dof: Coulomb torque at the top, T_cr sgn(w)."),
    [PLANT_PARAM_T_COULOMB_BIT] = DBL_RT("plant.t_coulomb_bit", "N.m", t_coulomb_bit, 0.4, 0.0, BIG,
                                         PLANT_CAP_RT_COULOMB, "seed2dof: Coulomb torque at the bit, T_cb sgn(w)."),
    [PLANT_PARAM_R_BIT] = DBL("plant.r_bit", "m", r_bit, 0.155575, 0.0, 2.0, OPEN, "Bit radius (friction torque arm)."),
    [PLANT_PARAM_MU_STATIC] = DBL_RT("plant.mu_static", "1", mu_static, 0.8, 0.0, 10.0, RT_MU,
                                     "Static friction coefficient of the bit (>= plant.mu_coulomb)."),
    [PLANT_PARAM_MU_COULOMB] = DBL_RT("plant.mu_coulomb", "1", mu_coulomb, 0.5, 0.0, 10.0, RT_MU,
                                      "Coulomb (high-speed) friction coefficient of the bit."),
    [PLANT_PARAM_GAMMA] = DBL("plant.gamma", "1", gamma, 0.9, 0.0, 1e3, 0, "Stribeck decay rate of the bit friction."),
    [PLANT_PARAM_V_F] = DBL("plant.v_f", "rad/s", v_f, 1.0, 0.0, 1e3, OPEN, "Stribeck velocity scale."),
    [PLANT_PARAM_D_V] = DBL("plant.d_v", "rad/s", d_v, 1e-6, 0.0, 10.0, OPEN,
                            "Karnopp zero-speed band: the bit can stick while |w_bit| < d_v."),
    [PLANT_PARAM_G] = DBL("plant.g", "Pa", g, 61e9, 0.0, 1e12, OPEN, "Shear modulus of the string (lumped, wave)."),
    [PLANT_PARAM_RHO] = DBL("plant.rho", "kg/m^3", rho, 7850.0, 0.0, 1e5, OPEN,
                            "Density of the string (lumped, wave)."),
    [PLANT_PARAM_PIPE_OD] = DBL("plant.pipe_od", "m", pipe_od, 0.1465, 0.0, 2.0, OPEN, "Drill pipe outer diameter."),
    [PLANT_PARAM_PIPE_ID] = DBL("plant.pipe_id", "m", pipe_id, 0.123, 0.0, 2.0, 0,
                                "Drill pipe inner diameter (< pipe_od)."),
    [PLANT_PARAM_PIPE_LENGTH] = DBL("plant.pipe_length", "m", pipe_length, 2270.0, 0.0, 2e4, OPEN,
                                    "Drill pipe length."),
    [PLANT_PARAM_BHA_OD] = DBL("plant.bha_od", "m", bha_od, 0.2032, 0.0, 2.0, OPEN,
                               "BHA / drill collar outer diameter."),
    [PLANT_PARAM_BHA_ID] = DBL("plant.bha_id", "m", bha_id, 0.0714, 0.0, 2.0, 0, "BHA inner diameter (< bha_od)."),
    [PLANT_PARAM_BHA_LENGTH] = DBL("plant.bha_length", "m", bha_length, 230.0, 0.0, 5e3, 0,
                                   "BHA length; 0 = no collar section (pipe only)."),
    [PLANT_PARAM_DAMPING] = DBL("plant.damping", "N.m.s/rad/m", damping, 0.0, 0.0, 1e6, 0,
                                "Distributed viscous damping per metre of string (lumped, wave)."),
    [PLANT_PARAM_DAMPING_BETA] = DBL_NEEDS(
        "plant.damping_beta", "s", damping_beta, 0.0, 0.0, 100.0, 0, PLANT_CAP_SECTIONS,
        "Internal (Kelvin-Voigt) damping of the string (lumped, wave): the torque is G "
        "I_p (theta' + beta w'), a mode of angular frequency omega gets the damping ratio "
        "beta omega / 2 (the stiffness-proportional half of Rayleigh damping)."),
    [PLANT_PARAM_N_SEGMENTS] = INT("plant.n_segments", n_segments, 100, 1, 100000,
                                   "lumped: number of segments (pipe and BHA share them by length)."),
    [PLANT_PARAM_N_CELLS] = ROW("plant.n_cells", PLANT_VALUE_INT, F(n_cells), "1", 1000, 2, 100000, 0, 0, 0, NULL,
                                "and the cells at sim.dt within 512 MiB and 1e8 cell updates a step",
                                "wave: target number of cells; the actual count is the nearest that fits an integer "
                                "number of internal steps into sim.dt with Courant number <= 1."),
    [PLANT_PARAM_SECTION_LENGTH] = HELD("section.*.length", PLANT_VALUE_TEXT, "m", 0, 0, 0, 0, "",
                                        "[section.NAME] length, or rest for the top section (well.depth minus the "
                                        "others). The preset columns show the first section listed in "
                                        "string.sections."),
    [PLANT_PARAM_SECTION_POLAR_MOMENT] = SECTION("section.*.polar_moment", "m^4", 1.0,
                                                 "Effective polar moment of area, instead of od/id (as published "
                                                 "models give it)."),
    [PLANT_PARAM_SECTION_AREA] = SECTION("section.*.area", "m^2", 10.0,
                                         "Effective steel area (weight), with polar_moment."),
    [PLANT_PARAM_SECTION_CONTACT_RADIUS] = SECTION("section.*.contact_radius", "m", 2.0,
                                                   "Effective contact radius (friction arm), with polar_moment."),
    [PLANT_PARAM_SECTION_G] = SECTION("section.*.g", "Pa", 1e12, "Shear modulus; 0: plant.g."),
    [PLANT_PARAM_SECTION_RHO] = SECTION("section.*.rho", "kg/m^3", 1e5, "Density; 0: plant.rho."),
    [PLANT_PARAM_SECTION_DAMPING] = SECTION("section.*.damping", "N.m.s/rad/m", 1e6,
                                            "Distributed viscous damping of this section per metre (plant.damping is "
                                            "the pipe/BHA string's)."),
    [PLANT_PARAM_SECTION_DAMPING_BETA] = SECTION("section.*.damping_beta", "s", 100.0,
                                                 "Internal (Kelvin-Voigt) damping of this section (plant.damping_beta "
                                                 "is the pipe/BHA string's)."),
    [PLANT_PARAM_N_SECTIONS] = HELD("string.sections", PLANT_VALUE_TEXT, "", 0, 0, 0, 0, "",
                                    "The sections from the bit up, by name (bha hwdp pipe), each one [section.NAME]; "
                                    "they replace plant.pipe_* and plant.bha_* (lumped, wave). Empty: the pipe and "
                                    "BHA keys."),
    [PLANT_PARAM_SURVEY] = HELD("well.survey", PLANT_VALUE_TEXT, "m:deg:deg", 0, 0, 0, 0, "",
                                "Survey inline: MD:inclination[:azimuth] entries separated by commas, increasing MD, "
                                "e.g. 0:0:0, 500:0:0, 1600:60:0, 4000:60:0; minimum-curvature interpolation. Empty: "
                                "vertical."),
    [PLANT_PARAM_MUD_DENSITY] = DBL("well.mud_density", "kg/m^3", mud_density, 0.0, 0.0, 5e3, 0,
                                    "Mud density for the buoyed weight of the string (0 = in air)."),
    [PLANT_PARAM_SIDE_FORCE] = CHOICE("string.side_force", side_force, side_force_choices, 0,
                                      "Side force of the wall per cell: weight (buoyed weight x sin(inclination)) or "
                                      "weight+tension (Johancsik: adds tension x curvature, tension 0 at the bit)."),
    [PLANT_PARAM_STRING_MU_STATIC] = DBL_NEEDS("string.mu_static", "1", string_mu_static, 0.0, 0.0, 10.0, 0,
                                               PLANT_CAP_STRING_FRICTION,
                                               "Static friction coefficient of the wall along the string (wave), the "
                                               "level within the stiction band (>= string.mu_kinetic). 0 with "
                                               "mu_kinetic 0: no friction along the string."),
    [PLANT_PARAM_STRING_MU_KINETIC] = DBL_NEEDS("string.mu_kinetic", "1", string_mu_kinetic, 0.0, 0.0, 10.0, 0,
                                                PLANT_CAP_STRING_FRICTION,
                                                "Kinetic friction coefficient along the string outside the stiction "
                                                "band (absolute, not a ratio)."),
    [PLANT_PARAM_STICTION_SPEED] = DBL("string.stiction_speed", "rad/s", stiction_speed, 0.0, 0.0, 1e3, 0,
                                       "Stiction band: a cell turning slower takes whatever torque stops it, up to "
                                       "the static level."),
    [PLANT_PARAM_TOPDRIVE_TAU] = DBL_NEEDS("topdrive.torque_tau", "s", topdrive_tau, 0.0, 0.0, 100.0, 0, TOPDRIVE,
                                           "The motor torque follows the command through a first-order lag of this "
                                           "time constant (0: at once)."),
    [PLANT_PARAM_TOPDRIVE_RATE] = DBL_NEEDS("topdrive.torque_rate", "N.m/s", topdrive_rate, HUGE_VAL, 0.0, BIG,
                                            OPEN | PLANT_BOUND_INF_OK, TOPDRIVE,
                                            "Rate limit of the motor torque (inf: none)."),
    [PLANT_PARAM_GEAR_RATIO] = DBL_NEEDS("topdrive.gear_ratio", "1", gear_ratio, 1.0, 0.0, 1e3, OPEN, TOPDRIVE,
                                         "Quill torque / motor torque; the command and the motor's limits are the "
                                         "motor's."),
    [PLANT_PARAM_MOTOR_INERTIA] = DBL_NEEDS("topdrive.motor_inertia", "kg.m^2", motor_inertia, 0.0, 0.0, BIG, 0,
                                            TOPDRIVE,
                                            "Motor rotor inertia, seen at the quill as gear_ratio^2 x it on top of "
                                            "plant.j_top."),
    /* rpm as configured, omega_top in rad/s (sim_config_resolve) */
    [PLANT_PARAM_OMEGA_TOP] = HELD("drive.speed_rpm", PLANT_VALUE_DOUBLE, "rpm", 40.0, -1e4, 1e4, 0, "",
                                   "speed: target top speed. rgd2dof: the top turns at exactly this speed (imposed, > "
                                   "0; no PI, no ramp)."),
    /* rgd2dof: the first published set of Richard, Germay & Detournay (docs/model.md) */
    [PLANT_PARAM_BHA_MASS] = DBL("plant.bha_mass", "kg", bha_mass, 12e3, 0.0, BIG, OPEN,
                                 "rgd2dof: axial inertia M of the BHA."),
    [PLANT_PARAM_RGD_A] = DBL("rgd.a", "m", rgd_a, 0.108, 0.0, 2.0, OPEN, "rgd2dof: bit radius a of the bit-rock law."),
    [PLANT_PARAM_RGD_EPSILON] = DBL("rgd.epsilon", "Pa", rgd_epsilon, 60e6, 1e5, 1e10, 0,
                                    "rgd2dof: intrinsic specific energy of the rock (from 0.1 MPa, below any rock: "
                                    "less drills at rates without meaning, past what a double holds in m/h)."),
    [PLANT_PARAM_RGD_ZETA] = DBL("rgd.zeta", "1", rgd_zeta, 0.6, 0.0, 10.0, OPEN,
                                 "rgd2dof: ratio of the vertical to the horizontal cutting force."),
    [PLANT_PARAM_RGD_SIGMA] = DBL("rgd.sigma", "Pa", rgd_sigma, 60e6, 0.0, 1e10, 0,
                                  "rgd2dof: contact stress under the wear flats."),
    [PLANT_PARAM_RGD_L] = DBL("rgd.l", "m", rgd_l, 0.011, 0.0, 1.0, 0,
                              "rgd2dof: total length of the wear flats (0: a sharp bit)."),
    [PLANT_PARAM_RGD_MU] = DBL("rgd.mu", "1", rgd_mu, 0.6, 0.0, 10.0, 0,
                               "rgd2dof: friction coefficient of the wear flats on the rock."),
    [PLANT_PARAM_RGD_GAMMA] = DBL("rgd.gamma", "1", rgd_gamma, 1.0, 0.0, 10.0, 0,
                                  "rgd2dof: bit geometry number of the frictional torque."),
    [PLANT_PARAM_RGD_MIN_RPM] = ROW("rgd.min_rpm", PLANT_VALUE_DOUBLE, F(rgd_min_rpm), "rpm", 1.0, 0.0, 1e4, OPEN, 0, 0,
                                    NULL, "and a history of at most 2^24 samples",
                                    "rgd2dof: slowest mean bit speed over one blade interval the history covers (its "
                                    "size, set at start-up: 2 pi / (N min_rpm) / sim.dt samples). Time stuck does not "
                                    "count."),
    [PLANT_PARAM_RGD_KICK] = DBL("rgd.kick", "1", rgd_kick, 1.0, 0.0, 10.0, 0,
                                 "rgd2dof: bit speed at t = 0 over the top speed; the history before is steady "
                                 "drilling (1: stays there)."),
    [PLANT_PARAM_RGD_BLADES] = INT("rgd.blades", rgd_blades, 4, 1, 64,
                                   "rgd2dof: number of blades N (the delay is a 1/N revolution)."),
    [PLANT_PARAM_RGD_STEP_DEPTH] = DBL_NEEDS("rgd.step_depth", "m", rgd_step_depth, HUGE_VAL, 0.0, 1e5,
                                             PLANT_BOUND_INF_OK, PLANT_CAP_AXIAL,
                                             "rgd2dof, rgdwave: a formation change: once the bit's measured depth "
                                             "reaches this, it drills rock of rgd.step_epsilon and rgd.step_sigma "
                                             "(inf: none)."),
    [PLANT_PARAM_RGD_STEP_EPSILON] = DBL_NEEDS(
        "rgd.step_epsilon", "Pa", rgd_step_epsilon, 0.0, 0.0, 1e10, 0, PLANT_CAP_AXIAL,
        "Intrinsic specific energy below rgd.step_depth (0: rgd.epsilon; else at least rgd.epsilon's "
        "floor, 1e5 Pa)."),
    [PLANT_PARAM_RGD_STEP_SIGMA] = DBL_NEEDS(
        "rgd.step_sigma", "Pa", rgd_step_sigma, 0.0, 0.0, 1e10, 0, PLANT_CAP_AXIAL,
        "Contact stress under the wear flats below rgd.step_depth (0: rgd.sigma)."),
    [PLANT_PARAM_HOOK_MODE] = CHOICE("hook.mode", hook_mode, hook_choices, PLANT_CAP_AXIAL,
                                     "rgd2dof, rgdwave: how the BHA is held. weight: bit.wob applied at the BHA (no "
                                     "axial string). driller: the BHA hangs on the string (rgd2dof: an axial spring E "
                                     "A / L of the pipe; rgdwave: the axial wave; its buoyed weight on the hook) from "
                                     "a block the auto-driller moves to hold bit.wob; speed: the same hook, the block "
                                     "moved at hook.block_speed (tripping: pick-up, slack-off); the bit starts "
                                     "hook.height off bottom (docs/model.md \"The hook\")."),
    /* the hook: steel pipe (E = 2 G (1 + 0.3) = 200 GPa at G 77 GPa), the bit 0.25 m off bottom, an
     * auto-driller of about 5 s on rgd-hook's string (kp = 1 / (5 s k_ax), ki = k_ax kp^2 / 4:
     * critically damped on k_ax = E A / L = 3.5e5 N/m) lowering at up to 5 cm/s */
    [PLANT_PARAM_YOUNG] = DBL("plant.young", "Pa", young, 200e9, 0.0, 1e12, OPEN,
                              "Young's modulus E of the string (on the hook): rgd2dof's spring E A / L, "
                              "rgdwave's axial wave speed sqrt(E / rho) and impedance A sqrt(E rho)."),
    [PLANT_PARAM_HOOK_HEIGHT] = DBL("hook.height", "m", hook_height, 0.25, 0.0, 1e3, 0,
                                    "On the hook: the bit above the bottom at t = 0 (0: touching it)."),
    [PLANT_PARAM_HOOK_KP] = DBL("hook.kp", "m/s/N", hook_kp, 6e-7, 0.0, 1.0, 0,
                                "Auto-driller: block speed per N of WOB error (setpoint bit.wob minus the WOB seen at "
                                "the hook)."),
    [PLANT_PARAM_HOOK_KI] = DBL("hook.ki", "m/s^2/N", hook_ki, 3e-8, 0.0, 1.0, 0,
                                "Auto-driller: block speed per N.s of integrated WOB error."),
    [PLANT_PARAM_HOOK_MAX_SPEED] = DBL("hook.max_speed", "m/s", hook_max_speed, 0.05, 0.0, 10.0, OPEN,
                                       "Auto-driller: the block's speed limit, lowering and hoisting (off bottom it "
                                       "lowers at this speed)."),
    [PLANT_PARAM_TORQUE_LIMIT] = ROW("topdrive.torque_limit", PLANT_VALUE_DOUBLE, F(torque_limit), "N.m", HUGE_VAL, 0.0,
                                     BIG, PLANT_BOUND_INF_OK, PLANT_CAP_RT_TORQUE_LIMIT, PLANT_CAP_RT_TORQUE_LIMIT,
                                     NULL, "",
                                     "The drive's available motor torque: |T_m| clamped to it (inf: none; a torque "
                                     "limit, derating or trip during a run)."),
    [PLANT_PARAM_PACK_OFF] = ROW("string.pack_off", PLANT_VALUE_DOUBLE, F(pack_off), "1", 1.0, 0.0, 1e3, 0,
                                 PLANT_CAP_RT_PACK_OFF, PLANT_CAP_RT_PACK_OFF, NULL, "",
                                 "wave: factor on the friction along the string (string.mu_*): a pack-off (1: "
                                 "none)."),
    [PLANT_PARAM_PART_DEPTH] = ROW("string.part_depth", PLANT_VALUE_DOUBLE, F(part_depth), "m", HUGE_VAL, 0.0, BIG,
                                   PLANT_BOUND_INF_OK, PLANT_CAP_RT_PART, PLANT_CAP_RT_PART, NULL, "",
                                   "twodof: depth below the top where the string has parted (a twist-off: what is "
                                   "below is lost to the top; the 2-DOF string parts its one spring; inf: intact)."),
    /* the drive (topdrive.h, docs/model.md "The top drive as a drive"): all off by default */
    [PLANT_PARAM_MOTOR_TORQUE_MAX] = DBL_NEEDS("motor.torque_max", "N.m", motor_torque_max, HUGE_VAL, 0.0, BIG, LIMIT,
                                               TOPDRIVE,
                                               "Rated torque of the motor (at the motor): the command is clipped to "
                                               "it up to the base speed, and TD_FbStatus says LIMITED (inf: none)."),
    [PLANT_PARAM_MOTOR_POWER_MAX] = DBL_NEEDS(
        "motor.power_max", "W", motor_power_max, HUGE_VAL, 0.0, BIG, LIMIT, TOPDRIVE,
        "Power limit: the torque at most P / w_motor (inf: torque_max x base_speed, "
        "or none)."),
    [PLANT_PARAM_MOTOR_BASE_SPEED] = DBL_NEEDS("motor.base_speed", "rad/s", motor_base_speed, HUGE_VAL, 0.0, BIG, LIMIT,
                                               TOPDRIVE,
                                               "Motor speed where constant power (torque_max x base_speed) starts "
                                               "(<= speed_max; inf: none)."),
    [PLANT_PARAM_MOTOR_SPEED_MAX] = DBL_NEEDS("motor.speed_max", "rad/s", motor_speed_max, HUGE_VAL, 0.0, BIG, LIMIT,
                                              TOPDRIVE,
                                              "Maximum motor speed: no motoring torque beyond it, braking still "
                                              "allowed (inf: none)."),
    [PLANT_PARAM_TD_ENCODER_COUNTS] = INT_NEEDS("topdrive.encoder_counts", td_encoder_counts, 0, 0, 10000000, TOPDRIVE,
                                                "TD_FB's speed from an encoder of this many counts per motor "
                                                "revolution, differenced over each period (0: the exact speed)."),
    [PLANT_PARAM_TD_SPEED_TAU] = DBL_NEEDS("topdrive.speed_filter_tau", "s", td_speed_tau, 0.0, 0.0, 100.0, 0, TOPDRIVE,
                                           "First-order filter of TD_FB's speed estimate (0: none)."),
    [PLANT_PARAM_TD_TORQUE_FEEDBACK] = ROW("topdrive.torque_feedback", PLANT_VALUE_CHOICE, F(td_torque_feedback), "", 0,
                                           0, 0, 0, TOPDRIVE, 0, td_torque_choices, "",
                                           "TD_FB's torque: string (the torque sub below the quill) or motor (the "
                                           "quill torque estimated from the motor's current: current_tau, ripple)."),
    [PLANT_PARAM_TD_CURRENT_TAU] = DBL_NEEDS("topdrive.current_tau", "s", td_current_tau, 0.0, 0.0, 100.0, 0, TOPDRIVE,
                                             "torque_feedback = motor: first-order lag of the torque estimate."),
    [PLANT_PARAM_TD_RIPPLE] = DBL_NEEDS("topdrive.ripple", "1", td_ripple, 0.0, 0.0, 1.0, 0, TOPDRIVE,
                                        "torque_feedback = motor: relative ripple of the estimate, T (1 + ripple "
                                        "sin(ripple_per_rev phi_motor))."),
    [PLANT_PARAM_TD_RIPPLE_PER_REV] = INT_NEEDS("topdrive.ripple_per_rev", td_ripple_per_rev, 6, 1, 1000, TOPDRIVE,
                                                "torque_feedback = motor: ripple periods per motor revolution."),
    [PLANT_PARAM_TD_GEAR_STIFFNESS] = DBL_NEEDS(
        "topdrive.gear_stiffness", "N.m/rad", td_gear_stiffness, HUGE_VAL, 0.0, BIG, LIMIT, GEARBOX,
        "seed2dof, twodof, lumped, wave, rgdwave: contact stiffness of the gearbox at the quill; finite: "
        "the motor (topdrive.motor_inertia > 0) turns apart from the quill "
        "(inf: rigid)."),
    [PLANT_PARAM_TD_BACKLASH] = DBL_NEEDS(
        "topdrive.backlash", "rad", td_backlash, 0.0, 0.0, 1.0, 0, GEARBOX,
        "seed2dof, twodof, lumped, wave, rgdwave: the gearbox's dead band at the quill, in all (needs a "
        "finite gear_stiffness)."),
    [PLANT_PARAM_TD_GEAR_DAMPING] =
        DBL_NEEDS("topdrive.gear_damping", "N.m.s/rad", td_gear_damping, 0.0, 0.0, BIG, 0, GEARBOX,
                  "seed2dof, twodof, lumped, wave, rgdwave: the gearbox's damping while the teeth touch."),
    [PLANT_PARAM_HOOK_BLOCK_SPEED] = DBL_NEEDS("hook.block_speed", "m/s", hook_block_speed, 0.0, -10.0, 10.0, 0,
                                               PLANT_CAP_AXIAL,
                                               "hook.mode = speed: the block's constant speed, down positive "
                                               "(slack-off; < 0: pick-up; 0: the block held)."),
};

const plant_param_info *plant_param_info_get(plant_param param)
{
    return (unsigned)param < PLANT_PARAM_COUNT ? &params[param] : NULL;
}

const char *plant_param_key(plant_param param)
{
    return (unsigned)param < PLANT_PARAM_COUNT ? params[param].key : "";
}

void plant_params_default(plant_params *prm)
{
    memset(prm, 0, sizeof *prm);
    for (size_t i = 0; i < PLANT_PARAM_COUNT; i++) {
        const plant_param_info *r = &params[i];
        if (r->offset == PLANT_NO_FIELD) {
            continue;
        }
        char *field = (char *)prm + r->offset;
        if (r->type == PLANT_VALUE_DOUBLE) {
            memcpy(field, &r->def, sizeof r->def);
        } else {
            const int v = (int)r->def; /* ints and choices (enums stored as int) */
            memcpy(field, &v, sizeof v);
        }
    }
}

const char *plant_model_name(plant_model m)
{
    return (unsigned)m < PLANT_MODEL_COUNT ? model_choices[m] : "?";
}

const char *plant_integrator_name(plant_integrator i)
{
    return (unsigned)i < PLANT_INTEGRATOR_COUNT ? integrator_choices[i] : "?";
}

int plant_model_find(const char *name, plant_model *m)
{
    for (unsigned i = 0; name && i < PLANT_MODEL_COUNT; i++) {
        if (strcmp(model_choices[i], name) == 0) {
            *m = (plant_model)i;
            return 0;
        }
    }
    return -ENOENT;
}

double *plant_param_field(plant_params *q, plant_param param)
{
    if ((unsigned)param >= PLANT_PARAM_COUNT || params[param].offset == PLANT_NO_FIELD ||
        params[param].type != PLANT_VALUE_DOUBLE) {
        return NULL;
    }
    return (double *)(void *)((char *)q + params[param].offset);
}

int plant_refuse(plant_diag *diag, int rc, plant_param param, plant_reason reason, double value, double limit)
{
    if (diag) {
        memset(diag, 0, sizeof *diag);
        diag->param = param;
        diag->reason = reason;
        diag->value = value;
        diag->limit = limit;
    }
    return rc;
}

int plant_refuse_against(plant_diag *diag, int rc, plant_param param, plant_param other, plant_reason reason,
                         double value, double limit)
{
    (void)plant_refuse(diag, rc, param, reason, value, limit);
    if (diag) {
        diag->other = other;
    }
    return rc;
}

int plant_check_signs(const plant_params *q, const plant_sign_rule *rules, size_t n, plant_diag *diag)
{
    for (size_t i = 0; i < n; i++) {
        double v;
        memcpy(&v, (const char *)q + params[rules[i].param].offset, sizeof v);
        if (rules[i].strict ? !(v > 0.0) : !(v >= 0.0)) {
            return plant_refuse(diag, -EINVAL, rules[i].param,
                                rules[i].strict ? PLANT_REASON_NOT_POSITIVE : PLANT_REASON_NEGATIVE, v, 0.0);
        }
    }
    return 0;
}
