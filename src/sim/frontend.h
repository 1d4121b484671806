/*
 * frontend.h - a bus protocol in front of the loop (prefix frontend_ / fe_).
 *
 * A front end turns received frames into loop events and loop reports into the
 * frames due on the bus; the programs (`drillhil run`, the offline replay) see only
 * this interface, and the clock (sim/clock.h) only the event's ends_period. It is an
 * ops table plus the implementation's private state, which the caller owns:
 *
 *     iomap map;  frontend fe;                      the DBC I/O map (sim/frontend_dbc.h)
 *     iomap_init(&map, ...);  frontend_dbc(&fe, &map);
 *     fe_event ev;  n = frontend_consume(&fe, &frame, &ev, replies, max);
 *     frontend_deliver(&ev, &lp);  if (clk_frame_ends_period(&clk, ev.ends_period)) ...
 *     n = frontend_frames_due(&fe, loop_period(&lp), out, max);
 *
 * The contract an implementation keeps:
 *   consume      one received data frame (error frames are the driver's): fills *ev
 *                (a command, a control, or ignored) and says whether the frame ends a
 *                period (the DBC map: its command message; a CANopen node: SYNC).
 *                Frames to answer at once (a CANopen SDO response) go to replies;
 *                returns how many (the DBC map: none). Values it answers with come
 *                from the last report frames_due was given.
 *   frames_due   after each period report, and once before the first period with
 *                the initial report (tick 0): the frames the protocol sends now (the
 *                DBC map: its output messages on their schedules; a CANopen node:
 *                boot-up at tick 0, its TPDOs and EMCYs after a period).
 *   tick         (optional; NULL: the protocol has no timer of its own) the monotonic wall
 *                clock's now: the frames a protocol's real-time supervision sends now (a
 *                CANopen node: heartbeat, SDO timeout, EMCY inhibit, in every clock mode)
 *                and *next_ns, the latest time to call it again. The driver calls it after
 *                every receive (a frame or a timeout) and after every period, and bounds
 *                its receive waits by *next_ns.
 *   final_frames at shutdown, after loop_stop: the last status (the DBC map: EMU_STATUS).
 *   filters      the receive filters the socket needs (can_socket.h rules).
 *   period_s     the period in force [s].
 *   saturated    output values clamped to their signal's range so far.
 *   fault        (optional; NULL: the protocol has none) a fault of the protocol's own raised
 *                now (fe_fault: a CANopen node's EMCY with an error code, its reset) and the
 *                frames it sends at once (the EMCY, the boot-up); -ENOTSUP for a kind the
 *                protocol does not have.
 *
 * None of them allocates, blocks or looks anything up by name: they run in the
 * real-time path.
 */
#ifndef DRILLHIL_SIM_FRONTEND_H
#define DRILLHIL_SIM_FRONTEND_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "canbus/can_msg.h"
#include "canbus/can_socket.h"
#include "dbc/e2e.h"
#include "sim/loop.h"

typedef enum { FE_IGNORED, FE_COMMAND, FE_CONTROL } fe_event_kind;

/** What one received frame means to the loop. */
typedef struct {
    fe_event_kind kind;
    bool ends_period;    /* a lockstep or sync clock advances one period after this frame */
    bool valid;          /* COMMAND: checks passed (else rejected); CONTROL: to be acted on */
    e2e_verdict verdict; /* COMMAND: the E2E result (E2E_OK when rejected for another reason) */
    loop_command cmd;    /* COMMAND */
    loop_control ctrl;   /* CONTROL, when valid */
} fe_event;

/* A fault of the protocol's own (frontend_fault). */
typedef enum {
    FE_FAULT_EMCY, /* a CANopen node raises an emergency with an error code and enters FAULT */
    FE_FAULT_RESET /* a CANopen node resets as when its power is cycled: boot-up, defaults */
} fe_fault_kind;

typedef struct {
    fe_fault_kind kind;
    uint16_t code; /* FE_FAULT_EMCY: the error code (CiA 301 / 402, e.g. 0x4310) */
} fe_fault;

typedef struct {
    const char *name;
    size_t (*consume)(void *state, const can_msg *frame, fe_event *ev, can_msg *replies, size_t max);
    size_t (*frames_due)(void *state, const loop_report *report, can_msg *out, size_t max);
    size_t (*final_frames)(void *state, const loop_report *report, can_msg *out, size_t max);
    size_t (*tick)(void *state, int64_t now_ns, can_msg *out, size_t max, int64_t *next_ns);
    size_t (*filters)(const void *state, can_filter_rule *out, size_t max);
    double (*period_s)(const void *state);
    uint64_t (*saturated)(const void *state);
    int (*fault)(void *state, const fe_fault *f, can_msg *out, size_t max);
} fe_ops;

typedef struct {
    const fe_ops *ops;
    void *state; /* the implementation's, owned by the caller */
} frontend;

/** Most frames any front end produces at one call (the callers' buffers). */
#define FE_MAX_FRAMES 16u
/** Most receive filters a front end asks for. */
#define FE_MAX_FILTERS 8u

/** Takes one received frame (see consume above); returns the number of replies written. */
size_t frontend_consume(const frontend *fe, const can_msg *frame, fe_event *ev, can_msg *replies, size_t max);

/** The frames due after report; returns how many were written (at most max). */
size_t frontend_frames_due(const frontend *fe, const loop_report *report, can_msg *out, size_t max);

/**
 * The wall clock's frames due at now_ns (CLOCK_MONOTONIC); *next_ns the latest time to call
 * again (INT64_MAX: never, for a front end without tick). Returns how many were written.
 */
size_t frontend_tick(const frontend *fe, int64_t now_ns, can_msg *out, size_t max, int64_t *next_ns);

/** Whether the front end has wall-clock timers (a tick op): without, its caller need not read a clock. */
bool frontend_has_tick(const frontend *fe);

/** The frames sent at shutdown after report (from loop_stop); returns how many. */
size_t frontend_final_frames(const frontend *fe, const loop_report *report, can_msg *out, size_t max);

/** The receive filters (at most max); returns how many. */
size_t frontend_filters(const frontend *fe, can_filter_rule *out, size_t max);

/** The period in force [s]. */
double frontend_period_s(const frontend *fe);

/** Output values clamped so far. */
uint64_t frontend_saturated(const frontend *fe);

/** Raises f (see fault above): the number of frames to send now in out, or -ENOTSUP. */
int frontend_fault(const frontend *fe, const fe_fault *f, can_msg *out, size_t max);

/**
 * Hands an event to the loop: a command (valid or rejected) to loop_command_received,
 * a valid control to loop_control_received; nothing for the others. Does not end the
 * period: that is the clock's decision.
 */
void frontend_deliver(const fe_event *ev, loop *lp);

#endif
