/*
 * bus_driver.h - received frames turned into periods, for every program that runs the loop on
 * a bus (prefix bd_): `drillhil run`, `drillhil test`, the offline replay of a candump log and
 * the catalog's bus of --observe-iface all use this one driver.
 *
 * What is injected: the bus (a port, sim/bus_port.h: a SocketCAN socket, a log, a fake), the
 * clock (sim/clock.h, already set up with its mode, period and overrun policy, and its time
 * source: tests use a fake), the front end (sim/frontend.h) and the loop (sim/loop.h). What the
 * driver owns:
 *   - the receive loop of each clock mode:
 *       lockstep  one frame at a time (waits of at most BD_RX_SLICE_US); a frame that the
 *                 front end says ends a period runs it and is answered at once;
 *       sync      the same, the SYNC being the frame that ends a period;
 *       realtime  absolute deadlines; at each wake-up at most BD_MAX_RX_PER_DEADLINE frames
 *                 are taken (through the port's recv_many where it has one: one recvmmsg for
 *                 the frames waiting), commands stamped with their arrival (the kernel's stamp
 *                 less the wall clock's offset, read once a second; loop_command_received_at),
 *                 then the periods the clock hands out, each with its own slot of the grid
 *                 (loop_period_since), so periods caught up after a late wake-up are judged
 *                 by when the commands arrived, not taken for silence;
 *       free      a poll of the bus (at most BD_MAX_RX_PER_DEADLINE frames), then a period
 *                 driven by the internal drive;
 *   - the start beacon (sim/start_beacon.h, option beacon): until the first accepted command the
 *     time-0 frames are repeated; in realtime the clock starts at that command;
 *   - sending: the frames due at once (a period's, a reply's) in one call of the port's
 *     send_many where it has one (the socket: one sendmmsg), in order; lockstep and sync wait up
 *     to 200 ms for room in the queue, realtime and free 500 us; a frame the queue refused (-ENOBUFS) or sent while the
 * interface is down
 *     (-ENETDOWN) is counted in tx_dropped and flags the loop's bus fault; the interface is
 *     down at the first -ENETDOWN (one BD_EV_IFACE_DOWN) and up again at the next send that
 *     passes (BD_EV_IFACE_UP); an error frame is counted and flags the bus fault
 *     (BD_EV_BUS_ERROR);
 *   - the observe bus (optional): after each publish the observe front end's frames go to its
 *     port, and what arrived there (at most FE_MAX_FRAMES, no wait) is taken as EMU_CTRL; a
 *     fault injection that starts there asks the inject_started hook for a frame for the main
 *     bus (the CANopen node's EMCY);
 *   - the trace: each frame received and each frame sent (not the beacon's repeats) as a
 *     candump -L line, stamped with simulated time (trace_wall false: lockstep traces are
 *     byte-identical run after run) or the wall clock (received: the kernel's stamp); the lines
 *     are held in the driver (trace_buf, no allocation) and handed to the stream with one
 *     fwrite at each period's end, before every wait (a receive that may block, the realtime
 *     sleep) and at the end of the run; with trace_sync the stream is flushed there too, so that
 *     a trace file gets one write() per period and, killed between periods (SIGKILL), holds
 *     every line of the periods that ended and no partial line;
 *   - the front end's wall-clock timers (frontend_tick: a CANopen node's heartbeat and SDO
 *     timeout) before each receive in lockstep and sync (the receive waits no longer than the
 *     next timer), after each wake-up's frames in realtime and free; their frames unfiltered;
 *   - the stop conditions: simulated time at duration_s, *stop non-zero, the plant diverged, the wall clock at
 *     wall_end_ns, idle_limit_ns of wall time without an accepted command while the clock waits
 *     for commands (lockstep, sync, the realtime beacon), the port's source ended, a hook's
 *     refusal, a failure.
 *
 * Hooks (each may be NULL; ctx is the caller's): before_period (runs before each period;
 * negative ends the run with that error: drillhil test applies its events), after_period (the
 * report, once the period's frames are out: records, a status line), poll (at each turn of the receive loop; non-zero
 * ends the run with that value: a controller that died, a replay's consumer that objects), event (what the user should
 * be told: the library never prints) and inject_started (see the observe bus; 1 when *out is to be sent).
 *
 * Faults (optional, sim/bus_fault.h): the report a period's frames are made from passes
 * bf_report (the encoder faults), the period's frames (not the time-0 or final ones) bf_outgoing
 * (silence, drop, corrupt, delay, duplicate, reorder, mute, counted drops and corruptions of
 * any message, error frames, bus-off): drillhil test's events and drillhil run --control start
 * them; while
 * bf_deaf a received frame is traced and counted (deaf) but neither answered nor delivered,
 * and in lockstep and sync it still ends its period (the clock goes on: the emulator's
 * watchdog then sees no command). An error frame the port refuses (-EINVAL, -EPERM,
 * -EOPNOTSUPP) is counted in error_frames_unsent, not a failure.
 *
 * Usage:
 *     bus_driver d;  bd_setup s = {.lp = &rig.lp, .fe = &rig.fe, .clock = &clk, .bus = port, ...};
 *     bd_init(&d, &s);  rc = bd_run(&d);   d.end says why it ended, d.n counts, d.fail on rc < 0
 *
 * bd_run: the time-0 frames, the clock's loop, loop_stop and the front end's final frames (also
 * after a failure, unless the bus itself failed). Returns 0 when the run ended by one of the
 * stop conditions (d.end), or a negative errno with d.fail saying where: a port's receive or
 * send (its -errno), the trace (-errno of the write), a hook (its value: poll's may be positive). No allocation; the
 * waits are bounded (BD_RX_SLICE_US, the clock's deadlines).
 */
