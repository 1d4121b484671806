/*
 * dfw_opts.c - see dfw_opts.h.
 */
#include "dfw_opts.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "config/config.h"
#include "config/wells.h"
#include "dbc/e2e.h"
#include "units.h"

/* rpm -> rad/s as this file has always multiplied: by 2 pi / 60 */
#define RAD_S_PER_RPM (UNITS_TWO_PI / 60.0)

/* An option: its typed value and range as a configuration key (the one engine, config.h;
 * the key's name is the option without "--"), and the argument's name in --help (NULL: a flag,
 * CONFIG_BOOL, set by its presence). */
typedef struct dfw_opt {
    config_key key;
    const char *arg;
} dfw_opt;

static const char *const law_choices[] = {"pi", "softtorque", "ztorque", NULL};
static const char *const zt_choices[] = {"estimate", "torque-sub", NULL};
/* --overrun: in clk_overrun_policy order */
static const char *const overrun_choices[] = {"catch-up", "skip", NULL};
static const char *const setpoint_choices[] = {"cli", "bus", NULL};
/* in enum dfw_protocol / enum dfw_co_mode order */
static const char *const protocol_choices[] = {"dbc", "cia402", NULL};
static const char *const co_mode_choices[] = {"cst", "csv", NULL};
static const char *const hb_clock_choices[] = {"wall", "sim", NULL};
/* --string NAME: the rows of config/wells.h, in enum dfw_string order */
static const char *const string_choices[] = {"5in-dp", "field-2dof", "well-b", NULL};
static const well_data *const string_wells[] = {&well_5in_dp, &well_field_2dof, &well_b};
_Static_assert(sizeof string_wells / sizeof string_wells[0] == DFW_STRING_WELL_B + 1, "one well per --string");
_Static_assert(sizeof(enum fw_law) == sizeof(int) && sizeof(enum fw_zt_source) == sizeof(int) &&
                   sizeof(enum dfw_string) == sizeof(int) && sizeof(clk_overrun_policy) == sizeof(int),
               "choice options are stored as int");
_Static_assert(FW_LAW_ZTORQUE == 2 && FW_ZT_TORQUE_SUB == 1 && CLK_OVERRUN_SKIP == 1, "choices in enum order");
_Static_assert(DFW_PROTOCOL_CIA402 == 1 && DFW_CO_CSV == 1, "choices in enum order");
_Static_assert(E2E_MAX_DELTA_LIMIT == 14u, "--max-delta's help says 1..14");

/* clang-format would turn the braced row of each macro into a block: */
/* clang-format off */
#define OFF(field) offsetof(dfw_opts, field)
#define TEXT(name, field, arg, help) {{name, CONFIG_STRREF, "", OFF(field), 0, 0, 0, 0, NULL, help}, arg}
#define FLAG(name, field, help) {{name, CONFIG_BOOL, "", OFF(field), 0, 0, 0, 0, NULL, help}, NULL}
#define CHOICE(name, field, choices, arg, help) \
    {{name, CONFIG_ENUM, "", OFF(field), 0, 0, 0, 0, choices, help}, arg}
#define NUM(name, field, arg, unit, lo, hi, flags, help) \
    {{name, CONFIG_DOUBLE, unit, OFF(field), 0, lo, hi, flags, NULL, help}, arg}
#define WHOLE(name, field, lo, hi, help) \
    {{name, CONFIG_INT, "", OFF(field), sizeof(long), lo, hi, 0, NULL, help}, "N"}
/* clang-format on */
#define OPEN CONFIG_MIN_OPEN
#define ANY HUGE_VAL

