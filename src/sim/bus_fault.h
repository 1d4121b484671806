/*
 * bus_fault.h - faults on the emulator's side of the bus (prefix bf_): what the emulator's frames
 * suffer on their way out, what it hears, and what its drive's speed sensor reports. The bus
 * driver (sim/bus_driver.h, bd_setup.faults) applies them; `drillhil test`'s events start them
 * (docs/testing.md, "The fault catalogue"). Deterministic: every random choice comes from
 * generators seeded at bf_init, drawn in frame order, so a lockstep run gives the same trace
 * every time. No allocation (the state is the caller's struct), bounded work per period.
 *
 * A fault started at `at` is in force for the frames of the periods that end at simulated
 * times t (the report's, when the period's frames go out) in [at, at + for) (1e-9 s of
 * rounding): a runner that starts it before the period that begins at `at` hits the periods
 * that end at at + period ... at + for - period, as drillhil test's silence always did. Kinds (bf_request.value in the
 * unit given; for_s how long, HUGE_VAL: to the end of the run):
 *
 *   BF_SILENCE        no frame of the emulator's sent (received ones still taken; frames held
 *                     by a delay or a reorder are lost)
 *   BF_DROP           each TD_FB dropped with probability value; also ended by the next
 *                     SILENCE, DROP or CORRUPT (the scenario format's rule since it began)
 *   BF_CORRUPT        the next value TD_FB sent with byte 0 (the E2E CRC) inverted (no window)
 *   BF_DELAY          every frame of a period sent value s later: round(value / period)
 *                     periods (1..BF_MAX_DELAY_PERIODS; lockstep: whole periods, simulated
 *                     time); at the end of the window the frames held go out at once, in order
 *   BF_DUPLICATE      each TD_FB sent twice with probability value
 *   BF_REORDER        each TD_FB, with probability value, held back and sent after the next
 *                     period's TD_FB (the controller sees them out of order)
 *   BF_ERROR_FRAMES   one CAN error frame (bf_request.state: warning, passive or bus-off, with
 *                     the error counters of that state) after each of the next value periods;
 *                     on a port that refuses to send error frames the driver counts them
 *   BF_BUS_OFF        the emulator off the bus: nothing sent, nothing heard (bf_deaf); the
 *                     frames held by a delay or a reorder are lost
 *   BF_MUTE           the frames of the message bf_config.mute_id not sent (a downhole sensor
 *                     that stopped: BIT_STATE)
 *   BF_ENCODER_FROZEN the measured top-drive speed held at its value when the fault began
 *   BF_ENCODER_NOISE  Gaussian noise of standard deviation value [rad/s] on that speed
 *   BF_ENCODER_LOSS   that speed 0 and TD_FbStatus LOOP_FB_ENCODER_FAULT (the drive's encoder
 *                     lost: the feedback says so)
 * and, counted on any message (bf_count: drillhil run --control's drop and corrupt, run/control.h):
 * the next N frames of a message not sent, or sent with byte 0 inverted (the E2E CRC of a
 * protected message), at most BF_MAX_COUNTED messages and kinds at a time, not counted down
 * while a silence or a bus-off withholds everything.
 *   BF_RX_LOSS        received frames of the messages bf_config.rx_loss_id[] not heard (never
 *                     reach the front end; traced, counted in rx_lost): a CANopen node's RPDOs
 *                     lost on their way (bf_lost_rx)
 *
 * Errors: bf_init -EINVAL (period not > 0); bf_start -EINVAL (a kind out of range, a value
 * outside what the kind takes, for_s not > 0), -ERANGE (a delay beyond BF_MAX_DELAY_PERIODS).
 */
#ifndef DRILLHIL_SIM_BUS_FAULT_H
#define DRILLHIL_SIM_BUS_FAULT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "canbus/can_msg.h"
#include "canbus/can_socket.h"
#include "loop_io.h"
#include "sim/frontend.h"

#define BF_MAX_DELAY_PERIODS 50u
#define BF_RX_LOSS_IDS 4u
#define BF_MAX_COUNTED 8u
#define BF_MAX_PERIOD_FRAMES ((size_t)2 * FE_MAX_FRAMES)                             /* a period's, duplicates too */
#define BF_MAX_OUT ((size_t)(BF_MAX_DELAY_PERIODS + 2u) * BF_MAX_PERIOD_FRAMES + 1u) /* frames one period may send */

