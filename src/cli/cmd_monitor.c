/*
 * cmd_monitor.c - `drillhil monitor`: a live view of a CAN bus through a DBC, in the spirit
 * of can-utils' cansniffer: one row per message with its latest decoded signals, rate,
 * jitter and E2E state; with --canopen the CANopen nodes instead (cli/monitor_canopen.h).
 * Plain ANSI on a terminal (redrawn in place), periodic plain lines otherwise. Read-only: the
 * socket is opened to receive (error frames included) and never written to.
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "canbus/can_socket.h"
#include "cli/cli_config.h"
#include "cli/cli_trace.h"
#include "cli/commands.h"
#include "cli/decode_canopen.h"
#include "cli/monitor_canopen.h"
#include "dbc/dbc.h"
#include "dbc/e2e.h"
#include "inspect/trace_stats.h"
#include "sim/bus_port.h"

#define PROG "drillhil monitor"
#define RATE_WINDOW_NS 2000000000LL
#define RATE_SNAPS 48u                         /* > RATE_WINDOW_NS / the shortest --interval (50 ms) */
#define MONITOR_RCVBUF_BYTES (8 * 1024 * 1024) /* SO_RCVBUFFORCE as root; rmem_max otherwise */

static void usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil monitor --iface IFACE --dbc FILE [--interval S] [--duration S]\n"
            "                        [--e2e-max-delta N]\n"
            "       drillhil monitor --iface IFACE --canopen [--eds FILE] [--node-id N] [--interval S]\n"
            "                        [--duration S]\n"
            "\n"
            "A live view of the bus: one row per DBC message with its latest decoded signals, its\n"
            "rate over the last 2 s, the jitter (standard deviation of its periods since the\n"
            "start) and its E2E state (last verdict, faults so far); then unknown IDs, error frames\n"
            "and the controller state, and the frames the kernel dropped because this monitor fell\n"
            "behind (rx dropped: a lost frame also shows as an E2E fault). Read-only: nothing is ever sent.\n"
            "\n"
            "  --iface IFACE       the SocketCAN interface (required)\n"
            "  --dbc FILE          the catalog (required)\n"
            "  --interval S        refresh period (default 0.25 s on a terminal, 1 s otherwise)\n"
            "  --duration S        quit after S seconds (default: until q or SIGINT)\n"
            "  --e2e-max-delta N   largest accepted E2E counter step, 1..14 (default 1)\n"
            "  --canopen           the CANopen view (no DBC): per node its NMT state (heartbeat),\n"
            "                      CiA 402 state (0x6041) and mode (0x6061) from its PDOs and SDO\n"
            "                      answers, each PDO's last values by the mapping in force (remaps\n"
            "                      followed), its EMCYs; the SYNC period (docs/canopen.md)\n"
            "  --eds FILE          --canopen: the dictionary from this EDS (default: the node's own)\n"
            "  --node-id N         --canopen: only node N (1..127)\n"
            "  -h, --help          this text\n"
            "\n"
            "On a terminal the view is redrawn in place; q quits. When stdout is not a terminal each\n"
            "refresh prints a block of plain lines. Exit status 0 after q, SIGINT, SIGTERM or\n"
            "--duration, 1 bus failure, 2 bad usage.\n");
}

typedef struct {
    cli_trace_common common;
    const char *iface;
    double interval, duration;
    decode_canopen_opts co;
} monitor_args;

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

typedef struct {
    const dbc_db *db;
    trace_stats st;
    can_msg *last; /* latest frame per message */
    /* Counts at the last RATE_SNAPS refreshes (ring), n_messages + 1 each (the last: unknown
     * IDs), for rates over RATE_WINDOW_NS whatever the interval. */
    uint64_t *snap_count;
    int64_t snap_t[RATE_SNAPS];
    size_t snap_next, n_snaps;
    double *rate; /* frames/s over the window; rate[n_messages]: unknown IDs */
    can_socket_bus_state bus_state;
    uint32_t rx_dropped; /* frames the kernel dropped for this socket (its receive queue full) */
    int64_t start_ns;
    bool tty;
    unsigned width;
    mon_co *co; /* --canopen: the CANopen view instead of the DBC's */
} monitor;

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static void on_frame(monitor *mo, const can_msg *m, int64_t t_ns)
{
    if (mo->co != NULL) {
        if ((m->flags & CAN_MSG_ERR) == 0) {
            mon_co_frame(mo->co, m, t_ns);
        }
        return;
    }
    if (trace_stats_add(&mo->st, t_ns, m) != 0) {
        return;
    }
    if (m->flags & CAN_MSG_ERR) {
        can_socket_error_info e;
        if (can_socket_error_decode(m, &e) == 0 && e.state != CAN_SOCKET_STATE_UNKNOWN) {
            mo->bus_state = e.state;
        }
        return;
    }
    const int idx = trace_stats_message_index(&mo->st, m);
    if (idx >= 0 && !(m->flags & CAN_MSG_RTR)) {
        mo->last[idx] = *m;
    }
}

