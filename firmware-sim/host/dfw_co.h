/*
 * dfw_co: drive-fw as a CANopen master (--protocol cia402): the com_master
 * sequence on a SocketCAN socket, paced by the shared clock, with the control
 * law (dfw_law) run in each period the node is in OPERATION ENABLED.
 *
 *   CST: the law's torque command is the target torque (RPDO1).
 *   CSV: the drive closes its own speed loop, so the law drives a virtual top
 *        drive of inertia J_TD instead, J_TD v' = u - tau_s_hat with the string
 *        torque estimated from the drive's report, tau_s_hat = tau_motor - J_TD w'
 *        (0x6077 and the filtered acceleration of 0x606C); v is the target
 *        velocity (RPDO2). A stiff drive follows v, so the string sees the law as
 *        in CST (docs/firmware.md, "CANopen master").
 * Pacing: --lockstep sends the next SYNC as soon as both TPDOs of the last are in
 * (or after --fb-timeout-ms of wall time: a stale period); otherwise one SYNC per
 * deadline of the realtime clock. The frames of a turn (the heartbeat, the RPDO and the
 * SYNC of a period) go out together in one sendmmsg, before the next wait. Part of the
 * host program: it prints.
 */
#ifndef DRILLHIL_HOST_DFW_CO_H
#define DRILLHIL_HOST_DFW_CO_H

#include <signal.h>
#include <stdio.h>

#include "canbus/can_socket.h"
#include "com_master.h"
#include "dfw_law.h"
#include "dfw_opts.h"
#include "sim/clock.h"

/* Most frames queued for one send (a heartbeat, the RPDO and the SYNC, an SDO request): a
 * period's frames go out in one sendmmsg. */
#define DFW_CO_OUT_MAX ((size_t)COM_TX_MAX * 3u)

/* One run of the master: the caller owns it (main keeps it in static storage). */
typedef struct dfw_co {
    const dfw_opts *o;
    dfw_law *law;
    const fw_config *cfg;
    clk_state *clock;
    FILE *csv;
    const volatile sig_atomic_t *stop;
    com_master m;
    can_socket sock;
    fw_measurements meas; /* the last good feedback */
    bool law_running;     /* the law ran in the last period (else: re-initialise on enable) */
    double v_sp_rad_s;    /* CSV: the virtual top drive's speed, the target velocity */
    double t_s;           /* time of the current period: SYNC periods x dt */
    uint64_t periods, stale, tx_frames;
    bool awaiting;               /* a SYNC is out, its TPDOs not yet all in */
    int64_t sync_ns;             /* when it went out (lockstep: the feedback timeout counts from it) */
    int64_t last_good_ns;        /* realtime: the last complete feedback */
    int64_t hb_ns;               /* the wall time com_heartbeat has been told of */
    can_msg out[DFW_CO_OUT_MAX]; /* queued by send_all, sent together by flush_out */
    size_t n_out;
} dfw_co;

/*
 * Set up the master and bind its socket (filtered to the node's EMCY, TPDO1, TPDO2, SDO
 * responses and heartbeat, plus bus-off). law->fw is re-initialised from *cfg each time
 * OPERATION ENABLED is (re)entered; clock is set up for the pacing; csv (may be NULL) gets
 * one row per SYNC period. Returns 0, or the exit status (1 interface, 2 set-up) after a
 * message on stderr.
 */
int dfw_co_open(dfw_co *c, const dfw_opts *o, dfw_law *law, const fw_config *cfg, clk_state *clock, FILE *csv,
                const volatile sig_atomic_t *stop);

/*
 * Run it until --duration (counted in SYNC periods from NMT start), a signal (*stop) or an
 * error; prints the summary (unless --quiet) and closes the socket. Returns the exit status:
 * 0, or 1 (bus error, no boot-up within --start-timeout-ms, a failed SDO configuration, the
 * state walk stuck), the reason printed on stderr.
 */
int dfw_co_run(dfw_co *c);

/* The header of the --csv file of dfw_co_run. */
extern const char dfw_co_csv_header[];

#endif
