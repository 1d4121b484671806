/*
 * fw_plant_sweep: the firmware core (firmware-sim/core) against a plant model, offline, with the
 * HIL loop's coupling and no bus: the tool that chose the demo's operating point (docs/model.md,
 * "Demo operating point") and the engine of tests/integration/test_fw_plant_offline.sh.
 *
 * Coupling, as in src/sim/loop.c under lockstep: every command period (10 ms) the controller
 * reads the top-drive speed and the torque-sub torque (plant_outputs.torque_string_nm) as they
 * are at the end of the previous period, passed through the DBC's TD_FB encoding (so quantised
 * to its resolution), and its command, through TD_CMD's encoding, is held on
 * plant_input.torque_motor_nm for the period's sim.dt plant steps. The SSI meter takes one bit
 * speed per period, as the loop's does.
 *
 * The gains come from the preset's own plant data (fw_tune_string on pipe and BHA geometry,
 * J_TD = plant.j_top) through fw_tune_gains, unless --kp/--ki override them.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config/config.h"
#include "config/preset.h"
#include "dbc/dbc.h"
#include "firmware-sim/core/fw.h"
#include "firmware-sim/core/fw_tune.h"
#include "plant/plant.h"
#include "sim/ssi.h"

#define PROG "fw_plant_sweep"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: " PROG " [--preset NAME] [--law pi|softtorque|ztorque] [--rpm N] [--wob KN]\n"
            "       [--duration S] [--kz K] [--zt-source estimate|torque-sub] [--ft-hz F]\n"
            "       [--jcomp KGM2] [--kp NMS] [--ki NM] [--lp-hz F] [--torque-rate NMS]\n"
            "       [--speed-ramp A] [--period S] [--dbc FILE]\n"
            "       [--set section.key=value]... [--csv FILE]\n\n"
            "Runs the firmware core against a plant preset offline with the HIL loop's timing\n"
            "and prints, over the last sim.ssi_window seconds (20 s in the field presets):\n"
            "  law=... rpm=... wob_kn=... ssi=... bit_rpm_min=... bit_rpm_max=... stuck_frac=...\n"
            "  --preset NAME   plant preset (default field-wave)\n"
            "  --law L         controller law (default pi)\n"
            "  --rpm N         speed setpoint [rpm] (default the preset's drive.speed_rpm)\n"
            "  --wob KN        weight on bit [kN] (default the preset's bit.wob)\n"
            "  --duration S    simulated time [s] (default the preset's sim.duration)\n"
            "  --kz K          Z-Torque k_z, 0 < K <= 1 (default 0.25, NORCE; see docs/model.md)\n"
            "  --zt-source S   Z-Torque torque signal (default torque-sub)\n"
            "  --ft-hz F       SoftTorque tuning frequency (default 0: the string's f_1)\n"
            "  --jcomp J       SoftTorque inertia compensation [kg.m^2] (default 0)\n"
            "  --kp/--ki       override the tuned gains [N.m.s/rad], [N.m/rad]\n"
            "  --lp-hz F       Z-Torque string-torque low-pass corner (default 200, NORCE's 5 ms)\n"
            "  --torque-rate R torque rate limit [N.m/s] (default 1e5; 0 = none)\n"
            "  --speed-ramp A  setpoint ramp [rad/s^2] (default 1)\n"
            "  --period S      command period (default 0.01; a multiple of sim.dt)\n"
            "  --dbc FILE      catalogue whose TD_FB/TD_CMD resolutions quantise the signals\n"
            "                  (default dbc/drillstring.dbc; 'none' = no quantisation)\n"
            "  --set K=V       preset override, repeatable (keys: drillhil config)\n"
            "  --csv FILE      per period: t,top_rpm,bit_rpm,torque_cmd,torque_string\n"
            "Exit status: 0 ok, 1 runtime failure, 2 bad usage or configuration.\n");
}

typedef struct options {
    const char *preset, *rpm, *wob_kn, *duration, *csv, *dbc;
    enum fw_law law;
    double kz, ft_hz, jcomp, kp, ki, period_s;   /* kp, ki: NAN = tuned */
    double lp_hz, torque_rate, speed_ramp;       /* NAN = the core's default */
    enum fw_zt_source zt_source;
} options;