/* One signal as "name=value unit" (enums by name) appended at p, at most n bytes. */
static int signal_text(const dbc_message *dm, const dbc_signal *s, const can_msg *m, char *p, size_t n)
{
    uint64_t raw;
    if (!dbc_signal_active(dm, s, m->data, m->len) || dbc_signal_decode_raw(s, m->data, m->len, &raw) != 0) {
        return 0;
    }
    const char *vname = s->value_type == DBC_VT_INT ? dbc_value_name(s, dbc_raw_to_signed(s, raw)) : NULL;
    if (vname != NULL) {
        return snprintf(p, n, " %s=%s", s->name, vname);
    }
    const int d = dbc_signal_decimals(s);
    const double v = dbc_raw_to_physical(s, raw);
    return snprintf(p, n, d >= 0 ? " %s=%.*f%s%s" : " %s=%.*g%s%s", s->name, d >= 0 ? d : 7, v,
                    s->unit[0] != '\0' ? " " : "", s->unit);
}

static void message_row(const monitor *mo, size_t i, char *line, size_t size)
{
    const dbc_message *dm = &mo->db->messages[i];
    const trace_stats_msg *sm = &mo->st.msgs[i];
    char e2e[48] = "-";
    if (dm->e2e && sm->last_e2e >= 0) {
        snprintf(e2e, sizeof e2e, "%s/%" PRIu64, e2e_verdict_name((e2e_verdict)sm->last_e2e),
                 sm->e2e[E2E_BAD_CRC] + sm->e2e[E2E_REPEATED] + sm->e2e[E2E_WRONG_SEQUENCE]);
    }
    char id[16];
    snprintf(id, sizeof id, dm->extended ? "%08" PRIX32 : "%03" PRIX32, dm->id);
    int n = snprintf(line, size, "%-8s %-12s %8.1f %8.3f %-18s", id, dm->name, mo->rate[i],
                     trace_stats_period_std_s(sm) * 1e3, e2e);
    if (sm->count == 0) {
        snprintf(line + n, size - (size_t)n, " (not seen)");
        return;
    }
    for (size_t k = 0; k < dm->n_signals && n >= 0 && (size_t)n < size; k++) {
        n += signal_text(dm, &dm->signals[k], &mo->last[i], line + n, size - (size_t)n);
    }
}

/* Record the counts of this refresh; rates against the oldest refresh within the window. */
static void update_rates(monitor *mo, int64_t now)
{
    const size_t n = mo->db->n_messages;
    uint64_t *snap = &mo->snap_count[mo->snap_next * (n + 1u)];
    for (size_t i = 0; i < n; i++) {
        snap[i] = mo->st.msgs[i].count;
    }
    snap[n] = mo->st.unknown_frames;
    mo->snap_t[mo->snap_next] = now;
    mo->snap_next = (mo->snap_next + 1u) % RATE_SNAPS;
    if (mo->n_snaps < RATE_SNAPS) {
        mo->n_snaps++;
    }
    /* the oldest within the window, but at least the previous refresh (a long --interval) */
    size_t old = (mo->snap_next + RATE_SNAPS - mo->n_snaps) % RATE_SNAPS;
    const size_t prev = (mo->snap_next + RATE_SNAPS - (mo->n_snaps > 1 ? 2u : 1u)) % RATE_SNAPS;
    while (old != prev && now - mo->snap_t[old] > RATE_WINDOW_NS) {
        old = (old + 1u) % RATE_SNAPS;
    }
    const uint64_t *base = &mo->snap_count[old * (n + 1u)];
    const double dt = (double)(now - mo->snap_t[old]) * 1e-9;
    for (size_t i = 0; i <= n; i++) {
        mo->rate[i] = dt > 0 ? (double)(snap[i] - base[i]) / dt : 0.0;
    }
}