typedef enum {
    BF_SILENCE = 0,
    BF_DROP,
    BF_CORRUPT,
    BF_DELAY,
    BF_DUPLICATE,
    BF_REORDER,
    BF_ERROR_FRAMES,
    BF_BUS_OFF,
    BF_MUTE,
    BF_ENCODER_FROZEN,
    BF_ENCODER_NOISE,
    BF_ENCODER_LOSS,
    BF_RX_LOSS,
    BF_KIND_COUNT
} bf_kind;

typedef struct {
    bf_kind kind;
    double value;               /* see above; unused by SILENCE, BUS_OFF, MUTE, ENCODER_FROZEN, ENCODER_LOSS */
    double for_s;               /* > 0; HUGE_VAL: to the end */
    can_socket_bus_state state; /* ERROR_FRAMES: WARNING, PASSIVE or BUS_OFF */
} bf_request;

typedef struct {
    uint32_t fb_id;                      /* the feedback message (TD_FB) */
    uint32_t mute_id;                    /* BF_MUTE's message (BIT_STATE; a CANopen node's heartbeat) */
    double period_s;                     /* the command period: a delay in periods */
    uint64_t seed;                       /* the drop generator's (the others derive from it) */
    uint32_t rx_loss_id[BF_RX_LOSS_IDS]; /* BF_RX_LOSS's messages (a CANopen node's RPDOs); UINT32_MAX: none */
} bf_config;

typedef struct {
    uint64_t dropped, corrupted, delayed, duplicated, reordered, error_frames, deaf, muted, lost, rx_lost;
} bf_counters;

typedef struct {
    bool on;
    double from_s, to_s, value;
} bf_window;

/* bf_count's: the next `left` frames of one message dropped or corrupted. */
typedef struct {
    uint32_t id;
    bool extended;
    bool corrupt; /* false: drop */
    long left;    /* 0: a free slot */
} bf_counted;

typedef struct {
    bf_config cfg;
    bf_window w[BF_KIND_COUNT];
    long corrupt_left, error_left;
    can_socket_bus_state error_state;
    uint64_t rng_drop, rng; /* the drops (the format's first generator), everything else */
    bool have_spare;        /* Box-Muller makes two normals at a time */
    double spare;
    bool frozen_set;
    double frozen_rad_s;
    /* the delay line: slot (head + k) % (BF_MAX_DELAY_PERIODS + 1) goes out k periods from now */
    can_msg line[BF_MAX_DELAY_PERIODS + 1u][BF_MAX_PERIOD_FRAMES];
    size_t line_n[BF_MAX_DELAY_PERIODS + 1u];
    unsigned head, delay_periods;
    bf_counted counted[BF_MAX_COUNTED];
    bool have_held; /* a reordered TD_FB waits for the next one */
    can_msg held;
    can_msg out[BF_MAX_OUT];
    bf_counters n;
} bus_fault;

/** The configuration of a bus whose only known message is fb_id: no BF_MUTE or BF_RX_LOSS message
 * (UINT32_MAX), the command period period_s [s], the generators' seed. */
bf_config bf_config_of(uint32_t fb_id, double period_s, uint64_t seed);

/** No fault in force. 0 or -EINVAL. */
int bf_init(bus_fault *f, const bf_config *cfg);

/** "silence", "drop", ..., "encoder_loss"; "?" out of range. */
const char *bf_kind_name(bf_kind k);

/** Starts r at simulated time at_s (replacing a fault of the same kind). 0 or negative (above). */
int bf_start(bus_fault *f, const bf_request *r, double at_s);

/**
 * The next n frames of message id (extended: a 29-bit one) dropped (corrupt false) or sent with
 * byte 0 inverted, from the next period's frames on: replaces a count in force for the same
 * message and kind, else takes a free slot. 0, -EINVAL (n < 1), -ENOSPC (BF_MAX_COUNTED others
 * in force).
 */
int bf_count(bus_fault *f, uint32_t id, bool extended, long n, bool corrupt);

/** Whether the emulator is off the bus at t_s (BF_BUS_OFF): what it receives is not acted on. */
bool bf_deaf(const bus_fault *f, double t_s);

/** Whether received frame m goes unheard at t_s (BF_RX_LOSS; counted in rx_lost when it does). */
bool bf_lost_rx(bus_fault *f, double t_s, const can_msg *m);

/** The encoder faults on a copy of the report the frames are made from (r->t_s the time). */
void bf_report(bus_fault *f, loop_report *r);

/**
 * The frames to send after the period that ended at t_s, from the period's in[0..n): faults
 * applied, frames held back earlier that are due now, error frames. Returns how many, in
 * f->out (valid until the next call); at most BF_MAX_OUT.
 */
size_t bf_outgoing(bus_fault *f, double t_s, const can_msg *in, size_t n);

#endif
