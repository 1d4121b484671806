/*
 * preset.c - keys and presets of sim_config (see preset.h, docs/configuration.md).
 *
 * Field data (config/wells.h, shared with drive-fw's tuning presets): twodof from the
 * Navarro-Lopez parameter set, lumped and wave from "Well B" of Aarsnes & Shor, driven by its
 * stiff top-drive PI (Kp 38e3, Ki 100e3); sources in docs/model.md.
 */
#include "config/preset.h"
#include "config/wells.h"
#include "units.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

_Static_assert(sizeof(plant_model) == sizeof(int), "enum keys are stored as int");
_Static_assert(sizeof(plant_integrator) == sizeof(int), "enum keys are stored as int");
_Static_assert(sizeof(drive_source) == sizeof(int), "enum keys are stored as int");

static const char *const model_choices[] = {"seed2dof", "twodof", "lumped", "wave", "rgd2dof", "rgdwave", NULL};
static const char *const integrator_choices[] = {"rk4", "symplectic", NULL};
static const char *const source_choices[] = {"sine", "torque", "speed", "trace", NULL};
static const char *const side_force_choices[] = {"weight", "weight+tension", NULL}; /* plant_side_force */
_Static_assert(sizeof(plant_side_force) == sizeof(int) && PLANT_SIDE_WEIGHT_TENSION == 1, "enum keys in order");
static const char *const hook_choices[] = {"weight", "driller", NULL}; /* plant_hook_mode */
_Static_assert(sizeof(plant_hook_mode) == sizeof(int) && PLANT_HOOK_DRILLER == 1, "enum keys in order");

/* clang-format would turn the braced row of each macro into a block: */
/* clang-format off */
#define OFF(field) offsetof(sim_config, field)
#define DBL(name, unit, field, lo, hi, flags, doc) \
    {name, CONFIG_DOUBLE, unit, OFF(field), 0, lo, hi, flags, NULL, doc}
#define INT(name, field, lo, hi, doc) {name, CONFIG_INT, "", OFF(field), 0, lo, hi, 0, NULL, doc}
#define ENUM(name, field, choices, doc) {name, CONFIG_ENUM, "", OFF(field), 0, 0, 0, 0, choices, doc}
#define TEXT(name, unit, field, doc) {name, CONFIG_STRING, unit, OFF(field), sizeof(((sim_config *)0)->field), 0, 0, 0, NULL, doc}
/* clang-format on */
#define BIG 1e12
#define OPEN CONFIG_MIN_OPEN

