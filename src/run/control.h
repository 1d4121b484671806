/*
 * control.h - a control channel into a running emulator (prefix control_): `drillhil run
 * --control FD_OR_PATH`. A test program (the Python package's Rig, a shell with socat) changes
 * what the bus cannot: any run-time parameter of the plant, and faults on the emulator's own
 * frames with exact counts.
 *
 * The channel is a unix-domain datagram socket: an inherited descriptor (FD_OR_PATH all digits,
 * e.g. one end of a socketpair) or a path the emulator binds (removed at close; a client binds
 * its own address to get the answers). One request per datagram, one answer per request:
 *
 *     set KEY VALUE [at=T]    bit.wob, bit.friction_scale, or a run-time plant key (plant_set_param)
 *     silence S [at=T]        no frame at all sent for S s of simulated time (as drillhil test's)
 *     drop MSG N [at=T]       the next N frames of message MSG not sent
 *     corrupt MSG N [at=T]    the next N frames of MSG sent with byte 0 (the E2E CRC) inverted
 *     time                    answered at once with the simulated time
 *
 *     ok t=T                  done before the period that starts at simulated time T
 *     error MESSAGE           refused (the configuration engine's message naming the key), nothing done
 *
 * at=T holds a request until simulated time reaches T (at most CONTROL_MAX_PENDING wait), so
 * that a lockstep client that knows the time of its next command applies it exactly there,
 * whenever the emulator reads the datagram; without at= it applies before the next period.
 *
 * control_poll is meant to be called by the clock driver before each period, and while it
 * waits: it reads at most CONTROL_MAX_PER_POLL datagrams without blocking, allocates nothing,
 * and applies what is due between two periods. The faults are the bus fault module's
 * (sim/bus_fault.h: a silence, counted drops and corruptions), which the bus driver applies to
 * the frames of a period before they are sent. It does not print. The sets are checked by the
 * configuration's own rules (control_parse_set, which libdrillhil's dh_plant_set uses as well).
 *
 * Errors: control_open -EINVAL (a spec that is neither a descriptor nor a usable path), -errno
 * of socket/bind/fcntl, with msg; the request errors are answers, not return values.
 */
#ifndef DRILLHIL_RUN_CONTROL_H
#define DRILLHIL_RUN_CONTROL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/socket.h>
#include <sys/un.h>

#include "canbus/can_msg.h"
#include "config/config.h"
#include "config/preset.h"
#include "dbc/dbc.h"
#include "plant/plant.h"
#include "sim/bus_fault.h"
#include "sim/loop.h"

#define CONTROL_MAX_PER_POLL 8u
#define CONTROL_MAX_PENDING 16u
#define CONTROL_LINE_MAX 160u

/** What a `set` changes: the loop's inputs or a plant parameter. */
typedef enum { CONTROL_SET_WOB, CONTROL_SET_FRICTION_SCALE, CONTROL_SET_PLANT } control_set_kind;

typedef struct {
    control_set_kind kind;
    plant_param param; /* CONTROL_SET_PLANT */
    double value;      /* SI, as the configuration key takes it */
} control_set;

/** Nonzero when key can change during a run on model m: bit.wob, bit.friction_scale, the plant's
 * run-time parameters (plant_param_runtime). */
int control_runtime_key(plant_model m, const char *key);

/**
 * Resolves "KEY VALUE" of a set against cfg (the run's key tables) for model m: the key must be a
 * run-time key, the value what the key's range takes (parsed into scratch, a sim_config whose
 * contents do not matter). 0, -ENOENT unknown key, -EINVAL a key that cannot change during a run
 * (msg lists those that can) or a malformed value, -ERANGE out of the key's range; msg names it.
 */
int control_parse_set(const config *cfg, plant_model m, sim_config *scratch, const char *key, const char *value,
                      control_set *out, char *msg, size_t msg_len);

/** A request waiting for its time, with the client to answer. */
typedef struct {
    double at_s;
    char line[CONTROL_LINE_MAX];
    struct sockaddr_un from;
    socklen_t from_len;
} control_pending;

/** What the requests act on: the run's key tables and messages, its loop and plant, and the bus
 * faults the bus driver applies (NULL: silence, drop and corrupt are refused). */
typedef struct {
    const dbc_db *db;
    const config *cfg;
    plant_model model;
    loop *lp;
    plant *plant;
    bus_fault *faults;
} control_target;

typedef struct {
    int fd;                                                 /* -1: no channel (control_poll does nothing) */
    char path[sizeof(((struct sockaddr_un *)0)->sun_path)]; /* bound here; "" for an inherited fd */
    control_target to;
    sim_config scratch;
    control_pending pending[CONTROL_MAX_PENDING];
    size_t n_pending;
    uint64_t requests, refused;
} control_chan;

/** No channel: fd -1 (safe to poll and close). */
void control_none(control_chan *c);

/** Opens spec (NULL: none) for the run *to describes. 0 or negative with msg. */
int control_open(control_chan *c, const char *spec, const control_target *to, char *msg, size_t msg_len);

/** Closes the socket and removes a bound path. */
void control_close(control_chan *c);

/** Reads waiting requests and applies those due now (see above). Non-blocking, no allocation. */
void control_poll(control_chan *c);

#endif