/* The whole of s must be a finite number in [lo, hi]. */
static int parse_num(const char *opt, const char *s, double lo, double hi, double *v)
{
    char *end;
    errno = 0;
    const double x = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !isfinite(x) || x < lo || x > hi) {
        fprintf(stderr, PROG ": %s '%s': want a number in [%g, %g]\n", opt, s, lo, hi);
        return -1;
    }
    *v = x;
    return 0;
}

/* Returns 0, 1 for --help, or 2 for bad usage (message printed). */
static int parse_options(int argc, char **argv, options *o)
{
    *o = (options){.preset = "field-wave", .dbc = "dbc/drillstring.dbc", .law = FW_LAW_PI,
                   .kz = 0.25, .kp = NAN, .ki = NAN, .period_s = 0.01,
                   .lp_hz = NAN, .torque_rate = NAN, .speed_ramp = NAN,
                   .zt_source = FW_ZT_TORQUE_SUB};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage(stdout);
            return 1;
        }
        if (i + 1 >= argc || strncmp(a, "--", 2) != 0) {
            fprintf(stderr, PROG ": bad or incomplete option '%s'\n", a);
            usage(stderr);
            return 2;
        }
        const char *v = argv[++i];
        int bad = 0;
        if (strcmp(a, "--preset") == 0) {
            o->preset = v;
        } else if (strcmp(a, "--law") == 0) {
            if (fw_law_from_name(v, &o->law) < 0) {
                fprintf(stderr, PROG ": --law '%s': want pi, softtorque or ztorque\n", v);
                bad = 1;
            }
        } else if (strcmp(a, "--rpm") == 0) {
            o->rpm = v;
        } else if (strcmp(a, "--wob") == 0) {
            o->wob_kn = v;
        } else if (strcmp(a, "--duration") == 0) {
            o->duration = v;
        } else if (strcmp(a, "--csv") == 0) {
            o->csv = v;
        } else if (strcmp(a, "--dbc") == 0) {
            o->dbc = strcmp(v, "none") == 0 ? NULL : v;
        } else if (strcmp(a, "--kz") == 0) {
            bad = parse_num(a, v, 1e-6, 1.0, &o->kz) < 0;
        } else if (strcmp(a, "--ft-hz") == 0) {
            bad = parse_num(a, v, 0.0, 100.0, &o->ft_hz) < 0;
        } else if (strcmp(a, "--jcomp") == 0) {
            bad = parse_num(a, v, 0.0, 1e9, &o->jcomp) < 0;
        } else if (strcmp(a, "--kp") == 0) {
            bad = parse_num(a, v, 0.0, 1e12, &o->kp) < 0;
        } else if (strcmp(a, "--ki") == 0) {
            bad = parse_num(a, v, 0.0, 1e12, &o->ki) < 0;
        } else if (strcmp(a, "--lp-hz") == 0) {
            bad = parse_num(a, v, 1e-3, 1e6, &o->lp_hz) < 0;
        } else if (strcmp(a, "--torque-rate") == 0) {
            bad = parse_num(a, v, 0.0, 1e12, &o->torque_rate) < 0;
        } else if (strcmp(a, "--speed-ramp") == 0) {
            bad = parse_num(a, v, 1e-6, 1e6, &o->speed_ramp) < 0;
        } else if (strcmp(a, "--period") == 0) {
            bad = parse_num(a, v, 1e-6, 10.0, &o->period_s) < 0;
        } else if (strcmp(a, "--zt-source") == 0) {
            if (strcmp(v, "estimate") == 0) {
                o->zt_source = FW_ZT_ESTIMATE;
            } else if (strcmp(v, "torque-sub") == 0) {
                o->zt_source = FW_ZT_TORQUE_SUB;
            } else {
                fprintf(stderr, PROG ": --zt-source '%s': want estimate or torque-sub\n", v);
                bad = 1;
            }
        } else if (strcmp(a, "--set") != 0) {   /* --set: applied after the preset */
            fprintf(stderr, PROG ": unknown option '%s'\n", a);
            usage(stderr);
            return 2;
        }
        if (bad) {
            return 2;
        }
    }
    return 0;
}