static const config_key keys[] = {
    DBL("sim.dt", "s", dt_s, 0.0, 10.0, OPEN,
        "Fixed time step. Refused above the integrator's stability bound at the model's highest "
        "natural frequency (see docs/model.md). The wave model fits an integer number of internal "
        "steps into it."),
    DBL("sim.duration", "s", duration_s, 0.0, 1e7, OPEN,
        "Length of a batch run. The run makes round(duration/dt) + 1 steps and records the state "
        "after each one, as the seed's loop did (24 s at 0.01 s: 2401 rows)."),
    ENUM("sim.integrator", plant.integrator, integrator_choices,
         "ODE integrator of seed2dof/twodof/lumped: rk4 (classic Runge-Kutta) or symplectic "
         "(semi-implicit Euler). The wave model has its own scheme and ignores it."),
    DBL("sim.ssi_window", "s", ssi_window_s, 0.0, 1e4, OPEN, "Sliding window of the stick-slip severity SSI."),
    ENUM("plant.model", plant.model, model_choices,
         "Plant model: seed2dof, twodof, lumped, wave, rgd2dof or rgdwave (docs/model.md)."),
    DBL("plant.j_top", "kg.m^2", plant.j_top, 0.0, BIG, OPEN,
        "Top inertia: rotary table (2-DOF models) or top drive (lumped, wave)."),
    DBL("plant.j_bit", "kg.m^2", plant.j_bit, 0.0, BIG, 0,
        "Bit inertia: the BHA in the 2-DOF models; a lumped bit inertia added at the bottom of "
        "lumped (may be 0) and wave (must be > 0)."),
    DBL("plant.k", "N.m/rad", plant.k, 0.0, BIG, OPEN, "String torsional stiffness (2-DOF models)."),
    DBL("plant.c", "N.m.s/rad", plant.c, 0.0, BIG, 0, "String torsional damping (2-DOF models)."),
    DBL("plant.c_top", "N.m.s/rad", plant.c_top, 0.0, BIG, 0, "Viscous damping at the top."),
    DBL("plant.c_bit", "N.m.s/rad", plant.c_bit, 0.0, BIG, 0, "Viscous damping at the bit."),
    DBL("plant.t_coulomb_top", "N.m", plant.t_coulomb_top, 0.0, BIG, 0,
        "seed2dof: Coulomb torque at the top, T_cr sgn(w)."),
    DBL("plant.t_coulomb_bit", "N.m", plant.t_coulomb_bit, 0.0, BIG, 0,
        "seed2dof: Coulomb torque at the bit, T_cb sgn(w)."),
    DBL("plant.r_bit", "m", plant.r_bit, 0.0, 2.0, OPEN, "Bit radius (friction torque arm)."),
    DBL("plant.mu_static", "", plant.mu_static, 0.0, 10.0, 0,
        "Static friction coefficient of the bit (>= plant.mu_coulomb)."),
    DBL("plant.mu_coulomb", "", plant.mu_coulomb, 0.0, 10.0, 0,
        "Coulomb (high-speed) friction coefficient of the bit."),
    DBL("plant.gamma", "", plant.gamma, 0.0, 1e3, 0, "Stribeck decay rate of the bit friction."),
    DBL("plant.v_f", "rad/s", plant.v_f, 0.0, 1e3, OPEN, "Stribeck velocity scale."),
    DBL("plant.d_v", "rad/s", plant.d_v, 0.0, 10.0, OPEN,
        "Karnopp zero-speed band: the bit can stick while |w_bit| < d_v."),
    DBL("plant.g", "Pa", plant.g, 0.0, 1e12, OPEN, "Shear modulus of the string (lumped, wave)."),
    DBL("plant.rho", "kg/m^3", plant.rho, 0.0, 1e5, OPEN, "Density of the string (lumped, wave)."),
    DBL("plant.pipe_od", "m", plant.pipe_od, 0.0, 2.0, OPEN, "Drill pipe outer diameter."),
    DBL("plant.pipe_id", "m", plant.pipe_id, 0.0, 2.0, 0, "Drill pipe inner diameter (< pipe_od)."),
    DBL("plant.pipe_length", "m", plant.pipe_length, 0.0, 2e4, OPEN, "Drill pipe length."),
    DBL("plant.bha_od", "m", plant.bha_od, 0.0, 2.0, OPEN, "BHA / drill collar outer diameter."),
    DBL("plant.bha_id", "m", plant.bha_id, 0.0, 2.0, 0, "BHA inner diameter (< bha_od)."),
    DBL("plant.bha_length", "m", plant.bha_length, 0.0, 5e3, 0, "BHA length; 0 = no collar section (pipe only)."),
    DBL("plant.damping", "N.m.s/rad/m", plant.damping, 0.0, 1e6, 0,
        "Distributed viscous damping per metre of string (lumped, wave)."),
    INT("plant.n_segments", plant.n_segments, 1, 100000,
        "lumped: number of segments (pipe and BHA share them by length)."),
    INT("plant.n_cells", plant.n_cells, 2, 100000,
        "wave: target number of cells; the actual count is the nearest that fits an integer number "
        "of internal steps into sim.dt with Courant number <= 1."),
    DBL("bit.wob", "N", wob_n, 0.0, 1e8, 0,
        "Weight on bit (constant in batch runs); rgd2dof: the weight W_0 applied to the BHA, the rock's "
        "reaction is the model's output."),
    DBL("bit.friction_scale", "", friction_scale, 0.0, 100.0, 0,
        "Multiplies both bit friction coefficients (1 = nominal)."),
    ENUM("drive.source", drive.source, source_choices,
         "What drives the top in batch runs: sine (open-loop torque), torque (constant), speed "
         "(PI speed loop of the top-drive VFD), trace (a candump -L log whose TD_CMD frames drive the "
         "plant, one command period each, exactly as drillhil run --clock lockstep; [loop] and [iomap] apply)."),
    DBL("drive.amplitude", "N.m", drive.amplitude_nm, -BIG, BIG, 0, "sine: torque amplitude (the seed's T_max)."),
    DBL("drive.period", "s", drive.period_s, 0.0, 1e6, OPEN, "sine: period T."),
    DBL("drive.sine_pi", "", drive.sine_pi, 3.0, 3.2, OPEN,
        "sine: the value of pi in sin(2 pi t / T); the seed's listing used 3.1416."),
    DBL("drive.torque", "N.m", drive.torque_nm, -BIG, BIG, 0, "torque: constant motor torque."),
    DBL("drive.speed_rpm", "rpm", drive.speed_rpm, -1e4, 1e4, 0,
        "speed: target top speed. rgd2dof: the top turns at exactly this speed (imposed, > 0; no PI, "
        "no ramp)."),
    DBL("drive.ramp", "s", drive.ramp_s, 0.0, 1e6, 0,
        "speed: the reference ramps from 0 to drive.speed_rpm over this time (0 = step)."),
    DBL("drive.setpoint_filter", "s", drive.setpoint_filter_s, 0.0, 1e6, 0,
        "speed: the (ramped) reference passes through a first-order filter of this time constant, the top "
        "drive's setpoint filter; also on the speed commands of [loop] speed mode (0 = none)."),
    DBL("drive.kp", "N.m.s/rad", drive.kp, 0.0, BIG, 0,
        "speed: proportional gain. Default: the stiff PI of Well B (38e3)."),
    DBL("drive.ki", "N.m/rad", drive.ki, 0.0, BIG, 0, "speed: integral gain. Default: the stiff PI of Well B (100e3)."),
    DBL("drive.torque_max", "N.m", drive.torque_max_nm, 0.0, BIG, OPEN,
        "speed: motor torque limit (anti-windup by conditional integration)."),
    {"drive.trace", CONFIG_STRING, "path", OFF(drive.trace), DRIVE_PATH_MAX, 0, 0, 0, NULL,
     "trace: candump -L log whose TD_CMD (and EMU_CTRL) frames drive the plant."},
    TEXT("well.survey", "m:deg:deg", well.survey,
         "Survey inline: MD:inclination[:azimuth] entries separated by commas, increasing MD, e.g. "
         "0:0:0, 500:0:0, 1600:60:0, 4000:60:0; minimum-curvature interpolation. Empty: vertical."),
    TEXT("well.survey_file", "path", well.survey_file,
         "Survey as a CSV file: MD, inclination[, azimuth] per line (m, degrees), '#' comments, an optional "
         "header line. Instead of well.survey."),
    DBL("well.depth", "m", well.depth, 0.0, 1e5, 0,
        "Bit depth (measured). A section of length rest fills the string to it; else it must equal the "
        "string's length. 0: the string's length."),
    DBL("well.mud_density", "kg/m^3", plant.mud_density, 0.0, 5e3, 0,
        "Mud density for the buoyed weight of the string (0 = in air)."),
    TEXT("string.sections", "", well.sections,
         "The sections from the bit up, by name (bha hwdp pipe), each one [section.NAME]; they replace "
         "plant.pipe_* and plant.bha_* (lumped, wave). Empty: the pipe and BHA keys."),
    ENUM("string.side_force", plant.side_force, side_force_choices,
         "Side force of the wall per cell: weight (buoyed weight x sin(inclination)) or weight+tension "
         "(Johancsik: adds tension x curvature, tension 0 at the bit)."),
    DBL("string.mu_static", "", plant.string_mu_static, 0.0, 10.0, 0,
        "Static friction coefficient of the wall along the string (wave), the level within the stiction "
        "band (>= string.mu_kinetic). 0 with mu_kinetic 0: no friction along the string."),
    DBL("string.mu_kinetic", "", plant.string_mu_kinetic, 0.0, 10.0, 0,
        "Kinetic friction coefficient along the string outside the stiction band (absolute, not a ratio)."),
    DBL("string.stiction_speed", "rad/s", plant.stiction_speed, 0.0, 1e3, 0,
        "Stiction band: a cell turning slower takes whatever torque stops it, up to the static level."),
    TEXT("section.*.length", "m", well.slot[0].length,
         "[section.NAME] length, or rest for the top section (well.depth minus the others). The preset columns show "
         "the first "
         "section listed in string.sections."),
    DBL("section.*.od", "m", well.slot[0].od, 0.0, 2.0, 0, "Outer diameter (a tube: with id)."),
    DBL("section.*.id", "m", well.slot[0].id, 0.0, 2.0, 0, "Inner diameter (< od)."),
    DBL("section.*.tool_joint_od", "m", well.slot[0].tool_joint_od, 0.0, 2.0, 0,
        "Tool-joint outer diameter: the contact radius is max(od, tool_joint_od) / 2."),
    DBL("section.*.polar_moment", "m^4", well.slot[0].polar_moment, 0.0, 1.0, 0,
        "Effective polar moment of area, instead of od/id (as published models give it)."),
    DBL("section.*.area", "m^2", well.slot[0].area, 0.0, 10.0, 0, "Effective steel area (weight), with polar_moment."),
    DBL("section.*.contact_radius", "m", well.slot[0].contact_radius, 0.0, 2.0, 0,
        "Effective contact radius (friction arm), with polar_moment."),
    DBL("section.*.g", "Pa", well.slot[0].g, 0.0, 1e12, 0, "Shear modulus; 0: plant.g."),
    DBL("section.*.rho", "kg/m^3", well.slot[0].rho, 0.0, 1e5, 0, "Density; 0: plant.rho."),
    DBL("section.*.damping", "N.m.s/rad/m", well.slot[0].damping, 0.0, 1e6, 0,
        "Distributed viscous damping of this section per metre (plant.damping is the pipe/BHA string's)."),
    DBL("topdrive.torque_tau", "s", plant.topdrive_tau, 0.0, 100.0, 0,
        "lumped, wave: the motor torque follows the command through a first-order lag of this time "
        "constant (0: at once)."),
    DBL("topdrive.torque_rate", "N.m/s", plant.topdrive_rate, 0.0, BIG, OPEN | CONFIG_INF_OK,
        "lumped, wave: rate limit of the motor torque (inf: none)."),
    DBL("topdrive.gear_ratio", "", plant.gear_ratio, 0.0, 1e3, OPEN,
        "lumped, wave: quill torque / motor torque; the command and the motor's limits are the motor's."),
    DBL("topdrive.motor_inertia", "kg.m^2", plant.motor_inertia, 0.0, BIG, 0,
        "lumped, wave: motor rotor inertia, seen at the quill as gear_ratio^2 x it on top of plant.j_top."),
    DBL("plant.bha_mass", "kg", plant.bha_mass, 0.0, BIG, OPEN, "rgd2dof: axial inertia M of the BHA."),
    DBL("rgd.a", "m", plant.rgd_a, 0.0, 2.0, OPEN, "rgd2dof: bit radius a of the bit-rock law."),
    DBL("rgd.epsilon", "Pa", plant.rgd_epsilon, 0.0, 1e10, OPEN, "rgd2dof: intrinsic specific energy of the rock."),
    DBL("rgd.zeta", "", plant.rgd_zeta, 0.0, 10.0, OPEN,
        "rgd2dof: ratio of the vertical to the horizontal cutting force."),
    DBL("rgd.sigma", "Pa", plant.rgd_sigma, 0.0, 1e10, 0, "rgd2dof: contact stress under the wear flats."),
    DBL("rgd.l", "m", plant.rgd_l, 0.0, 1.0, 0, "rgd2dof: total length of the wear flats (0: a sharp bit)."),
    DBL("rgd.mu", "", plant.rgd_mu, 0.0, 10.0, 0, "rgd2dof: friction coefficient of the wear flats on the rock."),
    DBL("rgd.gamma", "", plant.rgd_gamma, 0.0, 10.0, 0, "rgd2dof: bit geometry number of the frictional torque."),
    INT("rgd.blades", plant.rgd_blades, 1, 64, "rgd2dof: number of blades N (the delay is a 1/N revolution)."),
    DBL("rgd.min_rpm", "rpm", plant.rgd_min_rpm, 0.0, 1e4, OPEN,
        "rgd2dof: slowest mean bit speed over one blade interval the history covers (its size, set at "
        "start-up: 2 pi / (N min_rpm) / sim.dt samples). Time stuck does not count."),
    DBL("rgd.kick", "", plant.rgd_kick, 0.0, 10.0, 0,
        "rgd2dof: bit speed at t = 0 over the top speed; the history before is steady drilling (1: "
        "stays there)."),
    ENUM("hook.mode", plant.hook_mode, hook_choices,
         "rgd2dof, rgdwave: how the BHA is held. weight: bit.wob applied at the BHA (no axial string). driller: "
         "the BHA hangs on the string (rgd2dof: an axial spring E A / L of the pipe; rgdwave: the axial wave; its "
         "buoyed weight on the hook) from a block the auto-driller moves to hold bit.wob; the bit starts "
         "hook.height off bottom (docs/model.md \"The hook\")."),
    DBL("plant.young", "Pa", plant.young, 0.0, 1e12, OPEN,
        "Young's modulus E of the string (hook.mode = driller): rgd2dof's spring E A / L, rgdwave's axial wave "
        "speed sqrt(E / rho) and impedance A sqrt(E rho)."),
    DBL("hook.height", "m", plant.hook_height, 0.0, 1e3, 0,
        "hook.mode = driller: the bit above the bottom at t = 0 (0: touching it)."),
    DBL("hook.kp", "m/s/N", plant.hook_kp, 0.0, 1.0, 0,
        "Auto-driller: block speed per N of WOB error (setpoint bit.wob minus the WOB seen at the hook)."),
    DBL("hook.ki", "m/s^2/N", plant.hook_ki, 0.0, 1.0, 0, "Auto-driller: block speed per N.s of integrated WOB error."),
    DBL("hook.max_speed", "m/s", plant.hook_max_speed, 0.0, 10.0, OPEN,
        "Auto-driller: the block's speed limit, lowering and hoisting (off bottom it lowers at this speed)."),
};

