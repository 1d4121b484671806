/* can_socket.c - SocketCAN raw socket (see can_socket.h). */
#define _GNU_SOURCE /* sendmmsg() and struct mmsghdr: Linux-only, like SocketCAN itself */
#include "canbus/can_socket.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if_arp.h>
#include <net/if.h>
#include <poll.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

can_socket_opts can_socket_default_opts(void)
{
    can_socket_opts o;
    memset(&o, 0, sizeof o);
    return o;
}

static int set_int_opt(int fd, int level, int name, int value)
{
    return setsockopt(fd, level, name, &value, sizeof value) == 0 ? 0 : -errno;
}

/* The kernel doubles the value asked for (its bookkeeping overhead); an unprivileged
 * process is capped at rmem_max rather than refused, as the header says. */
static int set_rcvbuf(int fd, int bytes)
{
    const int rc = set_int_opt(fd, SOL_SOCKET, SO_RCVBUFFORCE, bytes);
    return rc == -EPERM ? set_int_opt(fd, SOL_SOCKET, SO_RCVBUF, bytes) : rc;
}

static int granted_rcvbuf(int fd)
{
    int v = 0;
    socklen_t len = sizeof v;
    return getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &v, &len) == 0 ? v : 0;
}

/* An interface that exists but is no CAN device (lo, eth0): bind would say "No such device". */
static int check_can_device(int fd, const char *ifname)
{
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    memcpy(ifr.ifr_name, ifname, strlen(ifname) + 1u); /* length checked by the caller */
    if (ioctl(fd, SIOCGIFHWADDR, &ifr) != 0) {
        return 0; /* cannot tell: bind decides */
    }
    return ifr.ifr_hwaddr.sa_family == ARPHRD_CAN ? 0 : -EMEDIUMTYPE;
}

int can_socket_open(can_socket *s, const char *ifname, const can_socket_opts *opts)
{
    if (s == NULL || ifname == NULL || strlen(ifname) >= IFNAMSIZ || ifname[0] == '\0') {
        return -EINVAL;
    }
    s->fd = -1;
    s->rx_dropped = 0;
    s->tx_dropped = 0;
    s->rcvbuf_bytes = 0;
    s->fd_frames = false;
    can_socket_opts o = opts != NULL ? *opts : can_socket_default_opts();
    if (o.set_filters && (o.n_filters > CAN_SOCKET_MAX_FILTERS || (o.n_filters > 0 && o.filters == NULL))) {
        return -EINVAL;
    }
    unsigned idx = if_nametoindex(ifname);
    if (idx == 0) {
        return -ENODEV;
    }
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        return -errno;
    }
    int rc = check_can_device(fd, ifname);
    if (rc == 0 && o.set_filters) {
        struct can_filter f[CAN_SOCKET_MAX_FILTERS];
        for (size_t i = 0; i < o.n_filters; i++) {
            f[i].can_id = o.filters[i].id;
            f[i].can_mask = o.filters[i].mask;
        }
        if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, o.n_filters > 0 ? f : NULL,
                       (socklen_t)(o.n_filters * sizeof f[0])) != 0) {
            rc = -errno;
        }
    }
    if (rc == 0 && o.err_mask != 0) {
        can_err_mask_t m = o.err_mask & CAN_ERR_MASK;
        rc = setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &m, sizeof m) == 0 ? 0 : -errno;
    }
    if (rc == 0 && o.fd_frames) {
        rc = set_int_opt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1);
    }
    if (rc == 0 && o.recv_own) {
        rc = set_int_opt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, 1);
    }
    if (rc == 0 && o.rcvbuf_bytes > 0) {
        rc = set_rcvbuf(fd, o.rcvbuf_bytes);
    }
    if (rc == 0) {
        rc = set_int_opt(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1);
    }
    if (rc == 0) {
        rc = set_int_opt(fd, SOL_SOCKET, SO_RXQ_OVFL, 1);
    }
    if (rc == 0) {
        struct sockaddr_can addr;
        memset(&addr, 0, sizeof addr);
        addr.can_family = AF_CAN;
        addr.can_ifindex = (int)idx;
        if (bind(fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
            rc = -errno;
        }
    }
    if (rc != 0) {
        close(fd);
        return rc;
    }
    s->fd = fd;
    s->fd_frames = o.fd_frames;
    s->rcvtimeo_us = -1; /* the kernel's default: no timeout */
    s->rcvbuf_bytes = granted_rcvbuf(fd);
    return 0;
}

int can_socket_fd(const can_socket *s)
{
    return s == NULL || s->fd < 0 ? -EBADF : s->fd;
}