#ifndef DRILLHIL_SIM_BUS_DRIVER_H
#define DRILLHIL_SIM_BUS_DRIVER_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "canbus/can_socket.h"
#include "sim/bus_fault.h"
#include "sim/bus_port.h"
#include "sim/clock.h"
#include "sim/drive.h"
#include "sim/frontend.h"
#include "sim/loop.h"
#include "sim/start_beacon.h"

#define BD_MAX_RX_PER_DEADLINE 256u /* frames taken per realtime or free period: bounded work */
#define BD_RX_SLICE_US 200000       /* longest receive before the stop conditions are looked at again */
#define BD_MAX_CATCH_UP 100u        /* the clock's max_catch_up of drillhil run and test: one stall, one count */
#define BD_TRACE_BYTES 16384u       /* the trace lines held until a period's end (more: written sooner) */

typedef enum { BD_EV_IFACE_DOWN, BD_EV_IFACE_UP, BD_EV_BUS_ERROR } bd_event_kind;

typedef struct {
    bd_event_kind kind;
    can_socket_bus_state state; /* BUS_ERROR: the worst state the error frame reports */
} bd_event;

typedef struct {
    int (*before_period)(void *ctx);
    void (*after_period)(void *ctx, const loop_report *r);
    int (*poll)(void *ctx);
    void (*event)(void *ctx, const bd_event *ev);
    int (*inject_started)(void *ctx, can_msg *out);
    void *ctx;
} bd_hooks;

typedef struct {
    loop *lp;
    const frontend *fe;
    clk_state *clock;
    bd_port bus;
    bd_port observe;            /* none: zeroed */
    const frontend *observe_fe; /* with observe */
    bd_hooks hooks;
    FILE *trace;                       /* NULL: none */
    const char *trace_iface;           /* the interface named in its lines */
    bool trace_wall;                   /* stamps from the wall clock instead of simulated time */
    bool trace_sync;                   /* fflush the trace after each period's lines (see the trace above) */
    bool beacon;                       /* the start beacon (lockstep; realtime: the clock waits for it) */
    bool no_ctrl;                      /* EMU_CTRL on the main bus counted in ctrl_ignored, not acted on */
    double duration_s;                 /* simulated end; HUGE_VAL: none */
    int64_t wall_end_ns;               /* on the clock's time base; 0: none */
    int64_t idle_limit_ns;             /* 0: none */
    drive *internal;                   /* free: the drive source */
    const volatile sig_atomic_t *stop; /* NULL: none */
    bus_fault *faults;                 /* NULL: none (the emulator's faults on the main bus: below) */
} bd_setup;

