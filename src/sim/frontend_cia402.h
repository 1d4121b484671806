/*
 * frontend_cia402.h - the CiA 402 drive node (canopen/co_node.h) as a front end
 * (sim/frontend.h): the emulator is node N of a CANopen bus, its motor shaft the top
 * of the drill string.
 *
 *   consume      SYNC ends a period and is the period's command (co_node_command: the
 *                drive's state and mode; coast outside OPERATION ENABLED); NMT, SDO,
 *                RPDO and heartbeat frames are the node's (SDO responses and a boot-up
 *                after an NMT reset are the replies); everything else is ignored.
 *   frames_due   tick 0: the boot-up; afterwards each report ends one period of the plant
 *                and sends what is due (TPDOs after a SYNC, event TPDOs, EMCYs).
 *   tick         the monotonic wall clock: heartbeat, SDO timeout, EMCY inhibit and the
 *                heartbeat consumer (co_node_tick, in every clock mode); the first call
 *                starts the wall clock; call again within CO_NODE_TICK_US. With simulated-time
 *                supervision there is no tick: each period's frames_due advances the same
 *                timers by one period (0x1006), so that a lockstep run, its heartbeats and
 *                its supervision's verdicts included, is the same every time (the master
 *                must then count its own heartbeat in periods too: drive-fw
 *                --heartbeat-clock sim).
 *   fault        FE_FAULT_EMCY (co_node_fault: the EMCY at once, FAULT) and FE_FAULT_RESET
 *                (co_node_reset: the boot-up at once).
 *   final_frames none.
 *   filters      every 11-bit frame (the node's COB-IDs can be remapped at run time).
 *   period_s     the period (0x1006).
 *   saturated    periods in which 0x6072 clamped the torque.
 * The catalog's frames never go on this bus (docs/protocol.md: it needs a bus of its own).
 */
#ifndef DRILLHIL_SIM_FRONTEND_CIA402_H
#define DRILLHIL_SIM_FRONTEND_CIA402_H

#include <stdbool.h>
#include <stdint.h>

#include "canopen/co_node.h"
#include "sim/frontend.h"

typedef struct {
    co_node node;
    double period_s;
    uint32_t period_us;
    uint64_t limited;
    bool wall_started; /* tick was called once */
    int64_t wall_ns;   /* the wall time co_node_tick has been told of */
    bool sim_supervision;
} fe_cia402;

/**
 * Sets st up as node cfg->node_id with a period of period_s (a whole number of
 * microseconds; cfg->cycle_us is set from it) and makes fe its front end; sim_supervision:
 * the node's timers run on simulated time (see tick above), else on the wall clock.
 * -EINVAL for a configuration co_node_init refuses or a period outside 1 us .. 4294 s.
 */
int frontend_cia402(frontend *fe, fe_cia402 *st, co_node_config cfg, double period_s, bool sim_supervision);

#endif