/* Rows in --help order. */
static const dfw_opt opts[] = {
    TEXT("iface", iface, "IFACE", "CAN interface (required), e.g. vcan0"),
    CHOICE("law", law, law_choices, "LAW", "pi | softtorque | ztorque (required)"),
    NUM("speed-rpm", speed_rpm, "N", "rpm", -327.67, 327.67, 0,
        "[rpm] top-drive speed setpoint (required), within TD_SpeedCmd's +-327.67"),
    CHOICE("setpoint", setpoint_bus, setpoint_choices, "SRC",
           "cli | bus: follow the driller's setpoint in TD_SETPOINT (--speed-rpm until the first frame; "
           "default cli: --speed-rpm throughout)"),
    CHOICE("protocol", protocol, protocol_choices, "PROTO",
           "dbc: TD_CMD/TD_FB of the catalog (default) | cia402: CANopen master of a CiA 402 drive node"),
    WHOLE("node-id", node_id, 1, 127, "[-] cia402: the drive's node id, 1..127 (default 1)"),
    CHOICE("mode", co_mode, co_mode_choices, "MODE",
           "cia402: cst (law torque as target torque, RPDO1; default) | csv (law as speed setpoint, RPDO2)"),
    WHOLE("master-id", master_id, 1, 127,
          "[-] cia402: the master's heartbeat id 0x700+N that the node watches, 1..127 (default 127)"),
    CHOICE("heartbeat-clock", hb_sim, hb_clock_choices, "CLOCK",
           "cia402: the master's heartbeat on the wall clock (default) | sim: counted in SYNC periods, for a node "
           "whose supervision runs on simulated time (drillhil test's lockstep CANopen scenarios)"),
    FLAG("lockstep", lockstep,
         "wait for each TD_FB and answer it with exactly one TD_CMD; cia402: the next SYNC as soon as the "
         "TPDOs of the last are in (default: realtime)"),
    CHOICE("overrun", overrun, overrun_choices, "POLICY",
           "realtime, a late wake-up: skip (count the missed periods, resume on the grid; default) or "
           "catch-up (count them and run them at once, at most 100)"),
    TEXT("dbc", dbc, "FILE",
         "message catalog (default dbc/drillstring.dbc, else <exe>/../share/drillhil/drillstring.dbc)"),
    CHOICE("string", string, string_choices, "NAME",
           "tuning preset: 5in-dp | field-2dof | well-b (default 5in-dp, see docs/firmware.md)"),
    NUM("pipe-od", pipe_od_m, "M", "m", 0, ANY, OPEN, "[m] pipe outer diameter (5in-dp: 0.127)"),
    NUM("pipe-id", pipe_id_m, "M", "m", 0, ANY, 0, "[m] pipe inner diameter (5in-dp: 0.1086)"),
    NUM("pipe-length", pipe_length_m, "M", "m", 0, ANY, OPEN, "[m] pipe length (5in-dp: 2000)"),
    NUM("g", g_pa, "PA", "Pa", 0, ANY, OPEN, "[Pa] shear modulus (5in-dp: 79.3e9)"),
    NUM("rho", rho_kg_m3, "KG_M3", "kg/m^3", 0, ANY, OPEN, "[kg/m^3] steel density (7850)"),
    NUM("bha-inertia", bha_inertia_kgm2, "KGM2", "kg m^2", 0, ANY, OPEN,
        "[kg m^2] lumped BHA inertia (5in-dp: 259; well-b: its collars and bit, 317.6)"),
    NUM("bha-od", bha_od_m, "M", "m", 0, ANY, OPEN,
        "[m] collar outer diameter: BHA inertia from collar geometry (with --bha-length)"),
    NUM("bha-id", bha_id_m, "M", "m", 0, ANY, 0, "[m] collar inner diameter (default 0)"),
    NUM("bha-length", bha_length_m, "M", "m", 0, ANY, OPEN, "[m] collar length"),
    NUM("j-td", j_td_kgm2, "KGM2", "kg m^2", 0, ANY, OPEN, "[kg m^2] top-drive inertia (2900; field-2dof: 2122)"),
    NUM("kp", kp, "NMS_RAD", "N m s/rad", 0, ANY, 0,
        "[N m s/rad] proportional gain (default from the tuning: 50 zeta, softtorque 4 zeta)"),
    NUM("ki", ki, "NM_RAD", "N m/rad", 0, ANY, 0,
        "[N m/rad] integral gain (default 5 J_TD, softtorque (2 pi f_t)^2 (J_TD - J_comp))"),
    NUM("j-comp", j_comp_kgm2, "KGM2", "kg m^2", 0, ANY, 0,
        "[kg m^2] softtorque inertia compensation, < J_TD (default 0)"),
    NUM("kz", kz, "K", "", 0, 1, OPEN, "[-] ztorque tuning factor, 0 < kz <= 1 (default 0.25)"),
    NUM("ft-hz", ft_hz, "HZ", "Hz", 0, ANY, 0,
        "[Hz] softtorque tuning frequency (default 0 = the string's first torsional frequency)"),
    CHOICE("zt-source", zt_source, zt_choices, "SRC",
           "ztorque string torque: estimate | torque-sub (default estimate)"),
    NUM("torque-max", torque_max_nm, "NM", "N m", 0, 200000, OPEN,
        "[N m] torque command limit, <= 200000 (default 60000)"),
    NUM("torque-rate", torque_rate_nm_s, "NM_S", "N m/s", 0, ANY, OPEN | CONFIG_INF_OK,
        "[N m/s] torque rate limit, inf = none (default 100000)"),
    NUM("speed-ramp", speed_ramp_rpm_s, "RPM_S", "rpm/s", 0, ANY, OPEN | CONFIG_INF_OK,
        "[rpm/s] setpoint ramp, inf = step (default 9.549 = 1 rad/s^2)"),
    NUM("duration", duration_s, "S", "s", 0, 1e9, 0,
        "[s] stop after this drive time; lockstep: after round(S / period) TD_CMD (default 0 = until SIGINT/SIGTERM)"),
    NUM("period-ms", period_ms, "MS", "ms", 0, 10000, OPEN,
        "[ms] control period (default: TD_CMD's GenMsgCycleTime in the DBC, 10)"),
    NUM("fb-timeout-ms", fb_timeout_ms, "MS", "ms", 0, 1e7, OPEN,
        "[ms] TD_FB freshness: age beyond which feedback is stale (default 5 periods); realtime wall-clock, "
        "lockstep counted in periods (round(MS / period) periods without a TD_FB: deterministic)"),
    NUM("fb-wait-ms", fb_wait_ms, "MS", "ms", 0, 1e7, OPEN,
        "[ms] lockstep: wall-clock wait for a TD_FB after a good one, then its period runs without one (default 1000)"),
    NUM("fb-silence-wait-ms", fb_silence_wait_ms, "MS", "ms", 0, 1e7, OPEN,
        "[ms] lockstep: the same wait once a period went without TD_FB (the emulator silent; default --fb-wait-ms)"),
    NUM("start-timeout-ms", start_timeout_ms, "MS", "ms", 0, 1e7, OPEN,
        "[ms] wall-clock wait for the first TD_FB, then exit 1 (default 10000)"),
    WHOLE("max-delta", max_delta, 1, E2E_MAX_DELTA_LIMIT,
          "[frames] largest TD_FB counter step accepted, 1..14 (default 1: no frame may be lost)"),
    WHOLE("auto-reset", auto_reset, 0, 1e6,
          "[frames] leave the safe state after N consecutive good TD_FB (default 0 = never: latched)"),
    TEXT("csv", csv, "FILE", "per-period log: t_s,speed_ref_rpm,speed_meas_rpm,torque_meas_nm,torque_cmd_nm,flags"),
    FLAG("quiet", quiet, "no start and summary lines (faults still reported)"),
};
#define N_OPTS (sizeof opts / sizeof opts[0])
_Static_assert(N_OPTS <= sizeof(((dfw_opts *)0)->given) / sizeof(bool), "given[] too small");