static int64_t mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static int ms_ceil(int64_t us)
{
    int64_t ms = (us + 999) / 1000;
    return ms > 1000000 ? 1000000 : (int)ms;
}

/* m as the kernel's frame; *mtu its size. 0, -EMSGSIZE (FD without fd_frames) or -EINVAL. */
static int frame_of(const can_socket *s, const can_msg *m, struct canfd_frame *fr, size_t *mtu)
{
    memset(fr, 0, sizeof *fr);
    *mtu = CAN_MTU;
    if (m->flags & CAN_MSG_FD) {
        if (!s->fd_frames) {
            return -EMSGSIZE;
        }
        if (m->len > CANFD_MAX_DLEN || (m->flags & CAN_MSG_RTR)) {
            return -EINVAL;
        }
        *mtu = CANFD_MTU;
        fr->flags = (uint8_t)(((m->flags & CAN_MSG_BRS) ? CANFD_BRS : 0) | ((m->flags & CAN_MSG_ESI) ? CANFD_ESI : 0));
    } else if (m->len > CAN_MAX_DLEN) {
        return -EINVAL;
    }
    if (m->flags & CAN_MSG_ERR) {
        fr->can_id = (m->id & CAN_ERR_MASK) | CAN_ERR_FLAG;
    } else if (m->flags & CAN_MSG_EXT) {
        fr->can_id = (m->id & CAN_EFF_MASK) | CAN_EFF_FLAG;
    } else {
        fr->can_id = m->id & CAN_SFF_MASK;
    }
    if (m->flags & CAN_MSG_RTR) {
        fr->can_id |= CAN_RTR_FLAG;
    }
    fr->len = m->len;
    if (!(m->flags & CAN_MSG_RTR)) {
        memcpy(fr->data, m->data, m->len);
    }
    return 0;
}

/* The queue is full: waits for room until deadline_us (on mono_us). 0 to retry, -ENOBUFS when
 * the time is up (the drop counted), or the -errno of poll(). */
static int wait_for_room(can_socket *s, int64_t deadline_us)
{
    const int64_t t0 = mono_us();
    const int64_t left = deadline_us - t0;
    if (left <= 0) {
        s->tx_dropped++;
        return -ENOBUFS;
    }
    struct pollfd pfd = {.fd = s->fd, .events = POLLOUT};
    if (poll(&pfd, 1, ms_ceil(left)) < 0 && errno != EINTR) {
        return -errno;
    }
    /* ENOBUFS comes from the device queue, which POLLOUT does not track: when poll
     * returns at once, back off briefly instead of spinning on the send. */
    if (mono_us() - t0 < 50) {
        const int64_t nap = left < 100 ? left : 100;
        struct timespec ts = {.tv_sec = 0, .tv_nsec = (long)nap * 1000L};
        nanosleep(&ts, NULL);
    }
    return 0;
}

int can_socket_send(can_socket *s, const can_msg *m, int64_t max_wait_us)
{
    if (s == NULL || s->fd < 0 || m == NULL) {
        return -EINVAL;
    }
    struct canfd_frame fr;
    size_t mtu;
    const int frc = frame_of(s, m, &fr, &mtu);
    if (frc < 0) {
        return frc;
    }
    int64_t deadline = 0; /* read only once the queue refused a frame: a clock read is a system call */
    for (;;) {
        const ssize_t n = send(s->fd, &fr, mtu, MSG_DONTWAIT);
        if (n == (ssize_t)mtu) {
            return 0;
        }
        if (n >= 0) {
            return -EIO;
        }
        const int e = errno;
        if (e != ENOBUFS && e != EAGAIN) {
            return -e;
        }
        if (max_wait_us <= 0) {
            s->tx_dropped++;
            return -ENOBUFS;
        }
        if (deadline == 0) {
            deadline = mono_us() + max_wait_us;
        }
        const int wrc = wait_for_room(s, deadline);
        if (wrc < 0) {
            return wrc;
        }
    }
}

/* Whether a frame's send result ends a batch: anything but sent, dropped or the interface down. */
static bool batch_stops(int rc)
{
    return rc != 0 && rc != -ENOBUFS && rc != -ENETDOWN;
}

/* The valid frames from m[0] on (at most CAN_SOCKET_MAX_BATCH) in one sendmmsg: how many went out
 * (rc[] 0, or -EIO for a short one), 0 when the first was refused or is invalid. */
