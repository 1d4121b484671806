/*
 * co_node.h - the CiA 402 drive node assembled (prefix co_node_): the dictionary
 * (co_od.h), SDO server (co_sdo.h), NMT slave and heartbeat (co_nmt.h), PDOs
 * (co_pdo.h), emergencies (co_emcy.h) and the drive profile (cia402.h), on one bus.
 *
 *     co_node n;  co_node_init(&n, &cfg);
 *     per received frame:  k = co_node_rx(&n, &frame, &sync, out, max);    send out[0..k)
 *     when sync:           cmd = co_node_command(&n, period_s);           the period's motor command
 *     after each period:   k = co_node_process(&n, &report, out, max);    send out[0..k)
 *     often, on the wall:  k = co_node_tick(&n, dt_us, out, max);         send out[0..k)
 *
 * Two time bases, as CiA 301 and the emulation need them:
 *   - the plant's periods (co_node_process, one call per period ended: after a SYNC in
 *     --clock sync, at each deadline in realtime): the drive's ramps and slopes (advanced
 *     once per period whatever the number of SYNCs in it), the end of a fault reaction,
 *     RPDO deadlines (0x1400 sub 5, counted in periods of 0x1006: a synchronous RPDO is
 *     missed per SYNC period), synchronous and event TPDOs;
 *   - the monotonic wall clock (co_node_tick, dt_us since the last call; the caller
 *     calls it at least every CO_NODE_TICK_US): the heartbeat producer and consumer, the
 *     SDO timeout, the EMCY inhibit time 0x1015, and the end of a fault reaction when no
 *     period ends (SYNC stopped in --clock sync): communication supervision is real time
 *     in every clock mode.
 * The first co_node_process sends the boot-up message (the node is then PRE-OPERATIONAL).
 * SDO is served in PRE-OPERATIONAL and OPERATIONAL, PDOs only in OPERATIONAL, EMCYs in
 * both. A lost heartbeat (0x8130) or an overdue RPDO while OPERATION ENABLED (0x8250)
 * sends an EMCY, sets 0x603F/0x1001 and reacts as 0x6007 says (0 none, 1 fault, 2
 * disable voltage, 3 quick stop); an RPDO shorter than its mapping is dropped with the
 * EMCY 0x8210 (once per run of them); a fault reset sends the "no error" EMCY. Leaving
 * OPERATIONAL disables the drive's voltage (it coasts). NMT reset node restores every
 * object, reset communication the 0x1000-0x1FFF ones; both send the boot-up again.
 * No allocation; every call is bounded by the table and the four PDOs.
 */
#ifndef DRILLHIL_CANOPEN_CO_NODE_H
#define DRILLHIL_CANOPEN_CO_NODE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "canbus/can_msg.h"
#include "canopen/cia402.h"
#include "canopen/co_emcy.h"
#include "canopen/co_nmt.h"
#include "canopen/co_od.h"
#include "canopen/co_pdo.h"
#include "canopen/co_sdo.h"
#include "loop_io.h"

typedef struct {
    uint8_t node_id;           /* 1..127 */
    uint32_t cycle_us;         /* the period, 0x1006 */
    uint32_t rated_torque_mnm; /* 0x6076 */
    double velocity_unit_rpm;  /* > 0 */
    uint32_t sdo_timeout_us;   /* > 0 */
} co_node_config;

typedef struct {
    co_node_config cfg;
    co_objs od;
    co_sdo sdo;
    co_nmt nmt;
    co_pdo pdo;
    cia402 drive;
    co_emcy emcy;
    bool booted;      /* the boot-up of the present incarnation was sent */
    bool was_fault;   /* the drive was in FAULT at the last look */
    uint64_t syncs;   /* SYNCs consumed */
    uint64_t periods; /* periods of the plant ended (co_node_process) */
    uint64_t ramp_to; /* the period up to whose end the drive's ramps have advanced */
} co_node;

/** The node at power-on. -EINVAL for a node ID outside 1..127, a zero period, unit or timeout. */
int co_node_init(co_node *n, const co_node_config *cfg);

/**
 * One received frame. *sync is set when it was the SYNC (0x1005). Frames to send at
 * once (an SDO response, the boot-up after an NMT reset) go to out; returns how many.
 */
size_t co_node_rx(co_node *n, const can_msg *f, bool *sync, can_msg *out, size_t max);

/** Longest wall time between two co_node_tick calls [us] (the supervision's resolution). */
#define CO_NODE_TICK_US 2000u

/**
 * The motor command of the period a SYNC starts (coast outside OPERATION ENABLED), periods
 * of period_s: the ramps advance to the end of that period, so a further SYNC in the same
 * period (realtime) changes the command's target but not the ramps' time.
 */
loop_command co_node_command(co_node *n, double period_s);

/**
 * The first call: the boot-up. Each later call: a period of the plant ended with report r;
 * the frames due (TPDOs after a SYNC, event TPDOs, EMCYs); returns how many (0 when max <
 * CO_PDO_COUNT + CO_EMCY_QUEUE).
 */
size_t co_node_process(co_node *n, const loop_report *r, can_msg *out, size_t max);

/**
 * dt_us of monotonic wall time passed since the last call: the supervision's frames due
 * (an SDO timeout abort, EMCYs, the heartbeat); returns how many (0 before the boot-up or
 * when max < 6).
 */
size_t co_node_tick(co_node *n, uint32_t dt_us, can_msg *out, size_t max);

/**
 * Raises a fault with code (CO_EMCY_*, or any CiA 301/402 error code such as 0x4310 excess
 * temperature of the drive): 0x603F and 0x1001 (the generic bit and the code's class: current,
 * voltage, temperature, communication), its EMCY into *out, which the caller sends at once (the
 * EMCY inhibit time starts from it); the drive enters FAULT REACTION ACTIVE.
 */
void co_node_fault(co_node *n, uint16_t code, can_msg *out);

/**
 * The node reset as power is cycled (the NMT reset node command's effect, without the
 * command): every object back to its default, the boot-up into out (1, or 0 when max is 0).
 */
size_t co_node_reset(co_node *n, can_msg *out, size_t max);

#endif