const config_key *sim_config_keys(size_t *n)
{
    *n = sizeof keys / sizeof keys[0];
    return keys;
}

/* [section.NAME]: the slot's base, so that the keys' offsets into slot 0 land in its slot. */
static void *section_slot(void *target, const char *label, const char *origin)
{
    sim_config *sc = target;
    const int i = well_config_slot(&sc->well, label, origin);
    return i < 0 ? NULL : (char *)target + (size_t)i * sizeof(well_section_config);
}

int sim_config_register(config *cfg, sim_config *sc)
{
    return config_add_slot_table(cfg, keys, sizeof keys / sizeof keys[0], sc, section_slot);
}

/* Common base: seed-lab. */
static void base(sim_config *sc)
{
    memset(sc, 0, sizeof *sc);
    plant_params_default(&sc->plant);
    sc->drive.source = DRIVE_SINE;
    sc->drive.amplitude_nm = 1.2;
    sc->drive.period_s = 2.0;
    sc->drive.sine_pi = 3.1416;
    sc->drive.torque_nm = 0.0;
    sc->drive.speed_rpm = 40.0;
    sc->drive.ramp_s = 0.0;
    sc->drive.kp = 38e3;
    sc->drive.ki = 100e3;
    sc->drive.torque_max_nm = 60e3;
    sc->dt_s = 0.01;
    sc->duration_s = 24.0;
    sc->ssi_window_s = 20.0;
    sc->wob_n = 0.0;
    sc->friction_scale = 1.0;
}