/* One line: on a terminal cut to its width and cleared to its end. */
static void put_line(const monitor *mo, const char *text)
{
    if (mo->tty) {
        printf("%.*s\x1b[K\n", (int)mo->width, text);
    } else {
        printf("%s\n", text);
    }
}

static void put_view_line(void *ctx, const char *text)
{
    put_line(ctx, text);
}

static void draw(monitor *mo, const char *iface)
{
    char line[1024];
    const int64_t now = now_ns();
    if (mo->co == NULL) {
        update_rates(mo, now);
    }
    if (mo->tty) {
        fputs("\x1b[H", stdout);
    }
    snprintf(line, sizeof line, "drillhil monitor %s%s  +%.1f s  %" PRIu64 " frames%s", iface,
             mo->co != NULL ? " --canopen" : "", (double)(now - mo->start_ns) * 1e-9,
             mo->co != NULL ? mo->co->st.frames : mo->st.frames, mo->tty ? "  (q quits)" : "");
    put_line(mo, line);
    if (mo->co != NULL) {
        mon_co_draw(mo->co, now, put_view_line, mo);
        fputs(mo->tty ? "\x1b[J" : "\n", stdout);
        fflush(stdout);
        return;
    }
    snprintf(line, sizeof line, "%-8s %-12s %8s %8s %-18s %s", "ID", "MESSAGE", "RATE/s", "JIT/ms", "E2E/FAULTS",
             "SIGNALS");
    put_line(mo, line);
    for (size_t i = 0; i < mo->db->n_messages; i++) {
        message_row(mo, i, line, sizeof line);
        put_line(mo, line);
    }
    snprintf(line, sizeof line,
             "unknown IDs: %" PRIu64 " frames (%.1f/s)  error frames: %" PRIu64 " (bus-off %" PRIu64
             ")  controller: %s  rx dropped: %" PRIu32,
             mo->st.unknown_frames, mo->rate[mo->db->n_messages], mo->st.error_frames, mo->st.err_class[6],
             can_socket_bus_state_name(mo->bus_state), mo->rx_dropped);
    put_line(mo, line);
    if (mo->tty) {
        fputs("\x1b[J", stdout);
    } else {
        putchar('\n');
    }
    fflush(stdout);
}

/* Receive what is queued, or wait until the next refresh. 0, 1 quit (q), or -errno of the bus. */
static int pump(monitor *mo, can_socket *s, int64_t until_ns, bool keys)
{
    for (;;) {
        const int64_t left = until_ns - now_ns();
        if (left <= 0 || stop_requested) {
            return 0;
        }
        struct pollfd p[2] = {{.fd = can_socket_fd(s), .events = POLLIN}, {.fd = STDIN_FILENO, .events = POLLIN}};
        const int r = poll(p, keys ? 2u : 1u, (int)((left + 999999) / 1000000));
        if (r < 0) {
            return errno == EINTR ? 0 : -errno;
        }
        if (keys && (p[1].revents & POLLIN)) {
            char c = 0;
            if (read(STDIN_FILENO, &c, 1) == 1 && (c == 'q' || c == 'Q')) {
                return 1;
            }
        }
        const bd_port port = bd_port_socket(s);
        for (int k = 0; k < 256 && (p[0].revents & POLLIN); k++) { /* bounded: the view keeps refreshing */
            can_msg m;
            bd_rx_info info;
            const int got = port.recv(port.ctx, &m, &info, 0);
            if (got < 0) {
                return got;
            }
            if (got == 0) {
                break;
            }
            on_frame(mo, &m, info.wall_ns != 0 ? info.wall_ns : now_ns());
        }
        mo->rx_dropped = s->rx_dropped;
    }
}

enum { OPT_IFACE = CLI_TRACE_OPT_OWN, OPT_INTERVAL, OPT_DURATION, OPT_CANOPEN, OPT_EDS, OPT_NODE };