/* getopt_long's value of option i: above every character, so that 'h', '?' and ':' stay apart */
#define OPT_VAL(i) (256 + (int)(i))

static void usage(FILE *out)
{
    fprintf(out,
            "usage: drive-fw --iface IFACE --law pi|softtorque|ztorque --speed-rpm N [--lockstep] [options]\n"
            "       drive-fw --protocol cia402 --node-id N [--mode cst|csv] --iface IFACE --law LAW --speed-rpm N ...\n"
            "\n"
            "Simulated top-drive controller firmware: sends TD_CMD (TORQUE mode, E2E counter and\n"
            "CRC) every period and reads TD_FB; stale or corrupt TD_FB (freshness, CRC, counter,\n"
            "TD_FbStatus) puts it in the safe state: the torque ramps to zero (docs/firmware.md).\n"
            "--protocol cia402: a CANopen master instead: waits for the node's boot-up, configures it\n"
            "by SDO, starts it by NMT, walks CiA 402 to OPERATION ENABLED, then SYNC + RPDO every\n"
            "period with the law's torque (cst) or speed setpoint (csv); a FAULT gets a fault reset.\n"
            "Exit status: 0 duration reached or SIGINT/SIGTERM, 1 bus error, no TD_FB or boot-up, or a\n"
            "failed CANopen set-up (the SDO abort code named), 2 bad usage.\n"
            "\n");
    for (size_t i = 0; i < N_OPTS; i++) {
        char left[40];
        snprintf(left, sizeof left, "--%s%s%s", opts[i].key.name, opts[i].arg ? " " : "",
                 opts[i].arg ? opts[i].arg : "");
        fprintf(out, "  %-24s %s\n", left, opts[i].key.doc);
    }
    fprintf(out, "  %-24s %s\n", "-h, --help", "this text");
}