/* Preset, --set, then the dedicated options (which win). 0 or 2 (message printed). */
static int build_sim_config(int argc, char **argv, const options *o, sim_config *sc)
{
    char msg[512];
    config cfg;
    if (preset_apply(o->preset, sc) < 0) {
        fprintf(stderr, PROG ": --preset %s: unknown preset (see drillhil presets)\n", o->preset);
        return 2;
    }
    config_init(&cfg);
    if (sim_config_register(&cfg, sc) < 0) {
        fprintf(stderr, PROG ": too many configuration keys\n");
        return 2;
    }
    for (int i = 1; i + 1 < argc; i++) {
        if (strcmp(argv[i], "--set") == 0 && config_set_arg(&cfg, argv[++i], msg, sizeof msg) < 0) {
            fprintf(stderr, PROG ": %s\n", msg);
            return 2;
        }
    }
    if (o->rpm && config_set(&cfg, "drive.speed_rpm", o->rpm, "--rpm", msg, sizeof msg) < 0) {
        fprintf(stderr, PROG ": %s\n", msg);
        return 2;
    }
    if (o->duration && config_set(&cfg, "sim.duration", o->duration, "--duration", msg, sizeof msg) < 0) {
        fprintf(stderr, PROG ": %s\n", msg);
        return 2;
    }
    if (o->wob_kn) {
        double kn;
        char n[64];
        if (parse_num("--wob", o->wob_kn, 0.0, 1e5, &kn) < 0) {
            return 2;
        }
        snprintf(n, sizeof n, "%.17g", kn * 1e3);
        if (config_set(&cfg, "bit.wob", n, "--wob", msg, sizeof msg) < 0) {
            fprintf(stderr, PROG ": %s\n", msg);
            return 2;
        }
    }
    if (sim_config_check(&cfg, sc, msg, sizeof msg) < 0) {
        fprintf(stderr, PROG ": %s\n", msg);
        return 2;
    }
    return 0;
}

/* Controller configuration from the preset's plant data. 0 or 2 (message printed). */
static int build_fw_config(const options *o, const sim_config *sc, fw_config *fc, fw_string_props *props)
{
    const plant_params *p = &sc->plant;
    if (p->model != PLANT_LUMPED && p->model != PLANT_WAVE) {
        fprintf(stderr, PROG ": --preset %s: the tuning needs a distributed string (lumped or wave)\n",
                o->preset);
        return 2;
    }
    /* The tuning lumps the collars and the bit into one inertia at the bottom of the pipe. */
    const double j_bha = p->rho * fw_tune_polar_moment(p->bha_od, p->bha_id) * p->bha_length + p->j_bit;
    const fw_string_data d = {
        .pipe = {.od_m = p->pipe_od, .id_m = p->pipe_id, .shear_modulus_pa = p->g,
                 .density_kg_m3 = p->rho, .length_m = p->pipe_length},
        .bha_inertia_kgm2 = j_bha,
    };
    enum fw_tune_param tbad = FW_TUNE_PARAM_NONE;
    if (fw_tune_string(&d, props, &tbad) < 0) {
        fprintf(stderr, PROG ": the preset's string data are rejected by fw_tune_string (field %d)\n",
                (int)tbad);
        return 2;
    }
    (void)fw_config_defaults(fc);
    fc->dt_s = o->period_s;
    fc->j_td_kgm2 = p->j_top;
    fc->j_comp_kgm2 = o->jcomp;
    fc->kz = o->kz;
    fc->zt_source = o->zt_source;
    if (fw_tune_gains(o->law, props, o->ft_hz, fc) < 0) {
        fprintf(stderr, PROG ": fw_tune_gains rejects the tuning (--jcomp must be below J_TD = %g)\n",
                p->j_top);
        return 2;
    }
    if (!isnan(o->kp)) {
        fc->kp_nms_per_rad = o->kp;
    }
    if (!isnan(o->ki)) {
        fc->ki_nm_per_rad = o->ki;
    }
    if (!isnan(o->lp_hz)) {
        fc->lp_fc_hz = o->lp_hz;
    }
    if (!isnan(o->speed_ramp)) {
        fc->speed_ramp_rad_per_s2 = o->speed_ramp;
    }
    if (!isnan(o->torque_rate)) {
        fc->torque_rate_nm_per_s = o->torque_rate > 0.0 ? o->torque_rate : (double)INFINITY;
    }
    return 0;
}

/* The bus signals a value passes through; NULL sig: no quantisation. */
typedef struct bus_signals {
    const dbc_signal *speed_rpm, *torque_nm, *cmd_nm;
} bus_signals;

/* The value as the receiver decodes it after the sender encoded it. */
static double through_bus(const dbc_signal *sig, double value)
{
    uint8_t frame[64] = {0};
    double out;
    if (sig == NULL || dbc_signal_encode(sig, value, frame, sizeof frame) < 0 ||
        dbc_signal_decode(sig, frame, sizeof frame, &out) < 0) {
        return value;
    }
    return out;
}

