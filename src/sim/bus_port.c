/* bus_port.c - see bus_port.h. */
#include "sim/bus_port.h"

#include <errno.h>
#include <string.h>
#include <time.h>

#include <linux/can.h>
#include <linux/can/error.h>

#define NS_PER_S 1000000000LL

bool bd_port_present(const bd_port *p)
{
    return p->recv != NULL;
}

void bd_port_close(bd_port *p)
{
    if (p->close != NULL) {
        p->close(p->ctx);
    }
    *p = (bd_port){0};
}

int bd_port_socket_open(can_socket *s, const char *iface, const frontend *fe, bool error_frames, int rcvbuf_bytes)
{
    can_filter_rule rules[FE_MAX_FILTERS];
    can_socket_opts so = can_socket_default_opts();
    so.filters = rules;
    so.n_filters = frontend_filters(fe, rules, FE_MAX_FILTERS);
    so.set_filters = true;
    so.err_mask = error_frames ? CAN_ERR_MASK : 0u;
    so.rcvbuf_bytes = rcvbuf_bytes;
    return can_socket_open(s, iface, &so);
}

static int64_t now_ns(clockid_t clk)
{
    struct timespec ts;
    clock_gettime(clk, &ts);
    return (int64_t)ts.tv_sec * NS_PER_S + ts.tv_nsec;
}

int64_t bd_realtime_offset_ns(void)
{
    const int64_t mono = now_ns(CLOCK_MONOTONIC);
    return now_ns(CLOCK_REALTIME) - mono;
}

/* The kernel's receive stamp (CLOCK_REALTIME) on CLOCK_MONOTONIC; now when it has none. */
int64_t bd_rx_monotonic_ns(int64_t rx_wall_ns)
{
    const int64_t mono = now_ns(CLOCK_MONOTONIC);
    if (rx_wall_ns == 0) {
        return mono;
    }
    const int64_t rx = rx_wall_ns - (now_ns(CLOCK_REALTIME) - mono);
    return rx < mono ? rx : mono;
}

static int socket_recv(void *ctx, can_msg *f, bd_rx_info *info, int64_t timeout_us)
{
    can_rx_info rx;
    const int rc = can_socket_recv(ctx, f, &rx, timeout_us);
    if (rc == -EINTR) {
        return 0;
    }
    if (rc == 1) {
        *info = (bd_rx_info){0, rx.t_ns};
    }
    return rc;
}

static int socket_send(void *ctx, const can_msg *f, int64_t wait_us)
{
    return can_socket_send(ctx, f, wait_us);
}

static size_t socket_send_many(void *ctx, const can_msg *f, size_t n, int64_t wait_us, int *rc)
{
    return can_socket_send_many(ctx, f, n, wait_us, rc);
}

static int socket_recv_many(void *ctx, can_msg *f, bd_rx_info *info, size_t max)
{
    can_rx_info rx[CAN_SOCKET_MAX_BATCH];
    const int n = can_socket_recv_many(ctx, f, rx, max < CAN_SOCKET_MAX_BATCH ? max : CAN_SOCKET_MAX_BATCH);
    for (int i = 0; i < n; i++) {
        info[i] = (bd_rx_info){0, rx[i].t_ns};
    }
    return n;
}

static void socket_close(void *ctx)
{
    can_socket_close(ctx);
}

bd_port bd_port_socket(can_socket *s)
{
    return (bd_port){socket_recv, socket_send, socket_close, s, socket_send_many, socket_recv_many};
}

static int log_recv(void *ctx, can_msg *f, bd_rx_info *info, int64_t timeout_us)
{
    (void)timeout_us; /* a log has every frame at once */
    bd_log_source *src = ctx;
    can_log_record rec;
    const int rc = can_log_read(&src->reader, &rec, &src->diag);
    if (rc == 0) {
        return -ENODATA;
    }
    if (rc < 0) {
        return rc == -EIO ? -EIO : -EBADMSG;
    }
    *f = rec.msg;
    *info = (bd_rx_info){0, 0};
    return 1;
}

static int log_send(void *ctx, const can_msg *f, int64_t wait_us)
{
    (void)ctx; /* offline: nobody to answer */
    (void)f;
    (void)wait_us;
    return 0;
}

static void log_close(void *ctx)
{
    bd_log_source *src = ctx;
    if (src->fp != NULL) {
        fclose(src->fp);
        src->fp = NULL;
    }
}

bd_port bd_port_log(bd_log_source *src, FILE *fp)
{
    memset(src, 0, sizeof *src);
    src->fp = fp;
    can_log_reader_init(&src->reader, fp, src->line, sizeof src->line);
    return (bd_port){log_recv, log_send, log_close, src, NULL, NULL};
}