static void set_defaults(dfw_opts *o)
{
    memset(o, 0, sizeof *o);
    o->law = FW_LAW_PI;
    o->zt_source = FW_ZT_ESTIMATE;
    o->string = DFW_STRING_5IN_DP;
    o->overrun = CLK_OVERRUN_SKIP;
    o->kz = 0.25;
    o->torque_max_nm = 60000.0;
    o->torque_rate_nm_s = 100000.0;
    o->speed_ramp_rpm_s = 1.0 / RAD_S_PER_RPM;
    o->start_timeout_ms = 10000.0;
    o->fb_wait_ms = 1000.0;
    o->max_delta = 1;
    o->node_id = 1;
    o->master_id = 127;
}

/* The options that belong to one protocol only, and the node ids. */
static bool check_protocol(const dfw_opts *o, FILE *err)
{
    static const char *const co_only[] = {"node-id", "mode", "master-id"};
    static const char *const dbc_only[] = {"dbc", "max-delta", "fb-wait-ms", "fb-silence-wait-ms"};
    const bool co = o->protocol == DFW_PROTOCOL_CIA402;
    const char *const *other = co ? dbc_only : co_only;
    const size_t n = co ? sizeof dbc_only / sizeof dbc_only[0] : sizeof co_only / sizeof co_only[0];
    for (size_t k = 0; k < n; k++) {
        if (dfw_opts_given(o, other[k])) {
            fprintf(err, "drive-fw: --%s does not apply to --protocol %s\n", other[k], co ? "cia402" : "dbc");
            return false;
        }
    }
    if (!co) {
        return true;
    }
    /* nothing of the catalog is on a CANopen bus: no TD_SETPOINT, no torque sub */
    if (o->setpoint_bus) {
        fprintf(err, "drive-fw: --setpoint bus: TD_SETPOINT is not on a CANopen bus (--protocol cia402)\n");
        return false;
    }
    if (o->zt_source == FW_ZT_TORQUE_SUB) {
        fprintf(err,
                "drive-fw: --zt-source torque-sub: a CiA 402 node reports no torque-sub reading; "
                "use estimate (--protocol cia402)\n");
        return false;
    }
    if (o->master_id == o->node_id) {
        fprintf(err, "drive-fw: --master-id %ld: must differ from --node-id\n", o->master_id);
        return false;
    }
    return true;
}

