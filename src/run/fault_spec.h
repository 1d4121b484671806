/*
 * fault_spec.h - the fault catalogue of drillhil test's [event.NAME] sections (prefix fs_): the
 * keys of the fault kinds beyond set, setpoint_rpm, silence, drop and corrupt (run/scenario.h),
 * their parameters, and what each does, as an action on the bus (sim/bus_fault.h), on a plant
 * parameter through the run-time parameter API (plant_set_param) or on the bit's friction
 * input. The runner (cli/test_bench.c) carries the actions out without knowing the kinds.
 *
 *   key             value                     action
 *   delay           S in (0, 0.5], periods    bus: the emulator's frames S late (1 to 50 periods)
 *   duplicate       P in [0, 1]               bus: each TD_FB twice with probability P
 *   reorder         P in [0, 1]               bus: each TD_FB after the next with probability P
 *   error_frames    N >= 1                    bus: an error frame after each of N periods (error_state)
 *   bus_off         S                         bus: the emulator neither sends nor hears for S
 *   sensor_dropout  S                         bus: BIT_STATE not sent for S (the downhole sensor)
 *   encoder_frozen  S                         bus: TD_FB's speed held for S
 *   encoder_noise   RPM (std, >= 0)           bus: Gaussian noise on TD_FB's speed
 *   encoder_loss    S                         bus: TD_FB's speed 0, status ENCODER_FAULT for S
 *   torque_limit    N.m (>= 0)                plant: topdrive.torque_limit
 *   derate          N.m (>= 0), with ramp     plant: the limit ramps from the one in force (none:
 *                                             the motor torque applied then) down to N.m
 *   vfd_trip        S                         plant: topdrive.torque_limit 0 for S (motor torque 0)
 *   formation       FACTOR (>= 0), ramp       friction: bit.friction_scale x FACTOR
 *   bit_stuck       S                         friction: bit.friction_scale x FS_STUCK_FACTOR for S
 *   pack_off        FACTOR (>= 0)             plant: string.pack_off (friction along the string)
 *   twist_off       DEPTH m (>= 0)            plant: string.part_depth (the string parts)
 * and, on a CANopen bus (protocol = cia402: the emulator is a CiA 402 node; fs_resolve refuses
 * them elsewhere, and sensor_dropout there: BIT_STATE is not on a CANopen bus):
 *   heartbeat_stop  S                         bus: the node's heartbeat (0x700 + N) not sent for S
 *   rpdo_loss       S                         bus: the master's RPDOs (0x200..0x500 + N) lost for S
 *   emcy            CODE 0x1000..0xFFFF       node: an EMCY with that error code (e.g. 0x4310 drive
 *                                             over-temperature), the drive in FAULT
 *   node_reset      yes                       node: reset as at power-on: boot-up, every object at
 *                                             its default (the master must configure it again)
 * (on CANopen the bus faults that name TD_FB - drop, corrupt, duplicate, reorder - hit TPDO1)
 *
 * with `for = S` (how long: delay, duplicate, reorder, encoder_noise, torque_limit, derate,
 * formation, pack_off, and the scenario's own drop; default to the end of the run; the others take their length as the
 * value or are counted) and `error_state = warning|passive|bus-off` (error_frames; default passive). When `for` ends a
 * plant or friction fault the value in force before it comes back.
 *
 * Errors (negative, why filled with one line, without the file and line: the caller adds them):
 * fs_key -EINVAL/-ERANGE a value the key's parser refuses, a key given twice; fs_check -EINVAL
 * an auxiliary key (for, error_state, ramp) on a kind that does not take it; fs_resolve -EINVAL
 * a kind the model cannot do (naming the model and those that can).
 */
#ifndef DRILLHIL_RUN_FAULT_SPEC_H
#define DRILLHIL_RUN_FAULT_SPEC_H

#include <stdbool.h>
#include <stddef.h>

#include "plant/plant.h"
#include "sim/bus_fault.h"
#include "sim/frontend.h"

#define FS_STUCK_FACTOR 20.0 /* bit_stuck: the bit's friction x this: no drive frees it */

typedef enum {
    FS_NONE = 0,
    FS_DELAY,
    FS_DUPLICATE,
    FS_REORDER,
    FS_ERROR_FRAMES,
    FS_BUS_OFF,
    FS_SENSOR_DROPOUT,
    FS_ENCODER_FROZEN,
    FS_ENCODER_NOISE,
    FS_ENCODER_LOSS,
    FS_TORQUE_LIMIT,
    FS_DERATE,
    FS_VFD_TRIP,
    FS_FORMATION,
    FS_BIT_STUCK,
    FS_PACK_OFF,
    FS_TWIST_OFF,
    FS_HEARTBEAT_STOP,
    FS_RPDO_LOSS,
    FS_EMCY,
    FS_NODE_RESET,
    FS_KIND_COUNT
} fs_kind;

/** A fault event as its keys fill it. */
typedef struct {
    fs_kind kind;    /* fs_check */
    double arg;      /* the kind's value as written (rpm for encoder_noise) */
    double for_s;    /* fs_check: HUGE_VAL when not given */
    int error_state; /* 0 warning, 1 passive, 2 bus-off */
    int yes;         /* node_reset = yes */
    unsigned given;  /* the keys seen (fs_key) */
} fs_event;

typedef enum { FS_ON_BUS, FS_ON_PLANT, FS_ON_FRICTION, FS_ON_PROTOCOL } fs_target;

/** What the runner does at the event's time. */
typedef struct {
    fs_target target;
    bf_request bus;    /* FS_ON_BUS */
    fe_fault node;     /* FS_ON_PROTOCOL: raised through the front end (sim/frontend.h) */
    plant_param param; /* FS_ON_PLANT */
    double value;      /* FS_ON_PLANT: the parameter's value; FS_ON_FRICTION: the factor on the friction */
    double for_s;      /* FS_ON_PLANT, FS_ON_FRICTION: then the value before comes back; HUGE_VAL: never */
    bool from_load;    /* derate: the ramp starts at the limit in force, else at |the motor torque| */
} fs_action;

/** The key of kind k ("delay"); "" for FS_NONE. */
const char *fs_kind_name(fs_kind k);

/** "delay, duplicate, ..., twist_off": for a message listing the kinds. */
const char *fs_kind_list(void);

/** Takes key name = value of an event when it is a fault key: 1 taken, 0 not a fault key,
 * negative with why. */
int fs_key(fs_event *e, const char *name, const char *value, char *why, size_t len);

/** How many fault kinds e was given (0, 1, or more: two actions). */
unsigned fs_kinds_given(const fs_event *e);

/** After the keys: e->kind from the one kind given (or FS_NONE), the auxiliary keys checked
 * against it (ramp: the event has one; timed: the event's action is one of the scenario's own
 * that takes `for` as well, drop). 0 or -EINVAL with why. */
int fs_check(fs_event *e, bool ramp, bool timed, char *why, size_t len);

/** Whether model m on the scenario's bus (canopen: protocol = cia402) can do e (twist_off,
 * pack_off, the drive's faults need a model with the parameter at run time; the CANopen faults a
 * CANopen bus). 0 or -EINVAL with why naming the model and the models that can, or the protocol. */
int fs_resolve(const fs_event *e, plant_model m, bool canopen, char *why, size_t len);

/** The action of e (resolved) in SI units. */
fs_action fs_action_of(const fs_event *e);

#endif
