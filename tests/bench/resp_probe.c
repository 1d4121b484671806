/*
 * resp_probe.c - the response bench's drive and observer (make bench, docs/performance.md).
 *
 *   resp_probe IFACE COUNT [--check] [--gap-us US]
 *
 * Plays a drive in lockstep: sends a TD_CMD (TORQUE mode, 0.5 N.m, E2E protected, counter
 * +1 per frame), waits for the TD_FB that answers it, and sends the next, COUNT times (after
 * a warm-up that repeats the first command every 100 ms until an answer comes: the responder
 * may start after the probe). A third socket, bound to nothing but TD_CMD and TD_FB, takes
 * the kernel's receive time stamp (SO_TIMESTAMPNS) of both frames; the response is
 * t(TD_FB) - t(TD_CMD) on that socket, so neither the probe's own scheduling nor its
 * user-space clock reads are in it. --gap-us waits that long after each answer before the
 * next command (frames the responder sends after its TD_FB are then not in the next figure).
 * --check counts the answers whose E2E CRC is wrong or whose TD_FbStatus is not OK.
 * Prints one line:
 *   resp_probe: n=N min_us=.. p50_us=.. p99_us=.. max_us=.. mean_us=.. bad_fb=K
 * (nearest-rank percentiles over the N responses). Exit 0, 1 when an answer does not come
 * within 2 s or a socket fails, 2 on bad usage.
 */
#include <errno.h>
#include <net/if.h>
#include <poll.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

#include "dbc/e2e.h"

#define TD_CMD_ID 0x101u
#define TD_FB_ID 0x181u
#define ANSWER_TIMEOUT_MS 2000
#define WARMUP_TRIES 300 /* 30 s at 100 ms */

typedef struct {
    int drv; /* sends TD_CMD, receives TD_FB */
    int obs; /* the third socket: time stamps of both */
    uint8_t counter;
    bool check;
    long gap_us;
    uint64_t bad_fb;
} probe;

static int open_socket(const char *iface, const uint32_t *ids, size_t n, bool stamps)
{
    struct can_filter flt[2];
    for (size_t i = 0; i < n; i++) {
        flt[i] = (struct can_filter){ids[i], CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
    }
    const int on = 1;
    struct sockaddr_can addr = {.can_family = AF_CAN, .can_ifindex = (int)if_nametoindex(iface)};
    const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0 || addr.can_ifindex == 0 ||
        setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)(n * sizeof flt[0])) < 0 ||
        (stamps && setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) ||
        bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        fprintf(stderr, "resp_probe: %s: %s\n", iface, strerror(errno));
        return -1;
    }
    return fd;
}

static int send_cmd(probe *p, struct can_frame *sent)
{
    struct can_frame f = {.can_id = TD_CMD_ID, .can_dlc = 8};
    const int32_t torque_mnm = 500; /* 0.5 N.m at 0.001 N.m/bit */
    f.data[1] = (uint8_t)(1u << 4); /* TD_CmdMode TORQUE */
    memcpy(&f.data[2], &torque_mnm, sizeof torque_mnm);
    p->counter = (uint8_t)((p->counter + 1u) & 0x0Fu);
    e2e_set_counter(f.data, p->counter);
    e2e_protect(TD_CMD_ID, f.data);
    *sent = f;
    return write(p->drv, &f, sizeof f) == (ssize_t)sizeof f ? 0 : -1;
}