static void long_options(struct option *lo)
{
    for (size_t i = 0; i < N_OPTS; i++) {
        lo[i] = (struct option){opts[i].key.name, opts[i].arg ? required_argument : no_argument, NULL, OPT_VAL(i)};
    }
    lo[N_OPTS] = (struct option){"help", no_argument, NULL, 'h'};
    lo[N_OPTS + 1] = (struct option){NULL, 0, NULL, 0};
}

/* One option of the table with its value (NULL for a flag). */
static bool take(dfw_opts *o, size_t i, const char *val, FILE *err)
{
    char why[160];
    if (o->given[i]) {
        fprintf(err, "drive-fw: --%s given twice\n", opts[i].key.name);
        return false;
    }
    o->given[i] = true;
    if (config_parse(&opts[i].key, o, val ? val : "true", why, sizeof why) < 0) {
        fprintf(err, "drive-fw: --%s: %s\n", opts[i].key.name, why);
        return false;
    }
    return true;
}

enum dfw_parse dfw_opts_parse(dfw_opts *o, int argc, char **argv, FILE *out, FILE *err)
{
    struct option lo[N_OPTS + 2];
    set_defaults(o);
    long_options(lo);
    optind = 0; /* glibc: start afresh, whatever parsed before */
    for (;;) {
        /* '+': options end at the first other argument; ':': errors come back to report_bad */
        const int c = getopt_long(argc, argv, "+:h", lo, NULL);
        if (c == -1) {
            break;
        }
        if (c == 'h') {
            usage(out);
            return DFW_PARSE_HELP;
        }
        if (c < OPT_VAL(0)) {
            char msg[200];
            config_getopt_error(c, argv, lo, msg, sizeof msg);
            fprintf(err, "drive-fw: %s\n", msg);
            return DFW_PARSE_BAD;
        }
        if (!take(o, (size_t)(c - OPT_VAL(0)), optarg, err)) {
            return DFW_PARSE_BAD;
        }
    }
    if (optind < argc) {
        fprintf(err, "drive-fw: unexpected argument '%s' (see --help)\n", argv[optind]);
        return DFW_PARSE_BAD;
    }
    static const char *const required[] = {"iface", "law", "speed-rpm"};
    for (size_t k = 0; k < sizeof required / sizeof required[0]; k++) {
        if (!dfw_opts_given(o, required[k])) {
            fprintf(err, "drive-fw: --%s is required (see --help)\n", required[k]);
            return DFW_PARSE_BAD;
        }
    }
    return check_protocol(o, err) ? DFW_PARSE_OK : DFW_PARSE_BAD;
}

bool dfw_opts_given(const dfw_opts *o, const char *name)
{
    for (size_t k = 0; k < N_OPTS; k++) {
        if (strcmp(opts[k].key.name, name) == 0) {
            return o->given[k];
        }
    }
    return false;
}

static const char *tune_param_option(enum fw_tune_param p)
{
    switch (p) {
    case FW_TUNE_PARAM_PIPE_OD:
        return "--pipe-od";
    case FW_TUNE_PARAM_PIPE_ID:
        return "--pipe-id (must be < --pipe-od)";
    case FW_TUNE_PARAM_PIPE_G:
        return "--g";
    case FW_TUNE_PARAM_PIPE_RHO:
        return "--rho";
    case FW_TUNE_PARAM_PIPE_LENGTH:
        return "--pipe-length";
    case FW_TUNE_PARAM_BHA_INERTIA:
        return "--bha-inertia";
    case FW_TUNE_PARAM_BHA_OD:
        return "--bha-od";
    case FW_TUNE_PARAM_BHA_ID:
        return "--bha-id (must be < --bha-od)";
    case FW_TUNE_PARAM_BHA_RHO:
        return "--rho";
    case FW_TUNE_PARAM_BHA_LENGTH:
        return "--bha-length";
    case FW_TUNE_PARAM_NONE:
        break;
    }
    return "the string data";
}