static size_t send_run(can_socket *s, const can_msg *m, size_t n, int *rc)
{
    struct canfd_frame fr[CAN_SOCKET_MAX_BATCH];
    struct iovec iov[CAN_SOCKET_MAX_BATCH];
    struct mmsghdr mh[CAN_SOCKET_MAX_BATCH];
    size_t k = 0;
    for (; k < n && k < CAN_SOCKET_MAX_BATCH; k++) {
        size_t mtu;
        if (frame_of(s, &m[k], &fr[k], &mtu) < 0) {
            break;
        }
        iov[k] = (struct iovec){.iov_base = &fr[k], .iov_len = mtu};
        memset(&mh[k], 0, sizeof mh[k]);
        mh[k].msg_hdr.msg_iov = &iov[k];
        mh[k].msg_hdr.msg_iovlen = 1;
    }
    if (k == 0) {
        return 0;
    }
    const int sent = sendmmsg(s->fd, mh, (unsigned)k, MSG_DONTWAIT);
    for (int i = 0; i < sent; i++) {
        rc[i] = mh[i].msg_len == iov[i].iov_len ? 0 : -EIO;
    }
    return sent > 0 ? (size_t)sent : 0u;
}

size_t can_socket_send_many(can_socket *s, const can_msg *m, size_t n, int64_t max_wait_us, int *rc)
{
    if (s == NULL || s->fd < 0 || m == NULL || rc == NULL) {
        for (size_t i = 0; i < n && rc != NULL; i++) {
            rc[i] = -EINVAL;
        }
        return rc != NULL && n > 0 ? 1u : 0u;
    }
    size_t i = 0;
    while (i < n) {
        const size_t want = n - i < CAN_SOCKET_MAX_BATCH ? n - i : CAN_SOCKET_MAX_BATCH;
        const size_t k = send_run(s, &m[i], want, &rc[i]);
        for (size_t j = i; j < i + k; j++) {
            if (batch_stops(rc[j])) {
                return j + 1u;
            }
        }
        i += k;
        if (k < want) {
            /* refused (the queue full, the interface down, an invalid frame): this one the slow way */
            rc[i] = can_socket_send(s, &m[i], max_wait_us);
            if (batch_stops(rc[i++])) {
                return i;
            }
        }
    }
    return n;
}

/* The receive's wait as SO_RCVTIMEO (-1: none), set only when it changes: a steady wait costs
 * no system call. 0, or the -errno of setsockopt(). */
