/*
 * can_socket.h - SocketCAN raw socket for the HIL loop: filters, error frames,
 * kernel receive timestamps, receive-overflow counter, CAN FD, and a send that
 * never blocks for longer than the caller allows.
 *
 * No call blocks longer than the caller allows: sends are MSG_DONTWAIT with a bounded retry, a
 * receive with a timeout is one blocking recvmsg() bounded by SO_RCVTIMEO (set only when the
 * timeout changes), a receive without one MSG_DONTWAIT. Every function returns 0 / a count, or a
 * negative errno code; none prints. Error codes:
 *   -EINVAL     bad argument (NULL, interface name too long, too many filters, bad frame)
 *   -ENODEV     no such interface
 *   -ENETDOWN   the interface is down (send/recv)
 *   -ENOBUFS    send: the TX queue stayed full for max_wait_us; the frame was
 *               dropped and tx_dropped counted
 *   -EMSGSIZE   an FD frame on a socket opened without fd_frames
 *   -EIO        short write or read of an unexpected size
 *   any other -errno of socket(), setsockopt(), bind(), send(), sendmmsg(), recvmsg(), poll().
 */
#ifndef DRILLHIL_CAN_SOCKET_H
#define DRILLHIL_CAN_SOCKET_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "canbus/can_msg.h"

#define CAN_SOCKET_MAX_FILTERS 64u
#define CAN_SOCKET_MAX_BATCH 16u /* frames per sendmmsg() in can_socket_send_many */

/** One receive filter, kernel semantics: match when (rx_id & mask) == (id & mask).
 * id and mask may carry CAN_EFF_FLAG / CAN_RTR_FLAG (linux/can.h), and id CAN_INV_FILTER. */
typedef struct {
    uint32_t id;
    uint32_t mask;
} can_filter_rule;

typedef struct {
    const can_filter_rule *filters; /* n_filters rules; ignored unless set_filters */
    size_t n_filters;
    bool set_filters;  /* false: kernel default (receive all); true with 0 rules: receive no data frames */
    uint32_t err_mask; /* CAN_ERR_* classes to receive as error frames; 0 = none, CAN_ERR_MASK = all */
    bool fd_frames;    /* accept and send CAN FD frames */
    bool recv_own;     /* also receive the frames this socket sent (flagged CAN_RX_OWN) */
    /* Receive queue [bytes]; 0 = system default. Asked with SO_RCVBUFFORCE (CAP_NET_ADMIN:
     * beyond net.core.rmem_max), else SO_RCVBUF, which the kernel caps at rmem_max: an
     * unprivileged socket gets what it can, never an error. The kernel charges each queued
     * frame its buffer's true size (about 1 kB on vcan), not 16 bytes. */
    int rcvbuf_bytes;
} can_socket_opts;

typedef struct {
    int fd;
    bool fd_frames;
    uint32_t rx_dropped; /* kernel SO_RXQ_OVFL count (frames lost because the receive queue was full) */
    uint64_t tx_dropped; /* frames can_socket_send gave up on (-ENOBUFS) */
    int rcvbuf_bytes;    /* the receive queue the kernel granted [bytes] (SO_RCVBUF as read back) */
    int64_t rcvtimeo_us; /* the SO_RCVTIMEO in force [us], -1 none (can_socket_recv's cache) */
} can_socket;

#define CAN_RX_OWN 0x1u   /* the frame was sent by this socket (recv_own) */
#define CAN_RX_LOCAL 0x2u /* the frame was sent from this host */

typedef struct {
    int64_t t_ns;        /* kernel receive time, CLOCK_REALTIME, ns since the epoch; 0 if unavailable */
    uint32_t flags;      /* CAN_RX_* */
    uint32_t rx_dropped; /* SO_RXQ_OVFL count at this frame */
} can_rx_info;

/** Default options: no filter change, no error frames, classic only, no own frames. */
can_socket_opts can_socket_default_opts(void);

/**
 * Open and bind a raw socket on ifname ("vcan0"). opts NULL = defaults.
 * Returns 0, -EINVAL (bad name or filters), -ENODEV (no such interface), -EMEDIUMTYPE (the
 * interface exists but is not a CAN device: lo, eth0), or the -errno of socket(),
 * setsockopt() or bind(); s->fd is -1 after a failure.
 */
int can_socket_open(can_socket *s, const char *ifname, const can_socket_opts *opts);

/** The reason of a can_socket_open failure rc for ifname, into buf (returned): for -EMEDIUMTYPE
 * "lo is not a CAN interface (vcan0, can0: ip -details link)", else strerror's text. */
const char *can_socket_open_why(int rc, const char *ifname, char *buf, size_t len);