/* One frame from fd within timeout_ms, with its kernel stamp when t_ns is not NULL: 1, 0 none. */
static int recv_frame(int fd, int timeout_ms, struct can_frame *f, int64_t *t_ns)
{
    struct pollfd pfd = {.fd = fd, .events = POLLIN};
    if (poll(&pfd, 1, timeout_ms) <= 0) {
        return 0;
    }
    char ctrl[CMSG_SPACE(sizeof(struct timespec))];
    struct iovec iov = {.iov_base = f, .iov_len = sizeof *f};
    struct msghdr mh = {.msg_iov = &iov, .msg_iovlen = 1, .msg_control = ctrl, .msg_controllen = sizeof ctrl};
    if (recvmsg(fd, &mh, 0) != (ssize_t)sizeof *f) {
        return 0;
    }
    for (struct cmsghdr *c = CMSG_FIRSTHDR(&mh); t_ns != NULL && c != NULL; c = CMSG_NXTHDR(&mh, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
            struct timespec ts;
            memcpy(&ts, CMSG_DATA(c), sizeof ts);
            *t_ns = (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
        }
    }
    return 1;
}

static void drain(int fd)
{
    struct can_frame f;
    while (recv_frame(fd, 0, &f, NULL) == 1) {
    }
}

/* Until the responder answers a command; 0, or -1 after WARMUP_TRIES. */
static int warm_up(probe *p)
{
    struct can_frame sent, got;
    for (int i = 0; i < WARMUP_TRIES; i++) {
        if (send_cmd(p, &sent) < 0) {
            return -1;
        }
        if (recv_frame(p->drv, 100, &got, NULL) == 1) {
            const struct timespec settle = {0, 100000000}; /* answers still on their way */
            nanosleep(&settle, NULL);
            drain(p->drv);
            drain(p->obs);
            return 0;
        }
    }
    fprintf(stderr, "resp_probe: no TD_FB within %d s\n", WARMUP_TRIES / 10);
    return -1;
}

/* The observer's stamps of the command sent and of the first TD_FB after it; 0, or -1. */
static int observe(probe *p, const struct can_frame *sent, int64_t *dt_ns)
{
    struct can_frame f;
    int64_t t = 0, t_cmd = -1;
    while (recv_frame(p->obs, ANSWER_TIMEOUT_MS, &f, &t) == 1) {
        if (f.can_id == TD_CMD_ID && memcmp(f.data, sent->data, 8) == 0) {
            t_cmd = t;
        } else if (f.can_id == TD_FB_ID && t_cmd >= 0) {
            const bool crc_ok = f.can_dlc == 8 && f.data[0] == e2e_frame_crc(TD_FB_ID, f.data);
            p->bad_fb += p->check && (!crc_ok || (f.data[1] >> 4) != 0);
            *dt_ns = t - t_cmd;
            return 0;
        }
    }
    return -1;
}

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Nearest rank: the smallest value with at least q n values at or below it. */
static double rank_us(const int64_t *v, size_t n, double q)
{
    size_t k = (size_t)((double)n * q + 0.999999);
    k = k < 1 ? 1 : (k > n ? n : k);
    return (double)v[k - 1] / 1e3;
}

static int measure(probe *p, int64_t *dt, size_t count)
{
    for (size_t i = 0; i < count; i++) {
        struct can_frame sent, got;
        if (send_cmd(p, &sent) < 0) {
            fprintf(stderr, "resp_probe: send: %s\n", strerror(errno));
            return -1;
        }
        if (recv_frame(p->drv, ANSWER_TIMEOUT_MS, &got, NULL) != 1 || observe(p, &sent, &dt[i]) < 0) {
            fprintf(stderr, "resp_probe: no TD_FB answered TD_CMD #%zu within %d ms\n", i, ANSWER_TIMEOUT_MS);
            return -1;
        }
        if (p->gap_us > 0) {
            const struct timespec gap = {p->gap_us / 1000000, (p->gap_us % 1000000) * 1000};
            nanosleep(&gap, NULL);
        }
    }
    return 0;
}

static void report(const probe *p, int64_t *dt, size_t n)
{
    qsort(dt, n, sizeof dt[0], cmp_i64);
    double sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        sum += (double)dt[i];
    }
    printf("resp_probe: n=%zu min_us=%.1f p50_us=%.1f p99_us=%.1f max_us=%.1f mean_us=%.1f bad_fb=%llu\n", n,
           rank_us(dt, n, 0.0), rank_us(dt, n, 0.5), rank_us(dt, n, 0.99), rank_us(dt, n, 1.0), sum / (double)n / 1e3,
           (unsigned long long)p->bad_fb);
}

/* A whole number in [lo, hi] from s, or -1. */
static long parse_long(const char *s, long lo, long hi)
{
    char *end;
    errno = 0;
    const long v = strtol(s, &end, 10);
    return errno != 0 || end == s || *end != '\0' || v < lo || v > hi ? -1 : v;
}

int main(int argc, char **argv)
{
    probe p = {.check = false};
    const long count = argc >= 3 ? parse_long(argv[2], 1, 10000000) : -1;
    bool usage = count < 0 || strlen(argv[1]) >= IFNAMSIZ;
    for (int i = 3; i < argc && !usage; i++) {
        if (strcmp(argv[i], "--check") == 0) {
            p.check = true;
        } else if (strcmp(argv[i], "--gap-us") == 0 && i + 1 < argc) {
            p.gap_us = parse_long(argv[++i], 0, 1000000);
            usage = p.gap_us < 0;
        } else {
            usage = true;
        }
    }
    if (usage) {
        fprintf(stderr, "usage: resp_probe IFACE COUNT [--check] [--gap-us US]\n");
        return 2;
    }
    static const uint32_t fb_only[] = {TD_FB_ID}, both[] = {TD_CMD_ID, TD_FB_ID};
    p.drv = open_socket(argv[1], fb_only, 1, false);
    p.obs = open_socket(argv[1], both, 2, true);
    int64_t *dt = malloc((size_t)count * sizeof *dt);
    if (p.drv < 0 || p.obs < 0 || dt == NULL || warm_up(&p) < 0 || measure(&p, dt, (size_t)count) < 0) {
        free(dt);
        return 1;
    }
    report(&p, dt, (size_t)count);
    free(dt);
    return 0;
}