static int set_rcvtimeo(can_socket *s, int64_t timeout_us)
{
    if (timeout_us == s->rcvtimeo_us) {
        return 0;
    }
    struct timeval tv = {0, 0}; /* {0, 0}: no timeout */
    if (timeout_us > 0) {
        tv.tv_sec = (time_t)(timeout_us / 1000000);
        tv.tv_usec = (suseconds_t)(timeout_us % 1000000);
    }
    if (setsockopt(s->fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) {
        return -errno;
    }
    s->rcvtimeo_us = timeout_us;
    return 0;
}

/* The receive timestamp and the SO_RXQ_OVFL count from the control messages. */
static void read_cmsgs(can_socket *s, struct msghdr *mh, can_rx_info *ri)
{
    for (struct cmsghdr *c = CMSG_FIRSTHDR(mh); c != NULL; c = CMSG_NXTHDR(mh, c)) {
        if (c->cmsg_level != SOL_SOCKET) {
            continue;
        }
        if (c->cmsg_type == SCM_TIMESTAMPNS) {
            struct timespec ts;
            memcpy(&ts, CMSG_DATA(c), sizeof ts);
            ri->t_ns = (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
            uint32_t d;
            memcpy(&d, CMSG_DATA(c), sizeof d);
            s->rx_dropped = d;
            ri->rx_dropped = d;
        }
    }
    ri->flags = ((mh->msg_flags & MSG_CONFIRM) ? CAN_RX_OWN : 0u) |
        ((mh->msg_flags & MSG_DONTROUTE) ? CAN_RX_LOCAL : 0u);
}

/* The kernel frame as a can_msg; fd: it came as a CANFD_MTU read. */
static void msg_from_frame(const struct canfd_frame *fr, bool fd, can_msg *m)
{
    memset(m, 0, sizeof *m);
    if (fr->can_id & CAN_ERR_FLAG) {
        m->flags = CAN_MSG_ERR;
        m->id = fr->can_id & CAN_ERR_MASK;
    } else if (fr->can_id & CAN_EFF_FLAG) {
        m->flags = CAN_MSG_EXT;
        m->id = fr->can_id & CAN_EFF_MASK;
    } else {
        m->id = fr->can_id & CAN_SFF_MASK;
    }
    if (fr->can_id & CAN_RTR_FLAG) {
        m->flags |= CAN_MSG_RTR;
    }
    if (fd) {
        m->flags |= CAN_MSG_FD;
        m->flags |= (fr->flags & CANFD_BRS) ? CAN_MSG_BRS : 0u;
        m->flags |= (fr->flags & CANFD_ESI) ? CAN_MSG_ESI : 0u;
        m->len = fr->len > CANFD_MAX_DLEN ? CANFD_MAX_DLEN : fr->len;
    } else {
        m->len = fr->len > CAN_MAX_DLEN ? CAN_MAX_DLEN : fr->len;
    }
    if (!(m->flags & CAN_MSG_RTR)) {
        memcpy(m->data, fr->data, m->len);
    }
}

/* The receive buffers of one frame for recvmsg / recvmmsg: the frame, its address, its control
 * messages (the time stamp and the SO_RXQ_OVFL count). */
typedef struct {
    struct canfd_frame fr;
    struct iovec iov;
    struct sockaddr_can addr;
    union {
        char buf[CMSG_SPACE(sizeof(struct timespec)) + CMSG_SPACE(sizeof(uint32_t))];
        size_t align; /* a cmsghdr's (its first member is a size_t; the struct itself has a flexible array) */
    } ctrl;
} rx_slot;

static void rx_slot_init(rx_slot *r, struct msghdr *mh)
{
    r->iov = (struct iovec){.iov_base = &r->fr, .iov_len = sizeof r->fr};
    memset(mh, 0, sizeof *mh);
    mh->msg_name = &r->addr;
    mh->msg_namelen = sizeof r->addr;
    mh->msg_iov = &r->iov;
    mh->msg_iovlen = 1;
    mh->msg_control = r->ctrl.buf;
    mh->msg_controllen = sizeof r->ctrl.buf;
}

/* A frame read of n bytes into slot r (header mh) as *m and *info: 0, or -EIO for a read of
 * neither CAN_MTU nor CANFD_MTU bytes. */
static int rx_slot_take(can_socket *s, const rx_slot *r, struct msghdr *mh, size_t n, can_msg *m, can_rx_info *info)
{
    if (n != CAN_MTU && n != CANFD_MTU) {
        return -EIO;
    }
    can_rx_info ri = {0, 0, s->rx_dropped};
    read_cmsgs(s, mh, &ri);
    msg_from_frame(&r->fr, n == CANFD_MTU, m);
    if (info != NULL) {
        *info = ri;
    }
    return 0;
}

int can_socket_recv(can_socket *s, can_msg *m, can_rx_info *info, int64_t timeout_us)
{
    if (s == NULL || s->fd < 0 || m == NULL) {
        return -EINVAL;
    }
    if (timeout_us != 0) {
        const int rc = set_rcvtimeo(s, timeout_us < 0 ? -1 : timeout_us);
        if (rc < 0) {
            return rc;
        }
    }
    rx_slot r;
    struct msghdr mh;
    rx_slot_init(&r, &mh);
    /* one system call: a blocking receive bounded by SO_RCVTIMEO, or a poll only */
    const ssize_t n = recvmsg(s->fd, &mh, timeout_us == 0 ? MSG_DONTWAIT : 0);
    if (n < 0) {
        return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? 0 : -errno;
    }
    const int rc = rx_slot_take(s, &r, &mh, (size_t)n, m, info);
    return rc < 0 ? rc : 1;
}

int can_socket_recv_many(can_socket *s, can_msg *m, can_rx_info *info, size_t max)
{
    if (s == NULL || s->fd < 0 || m == NULL || info == NULL) {
        return -EINVAL;
    }
    rx_slot slots[CAN_SOCKET_MAX_BATCH];
    struct mmsghdr mh[CAN_SOCKET_MAX_BATCH];
    const size_t k = max < CAN_SOCKET_MAX_BATCH ? max : CAN_SOCKET_MAX_BATCH;
    for (size_t i = 0; i < k; i++) {
        rx_slot_init(&slots[i], &mh[i].msg_hdr);
        mh[i].msg_len = 0;
    }
    const int got = k > 0 ? recvmmsg(s->fd, mh, (unsigned)k, MSG_DONTWAIT, NULL) : 0;
    if (got < 0) {
        return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? 0 : -errno;
    }
    for (int i = 0; i < got; i++) {
        if (rx_slot_take(s, &slots[i], &mh[i].msg_hdr, mh[i].msg_len, &m[i], &info[i]) < 0) {
            return i > 0 ? i : -EIO; /* the frames before it; the odd read is lost, as recv's would be */
        }
    }
    return got;
}

void can_socket_close(can_socket *s)
{
    if (s != NULL && s->fd >= 0) {
        close(s->fd);
        s->fd = -1;
    }
}

/* The worst state the decoded frame reports; from the counters alone when it names none. */
static can_socket_bus_state worst_state(const can_socket_error_info *e)
{
    if (e->bus_off) {
        return CAN_SOCKET_STATE_BUS_OFF;
    }
    if (e->rx_passive || e->tx_passive) {
        return CAN_SOCKET_STATE_PASSIVE;
    }
    if (e->rx_warning || e->tx_warning) {
        return CAN_SOCKET_STATE_WARNING;
    }
    if (e->back_to_active || e->restarted) {
        return CAN_SOCKET_STATE_ACTIVE;
    }
    if (!e->have_counters) {
        return CAN_SOCKET_STATE_UNKNOWN;
    }
    unsigned worst = e->tx_errors > e->rx_errors ? e->tx_errors : e->rx_errors; /* ISO 11898-1 thresholds */
    if (worst >= CAN_ERROR_PASSIVE_THRESHOLD) {
        return CAN_SOCKET_STATE_PASSIVE;
    }
    return worst >= CAN_ERROR_WARNING_THRESHOLD ? CAN_SOCKET_STATE_WARNING : CAN_SOCKET_STATE_ACTIVE;
}

int can_socket_error_decode(const can_msg *msg, can_socket_error_info *out)
{
    if (msg == NULL || out == NULL || !(msg->flags & CAN_MSG_ERR) || msg->len < CAN_ERR_DLC) {
        return -EINVAL;
    }
    memset(out, 0, sizeof *out);
    uint32_t c = msg->id;
    const uint8_t *d = msg->data;
    out->tx_timeout = (c & CAN_ERR_TX_TIMEOUT) != 0;
    out->lost_arbitration = (c & CAN_ERR_LOSTARB) != 0;
    out->lost_arbitration_bit = out->lost_arbitration ? d[0] : 0;
    if (c & CAN_ERR_CRTL) {
        out->rx_overflow = (d[1] & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
        out->tx_overflow = (d[1] & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
        out->rx_warning = (d[1] & CAN_ERR_CRTL_RX_WARNING) != 0;
        out->tx_warning = (d[1] & CAN_ERR_CRTL_TX_WARNING) != 0;
        out->rx_passive = (d[1] & CAN_ERR_CRTL_RX_PASSIVE) != 0;
        out->tx_passive = (d[1] & CAN_ERR_CRTL_TX_PASSIVE) != 0;
        out->back_to_active = (d[1] & CAN_ERR_CRTL_ACTIVE) != 0;
    }
    out->protocol_violation = (c & CAN_ERR_PROT) != 0;
    if (out->protocol_violation) {
        out->protocol_type = d[2];
        out->protocol_location = d[3];
    }
    out->transceiver = (c & CAN_ERR_TRX) != 0;
    out->transceiver_status = out->transceiver ? d[4] : 0;
    out->no_ack = (c & CAN_ERR_ACK) != 0;
    out->bus_off = (c & CAN_ERR_BUSOFF) != 0;
    out->bus_error = (c & CAN_ERR_BUSERROR) != 0;
    out->restarted = (c & CAN_ERR_RESTARTED) != 0;
    out->have_counters = (c & CAN_ERR_CNT) != 0;
    if (out->have_counters) {
        out->tx_errors = d[6];
        out->rx_errors = d[7];
    }
    out->state = worst_state(out);
    return 0;
}

const char *can_socket_open_why(int rc, const char *ifname, char *buf, size_t len)
{
    if (rc == -EMEDIUMTYPE) {
        snprintf(buf, len, "%s is not a CAN interface (vcan0, can0: ip -details link)", ifname);
    } else {
        snprintf(buf, len, "%s", strerror(-rc));
    }
    return buf;
}

const char *can_socket_bus_state_name(can_socket_bus_state st)
{
    switch (st) {
    case CAN_SOCKET_STATE_UNKNOWN:
        return "unknown";
    case CAN_SOCKET_STATE_ACTIVE:
        return "error-active";
    case CAN_SOCKET_STATE_WARNING:
        return "error-warning";
    case CAN_SOCKET_STATE_PASSIVE:
        return "error-passive";
    case CAN_SOCKET_STATE_BUS_OFF:
        return "bus-off";
    }
    return "unknown";
}