static const struct option monitor_options[] = {
    CLI_TRACE_OPTIONS,
    CLI_TRACE_E2E_OPTION,
    {"iface", required_argument, NULL, OPT_IFACE},
    {"interval", required_argument, NULL, OPT_INTERVAL},
    {"duration", required_argument, NULL, OPT_DURATION},
    DECODE_CANOPEN_OPTIONS(OPT_CANOPEN),
    {NULL, 0, NULL, 0},
};

static int monitor_option(void *args, int c, const char *arg)
{
    monitor_args *a = args;
    switch (c) {
    case OPT_IFACE:
        a->iface = arg;
        return 0;
    case OPT_INTERVAL:
        if (cli_parse_seconds(PROG, "interval", arg, &a->interval) != 0) {
            return -EINVAL;
        }
        if (a->interval < 0.05 || a->interval > 60.0) {
            fprintf(stderr, PROG ": --interval '%s': expected 0.05..60 s\n", arg);
            return -EINVAL;
        }
        return 0;
    case OPT_CANOPEN:
    case OPT_EDS:
    case OPT_NODE:
        return decode_canopen_option(PROG, c - OPT_CANOPEN, arg, &a->co);
    default: /* OPT_DURATION */
        return cli_parse_seconds(PROG, "duration", arg, &a->duration);
    }
}

/* 0 to go on, 1 after --help, 2 on bad usage (printed). */
static int parse_args(int argc, char **argv, monitor_args *a)
{
    const int rc = cli_trace_options(PROG, argc, argv, monitor_options, usage, monitor_option, a, &a->common);
    if (rc != 0) {
        return rc;
    }
    if (optind < argc) {
        fprintf(stderr, PROG ": unexpected argument '%s'\n", argv[optind]);
        return 2;
    }
    if (a->iface == NULL) {
        fprintf(stderr, PROG ": --iface IFACE is required (see --help)\n");
        return 2;
    }
    if ((!a->co.on && (a->co.eds != NULL || a->co.node_id != 0)) || (a->co.on && a->common.dbc_path != NULL)) {
        fprintf(stderr, PROG ": --eds and --node-id go with --canopen, which takes no --dbc\n");
        return 2;
    }
    return 0;
}

static int monitor_init(monitor *mo, const dbc_db *db, uint8_t max_delta)
{
    const trace_stats_opts o = {.bitrate = 500000, .data_bitrate = 500000, .e2e_max_delta = max_delta};
    *mo = (monitor){.db = db, .bus_state = CAN_SOCKET_STATE_UNKNOWN};
    if (trace_stats_init(&mo->st, db, &o) != 0) {
        return -ENOMEM;
    }
    mo->last = calloc(db->n_messages + 1u, sizeof *mo->last);
    mo->snap_count = calloc((size_t)RATE_SNAPS * (db->n_messages + 1u), sizeof *mo->snap_count);
    mo->rate = calloc(db->n_messages + 1u, sizeof *mo->rate);
    return mo->last != NULL && mo->snap_count != NULL && mo->rate != NULL ? 0 : -ENOMEM;
}

static void monitor_free(monitor *mo)
{
    trace_stats_free(&mo->st);
    free(mo->last);
    free(mo->snap_count);
    free(mo->rate);
}

/* Terminal width, for cutting rows (160 when unknown). */
static unsigned term_width(void)
{
    struct winsize ws;
    return ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 ? ws.ws_col : 160u;
}

/* Refresh until q, a signal or the duration. 0, or 1 on a bus failure (printed). */
static int refresh_loop(monitor *mo, can_socket *s, const monitor_args *a, bool keys)
{
    const int64_t step = (int64_t)(a->interval * 1e9);
    const int64_t end = a->duration > 0 ? mo->start_ns + (int64_t)(a->duration * 1e9) : INT64_MAX;
    int64_t next = mo->start_ns + step;
    for (;;) {
        const int rc = pump(mo, s, next < end ? next : end, keys);
        if (rc < 0) {
            fprintf(stderr, PROG ": %s: %s\n", a->iface, strerror(-rc));
            return 1;
        }
        if (mo->tty) {
            mo->width = term_width();
        }
        draw(mo, a->iface);
        if (rc == 1 || stop_requested || now_ns() >= end) {
            return 0;
        }
        next += step;
    }
}

