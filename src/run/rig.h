/*
 * rig.h - the emulator assembled (prefix rig_): catalog, I/O map, plant, SSI meter and loop,
 * set up from the configuration in one call. Drivers talk to it about frames only through
 * its front end (sim/frontend.h: the DBC I/O map, or the CiA 402 node after rig_use_cia402).
 * `drillhil run` puts a bus around it; the offline replay of a trace (run/replay.h) feeds it
 * from a log: both get the same emulator.
 *
 * Set-up allocates (the plant, the SSI window); nothing after it does. The rig lives in
 * caller-owned memory; rig_close releases what rig_open took, and is safe on a zeroed or
 * half-opened rig.
 *
 * Errors (negative, msg filled with one line naming the file, key or port): those of
 * dbc_load_file (file:line:col), iomap_init, hil_loop_config, plant_create; -ENOMEM.
 */
#ifndef DRILLHIL_RUN_RIG_H
#define DRILLHIL_RUN_RIG_H

#include <stddef.h>
#include <stdint.h>

#include "config/hil.h"
#include "config/preset.h"
#include "dbc/dbc.h"
#include "sim/bus_fault.h"
#include "sim/frontend.h"
#include "sim/frontend_cia402.h"
#include "sim/iomap.h"
#include "sim/loop.h"
#include "sim/ssi.h"

typedef struct {
    dbc_db db;
    iomap map;
    frontend fe;         /* the map as the bus protocol: what drivers use */
    fe_cia402 co;        /* rig_use_cia402: the CiA 402 node that is the bus protocol instead */
    unsigned co_node_id; /* its node ID; 0: the DBC's protocol */
    plant *plant;
    ssi meter; /* ssi_alloc'ed */
    loop lp;
    bool db_loaded;
} rig;

/** Loads dbc_path, binds the ports, builds the plant and the loop. 0 or negative (see above). */
int rig_open(rig *r, const sim_config *sc, const hil_config *hc, const char *dbc_path, char *msg, size_t msg_len);

/**
 * After rig_open: the bus protocol becomes the CiA 402 drive node node_id (sim/frontend_cia402.h)
 * with the loop's period as 0x1006, sc's drive.torque_max as the rated torque 0x6076, hc's
 * velocity unit and SDO timeout; sim_supervision: its timers on simulated time. The I/O map stays
 * bound for the test tool's messages. 0, or -EINVAL with msg (node ID, period).
 */
int rig_use_cia402(rig *r, const sim_config *sc, const hil_config *hc, unsigned node_id, bool sim_supervision,
                   char *msg, size_t msg_len);

/**
 * The bus faults' messages on this rig's protocol (sim/bus_fault.h), the front end's period and
 * seed: the DBC's - TD_FB the feedback, the bit's speed message muted; a CiA 402 node's - TPDO1
 * the feedback, the heartbeat muted, the RPDOs lost.
 */
bf_config rig_fault_config(const rig *r, uint64_t seed);

/**
 * The computation one command period costs, measured on a scratch plant of sc's configuration
 * (the rig's own plant and loop are not touched, so a run stays bit-identical): the fastest of
 * RIG_COST_PROBES periods of steps_per_period plant steps, in ns of CLOCK_MONOTONIC. For a
 * realtime run to compare with its period before it starts. Negative errno of plant_create.
 */
#define RIG_COST_PROBES 3
int64_t rig_period_cost_ns(const rig *r, const sim_config *sc);

/** Frees everything rig_open allocated. */
void rig_close(rig *r);

#endif