/* Field presets: the stiff speed loop of Well B, then the plant's end inertias and damping
 * (no Coulomb terms: the bit friction is the Karnopp law). */
static plant_params *field(sim_config *sc, plant_model m, double j_top, double j_bit, double c_top, double c_bit)
{
    base(sc);
    sc->drive.source = DRIVE_SPEED;
    sc->drive.sine_pi = UNITS_PI;
    sc->drive.speed_rpm = 40.0;
    sc->drive.ramp_s = 5.0;
    sc->dt_s = 0.001;
    sc->duration_s = 120.0;
    sc->wob_n = 100e3;
    plant_params *p = &sc->plant;
    p->model = m;
    p->j_top = j_top;
    p->j_bit = j_bit;
    p->c_top = c_top;
    p->c_bit = c_bit;
    p->t_coulomb_top = p->t_coulomb_bit = 0.0;
    return p;
}

static void seed_lab(sim_config *sc)
{
    base(sc);
}

static void field_2dof(sim_config *sc)
{
    const well_data *w = &well_field_2dof;
    plant_params *p = field(sc, PLANT_TWODOF, w->j_top_kgm2, w->j_bha_kgm2, w->c_top_nms_per_rad, w->c_bit_nms_per_rad);
    p->k = w->k_nm_per_rad;
    p->c = w->c_nms_per_rad;
}