const char *dfw_opts_param_option(enum fw_param p)
{
    switch (p) {
    case FW_PARAM_DT:
        return "--period-ms";
    case FW_PARAM_J_TD:
        return "--j-td";
    case FW_PARAM_KP:
        return "--kp";
    case FW_PARAM_KI:
        return "--ki";
    case FW_PARAM_J_COMP:
        return "--j-comp";
    case FW_PARAM_ZETA:
        return "the string data (impedance)";
    case FW_PARAM_KZ:
        return "--kz";
    case FW_PARAM_ZT_SOURCE:
        return "--zt-source";
    case FW_PARAM_TORQUE_MAX:
        return "--torque-max";
    case FW_PARAM_TORQUE_RATE:
        return "--torque-rate";
    case FW_PARAM_SPEED_RAMP:
        return "--speed-ramp";
    case FW_PARAM_LAW:
        return "--law";
    case FW_PARAM_NONE:
    case FW_PARAM_ENC_FC:
    case FW_PARAM_VFD_FC:
    case FW_PARAM_ACC_FC:
    case FW_PARAM_HP_FC:
    case FW_PARAM_LP_FC:
    case FW_PARAM_TORQUE_MIN:
    case FW_PARAM_SAFE_RAMP:
    case FW_PARAM_COUNT:
        break;
    }
    return NULL;
}

/* The string of a tubular well as the tuning sees it. The lumped BHA is everything below the
 * pipe as the emulated plant has it: rho I_p L of the collars plus the bit. */
static fw_string_data well_string(const well_data *w)
{
    fw_string_data d;
    memset(&d, 0, sizeof d);
    d.pipe = (fw_tube){.od_m = w->pipe.od_m,
                       .id_m = w->pipe.id_m,
                       .shear_modulus_pa = w->g_pa,
                       .density_kg_m3 = w->rho_kg_m3,
                       .length_m = w->pipe.length_m};
    d.bha_inertia_kgm2 = w->bha.length_m > 0.0
        ? w->rho_kg_m3 * fw_tune_polar_moment(w->bha.od_m, w->bha.id_m) * w->bha.length_m + w->j_bit_kgm2
        : w->bha_inertia_kgm2;
    return d;
}

int dfw_opts_string_data(enum dfw_string s, fw_string_data *d)
{
    if ((unsigned)s > (unsigned)DFW_STRING_WELL_B || string_wells[s]->pipe.length_m <= 0.0) {
        return -EINVAL;
    }
    *d = well_string(string_wells[s]);
    return 0;
}

static const char *const pipe_opts[] = {"pipe-od",     "pipe-id", "pipe-length", "g",         "rho",
                                        "bha-inertia", "bha-od",  "bha-id",      "bha-length"};

/* field-2dof: a lumped model, no pipe data to override. */
static int lumped_props(const dfw_opts *o, const well_data *w, fw_config *cfg, fw_string_props *props, FILE *err)
{
    for (size_t k = 0; k < sizeof pipe_opts / sizeof pipe_opts[0]; k++) {
        if (dfw_opts_given(o, pipe_opts[k])) {
            fprintf(err, "drive-fw: --%s does not apply to --string field-2dof (a lumped model without pipe data)\n",
                    pipe_opts[k]);
            return -EINVAL;
        }
    }
    (void)fw_tune_lumped(w->k_nm_per_rad, w->j_bha_kgm2, props);
    cfg->j_td_kgm2 = w->j_top_kgm2;
    return 0;
}