static int load_bus(const char *path, dbc_db *db, bus_signals *b)
{
    *b = (bus_signals){NULL, NULL, NULL};
    if (path == NULL) {
        return 0;
    }
    dbc_diag diag;
    char msg[512];
    if (dbc_load_file(db, path, &diag) < 0) {
        fprintf(stderr, PROG ": --dbc %s\n", dbc_diag_format(&diag, msg, sizeof msg));
        return 2;
    }
    const dbc_message *fb = dbc_message_by_name(db, "TD_FB"), *cmd = dbc_message_by_name(db, "TD_CMD");
    b->speed_rpm = fb ? dbc_signal_by_name(fb, "TD_Speed") : NULL;
    b->torque_nm = fb ? dbc_signal_by_name(fb, "TD_Torque") : NULL;
    b->cmd_nm = cmd ? dbc_signal_by_name(cmd, "TD_TorqueCmd") : NULL;
    if (!b->speed_rpm || !b->torque_nm || !b->cmd_nm) {
        fprintf(stderr, PROG ": --dbc %s: needs TD_FB.TD_Speed, TD_FB.TD_Torque, TD_CMD.TD_TorqueCmd\n",
                path);
        return 2;
    }
    return 0;
}

typedef struct result {
    double ssi, bit_rpm_min, bit_rpm_max, stuck_frac;
    uint64_t fw_flags_seen;   /* OR of every step's fw_output.flags */
    double rate_frac, held_frac;   /* share of controller steps rate-limited / integrator held */
} result;

static int run(const sim_config *sc, const fw_config *fc, const bus_signals *bus, FILE *csv, result *r)
{
    char msg[256];
    const double ratio = fc->dt_s / sc->dt_s;
    const long spp = lround(ratio);
    if (spp < 1 || fabs(ratio - (double)spp) > 1e-9 * ratio) {
        fprintf(stderr, PROG ": --period %g is not a multiple of sim.dt = %g\n", fc->dt_s, sc->dt_s);
        return 2;
    }
    fw_state fs;
    enum fw_param bad = FW_PARAM_NONE;
    if (fw_init(&fs, fc, &bad) < 0) {
        fprintf(stderr, PROG ": fw_init rejects %s\n", fw_param_name(bad));
        return 2;
    }
    plant *p;
    plant_diag pd;
    if (plant_create(&sc->plant, sc->dt_s, &p, &pd) < 0) {
        plant_diag_format(&pd, msg, sizeof msg);
        fprintf(stderr, PROG ": %s\n", msg);
        return 2;
    }
    const size_t cap = ssi_capacity(sc->ssi_window_s, fc->dt_s);
    double *ring = calloc(cap, sizeof *ring);
    size_t *qmax = calloc(cap, sizeof *qmax), *qmin = calloc(cap, sizeof *qmin);
    double *bit = calloc(cap, sizeof *bit);         /* per period, same window as the SSI */
    unsigned char *stuck = calloc(cap, 1);
    ssi meter;
    int rc = 1;
    if (!ring || !qmax || !qmin || !bit || !stuck ||
        ssi_init(&meter, sc->ssi_window_s, fc->dt_s, ring, qmax, qmin, cap) < 0) {
        fprintf(stderr, PROG ": out of memory for the SSI window\n");
        goto out;
    }
    const uint64_t periods = (uint64_t)llround(sc->duration_s / fc->dt_s);
    plant_input u = PLANT_INPUT_INIT;
    u.wob_n = sc->wob_n;
    u.friction_scale = sc->friction_scale;
    const fw_setpoints sp = {.speed_rad_s = plant_rad_s(sc->drive.speed_rpm)};
    r->fw_flags_seen = 0;
    uint64_t n_rate = 0, n_held = 0;
    for (uint64_t k = 0; k < periods; k++) {
        const plant_outputs *y = plant_outputs_get(p);
        const fw_measurements m = {
            .speed_rad_s = plant_rad_s(through_bus(bus->speed_rpm, plant_rpm(y->omega_top_rad_s))),
            .string_torque_nm = through_bus(bus->torque_nm, y->torque_string_nm),
            .motor_torque_valid = false,   /* TD_FB carries no motor torque */
        };
        fw_output fo;
        u.torque_motor_nm = through_bus(bus->cmd_nm, fw_step(&fs, &m, &sp, &fo));
        r->fw_flags_seen |= fo.flags;
        n_rate += (fo.flags & FW_FLAG_RATE_LIMIT) != 0;
        n_held += (fo.flags & FW_FLAG_INT_HELD) != 0;
        for (long i = 0; i < spp; i++) {
            if (plant_step(p, &u, sc->dt_s) < 0) {
                fprintf(stderr, PROG ": plant step failed at period %llu\n", (unsigned long long)k);
                goto out;
            }
        }
        y = plant_outputs_get(p);
        ssi_push(&meter, y->omega_bit_rad_s);
        bit[k % cap] = y->omega_bit_rad_s;
        stuck[k % cap] = (unsigned char)(y->stuck != 0);
        if (csv && fprintf(csv, "%.6f,%.4f,%.4f,%.3f,%.3f\n", y->t_s, plant_rpm(y->omega_top_rad_s),
                           plant_rpm(y->omega_bit_rad_s), u.torque_motor_nm, y->torque_string_nm) < 0) {
            fprintf(stderr, PROG ": --csv: write failed\n");
            goto out;
        }
    }
    const size_t n = periods < meter.n ? (size_t)periods : meter.n;
    double lo = INFINITY, hi = -INFINITY;
    size_t nstuck = 0;
    for (size_t i = 0; i < n; i++) {
        const size_t j = (size_t)((periods - 1 - i) % cap);
        lo = fmin(lo, bit[j]);
        hi = fmax(hi, bit[j]);
        nstuck += stuck[j];
    }
    r->ssi = ssi_value(&meter);
    r->rate_frac = periods ? (double)n_rate / (double)periods : 0.0;
    r->held_frac = periods ? (double)n_held / (double)periods : 0.0;
    r->bit_rpm_min = plant_rpm(lo);
    r->bit_rpm_max = plant_rpm(hi);
    r->stuck_frac = n ? (double)nstuck / (double)n : 0.0;
    rc = 0;
out:
    free(ring);
    free(qmax);
    free(qmin);
    free(bit);
    free(stuck);
    plant_free(p);
    return rc;
}