/* Well B as tubes: top-drive and bit inertias, geometry and material of the string. */
static void well_b_string(sim_config *sc, plant_model m)
{
    const well_data *w = &well_b;
    plant_params *p = field(sc, m, w->j_top_kgm2, w->j_bit_kgm2, w->c_top_nms_per_rad, w->c_bit_nms_per_rad);
    p->damping = w->damping_nms_per_rad_m;
    p->g = w->g_pa;
    p->rho = w->rho_kg_m3;
    p->pipe_od = w->pipe.od_m;
    p->pipe_id = w->pipe.id_m;
    p->pipe_length = w->pipe.length_m;
    p->bha_od = w->bha.od_m;
    p->bha_id = w->bha.id_m;
    p->bha_length = w->bha.length_m;
}

static void field_lumped(sim_config *sc)
{
    well_b_string(sc, PLANT_LUMPED);
}

static void field_wave(sim_config *sc)
{
    well_b_string(sc, PLANT_WAVE);
}

/* One [section.NAME] of a preset from a well row's tube. */
static void preset_section(sim_config *sc, const char *name, const well_tube *t, const char *length)
{
    const int i = well_config_slot(&sc->well, name, "");
    well_section_config *s = &sc->well.slot[i]; /* a preset's few sections always fit */
    snprintf(s->length, sizeof s->length, "%s", length);
    if (t->polar_moment_m4 > 0.0) {
        s->polar_moment = t->polar_moment_m4;
        s->area = t->area_m2;
        s->contact_radius = t->contact_radius_m;
    } else {
        s->od = t->od_m;
        s->id = t->id_m;
    }
    s->g = t->g_pa;
    s->damping = t->damping_nms_per_rad_m;
}