static int run(monitor *mo, const monitor_args *a)
{
    can_socket s;
    can_socket_opts so = can_socket_default_opts();
    so.err_mask = CAN_ERR_MASK;
    /* a monitor shares the CPU with the bus it watches: a deep queue (about 1 kB a frame on vcan)
     * rides out its own late wake-ups; what is lost anyway is shown (rx dropped) */
    so.rcvbuf_bytes = MONITOR_RCVBUF_BYTES;
    const int orc = can_socket_open(&s, a->iface, &so);
    if (orc < 0) {
        char why[160];
        fprintf(stderr, PROG ": --iface %s: %s\n", a->iface, can_socket_open_why(orc, a->iface, why, sizeof why));
        return 1;
    }
    struct termios saved;
    const bool keys = mo->tty && isatty(STDIN_FILENO) && tcgetattr(STDIN_FILENO, &saved) == 0;
    if (keys) {
        struct termios raw = saved;
        raw.c_lflag &= ~(tcflag_t)(ICANON | ECHO);
        raw.c_cc[VMIN] = 0;
        raw.c_cc[VTIME] = 0;
        tcsetattr(STDIN_FILENO, TCSANOW, &raw);
    }
    if (mo->tty) {
        fputs("\x1b[2J\x1b[?25l", stdout); /* clear, hide the cursor */
    }
    mo->start_ns = now_ns();
    if (mo->co == NULL) {
        update_rates(mo, mo->start_ns); /* the counts at the start: all 0 */
    }
    const int rc = refresh_loop(mo, &s, a, keys);
    if (mo->tty) {
        fputs("\x1b[?25h", stdout);
        fflush(stdout);
    }
    if (keys) {
        tcsetattr(STDIN_FILENO, TCSANOW, &saved);
    }
    can_socket_close(&s);
    return rc;
}

/* The terminal, the refresh period, the signals; then the view until it ends. */
static int start(monitor *mo, monitor_args *a)
{
    mo->tty = isatty(STDOUT_FILENO) != 0;
    if (a->interval <= 0) {
        a->interval = mo->tty ? 0.25 : 1.0;
    }
    struct sigaction sa = {.sa_handler = on_signal};
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL); /* no SA_RESTART: poll returns at once */
    sigaction(SIGTERM, &sa, NULL);
    return run(mo, a);
}

/* --canopen: the dictionary (the node's or --eds), no DBC. */
/* The command's large state, on the heap (commands.h). */
typedef struct monitor_canopen_state {
    co_dict_obj store[CO_DICT_MAX];
    co_dict dict;
    mon_co view;
} monitor_canopen_state;

static int canopen_view_body(monitor_canopen_state *c, monitor_args *a)
{
    co_dict_obj *const store = c->store;
    co_dict *const dict = &c->dict;
    mon_co *const view = &c->view;
    if (decode_canopen_dict(PROG, a->co.eds, dict, store) != 0) {
        return 2;
    }
    mon_co_init(view, dict, (uint8_t)a->co.node_id);
    monitor mo = {.co = view, .bus_state = CAN_SOCKET_STATE_UNKNOWN};
    return start(&mo, a);
}

static int canopen_view(monitor_args *a)
{
    monitor_canopen_state *c = calloc(1, sizeof *c);
    if (c == NULL) {
        fprintf(stderr, "drillhil monitor: out of memory\n");
        return 1;
    }
    const int rc = canopen_view_body(c, a);
    free(c);
    return rc;
}

int cmd_monitor(int argc, char **argv)
{
    monitor_args a = {.common.e2e_max_delta = 1};
    const int parsed = parse_args(argc, argv, &a);
    if (parsed != 0) {
        return parsed == 1 ? 0 : 2;
    }
    if (a.co.on) {
        return canopen_view(&a);
    }
    dbc_db db;
    if (cli_load_dbc(PROG, a.common.dbc_path, &db) < 0) {
        return 2;
    }
    monitor mo;
    int rc = 1;
    if (monitor_init(&mo, &db, (uint8_t)a.common.e2e_max_delta) != 0) {
        fprintf(stderr, PROG ": out of memory\n");
    } else {
        rc = start(&mo, &a);
    }
    monitor_free(&mo);
    dbc_free(&db);
    return rc;
}
