/*
 * scenario.h - controller test scenarios as INI files (prefix scn_), read with libinih like
 * every configuration; `drillhil test` runs them (docs/testing.md has the format).
 *
 *     [scenario]   name, description, preset, duration (s), clock (lockstep|realtime),
 *                  setpoint_rpm, controller (a command line, no shell), ready (TEXT),
 *                  expect (pass|fail: fail = the scenario is known to fail, XFAIL; a pass of it
 *                  is XPASS, which fails the run, as pytest's strict xfail), reason (TEXT: why),
 *                  protocol (dbc|cia402: the emulator a CiA 402 node, node_id N, default 1;
 *                  lockstep is then CANopen's sync clock: each SYNC a period)
 *     [event.NAME] a trigger: at (s), or when = CONDITION (run/condition.h; with repeat = yes
 *                  and holdoff = S), and one action: set = section.key=value (with ramp = s),
 *                  setpoint_rpm = N, silence = S, drop = P, corrupt = N, or a fault of the
 *                  catalogue (run/fault_spec.h: delay = S, bus_off = S, twist_off = M, ...,
 *                  with for = S, error_state, ramp where the kind takes them)
 *     [check.NAME] signal, window = T0:T1 (with after = EVENT: from the event's firing, its
 *                  never_fired = fail|skip), and one criterion: max, min, mean_max, mean_min,
 *                  ssi_max, stuck_time_max, settle = TARGET:TOL with settle_max, faults = none,
 *                  overruns_max; tolerance (relative, default 0.05: how far the value may
 *                  move from a baseline run's, `drillhil test --baseline`)
 *     [any other section]  configuration keys (drillhil config), applied over the preset.
 *
 * The fixed keys are configuration keys themselves (config/config.h tables targeting the
 * structs below), so their values are parsed and range-checked by the one engine.
 *
 *     scenario s;  scn_diag d;
 *     scn_load(&s, path, &d);                      syntax, fixed keys, one action/criterion each
 *     preset_apply(s.preset, &sc); ...register sc, hc into cfg...
 *     scn_resolve(&s, &cfg, &sc, &d);              configuration lines, set keys, times
 *
 * Errors (negative, d filled with the file, the line and one line of text; scn_diag_format
 * writes "FILE:LINE: message"): -EIO the file cannot be read, -EINVAL syntax, an unknown key or
 * section, two actions or criteria, none, a signal that does not fit the criterion, an event
 * after the end, a window outside the run, (scn_resolve) a scenario without a [check.NAME], a
 * fault the model cannot do (twist_off on the wave: fs_resolve names the model); -ERANGE a value out of
 * range; -ENOSPC more events, checks or configuration lines than the limits below.
 */
#ifndef DRILLHIL_RUN_SCENARIO_H
#define DRILLHIL_RUN_SCENARIO_H

#include <stdbool.h>
#include <stddef.h>

#include "config/config.h"
#include "config/preset.h"
#include "run/condition.h"
#include "run/fault_spec.h"

#define SCN_NAME_MAX 64u
#define SCN_TEXT_MAX 512u
#define SCN_PATH_MAX 256u
#define SCN_MAX_EVENTS 32u
#define SCN_MAX_CHECKS 32u
#define SCN_MAX_LINES 64u /* configuration lines */

typedef enum { SCN_CLOCK_LOCKSTEP = 0, SCN_CLOCK_REALTIME = 1 } scn_clock;
typedef enum { SCN_EXPECT_PASS = 0, SCN_EXPECT_FAIL = 1 } scn_expect;
typedef enum { SCN_PROTOCOL_DBC = 0, SCN_PROTOCOL_CIA402 = 1 } scn_protocol;
/* A check whose after event never fired: a failure, or skipped (not measured, not failed). */
typedef enum { SCN_NEVER_FAIL = 0, SCN_NEVER_SKIP = 1 } scn_never;

/* The trace columns a check may read (the CSV of a run, in this order). */
typedef enum {
    SCN_SIG_BIT_RPM = 0,
    SCN_SIG_TOP_RPM,
    SCN_SIG_TORQUE_MOTOR,
    SCN_SIG_TORQUE_STRING,
    SCN_SIG_TORQUE_BIT,
    SCN_SIG_WOB,
    SCN_SIG_SSI,
    SCN_SIG_STUCK,
    SCN_SIG_STATE,
    SCN_SIG_COUNT
} scn_signal;

typedef enum {
    SCN_ACT_NONE = 0,
    SCN_ACT_SET,
    SCN_ACT_SETPOINT,
    SCN_ACT_SILENCE,
    SCN_ACT_DROP,
    SCN_ACT_CORRUPT,
    SCN_ACT_FAULT /* one of the fault catalogue's kinds: scn_event.fault (run/fault_spec.h) */
} scn_action;

/* What a `set` event changes during a run: the plant's inputs bit.wob and bit.friction_scale,
 * or one of the plant's run-time parameters (plant_set_param, plant/plant.h; scn_event.param). */
typedef enum { SCN_QTY_WOB = 0, SCN_QTY_FRICTION_SCALE, SCN_QTY_PLANT } scn_quantity;