/* Well B as published, in its well: collar and pipe (the rest to 2500 m), friction along the
 * string, the stiff PI every 10 ms to 40 rpm. */
static plant_params *well_b_hole(sim_config *sc, double wob_n)
{
    const well_data *w = &well_b_published;
    plant_params *p = field(sc, PLANT_WAVE, w->j_top_kgm2, w->j_bit_kgm2, w->c_top_nms_per_rad, w->c_bit_nms_per_rad);
    sc->dt_s = 0.01;
    sc->drive.setpoint_filter_s = 1.0; /* their 1 s first-order filter on the setpoint */
    sc->wob_n = wob_n;
    p->g = w->g_pa;
    p->rho = w->rho_kg_m3;
    p->string_mu_static = w->hole.mu_static;
    p->string_mu_kinetic = w->hole.mu_kinetic;
    p->stiction_speed = w->hole.stiction_speed_rad_s;
    p->mud_density = w->hole.mud_density_kg_m3;
    p->side_force = PLANT_SIDE_WEIGHT;
    snprintf(sc->well.survey, sizeof sc->well.survey, "%s", w->hole.survey);
    snprintf(sc->well.sections, sizeof sc->well.sections, "collar pipe");
    sc->well.depth = w->pipe.length_m + w->bha.length_m;
    preset_section(sc, "collar", &w->bha, "230");
    preset_section(sc, "pipe", &w->pipe, "rest");
    return p;
}

