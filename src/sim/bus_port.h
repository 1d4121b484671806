/*
 * bus_port.h - where the bus driver's frames come from and go to (prefix bd_port_): a small
 * ops table, so that one driver (sim/bus_driver.h) serves a SocketCAN socket, a candump -L
 * log replayed offline (sends discarded) and the unit tests' fake bus.
 *
 *   recv   one frame within timeout_us (0: poll only): 1 with *f and *info filled; 0 none
 *          (timeout, a signal); -ENODATA the source has ended (a log's end); -ENETDOWN the
 *          interface is down; any other -errno: the port failed.
 *   send   one frame, waiting at most wait_us for room: 0 sent; -ENOBUFS the queue stayed
 *          full (the frame is dropped); -ENETDOWN the interface is down; other -errno: failed.
 *   send_many  optional: frames in order in as few system calls as it can (the socket: one
 *          sendmmsg), each with send's code.
 *   recv_many  optional: the frames waiting, at most max, without waiting (the socket: one
 *          recvmmsg): how many (0 none), or recv's negative codes.
 *   close  releases what the port holds (NULL-safe through bd_port_close).
 *
 * Nothing here prints; the ports do not allocate.
 */
#ifndef DRILLHIL_SIM_BUS_PORT_H
#define DRILLHIL_SIM_BUS_PORT_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "canbus/can_log.h"
#include "canbus/can_socket.h"
#include "sim/frontend.h"

/** When a received frame arrived. */
typedef struct {
    int64_t rx_mono_ns; /* on CLOCK_MONOTONIC, the clock's time base; 0 = unknown (the driver converts
                           wall_ns with bd_rx_monotonic_ns where it needs the time, or takes now) */
    int64_t wall_ns;    /* on CLOCK_REALTIME (the kernel's stamp), for a wall-clock trace; 0 = unknown */
} bd_rx_info;

typedef struct {
    int (*recv)(void *ctx, can_msg *f, bd_rx_info *info, int64_t timeout_us);
    int (*send)(void *ctx, const can_msg *f, int64_t wait_us);
    void (*close)(void *ctx);
    void *ctx;
    /* optional (NULL: send one by one): f[0..n) in order, rc[i] each one's send code; stops after
     * a code other than 0, -ENOBUFS, -ENETDOWN; returns how many were tried */
    size_t (*send_many)(void *ctx, const can_msg *f, size_t n, int64_t wait_us, int *rc);
    /* optional (NULL: recv with no wait until none): f[0..max), info[0..max) */
    int (*recv_many)(void *ctx, can_msg *f, bd_rx_info *info, size_t max);
} bd_port;

/** Whether p is a port (a zeroed bd_port is none). */
bool bd_port_present(const bd_port *p);

/** Calls p's close when it has one. */
void bd_port_close(bd_port *p);

/**
 * Opens s on iface with the receive filters fe asks for; error_frames: every error class too;
 * rcvbuf_bytes: the receive queue asked for (0: the system's). The can_socket_open codes.
 */
int bd_port_socket_open(can_socket *s, const char *iface, const frontend *fe, bool error_frames, int rcvbuf_bytes);

/** The port of an open socket: receive stamps from the kernel (wall_ns; rx_mono_ns 0: the
 * conversion costs two clock reads, made only where the time is used), one sendmmsg per send_many,
 * one recvmmsg per recv_many. */
bd_port bd_port_socket(can_socket *s);

/** A kernel receive stamp rx_wall_ns (CLOCK_REALTIME) on CLOCK_MONOTONIC, at most now; now for 0. */
int64_t bd_rx_monotonic_ns(int64_t rx_wall_ns);

/** CLOCK_REALTIME - CLOCK_MONOTONIC now [ns] (two clock reads): a receive stamp minus it is on
 * CLOCK_MONOTONIC, while the wall clock is not stepped or slewed. */
int64_t bd_realtime_offset_ns(void);

/** A candump -L log as the receive side (a log port); the caller owns it. */
typedef struct {
    FILE *fp;
    can_log_reader reader;
    char line[512];
    can_log_diag diag; /* after recv returned -EBADMSG or -EIO: where and why */
} bd_log_source;

/**
 * The port of a log read from fp (closed by bd_port_close): recv returns its records in order,
 * whatever the timeout, -ENODATA at its end, -EBADMSG (a malformed line) or -EIO (a failed
 * read) with src->diag; send discards the frame.
 */
bd_port bd_port_log(bd_log_source *src, FILE *fp);

#endif