/* The BHA: the preset's, --bha-inertia, or the collar geometry. */
static int bha_data(const dfw_opts *o, fw_string_data *d, FILE *err)
{
    const bool collars = dfw_opts_given(o, "bha-od") || dfw_opts_given(o, "bha-id") || dfw_opts_given(o, "bha-length");
    if (collars && dfw_opts_given(o, "bha-inertia")) {
        fprintf(
            err,
            "drive-fw: --bha-inertia and the collar geometry (--bha-od/--bha-id/--bha-length) exclude each other\n");
        return -EINVAL;
    }
    if (collars) {
        if (!dfw_opts_given(o, "bha-od") || !dfw_opts_given(o, "bha-length")) {
            fprintf(err, "drive-fw: %s: the collar geometry needs both --bha-od and --bha-length\n",
                    dfw_opts_given(o, "bha-od") ? "--bha-length" : "--bha-od");
            return -EINVAL;
        }
        d->bha_inertia_kgm2 = 0.0;
        d->bha = (fw_tube){.od_m = o->bha_od_m,
                           .id_m = o->bha_id_m,
                           .shear_modulus_pa = d->pipe.shear_modulus_pa,
                           .density_kg_m3 = d->pipe.density_kg_m3,
                           .length_m = o->bha_length_m};
    } else if (dfw_opts_given(o, "bha-inertia")) {
        d->bha_inertia_kgm2 = o->bha_inertia_kgm2;
    }
    return 0;
}

/* A tubular well: its pipe data, each overridable by its option. */
static int tube_props(const dfw_opts *o, const well_data *w, fw_config *cfg, fw_string_props *props, FILE *err)
{
    fw_string_data d = well_string(w);
    if (dfw_opts_given(o, "pipe-od"))
        d.pipe.od_m = o->pipe_od_m;
    if (dfw_opts_given(o, "pipe-id"))
        d.pipe.id_m = o->pipe_id_m;
    if (dfw_opts_given(o, "pipe-length"))
        d.pipe.length_m = o->pipe_length_m;
    if (dfw_opts_given(o, "g"))
        d.pipe.shear_modulus_pa = o->g_pa;
    if (dfw_opts_given(o, "rho"))
        d.pipe.density_kg_m3 = o->rho_kg_m3;
    if (bha_data(o, &d, err) != 0) {
        return -EINVAL;
    }
    enum fw_tune_param bad = FW_TUNE_PARAM_NONE;
    if (fw_tune_string(&d, props, &bad) != 0) {
        fprintf(err, "drive-fw: %s: rejected by the tuning (docs/firmware.md, \"Tuning from pipe data\")\n",
                tune_param_option(bad));
        return -EINVAL;
    }
    cfg->j_td_kgm2 = w->j_top_kgm2;
    return 0;
}

int dfw_opts_config(const dfw_opts *o, double dt_s, fw_config *cfg, fw_string_props *props, FILE *err)
{
    (void)fw_config_defaults(cfg);
    cfg->dt_s = dt_s;
    const well_data *w = string_wells[o->string];
    const int rc = o->string == DFW_STRING_FIELD_2DOF ? lumped_props(o, w, cfg, props, err)
                                                      : tube_props(o, w, cfg, props, err);
    if (rc != 0) {
        return rc;
    }
    if (dfw_opts_given(o, "j-td"))
        cfg->j_td_kgm2 = o->j_td_kgm2;
    cfg->j_comp_kgm2 = o->j_comp_kgm2;
    if (cfg->j_comp_kgm2 >= cfg->j_td_kgm2) {
        fprintf(err, "drive-fw: --j-comp: %g must be below J_TD = %g kg m^2\n", cfg->j_comp_kgm2, cfg->j_td_kgm2);
        return -EINVAL;
    }
    if (fw_tune_gains(o->law, props, o->ft_hz, cfg) != 0) {
        fprintf(err, "drive-fw: --ft-hz / string data: the gains cannot be derived\n");
        return -EINVAL;
    }
    if (dfw_opts_given(o, "kp"))
        cfg->kp_nms_per_rad = o->kp;
    if (dfw_opts_given(o, "ki"))
        cfg->ki_nm_per_rad = o->ki;
    cfg->kz = o->kz;
    cfg->zt_source = o->zt_source;
    cfg->torque_max_nm = o->torque_max_nm;
    cfg->torque_rate_nm_per_s = o->torque_rate_nm_s;
    cfg->speed_ramp_rad_per_s2 = o->speed_ramp_rpm_s * RAD_S_PER_RPM;
    return 0;
}
