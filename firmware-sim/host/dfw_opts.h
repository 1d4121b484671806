/*
 * dfw_opts: drive-fw's command line, and the controller configuration it
 * implies (tuning from pipe data, presets, explicit gains).
 *
 * One table drives parsing (getopt_long), validation and --help, so every
 * option is listed with its unit and default and every value is range-checked
 * the same way: by the configuration engine (config/config.h, config_parse).
 * Part of the host program: it prints its messages to the stream it is given.
 */
#ifndef DRILLHIL_HOST_DFW_OPTS_H
#define DRILLHIL_HOST_DFW_OPTS_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "firmware-sim/core/fw.h"
#include "firmware-sim/core/fw_tune.h"
#include "sim/clock.h"

/* The string presets of docs/firmware.md ("Tuning from pipe data"): the rows of
 * config/wells.h, the emulator's presets' own data. */
enum dfw_string {
    DFW_STRING_5IN_DP = 0, /* 5" drill pipe, 2000 m, 259 kg m^2 BHA, J_TD 2900 (default) */
    DFW_STRING_FIELD_2DOF, /* lumped 2-DOF: k_t 861.53 N m/rad, J_b 471.97, J_TD 2122 */
    DFW_STRING_WELL_B      /* Well B: 2270 m pipe, BHA rho I_p L of the collars + bit (317.6 kg m^2) */
};

/* --protocol: the bus drive-fw talks (docs/firmware.md) */
enum dfw_protocol {
    DFW_PROTOCOL_DBC = 0, /* TD_CMD / TD_FB of the catalog (default) */
    DFW_PROTOCOL_CIA402   /* CANopen master of a CiA 402 node (com_master.h) */
};

/* --mode: the CiA 402 mode of operation the master drives */
enum dfw_co_mode {
    DFW_CO_CST = 0, /* cyclic synchronous torque: the law's torque in RPDO1 */
    DFW_CO_CSV      /* cyclic synchronous velocity: the law's speed setpoint in RPDO2 */
};

typedef struct dfw_opts {
    const char *iface;
    int protocol;    /* enum dfw_protocol */
    long node_id;    /* cia402: the drive node, 1..127 (default 1) */
    long master_id;  /* cia402: the master's own heartbeat id, 1..127 (default 127) */
    int co_mode;     /* cia402: enum dfw_co_mode */
    int hb_sim;      /* cia402: 0 the master's heartbeat on the wall clock, 1 counted in SYNC periods */
    const char *dbc; /* NULL: the default search (see dfw_opts_dbc_path) */
    const char *csv; /* NULL: no CSV */
    enum fw_law law;
    enum fw_zt_source zt_source;
    enum dfw_string string;
    double speed_rpm;
    int setpoint_bus; /* 0 cli: --speed-rpm throughout; 1 bus: follow TD_SETPOINT once one arrived */
    bool lockstep, quiet;
    clk_overrun_policy overrun; /* realtime: skip (default) or catch-up (sim/clock.h) */
    /* tuning inputs (SI units); meaningful when the matching given[] is set,
     * else taken from the preset */
    double pipe_od_m, pipe_id_m, pipe_length_m, g_pa, rho_kg_m3;
    double bha_inertia_kgm2, bha_od_m, bha_id_m, bha_length_m, j_td_kgm2;
    double kp, ki, j_comp_kgm2, kz, ft_hz;
    double torque_max_nm, torque_rate_nm_s, speed_ramp_rpm_s;
    /* timing */
    double duration_s;         /* 0 = until SIGINT/SIGTERM */
    double period_ms;          /* 0 = the DBC's TD_CMD GenMsgCycleTime */
    double fb_timeout_ms;      /* 0 = 5 periods; lockstep: counted in periods */
    double fb_wait_ms;         /* lockstep: wall-clock wait for a TD_FB after a good one */
    double fb_silence_wait_ms; /* lockstep: the wait after a period without one; 0 = fb_wait_ms */
    double start_timeout_ms;
    long max_delta;
    long auto_reset; /* good frames before leaving the safe state; 0 = never */
    bool given[64];  /* indexed by the option table; see dfw_opts_given */
} dfw_opts;

/* Result of dfw_opts_parse. */
enum dfw_parse {
    DFW_PARSE_OK = 0,
    DFW_PARSE_HELP = 1, /* --help: text printed, exit 0 */
    DFW_PARSE_BAD = 2   /* message printed, exit 2 */
};

/* Parse argv into *o (fully initialised with defaults first). Messages and
 * the help text go to err / out. */
enum dfw_parse dfw_opts_parse(dfw_opts *o, int argc, char **argv, FILE *out, FILE *err);

/* Whether the option named name (without "--") was on the command line. */
bool dfw_opts_given(const dfw_opts *o, const char *name);

/*
 * Build the controller configuration for period dt_s: defaults, preset or
 * pipe data -> fw_tune_string / fw_tune_lumped -> fw_tune_gains, then the
 * explicit options. *props receives the string properties used. Returns 0,
 * or prints a message naming the option to err and returns -EINVAL. The caller
 * still validates the result with fw_init (dfw_opts_param_option names the
 * option behind a rejected field).
 */
int dfw_opts_config(const dfw_opts *o, double dt_s, fw_config *cfg, fw_string_props *props, FILE *err);

/*
 * The pipe data of a tubular --string preset (5in-dp, well-b) before any option
 * overrides it; the BHA inertia of well-b is derived from config/wells.h as the
 * plant has it. 0, or -EINVAL for field-2dof (lumped, no pipe data).
 */
int dfw_opts_string_data(enum dfw_string s, fw_string_data *d);

/* The command-line option that sets a fw_config field ("--kp"), or NULL. */
const char *dfw_opts_param_option(enum fw_param p);

#endif
