/*
 * drillhil.h - the public C API of libdrillhil.so (prefix dh_): the DBC engine, the plant and the
 * SSI meter of drillhil behind a small, stable interface, for programs in other languages (the
 * Python package python/drillhil uses it through ctypes) and for C programs that link
 * `pkg-config --libs drillhil`. It is the same code the drillhil programs run: one DBC engine,
 * one configuration engine, one plant.
 *
 *     dh_diag d;
 *     dh_dbc *db;   dh_dbc_load(NULL, 0, &db, &d);                     the catalog drillhil finds
 *     size_t cmd;   dh_dbc_message_find(db, "TD_CMD", &cmd);
 *     const char *names[] = {"TD_CmdMode", "TD_TorqueCmd"};  const double v[] = {1, 5000};
 *     uint8_t frame[64];  size_t len;  unsigned counter = 0;
 *     dh_encode(db, cmd, names, v, 2, &counter, frame, sizeof frame, &len, &d);
 *
 *     const char *sets[] = {"bit.wob=100e3"};
 *     dh_plant *p;  dh_plant_create("field-2dof", sets, 1, &p, &d);
 *     dh_plant_step(p, 12e3, 0.0);   dh_outputs y;  dh_plant_outputs(p, &y);
 *     dh_plant_free(p);  dh_dbc_free(db);
 *
 * Conventions. Every object is the caller's: created by a dh_*_create / dh_*_load, released by
 * its dh_*_free (NULL-safe); there is no global state, so objects may be used from several
 * threads as long as one object is used by one thread at a time. Every function that can fail
 * returns 0 (or a documented positive value) or a negative errno, and fills the dh_diag given
 * (which may be NULL) with the code and one line of text naming the file:line:col, the key or
 * the name at fault. Units are SI (rad, rad/s, N.m, N, m, s, J) except where a name says rpm;
 * DBC signal values are in the physical units of the DBC. Nothing here prints or exits.
 * Set-up (load, create) allocates; encode, decode, the plant steps and the SSI pushes do not.
 */
