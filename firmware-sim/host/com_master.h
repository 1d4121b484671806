/*
 * com_master: drive-fw's CANopen master for one CiA 402 drive node (CiA 301
 * NMT, SDO client, SYNC, PDO; CiA 402 power drive state machine).
 *
 * Sequence (docs/firmware.md, "CANopen master"):
 *   1. wait for the boot-up of node N (0x700+N, one byte 0);
 *   2. configure it by expedited SDO (0x600+N -> 0x580+N), one request at a
 *      time, every response checked: upload 0x6076 rated torque, download
 *      0x1006 cycle period, 0x1017 heartbeat, 0x1016:1 consumer of the
 *      master's heartbeat, 0x6060 modes of operation;
 *   3. NMT start (0x000: 0x01 N);
 *   4. every period: the RPDO (RPDO1 0x200+N controlword + target torque in
 *      CST, RPDO2 0x300+N controlword + target velocity in CSV), then SYNC
 *      (0x080, no data); the node answers each SYNC with TPDO1 (0x180+N:
 *      statusword + torque actual) and TPDO2 (0x280+N: statusword + velocity
 *      actual). The controlword walks the state machine from the statusword:
 *      shutdown, switch on, enable operation; in FAULT a fault reset (a rising
 *      edge of bit 7) and the walk again. Targets are sent only in OPERATION
 *      ENABLED; elsewhere the target is 0.
 * Units on the bus (the node's defaults): torque in per mille of 0x6076 (mN.m),
 * velocity in 0.01 rpm. This API is in SI units (N m, rad/s).
 *
 * No I/O, no clock, no printing, no allocation: the caller owns a com_master,
 * hands it every received frame (com_rx) and the time elapsed (com_process, in
 * microseconds of whichever clock paces it: wall time, or k periods of
 * simulated time in lockstep; com_heartbeat, always wall time: the node
 * supervises the master's heartbeat on its wall clock), and sends the frames
 * they return in a com_tx.
 * Every call does a bounded amount of work.
 *
 * Error codes (negative errno values): -EINVAL a bad argument or configuration.
 * Failures of the sequence are not return codes but COM_EV_ERROR with
 * com_master.error describing it (com_error_text formats it).
 */
#ifndef DRILLHIL_HOST_COM_MASTER_H
#define DRILLHIL_HOST_COM_MASTER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "canbus/can_msg.h"

/* Most frames one com_process call returns: heartbeat, RPDO, SYNC, one SDO/NMT request. */
#define COM_TX_MAX 4

/* CiA 402 modes of operation (0x6060 values) the master drives. */
typedef enum { COM_MODE_CSV = 9, COM_MODE_CST = 10 } com_mode;

/* CiA 402 states as the statusword shows them. */
typedef enum {
    COM_DS_NOT_READY,
    COM_DS_SWITCH_ON_DISABLED,
    COM_DS_READY,
    COM_DS_SWITCHED_ON,
    COM_DS_ENABLED,
    COM_DS_QUICK_STOP,
    COM_DS_FAULT_REACTION,
    COM_DS_FAULT,
    COM_DS_UNKNOWN /* no statusword yet */
} com_drive_state;

/* Phases of the master. */
typedef enum {
    COM_PH_BOOT,   /* waiting for the boot-up */
    COM_PH_SDO,    /* configuring by SDO */
    COM_PH_CYCLIC, /* NMT started: SYNC + RPDO every period, state walk, control */
    COM_PH_ERROR   /* stopped on an error (see com_master.error) */
} com_phase;

/* What a com_rx or com_process call found: a mask of these bits (0 = nothing). */
#define COM_EV_BOOTED \
    0x01u /* the node's boot-up arrived; the SDO sequence starts (again after a reset of the node: reboots) */
#define COM_EV_STARTED 0x02u  /* configured; NMT start is among this call's frames */
#define COM_EV_ENABLED 0x04u  /* statusword OPERATION ENABLED (first time or again after a fault) */
#define COM_EV_FAULT 0x08u    /* statusword FAULT: the fault reset begins */
#define COM_EV_EMCY 0x10u     /* an EMCY frame (com_master.emcy_code / emcy_register) */
#define COM_EV_FEEDBACK 0x20u /* TPDO1 and TPDO2 of the latest SYNC are both in (com_master.fb) */
#define COM_EV_ERROR 0x40u    /* the master stopped (com_master.error) */

/* Why the master stopped. */
typedef enum {
    COM_ERR_NONE,
    COM_ERR_BOOT_TIMEOUT,  /* no boot-up within boot_timeout_us */
    COM_ERR_SDO_TIMEOUT,   /* no SDO response within sdo_timeout_us (the master sent abort 0x05040000) */
    COM_ERR_SDO_ABORT,     /* the node aborted a transfer (abort_code) */
    COM_ERR_SDO_BAD_REPLY, /* a response that does not answer the request */
    COM_ERR_ENABLE_TIMEOUT /* OPERATION ENABLED not reached within enable_timeout_us */
} com_error_kind;

typedef struct com_error {
    com_error_kind kind;
    uint16_t index;        /* SDO errors: the object */
    uint8_t subindex;      /* and its sub-index */
    uint32_t abort_code;   /* COM_ERR_SDO_ABORT */
    com_drive_state state; /* COM_ERR_ENABLE_TIMEOUT: where the walk stuck */
} com_error;