static void wellb_offbottom(sim_config *sc)
{
    (void)well_b_hole(sc, 0.0);
}

static void wellb_drilling(sim_config *sc)
{
    (void)well_b_hole(sc, 100e3);
}

/* The published 3-DOF form of Richard, Germay & Detournay (2007) with the parameters of the
 * ulfjakob/AxialTorsionalDrillString scripts: 5" pipe of 2000 m (C = G I_p / L = 469.1 N.m/rad at
 * G 77 GPa) turned at exactly 60 rpm, the BHA, the bit, 100 kN applied. */
static void rgd_2dof(sim_config *sc)
{
    /* the imposed speed needs no top inertia: j_top is not used */
    plant_params *p = field(sc, PLANT_RGD2DOF, 1.0, 41.0, 0.0, 0.0);
    sc->drive.speed_rpm = 60.0;
    sc->drive.ramp_s = 0.0;
    sc->duration_s = 60.0;
    p->integrator = PLANT_SYMPLECTIC;
    p->k = 469.1;
    p->c = 0.0;
    p->bha_mass = 12e3;
    p->g = 77e9;
    p->pipe_od = 0.127;
    p->pipe_id = 0.108;
    p->pipe_length = 2000.0;
    p->bha_length = 0.0;
    p->rgd_kick = 1.01;
}

/* Well B's string (field-wave) with the RGD bit: the BHA's mass from its collars' steel (an
 * assumption: the source gives no axial data), the bit parameters of rgd-2dof. */
static void rgd_wave(sim_config *sc)
{
    well_b_string(sc, PLANT_RGDWAVE);
    const well_tube *b = &well_b.bha;
    sc->plant.bha_mass = well_b.rho_kg_m3 * UNITS_PI / 4.0 * (b->od_m * b->od_m - b->id_m * b->id_m) * b->length_m;
    sc->duration_s = 60.0;
}

/* The hook of the rgd presets: in mud of 1200 kg/m^3, the pipe, the height and the auto-driller
 * of plant_params_default (200 GPa steel, 0.25 m off bottom, about 5 s on rgd-hook's string). */
static void on_the_hook(plant_params *p)
{
    p->hook_mode = PLANT_HOOK_DRILLER;
    p->mud_density = 1200.0;
}

static void rgd_hook(sim_config *sc)
{
    rgd_2dof(sc);
    on_the_hook(&sc->plant);
}

/* rgd-wave on the hook: the axial wave on the same cells, the collars' mass in it, so the lumped
 * mass at the bit is the bit's and a near-bit sub's (1000 kg, an assumption). */
static void rgd_wave_hook(sim_config *sc)
{
    rgd_wave(sc);
    on_the_hook(&sc->plant);
    sc->plant.bha_mass = 1000.0;
}

typedef struct preset_def {
    preset_info info;
    void (*apply)(sim_config *sc);
} preset_def;

static const preset_def presets[] = {
    {{"seed-lab", "the seed's lab model: seed2dof, RK4, h = 0.01 s, sine T_max 1.2 N.m, T 2 s, 24 s"}, seed_lab},
    {{"field-2dof", "twodof with the Navarro-Lopez field set, stiff PI speed drive"}, field_2dof},
    {{"field-lumped", "Well B (2500 m, 230 m BHA) as 100 lumped segments, stiff PI speed drive"}, field_lumped},
    {{"field-wave", "Well B (2500 m, 230 m BHA) as a wave model, stiff PI speed drive"}, field_wave},
    {{"wellb-offbottom",
      "Aarsnes & Shor's Well B as published, 60 deg tangent, friction along the string, bit off "
      "bottom, stiff PI every 10 ms to 40 rpm"},
     wellb_offbottom},
    {{"wellb-drilling", "wellb-offbottom on bottom: 100 kN WOB and the Karnopp bit law"}, wellb_drilling},
    {{"rgd-2dof",
      "Richard-Germay-Detournay 3-DOF: top at exactly 60 rpm, 2000 m of 5\" pipe as a spring, BHA, "
      "RGD bit, 100 kN applied"},
     rgd_2dof},
    {{"rgd-wave", "field-wave (Well B, stiff PI to 40 rpm) with the RGD bit on the BHA's mass, 100 kN applied, 60 s"},
     rgd_wave},
    {{"rgd-hook",
      "rgd-2dof on a hook: the pipe as an axial spring, the auto-driller holds 100 kN, the bit starts 0.25 m "
      "off bottom, tags and drills"},
     rgd_hook},
    {{"rgd-wave-hook",
      "rgd-wave on a hook: the axial wave string on the same cells, the auto-driller holds 100 kN, the bit "
      "starts 0.25 m off bottom"},
     rgd_wave_hook},
};