#ifndef DRILLHIL_API_H
#define DRILLHIL_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The API's version: MAJOR changes when a program built against an older header may break
 * (the shared library's soname is libdrillhil.so.MAJOR); MINOR when functions are added or an output
 * says more than it did (1.2: dh_outputs.hook_load_n is NaN where no hook is modelled). */
#define DH_VERSION_MAJOR 1
#define DH_VERSION_MINOR 2
#define DH_VERSION_PATCH 0

/** "MAJOR.MINOR.PATCH" of the library actually loaded (compare with the DH_VERSION_* built against). */
const char *dh_version(void);

/** What went wrong, and where. All fields are empty (code 0) after a success. */
typedef struct dh_diag {
    int code;          /* the negative errno the function returned */
    char file[256];    /* the file at fault ("" when none) */
    unsigned line;     /* 1-based, 0 when unknown */
    unsigned col;      /* 1-based, 0 when unknown */
    char key[96];      /* the configuration key, signal or message name at fault ("" when none) */
    char message[600]; /* one line, as drillhil prints it ("file:line:col: error: ...", "--set K=V: ...") */
} dh_diag;

/* --- DBC ------------------------------------------------------------------------------------ */

typedef struct dh_dbc dh_dbc;

/** dh_dbc_load flags: every warning is an error (the --strict of the programs). */
#define DH_DBC_STRICT 1u

/**
 * Loads a DBC file (path NULL: the catalog drillhil finds, dbc/drillstring.dbc in a source tree
 * or the installed one). Lenient unless flags has DH_DBC_STRICT: a file with warnings only loads
 * and keeps them (dh_dbc_diag_count). 0, or -EINVAL (out NULL, unknown flags), -ENOENT and the
 * other -errno of opening the file, -EFBIG, -ENOMEM, -EBADMSG malformed content: diag holds the
 * first error as file:line:col; *out is then NULL.
 */
int dh_dbc_load(const char *path, unsigned flags, dh_dbc **out, dh_diag *diag);

/** Releases a loaded DBC (NULL is fine). */
void dh_dbc_free(dh_dbc *db);

/** Number of diagnostics (the warnings of a lenient load) and the i-th: 0 or -ERANGE. */
size_t dh_dbc_diag_count(const dh_dbc *db);
int dh_dbc_diag_at(const dh_dbc *db, size_t i, dh_diag *out);

/** One message of the DBC; the strings belong to the dh_dbc. */
typedef struct dh_message_info {
    const char *name;
    const char *sender; /* "" when none */
    uint32_t id;        /* without the extended flag */
    int extended;       /* 1: a 29-bit ID */
    unsigned dlc;       /* bytes */
    int e2e;            /* 1: DrillhilE2E = 1, byte 0 the CRC, the low nibble of byte 1 the counter */
    int cycle_ms;       /* GenMsgCycleTime, 0 when none */
    size_t n_signals;
} dh_message_info;

/** One signal of a message; the strings belong to the dh_dbc. */
typedef struct dh_signal_info {
    const char *name;
    const char *unit;
    unsigned start_bit, length;
    int is_signed;
    double factor, offset; /* physical = raw * factor + offset */
    double min, max;       /* valid when has_range */
    int has_range;
    int multiplexed; /* 1: carried only for some values of its multiplexer switch */
} dh_signal_info;

size_t dh_dbc_message_count(const dh_dbc *db);
/** The i-th message in file order: 0, -EINVAL (NULL) or -ERANGE. */
int dh_dbc_message_at(const dh_dbc *db, size_t i, dh_message_info *out);
/** Index of the message named name: 0, -EINVAL or -ENOENT (diag: the closest names). */
int dh_dbc_message_find(const dh_dbc *db, const char *name, size_t *index, dh_diag *diag);
/** Index of the message with this ID: 0, -EINVAL or -ENOENT. Constant time. */
int dh_dbc_message_by_id(const dh_dbc *db, uint32_t id, int extended, size_t *index);
/** Signal j of message i: 0, -EINVAL or -ERANGE. */
int dh_dbc_signal_at(const dh_dbc *db, size_t i, size_t j, dh_signal_info *out);

/** Positive return of dh_encode: a value was clamped to its signal's range (and written). */
#define DH_SATURATED 1

/**
 * Encodes message msg from n physical values of the signals named in names (each signal at most
 * once; the others are raw 0) into data (cap >= the message's DLC), *len = its DLC. On an E2E
 * message the alive counter signal is *counter modulo 16 and *counter is then advanced by one
 * (caller-owned: one counter per message sent), and byte 0 the CRC over the final bytes; its CRC
 * and counter signals are not to be named. counter may be NULL for a message without E2E.
 * 0, DH_SATURATED, or -EINVAL (NULL, NaN value, an E2E message without counter, the CRC or counter
 * named, a name given twice), -ENOENT unknown signal (diag.key, with the closest names), -ERANGE
 * msg out of range or cap too small; nothing is written on an error.
 */
int dh_encode(const dh_dbc *db, size_t msg, const char *const *names, const double *values, size_t n, unsigned *counter,
              uint8_t *data, size_t cap, size_t *len, dh_diag *diag);

/**
 * Decodes a frame of message msg: values[j] the physical value of signal j (dh_dbc_signal_at
 * order), NaN for a multiplexed signal this frame does not carry or a signal beyond len.
 * cap >= the message's n_signals. 0, -EINVAL (NULL) or -ERANGE (msg out of range, cap too small).
 */
int dh_decode(const dh_dbc *db, size_t msg, const uint8_t *data, size_t len, double *values, size_t cap);

/**
 * The E2E check of one received frame of message msg without a counter history: 1 the message
 * is E2E protected, 8 bytes long and its CRC is right; 0 it is not; -EINVAL / -ERANGE as above.
 */
int dh_e2e_crc_ok(const dh_dbc *db, size_t msg, const uint8_t *data, size_t len);

/* --- the plant -------------------------------------------------------------------------------- */

typedef struct dh_plant dh_plant;

/**
 * A plant configured as `drillhil batch --preset PRESET --set K=V ...` configures it: the preset
 * (NULL: seed-lab), then each sets[i] "section.key=value" in order through the configuration
 * engine (every key of `drillhil config`, [loop] and [iomap] included), then the cross-field
 * checks. 0, or -EINVAL / -ERANGE / -ENOENT with diag.key the key at fault and diag.message the
 * program's message ("--set bit.wob=x: 'x' is not a number"; an unknown preset: -ENOENT, key
 * "preset"), -ENOMEM.
 */
int dh_plant_create(const char *preset, const char *const *sets, size_t n_sets, dh_plant **out, dh_diag *diag);

/** Releases a plant (NULL is fine). */
void dh_plant_free(dh_plant *p);

/**
 * One step of dt_s (0: sim.dt) with the motor torque torque_nm held over it, the weight on bit
 * and friction scale in force (bit.wob, bit.friction_scale). The same plant_step `drillhil batch`
 * makes with drive.source=torque, bit for bit. 0, -EINVAL (dt not > 0, wave: dt other than sim.dt).
 */
int dh_plant_step(dh_plant *p, double torque_nm, double dt_s);

/**
 * One step with the configured speed drive (drive.kp, drive.ki, drive.torque_max, drive.ramp,
 * drive.setpoint_filter: the top drive's own PI) turning the top towards speed_rpm: batch with
 * drive.source=speed and drive.speed_rpm = speed_rpm, bit for bit. The models with an imposed top
 * speed (rgd2dof) turn at the configured drive.speed_rpm: another speed_rpm is -EINVAL.
 */
int dh_plant_step_speed(dh_plant *p, double speed_rpm, double dt_s);

/** One step of the configured drive.source (sine, torque or speed), exactly as `drillhil batch`
 * makes it. -ENOTSUP for drive.source=trace (a replay, not a drive). */
int dh_plant_step_drive(dh_plant *p, double dt_s);

/** The state after the last step (or the initial one). */
typedef struct dh_outputs {
    double t_s;
    double phi_top_rad, phi_bit_rad;
    double omega_top_rad_s, omega_bit_rad_s;
    double torque_motor_nm;  /* applied over the last step */
    double torque_string_nm; /* just below the top: what a torque sub reads */
    double torque_bit_nm;
    double wob_n;
    int stuck;               /* 1 while |omega_bit| < sim.stuck_speed (since 1.1; 1.0: the bit law's stick flag) */
    double depth_m, rop_m_s; /* axial models (rgd2dof, rgdwave); 0 otherwise */
    double hook_load_n;      /* where a hook is modelled (hook.mode = driller); NaN elsewhere (since 1.2; 1.1 said 0) */
} dh_outputs;

/** Energy bookkeeping since the start [J]. */
typedef struct dh_energy {
    double stored_j, work_in_j, dissipated_j, numerical_j, axial_work_j;
} dh_energy;

/** 0 or -EINVAL (NULL). */
int dh_plant_outputs(const dh_plant *p, dh_outputs *out);
int dh_plant_energy(const dh_plant *p, dh_energy *out);

/**
 * A change during a run, between two steps, by the rules the emulator applies (plant_set_param):
 * bit.wob and bit.friction_scale (the plant's inputs, checked against their keys' ranges) and the
 * run-time parameters of the configured model (plant.mu_static, plant.mu_coulomb, plant.c, ...,
 * docs/configuration.md). 0; -ENOENT unknown key; -EINVAL a key that cannot change during a run
 * on this model, or a value the key or the plant refuses; -ERANGE the step is no longer stable.
 * diag.key names the key, diag.message why. Nothing changes on an error.
 */
int dh_plant_set(dh_plant *p, const char *key, const char *value, dh_diag *diag);

/** Nonzero when key can change during a run on this plant's model (dh_plant_set's list). */
int dh_plant_runtime_key(const dh_plant *p, const char *key);

/**
 * The value in force of a configuration key as text (%.17g for numbers, the name for a choice):
 * what the preset and the sets made of it, a run-time change by dh_plant_set included. 0,
 * -EINVAL (NULL), -ENOENT unknown key, -ERANGE buf too small.
 */
int dh_plant_get(const dh_plant *p, const char *key, char *buf, size_t size);

/**
 * What `drillhil run` on this configuration sends, with db its catalog (NULL: the catalog drillhil
 * finds): *period_s the command period (loop.cmd_period, or when 0 the cycle time of the command
 * message), and every[i] for message i of db (cap >= its message count) the number of periods
 * between two frames of it (1: every period), 0 for a message the emulator does not send. 0, or
 * -EINVAL / -ERANGE / -ENOENT with diag (the [iomap] binding or the period refused).
 */
int dh_plant_schedule(const dh_plant *p, const dh_dbc *db, double *period_s, unsigned *every, size_t cap,
                      dh_diag *diag);

/* --- the stick-slip severity index ----------------------------------------------------------- */

typedef struct dh_ssi dh_ssi;

/** The SSI meter of drillhil (sim/ssi.h: (max - min) / (2 mean) of the bit speed over the last
 * round(window_s / dt_s) samples, gated on the top drive's mean speed over them). 0, -EINVAL
 * (not > 0 and finite) or -ENOMEM. */
int dh_ssi_create(double window_s, double dt_s, dh_ssi **out, dh_diag *diag);
void dh_ssi_free(dh_ssi *s);
/** Adds one bit speed [rad/s]; the gate then reads it as the top drive's speed too (1.0's call). */
void dh_ssi_push(dh_ssi *s, double omega_bit_rad_s);
/** Adds one bit speed and the top drive's speed [rad/s] (since 1.1). */
void dh_ssi_push_top(dh_ssi *s, double omega_bit_rad_s, double omega_top_rad_s);
/** The SSI of the window: NaN (not available) while it is not full or while the top drive's mean
 * speed is below 0.5 rad/s (since 1.1; 1.0 said 0); at least 2 when the bit did not turn. */
double dh_ssi_value(const dh_ssi *s);
/** 1 once the window is full. */
int dh_ssi_full(const dh_ssi *s);

/** rpm -> rad/s and back, as drillhil converts (units.h). */
double dh_rad_s(double rpm);
double dh_rpm(double rad_s);

#ifdef __cplusplus
}
#endif

#endif