typedef struct {
    uint64_t frames_in, frames_out;
    uint64_t accepted;     /* commands the front end found valid */
    uint64_t tx_dropped;   /* main bus: -ENOBUFS or -ENETDOWN on send */
    uint64_t bus_errors;   /* error frames received */
    uint64_t ctrl_refused; /* EMU_CTRL not acted on: bad CRC, repeated, short, unknown request */
    uint64_t ctrl_ignored; /* EMU_CTRL dropped by no_ctrl */
    uint64_t net_downs;    /* times the interface went down */
    uint64_t observe_tx_dropped;
    uint64_t deaf;                /* frames received while faults said bus-off: not acted on */
    uint64_t error_frames_out;    /* error frames the faults put on the bus */
    uint64_t error_frames_unsent; /* of those, refused by the port (a bus that takes none) */
} bd_counters;

typedef enum {
    BD_END_NONE,
    BD_END_DURATION,    /* simulated time reached duration_s */
    BD_END_STOP,        /* *stop */
    BD_END_WALL,        /* wall_end_ns */
    BD_END_IDLE,        /* idle_limit_ns without an accepted command */
    BD_END_SOURCE,      /* the bus port's source ended (a log) */
    BD_END_PLANT_FAULT, /* the plant diverged (loop_plant_fault): frozen in FAULT */
    BD_END_FAILED,      /* see fail */
} bd_end;

typedef enum { BD_FAIL_NONE, BD_FAIL_RECV, BD_FAIL_SEND, BD_FAIL_TRACE, BD_FAIL_HOOK } bd_fail_what;

typedef struct {
    bd_fail_what what;
    bool observe; /* RECV, SEND: on the observe port */
    int rc;       /* the negative errno (HOOK: the hook's value) */
} bd_failure;

typedef struct {
    bd_setup s;
    start_beacon beacon;
    bd_counters n;
    bd_end end;
    bd_failure fail;
    bool net_down; /* the interface reported down and no frame passed since */
    bool waiting;  /* the clock waits for commands: the idle limit applies */
    int64_t last_accepted_ns;
    loop_fault_inject last_inject; /* on the observe bus */
    int64_t wake_ns;               /* realtime: the last wake-up (0: none yet) */
    int64_t rt_offset_ns;          /* CLOCK_REALTIME - CLOCK_MONOTONIC, for the receive stamps */
    int64_t rt_offset_at_ns;       /* the wake-up it was read at (0: to be read) */
    size_t trace_len;              /* bytes held in trace_buf */
    char trace_buf[BD_TRACE_BYTES];
} bus_driver;

/**
 * The clock of a run on fe: mode, overrun policy, fe's period, BD_MAX_CATCH_UP, CLOCK_MONOTONIC
 * (latency may be NULL). clk_init's -EINVAL for a period that rounds to 0 ns (the rig refuses
 * such a period before).
 */
int bd_clock_init(clk_state *c, clk_mode mode, clk_overrun_policy overrun, const frontend *fe, lat_histogram *latency);

/** Sets d up for s (copied). */
void bd_init(bus_driver *d, const bd_setup *s);

/** Runs to a stop condition; see above. */
int bd_run(bus_driver *d);

/**
 * During bd_run (from a hook): the front end raises f (frontend_fault: a CANopen node's EMCY or
 * reset) and its frames go out at once, traced, past the faults as a reply's do. 0, -ENOTSUP
 * (the protocol has no such fault), or the send's negative errno.
 */
int bd_protocol_fault(bus_driver *d, const fe_fault *f);

/**
 * What the host's stalls cost a realtime run, from the clock's counters, into buf (returned):
 * "policy=catch-up|skip caught_up=N compressed=S s skipped=N lost=S s longest_late=S s"
 * (caught up: periods run late at once, simulated time compressed; skipped: never run, lost).
 */
const char *bd_stall_format(const clk_state *c, char *buf, size_t len);

/** "receive", "send", "trace" or "hook". */
const char *bd_fail_name(bd_fail_what w);

#endif