typedef enum {
    SCN_CRIT_NONE = 0,
    SCN_CRIT_MAX,
    SCN_CRIT_MIN,
    SCN_CRIT_MEAN_MAX,
    SCN_CRIT_MEAN_MIN,
    SCN_CRIT_SSI_MAX,
    SCN_CRIT_STUCK_TIME_MAX,
    SCN_CRIT_SETTLE,
    SCN_CRIT_FAULTS,
    SCN_CRIT_OVERRUNS_MAX
} scn_criterion;

typedef struct {
    char name[SCN_NAME_MAX];
    int line;          /* of its section header */
    double at_s;       /* +inf for a when event: its time is known when it fires */
    cond_trigger trig; /* when, repeat, holdoff */
    scn_action action;
    /* the fields as the keys fill them; scn_load/scn_resolve derive action and value */
    char set[SCN_TEXT_MAX]; /* "section.key=value" */
    double ramp_s;          /* set: 0 = a step */
    double setpoint_rpm, silence_s, drop_p;
    int corrupt_n;
    int set_line;      /* line of the set key, for scn_resolve's messages */
    scn_quantity qty;  /* set: what changes (scn_resolve) */
    plant_param param; /* set, SCN_QTY_PLANT: which parameter */
    double value;      /* set: the target value in SI units; drop: P; silence: S; corrupt: N */
    unsigned given;    /* bit mask of the action keys seen */
    fs_event fault;    /* SCN_ACT_FAULT: the fault's kind and parameters (its own keys) */
} scn_event;

typedef struct {
    char name[SCN_NAME_MAX];
    int line;
    scn_signal signal;
    bool have_signal;
    char window[SCN_NAME_MAX]; /* "T0:T1" as written; "" = the whole run */
    double t0_s, t1_s;         /* resolved: the whole run when window is ""; with after: from its firing */
    char after[SCN_NAME_MAX];  /* "" = none: the window is simulated time */
    int after_event;           /* its index in scenario.events (-1: none) */
    int after_line;
    int never_fired; /* scn_never */
    scn_criterion crit;
    double limit;
    char settle[SCN_NAME_MAX]; /* "TARGET:TOL" */
    double target, tol;
    int faults; /* 0 = none (the only choice) */
    double max, min, mean_max, mean_min, ssi_max, stuck_time_max, settle_max, overruns_max;
    double tolerance; /* relative: --baseline flags a move beyond tolerance x |baseline| (run/values.h) */
    unsigned given;   /* bit mask of the criterion keys seen */
} scn_check;

typedef struct {
    char key[SCN_NAME_MAX]; /* section.key */
    char value[SCN_TEXT_MAX];
    int line;
} scn_line;

typedef struct {
    char path[SCN_PATH_MAX];
    char name[SCN_NAME_MAX]; /* "" in the file: the file's base name without .ini */
    char description[SCN_TEXT_MAX];
    char preset[SCN_NAME_MAX]; /* default field-wave */
    double duration_s;
    int clock; /* scn_clock */
    double setpoint_rpm;
    char controller[SCN_TEXT_MAX]; /* "" = none: an external controller */
    char ready[SCN_NAME_MAX];      /* "" = do not wait for a line */
    int expect;                    /* scn_expect */
    char reason[SCN_TEXT_MAX];     /* why it is expected to fail ("" = not said) */
    int protocol;                  /* scn_protocol */
    int node_id;                   /* cia402: 1..127 (default 1) */
    bool have_duration;
    scn_line lines[SCN_MAX_LINES];
    size_t n_lines;
    scn_event events[SCN_MAX_EVENTS];
    size_t n_events;
    scn_check checks[SCN_MAX_CHECKS];
    size_t n_checks;
} scenario;

typedef struct {
    char file[SCN_PATH_MAX];
    int line; /* 0 = the file as a whole */
    char msg[400];
} scn_diag;

/** Column name of a signal ("bit_rpm"); "?" out of range. */
const char *scn_signal_name(scn_signal s);

/** Criterion key ("ssi_max", "settle", "faults"). */
const char *scn_criterion_name(scn_criterion c);

/** Configuration key a set event changes ("bit.wob"; "plant" for SCN_QTY_PLANT: see e->param). */
const char *scn_quantity_key(scn_quantity q);

/** Configuration key of e's set action ("bit.wob", "plant.mu_coulomb"). */
const char *scn_event_key(const scn_event *e);

/** Reads and checks path (see above). 0 or negative with d filled. */
int scn_load(scenario *s, const char *path, scn_diag *d);

/**
 * Applies the configuration lines to cfg (which writes sc; each key's origin becomes
 * "FILE:LINE"), then checks what needs the configuration: the set events' keys (bit.wob,
 * bit.friction_scale or a run-time parameter of the configured model, plant_param_runtime)
 * and values (the key's range, then the plant's rules on the parameters as the set events
 * leave them, in the order of their times), event times and check windows against the
 * duration. sc must hold the scenario's preset.
 * 0 or negative with d filled.
 */
int scn_resolve(scenario *s, config *cfg, sim_config *sc, scn_diag *d);

/** "FILE:LINE: message" (or "FILE: message") into buf; returns buf. */
const char *scn_diag_format(const scn_diag *d, char *buf, size_t len);

#endif