size_t preset_count(void)
{
    return sizeof presets / sizeof presets[0];
}

const preset_info *preset_at(size_t i)
{
    return i < preset_count() ? &presets[i].info : NULL;
}

int preset_apply(const char *name, sim_config *sc)
{
    char msg[160];
    for (size_t i = 0; i < preset_count(); i++) {
        if (strcmp(presets[i].info.name, name) == 0) {
            presets[i].apply(sc);
            return sim_config_resolve(NULL, sc, msg, sizeof msg) < 0 ? -EINVAL : 0; /* the table's own data */
        }
    }
    return -ENOENT;
}

int sim_config_resolve(const config *cfg, sim_config *sc, char *msg, size_t msg_len)
{
    sc->plant.omega_top = units_rad_s(sc->drive.speed_rpm); /* rgd2dof's imposed top speed */
    const well_config_origins o = {
        cfg ? config_origin(cfg, "well.survey") : "", cfg ? config_origin(cfg, "well.survey_file") : "",
        cfg ? config_origin(cfg, "well.depth") : "", cfg ? config_origin(cfg, "string.sections") : ""};
    return well_config_resolve(&sc->well, &o, &sc->plant, msg, msg_len);
}

/* A plant refusal with the key as configured: a section's by its name and where it was set. */
static void plant_refusal(const config *cfg, const sim_config *sc, const plant_diag *pd, char *msg, size_t msg_len)
{
    char why[256];
    const char *origin = "";
    const int slot = pd->param >= PLANT_PARAM_SECTION_LENGTH && pd->param <= PLANT_PARAM_SECTION_DAMPING
        ? well_config_section_at(&sc->well, pd->index)
        : -1;
    if (slot >= 0) {
        char key[80];
        const char *field = strrchr(plant_param_key(pd->param), '.') + 1;
        snprintf(key, sizeof key, "section.%s.%s", sc->well.slot[slot].name, field);
        plant_diag_format_as(pd, key, why, sizeof why);
        origin = sc->well.slot[slot].origin;
    } else {
        plant_diag_format(pd, why, sizeof why);
        /* where the refused key was set, else where the key it was checked against was */
        origin = cfg ? config_origin(cfg, plant_param_key(pd->param)) : "";
        if (origin[0] == '\0' && cfg && pd->other != PLANT_PARAM_NONE) {
            origin = config_origin(cfg, plant_param_key(pd->other));
        }
    }
    snprintf(msg, msg_len, "%s%s%s", origin, origin[0] ? ": " : "", why);
}

int sim_config_check(const config *cfg, const sim_config *sc, char *msg, size_t msg_len)
{
    plant_diag pd;
    int rc = plant_validate(&sc->plant, sc->dt_s, &pd);
    if (rc < 0) {
        plant_refusal(cfg, sc, &pd, msg, msg_len);
        return rc;
    }
    drive d;
    rc = drive_init(&d, &sc->drive);
    if (rc < 0 && sc->drive.source == DRIVE_TRACE) {
        const char *origin = cfg ? config_origin(cfg, "drive.source") : "";
        snprintf(msg, msg_len, "%s%sdrive.source=trace needs drive.trace (a candump -L log)", origin,
                 origin[0] ? ": " : "");
        return rc;
    }
    if (rc < 0) {
        snprintf(msg, msg_len, "drive.%s: invalid parameters for drive.source=%s",
                 sc->drive.source == DRIVE_SPEED ? "kp/ki/torque_max/ramp" : "amplitude/period",
                 drive_source_name(sc->drive.source));
        return rc;
    }
    return 0;
}