typedef struct com_config {
    uint8_t node_id;              /* 1..127 */
    uint8_t master_id;            /* 1..127, != node_id: the master's own heartbeat 0x700+id */
    com_mode mode;                /* CST or CSV */
    uint32_t period_us;           /* SYNC period, written to 0x1006; > 0 */
    uint16_t node_heartbeat_ms;   /* 0x1017 producer time of the node (0 = off) */
    uint16_t master_heartbeat_ms; /* the master's own heartbeat period (0 = none) */
    uint16_t consumer_ms;       /* 0x1016:1 consumer time of the master's heartbeat (0 = off); > master_heartbeat_ms */
    uint32_t boot_timeout_us;   /* wait for the boot-up; 0 = forever */
    uint32_t sdo_timeout_us;    /* per SDO request; > 0 */
    uint32_t enable_timeout_us; /* the state walk, each time it starts; > 0 */
    double velocity_unit_rpm;   /* one bit of 0x60FF/0x606C [rpm]; the node's default 0.01 */
} com_config;

/* The feedback of one SYNC period, in SI units. */
typedef struct com_feedback {
    double speed_rad_s;     /* 0x606C velocity actual */
    double motor_torque_nm; /* 0x6077 torque actual x 0x6076 */
    uint16_t statusword;
    com_drive_state state;
} com_feedback;

/* The frames a call asks the caller to send, in order. */
typedef struct com_tx {
    can_msg frames[COM_TX_MAX];
    size_t n;
} com_tx;

/* Master state: the caller owns it; read the documented fields, write none. */
typedef struct com_master {
    com_config cfg;
    com_phase phase;
    com_error error;
    /* SDO sequence */
    unsigned sdo_step;         /* index of the request in flight */
    bool sdo_pending;          /* a request is out, its response awaited */
    uint64_t sdo_wait_us;      /* since the request went out */
    uint32_t rated_torque_mnm; /* 0x6076 as uploaded */
    /* timers [us] */
    uint64_t phase_us; /* since the phase (or the walk) started */
    uint64_t since_sync_us, since_hb_us;
    /* cyclic */
    bool sync_due_now; /* NMT start just went out: the first SYNC follows at once */
    bool walking;      /* not (yet or again) in OPERATION ENABLED */
    bool got_tpdo1, got_tpdo2;
    uint16_t controlword; /* the last one sent */
    double target;        /* N m (CST) or rad/s (CSV): com_set_target, sent when enabled */
    com_feedback fb;      /* the latest complete feedback */
    uint16_t emcy_code;   /* the latest EMCY */
    uint8_t emcy_register;
    /* counters */
    uint64_t syncs, tpdo_rx, rx_rejected, emcys, fault_resets, enables, saturated;
    uint64_t reboots; /* boot-ups after the first: the node was reset and configured again */
} com_master;

/* Defaults: CST, master id 127, period 10 ms, node heartbeat 100 ms, master heartbeat 100 ms,
 * consumer 300 ms, boot timeout 10 s, SDO timeout 1 s, enable timeout 1 s, 0.01 rpm. */
void com_config_defaults(com_config *cfg, uint8_t node_id);

/* Start (or restart) the master in COM_PH_BOOT. 0, or -EINVAL for a bad configuration. */
int com_init(com_master *m, const com_config *cfg);

/*
 * One received frame. Frames of other nodes and objects are ignored; a PDO of the
 * wrong length counts in rx_rejected. Returns the COM_EV_* bits it caused; an SDO
 * reply that fails the sequence leaves the master's abort in *tx (tx->n is reset first).
 */
unsigned com_rx(com_master *m, const can_msg *f, com_tx *tx);

/*
 * Advance the master's time by dt_us and return the frames now due in *tx (reset
 * first): the next SDO request and, in COM_PH_CYCLIC, once a
 * period has elapsed since the last SYNC, the RPDO (controlword from the latest
 * statusword, the target when enabled) followed by SYNC. Returns COM_EV_STARTED when
 * NMT start goes out, COM_EV_ERROR on a timeout, else 0.
 */
unsigned com_process(com_master *m, uint64_t dt_us, com_tx *tx);

/*
 * Advance the master's wall time by dt_us: its heartbeat (0x700 + master_id, OPERATIONAL)
 * in *tx (reset first) when master_heartbeat_ms has passed since the last, after the boot-up.
 */
void com_heartbeat(com_master *m, uint64_t dt_us, com_tx *tx);

/* The target of the next RPDO: torque [N m] in CST, velocity [rad/s] in CSV. Sent only in
 * OPERATION ENABLED; clamped to the PDO field (saturated counts it) when encoded. */
void com_set_target(com_master *m, double value);

/* Whether the node is in OPERATION ENABLED by its latest statusword (the control law runs). */
bool com_enabled(const com_master *m);

/* The state a statusword shows (CiA 402 masks 0x4F / 0x6F). */
com_drive_state com_state_of(uint16_t sw);

/* "SWITCH ON DISABLED", ... */
const char *com_state_name(com_drive_state s);

/* The CiA 301 text of an SDO abort code, "unknown abort code" for others. */
const char *com_abort_name(uint32_t code);

/* A short text of common EMCY error codes (CiA 301 / 402), else the class ("current", ...). */
const char *com_emcy_name(uint16_t code);

/* m->error as one line ("SDO abort 0x06090030 (value range exceeded) on 0x1017:00"); returns buf. */
char *com_error_text(const com_master *m, char *buf, size_t size);

#endif