int main(int argc, char **argv)
{
    options o;
    int rc = parse_options(argc, argv, &o);
    if (rc != 0) {
        return rc == 1 ? 0 : rc;
    }
    sim_config sc;
    fw_config fc;
    fw_string_props props;
    if ((rc = build_sim_config(argc, argv, &o, &sc)) != 0 || (rc = build_fw_config(&o, &sc, &fc, &props)) != 0) {
        return rc;
    }
    dbc_db db;
    memset(&db, 0, sizeof db);
    bus_signals bus;
    if ((rc = load_bus(o.dbc, &db, &bus)) != 0) {
        return rc;
    }
    FILE *csv = NULL;
    if (o.csv && (csv = fopen(o.csv, "w")) == NULL) {
        fprintf(stderr, PROG ": --csv %s: %s\n", o.csv, strerror(errno));
        dbc_free(&db);
        return 1;
    }
    if (csv) {
        fprintf(csv, "t,top_rpm,bit_rpm,torque_cmd,torque_string\n");
    }
    result r;
    rc = run(&sc, &fc, &bus, csv, &r);
    if (csv && fclose(csv) != 0 && rc == 0) {
        fprintf(stderr, PROG ": --csv %s: %s\n", o.csv, strerror(errno));
        rc = 1;
    }
    dbc_free(&db);
    if (rc != 0) {
        return rc;
    }
    fprintf(stderr,
            PROG ": %s zeta=%.1f f1=%.4f Hz J_BHA=%.1f kp=%.1f ki=%.1f kz=%g jcomp=%g; steps rate-limited "
                 "%.3f, integrator held %.3f%s\n",
            o.preset, props.zeta_nms_per_rad, props.f1_hz, props.bha_inertia_kgm2, fc.kp_nms_per_rad,
            fc.ki_nm_per_rad, fc.kz, fc.j_comp_kgm2, r.rate_frac, r.held_frac,
            (r.fw_flags_seen & FW_FLAG_TORQUE_LIMIT) ? " (torque limit reached)" : "");
    printf("law=%s rpm=%g wob_kn=%g ssi=%.3f bit_rpm_min=%.1f bit_rpm_max=%.1f stuck_frac=%.3f\n",
           fw_law_name(o.law), sc.drive.speed_rpm, sc.wob_n / 1e3, r.ssi, r.bit_rpm_min, r.bit_rpm_max,
           r.stuck_frac);
    return 0;
}