/** File descriptor for poll(), or -EBADF when s is NULL or closed (poll() skips a negative fd). */
int can_socket_fd(const can_socket *s);

/**
 * Send one frame (classic, FD if enabled, RTR). If the queue is full (ENOBUFS
 * or EAGAIN), waits for POLLOUT and retries for at most max_wait_us (0 = no
 * wait), then counts the drop and returns -ENOBUFS; the clock is read only once the
 * queue refused the frame (a frame that goes out is one system call). Returns 0 when sent,
 * -EINVAL (closed socket, bad frame), -EMSGSIZE (FD frame without fd_frames),
 * -ENOBUFS, -EIO (short write), or the -errno of send() / poll() (-ENETDOWN).
 */
int can_socket_send(can_socket *s, const can_msg *msg, int64_t max_wait_us);

/**
 * Send m[0..n) in order, as can_socket_send would one by one, in as few system calls as the queue
 * allows: runs of valid frames in one sendmmsg() (no clock read); a frame the queue refused
 * (ENOBUFS, EAGAIN), a short count or an invalid frame goes through can_socket_send (its retry
 * for max_wait_us), and the rest in the next sendmmsg(). rc[i] is frame i's can_socket_send
 * code. Stops after the first frame whose code is neither 0, -ENOBUFS nor -ENETDOWN; returns the
 * number of frames tried (rc[0..that) filled). A NULL or closed s: rc[0] = -EINVAL, returns 1
 * (0 when n is 0).
 */
size_t can_socket_send_many(can_socket *s, const can_msg *m, size_t n, int64_t max_wait_us, int *rc);

/**
 * Receive one frame: timeout_us 0 = poll only, -1 = wait forever, else at most
 * that long (SO_RCVTIMEO: the kernel rounds it up to its tick). Returns 1 with *msg (and *info when not NULL)
 * filled, 0 on timeout (or a signal), -EINVAL (closed socket), -EIO (a read of
 * neither CAN_MTU nor CANFD_MTU bytes), or the -errno of setsockopt() / recvmsg()
 * (-ENETDOWN). Error frames come back with CAN_MSG_ERR set (see can_socket_error_decode).
 */
int can_socket_recv(can_socket *s, can_msg *msg, can_rx_info *info, int64_t timeout_us);

/**
 * Receive the frames waiting, at most max (at most CAN_SOCKET_MAX_BATCH a call), without
 * waiting: one recvmmsg() for all of them. Fills m[i] and info[i]; returns how many (0 none, or
 * a signal), -EINVAL (closed socket, NULL), -EIO (the first read was of neither CAN_MTU nor
 * CANFD_MTU bytes; a later odd one ends the count before it), or the -errno of recvmmsg()
 * (-ENETDOWN).
 */
int can_socket_recv_many(can_socket *s, can_msg *m, can_rx_info *info, size_t max);

/** Close; s->fd becomes -1. NULL-safe, idempotent. */
void can_socket_close(can_socket *s);

/* --- error frames ----------------------------------------------------- */

/** Controller state as an error frame reports it. Named after this module, not CAN_STATE_*:
 * linux/can/netlink.h defines those (enum can_state) with other values. */
typedef enum {
    CAN_SOCKET_STATE_UNKNOWN, /* the frame says nothing about the controller state */
    CAN_SOCKET_STATE_ACTIVE,
    CAN_SOCKET_STATE_WARNING,
    CAN_SOCKET_STATE_PASSIVE,
    CAN_SOCKET_STATE_BUS_OFF,
} can_socket_bus_state;

typedef struct {
    can_socket_bus_state state; /* worst state the frame reports */
    bool bus_off, restarted, tx_timeout, no_ack, bus_error;
    bool rx_warning, tx_warning, rx_passive, tx_passive, back_to_active;
    bool rx_overflow, tx_overflow;
    bool lost_arbitration;
    uint8_t lost_arbitration_bit; /* data[0], 0 = unspecified */
    bool protocol_violation;
    uint8_t protocol_type;     /* data[2]: CAN_ERR_PROT_* bits */
    uint8_t protocol_location; /* data[3]: CAN_ERR_PROT_LOC_* */
    bool transceiver;
    uint8_t transceiver_status; /* data[4] */
    bool have_counters;         /* CAN_ERR_CNT: counters below are valid */
    uint8_t tx_errors;          /* data[6] */
    uint8_t rx_errors;          /* data[7] */
} can_socket_error_info;

/** Decode an error frame (CAN_MSG_ERR set, len 8). Returns 0, or -EINVAL for other frames. */
int can_socket_error_decode(const can_msg *msg, can_socket_error_info *out);

/** "unknown", "error-active", "error-warning", "error-passive", "bus-off". */
const char *can_socket_bus_state_name(can_socket_bus_state st);

#endif
