/*
 * cmd_run.c - `drillhil run`: the HIL emulator on a SocketCAN interface.
 *
 * This file is the command and the only part that talks to the user: it loads the
 * configuration and the DBC, opens the rig (run/rig.h) behind --iface and hands it to the
 * bus driver (sim/bus_driver.h), which runs the periods on one of four clocks (sim/clock.h):
 *   lockstep  each frame that ends a period (TD_CMD) advances the plant one command
 *             period and is answered at once (simulated time only: deterministic, CI);
 *             until the first, the time-0 frames are the start beacon (sim/start_beacon.h);
 *   realtime  absolute deadlines every period; frames that arrived during the sleep
 *             are taken at the deadline; missed deadlines per loop.overrun (catch up:
 *             counted and their periods run at once; skip: counted only);
 *   free      the internal drive source (drive.*) turns the string, as fast as the bus
 *             takes the frames;
 *   sync      --protocol cia402: each SYNC from the CANopen master advances one period of
 *             0x1006, and every timer of the node runs on that simulated time.
 * What stays here: the options, the sockets and the trace file, the live status line, the
 * driver's events told to the user, and the summary.
 * --protocol cia402 makes the emulator CANopen node --node-id (sim/frontend_cia402.h); the
 * catalog's frames then go to --observe-iface, where EMU_CTRL is also taken, or nowhere.
 */
/* sched_setaffinity and CPU_SET are GNU extensions: this file is the front end, not numeric code. */
#define _GNU_SOURCE
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include "canbus/can_socket.h"
#include "cli/cli_config.h"
#include "cli/cli_file.h"
#include "cli/cli_out.h"
#include "cli/commands.h"
#include "cli/run_options.h"
#include "config/hil.h"
#include "config/preset.h"
#include "dbc/dbc.h"
#include "sim/bus_driver.h"
#include "sim/clock.h"
#include "sim/frontend.h"
#include "sim/frontend_dbc.h"
#include "sim/latency.h"
#include "sim/loop.h"
#include "run/control.h"
#include "run/rig.h"

#define NS_PER_S 1000000000LL
/* The kernel's receive queue: vcan has no bus rate, so a flood outruns any reader, and a
 * full queue drops the controller's commands with the junk (counted in rx_dropped). 4 MiB
 * (8 MiB as the kernel doubles it; about 8 000 vcan frames) absorbs a burst of thousands of
 * frames; unprivileged, the kernel grants net.core.rmem_max (the summary says what it got). */
#define RX_QUEUE_BYTES (4 << 20)

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

typedef struct {
    run_options opt;
    can_socket sock;
    can_socket observe_sock; /* --observe-iface */
    frontend catalog;        /* the I/O map as seen on --observe-iface */
    rig rig;
    clk_state clock;
    bus_driver bus;
    FILE *trace;
    double duration_s;
    lat_histogram *latency;
    int64_t last_status_ns;
    int tty;
    control_chan control; /* --control */
    bus_fault faults;     /* --control's silences, drops and corruptions, applied by the bus driver */
} run_state;

static int64_t now_ns(clockid_t clk)
{
    struct timespec ts;
    clock_gettime(clk, &ts);
    return (int64_t)ts.tv_sec * NS_PER_S + ts.tv_nsec;
}

/* The stack the loop will use touched once under mlockall: its first deep call (the wave's 8 KiB
 * blocks of cells, transport.c) then finds its pages resident instead of faulting inside a period. */
#define RT_STACK_PREFAULT (256u * 1024u)
static void prefault_stack(void)
{
    volatile unsigned char stack[RT_STACK_PREFAULT];
    for (size_t i = 0; i < sizeof stack; i += 4096u) {
        stack[i] = 0;
    }
}

static void set_realtime(const run_options *o)
{
    if (o->cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET((size_t)o->cpu, &set);
        if (sched_setaffinity(0, sizeof set, &set) < 0) {
            fprintf(stderr, "drillhil run: warning: --cpu %d: %s; running unpinned\n", o->cpu, strerror(errno));
        }
    }
    if (o->rt_prio > 0) {
        struct sched_param sp = {.sched_priority = o->rt_prio};
        if (sched_setscheduler(0, SCHED_FIFO, &sp) < 0) {
            fprintf(stderr, "drillhil run: warning: --rt %d: SCHED_FIFO refused (%s); running without it\n", o->rt_prio,
                    strerror(errno));
        } else if (mlockall(MCL_CURRENT | MCL_FUTURE) < 0) {
            fprintf(stderr, "drillhil run: warning: mlockall: %s\n", strerror(errno));
        } else {
            prefault_stack();
        }
    }
}

/* The bus driver's news for the user: the interface down and up, bus error frames. */
static void on_event(void *ctx, const bd_event *ev)
{
    const run_state *st = ctx;
    const char *nl = st->tty ? "\n" : "";
    switch (ev->kind) {
    case BD_EV_IFACE_DOWN:
        fprintf(stderr,
                "%sdrillhil run: %s is down: holding the run (fail-safe after loop.cmd_timeout), waiting for it\n", nl,
                st->opt.iface);
        break;
    case BD_EV_IFACE_UP:
        fprintf(stderr, "%sdrillhil run: %s is up again: resuming\n", nl, st->opt.iface);
        break;
    case BD_EV_BUS_ERROR:
        if (!st->opt.quiet) {
            fprintf(stderr, "%sdrillhil run: bus error frame: %s\n", nl, can_socket_bus_state_name(ev->state));
        }
        break;
    }
}

static void live_status(void *ctx, const loop_report *r)
{
    run_state *st = ctx;
    if (!st->tty || st->opt.quiet) {
        return;
    }
    const int64_t now = now_ns(CLOCK_MONOTONIC);
    if (now - st->last_status_ns < NS_PER_S / 4) {
        return;
    }
    st->last_status_ns = now;
    char ssi_text[16];
    fprintf(stderr,
            "\r t=%9.2f s  top %7.2f rpm  bit %7.2f rpm  SSI %5s  overruns %" PRIu64 "  rejected %" PRIu64 "   ",
            r->t_s, plant_rpm(r->meas_speed_rad_s), plant_rpm(r->bit_speed_rad_s),
            cli_out_fixed(r->ssi, 3, ssi_text, sizeof ssi_text), r->overruns, r->rx_rejected);
}

/* --control's requests, read at each turn of the driver's loop (run/control.h). */
static int poll_control(void *ctx)
{
    run_state *st = ctx;
    control_poll(&st->control);
    return 0;
}

/* A fault injection started on the observe bus: a drive fault, the node's EMCY on the CANopen bus. */
static int injected(void *ctx, can_msg *emcy)
{
    run_state *st = ctx;
    co_node_fault(&st->rig.co.node, CO_EMCY_INJECTED, emcy);
    return 1;
}

static void print_summary(const run_state *st, const loop_report *r)
{
    if (st->tty && !st->opt.quiet) {
        fputc('\n', stderr);
    }
    if (st->opt.quiet) {
        return;
    }
    char ssi_text[16];
    printf("drillhil run: sim_time=%.3f s periods=%" PRIu64 " frames_in=%" PRIu64 " frames_out=%" PRIu64
           " commands=%" PRIu64 " rejected=%" PRIu64 " overruns=%" PRIu64 " ssi=%s\n",
           r->t_s, r->period, st->bus.n.frames_in, st->bus.n.frames_out, r->rx_commands, r->rx_rejected, r->overruns,
           cli_out_fixed(r->ssi, 3, ssi_text, sizeof ssi_text));
    printf("drillhil run: tx_dropped=%" PRIu64 " rx_dropped=%" PRIu32 " rx_queue_kb=%d bus_errors=%" PRIu64
           " saturated=%" PRIu64 " state=%s\n",
           st->bus.n.tx_dropped, st->sock.rx_dropped, st->sock.rcvbuf_bytes / 1024, st->bus.n.bus_errors,
           frontend_saturated(&st->rig.fe), r->faults & LOOP_FAULT_WATCHDOG ? "watchdog-fault" : "stopped");
    const uint64_t *rej = st->rig.map.rejects;
    printf("drillhil run: rejected_by dlc=%" PRIu64 " crc=%" PRIu64 " repeated=%" PRIu64 " sequence=%" PRIu64
           " mode=%" PRIu64 " range=%" PRIu64 " limit=%" PRIu64 "\n",
           rej[IOMAP_REJECT_DLC], rej[IOMAP_REJECT_CRC], rej[IOMAP_REJECT_REPEATED], rej[IOMAP_REJECT_SEQUENCE],
           rej[IOMAP_REJECT_MODE], rej[IOMAP_REJECT_RANGE], rej[IOMAP_REJECT_LIMIT]);
    printf("drillhil run: control bad_crc=%" PRIu64 " repeats=%" PRIu64 " refused=%" PRIu64 " ignored=%" PRIu64
           " iface_down=%" PRIu64 " watchdog_trips=%" PRIu64 "\n",
           st->rig.map.ctrl_rejected, st->rig.map.ctrl_repeats, st->bus.n.ctrl_refused, st->bus.n.ctrl_ignored,
           st->bus.n.net_downs, st->rig.lp.watchdog_trips);
    if (st->opt.clock == RUN_REALTIME) {
        char stall[160];
        printf("drillhil run: stall %s\n", bd_stall_format(&st->clock, stall, sizeof stall));
    }
    if (st->opt.clock == RUN_REALTIME && st->latency->count > 0) {
        printf("drillhil run: wake-up latency us: min=%.1f p50=%.1f p99=%.1f max=%.1f (%" PRIu64 " periods)\n",
               (double)lat_percentile_ns(st->latency, 0.0) / 1e3, (double)lat_percentile_ns(st->latency, 0.5) / 1e3,
               (double)lat_percentile_ns(st->latency, 0.99) / 1e3, (double)lat_percentile_ns(st->latency, 1.0) / 1e3,
               st->latency->count);
    }
}

static clk_mode clock_mode(run_clock c)
{
    switch (c) {
    case RUN_LOCKSTEP:
        return CLK_LOCKSTEP;
    case RUN_REALTIME:
        return CLK_REALTIME;
    case RUN_FREE:
        return CLK_FREE;
    case RUN_SYNC:
        return CLK_SYNC;
    }
    return CLK_LOCKSTEP;
}

/* The clock of --clock with the loop.overrun policy, and the sockets with the front ends' filters. */
static int open_bus(run_state *st, const hil_config *hc)
{
    (void)bd_clock_init(&st->clock, clock_mode(st->opt.clock), (clk_overrun_policy)hc->overrun, &st->rig.fe,
                        st->latency); /* period checked by the rig */
    int rc = bd_port_socket_open(&st->sock, st->opt.iface, &st->rig.fe, true, RX_QUEUE_BYTES);
    if (rc < 0) {
        char why[160];
        fprintf(stderr, "drillhil run: --iface %s: %s\n", st->opt.iface,
                can_socket_open_why(rc, st->opt.iface, why, sizeof why));
        return rc == -EMEDIUMTYPE || rc == -ENODEV ? -2 : -1; /* a wrong name is bad usage */
    }
    if (st->opt.observe_iface != NULL) {
        frontend_dbc(&st->catalog, &st->rig.map);
        rc = bd_port_socket_open(&st->observe_sock, st->opt.observe_iface, &st->catalog, false, 0);
        if (rc < 0) {
            fprintf(stderr, "drillhil run: --observe-iface %s: %s\n", st->opt.observe_iface, strerror(-rc));
            return -1;
        }
    }
    if (st->opt.trace_path != NULL) {
        int err;
        st->trace = cli_file_open(st->opt.trace_path, &err);
        if (st->trace == NULL) {
            fprintf(stderr, "drillhil run: --trace %s: %s\n", st->opt.trace_path, cli_file_why(err));
            return -1;
        }
        /* nothing lost when we or the peer die: the driver flushes each period's lines at once
         * (trace_sync), in one write as long as the stream's buffer holds them */
        setvbuf(st->trace, NULL, _IOFBF, (size_t)BD_TRACE_BYTES * 4u);
    }
    return 0;
}

/* Realtime: a period that costs more computation than it lasts can never keep its deadlines. */
static int check_period_cost(const run_state *st, const sim_config *sc)
{
    if (st->opt.clock != RUN_REALTIME) {
        return 0;
    }
    const int64_t cost = rig_period_cost_ns(&st->rig, sc);
    const int64_t period = (int64_t)llround(frontend_period_s(&st->rig.fe) * 1e9);
    if (cost > period) {
        fprintf(stderr,
                "drillhil run: --clock realtime: one command period costs %.3f ms of computation, more than the "
                "period (%.3f ms); lower plant.n_cells or plant.n_segments, raise sim.dt, or run --clock lockstep\n",
                (double)cost / 1e6, (double)period / 1e6);
        return -1;
    }
    if (cost > period / 2 && !st->opt.quiet) {
        fprintf(stderr,
                "drillhil run: warning: one command period costs %.3f ms of computation, over half the period "
                "(%.3f ms): expect overruns on a busy machine\n",
                (double)cost / 1e6, (double)period / 1e6);
    }
    return 0;
}

/* The bus driver for this run: the rig behind --iface (and --observe-iface), on --clock. */
static void setup_driver(run_state *st, drive *internal)
{
    const bool simulated = st->opt.clock == RUN_LOCKSTEP || st->opt.clock == RUN_SYNC;
    bd_setup s = {
        .lp = &st->rig.lp,
        .fe = &st->rig.fe,
        .clock = &st->clock,
        .bus = bd_port_socket(&st->sock),
        .hooks = {.after_period = live_status,
                  .poll = poll_control,
                  .event = on_event,
                  .inject_started = injected,
                  .ctx = st},
        .trace = st->trace,
        .trace_iface = st->opt.iface,
        .trace_wall = !simulated, /* simulated time in lockstep and sync: reproducible logs */
        .trace_sync = true,
        .beacon = st->opt.clock == RUN_LOCKSTEP,
        .no_ctrl = st->opt.no_ctrl != 0,
        .duration_s = st->duration_s,
        .internal = internal,
        .stop = &stop_requested,
        .faults = st->opt.control != NULL ? &st->faults : NULL, /* --control's (run/control.h) */
    };
    if (st->observe_sock.fd >= 0) {
        s.observe = bd_port_socket(&st->observe_sock);
        s.observe_fe = &st->catalog;
    }
    if (st->opt.timeout_s > 0.0) {
        s.wall_end_ns = now_ns(CLOCK_MONOTONIC) + (int64_t)llround(st->opt.timeout_s * 1e9);
    }
    bd_init(&st->bus, &s);
}

/* What ended the run, on stderr; the exit status. */
static int bus_outcome(const run_state *st, int rc, const loop_report *last)
{
    const bd_failure *f = &st->bus.fail;
    uint64_t period;
    const plant_fault *pf = loop_plant_fault(&st->rig.lp, &period);
    if (pf != NULL) {
        char what[160];
        fprintf(stderr, "drillhil run: FAULT: the plant diverged in period %" PRIu64 ": %s\n", period,
                plant_fault_format(pf, what, sizeof what));
        return 1;
    }
    if (f->what == BD_FAIL_TRACE) {
        fprintf(stderr, "drillhil run: --trace %s: write failed: %s; stopped\n", st->opt.trace_path,
                cli_file_why(f->rc));
        return 1;
    }
    if (rc < 0) {
        fprintf(stderr, "drillhil run: %s on %s: %s\n", bd_fail_name(f->what),
                f->observe ? st->opt.observe_iface : st->opt.iface, strerror(-f->rc));
        return 1;
    }
    if (st->bus.end == BD_END_WALL) {
        fprintf(stderr, "drillhil run: --timeout %g s reached at simulated time %.3f s\n", st->opt.timeout_s,
                last->t_s);
        return 3;
    }
    return 0;
}

/* The run on the bus and its summary; the exit status. */
static int serve(run_state *st, drive *internal)
{
    struct sigaction sa = {.sa_handler = on_signal};
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL); /* no SA_RESTART: a blocked receive returns at once */
    sigaction(SIGTERM, &sa, NULL);
    loop_set_stop_flag(&st->rig.lp, &stop_requested); /* a long period ends at the next plant step */
    set_realtime(&st->opt);
    st->tty = isatty(STDERR_FILENO);
    setup_driver(st, internal);
    const int rc = bd_run(&st->bus);
    const loop_report *last = loop_last_report(&st->rig.lp);
    print_summary(st, last);
    if (st->bus.beacon.repeats > 0 && !st->opt.quiet) {
        printf("drillhil run: start beacon: the time-0 frames repeated %" PRIu64 " times before the first TD_CMD\n",
               st->bus.beacon.repeats);
    }
    return bus_outcome(st, rc, last);
}

/* The command's large state, on the heap (commands.h). */
typedef struct run_command {
    run_state st;
    sim_config sc;
    hil_config hc;
    config cfg;
} run_command;

static int cmd_run_body(void *state, int argc, char **argv)
{
    run_command *const c = state;
    run_state *const st = &c->st;
    sim_config *const sc = &c->sc;
    hil_config *const hc = &c->hc;
    config *const cfg = &c->cfg;
    char msg[512];
    const int parsed = run_options_parse(argc, argv, &st->opt);
    if (parsed > 0) {
        return 0; /* --help */
    }
    if (parsed < 0 || cli_load_config("drillhil run", &st->opt.src, sc, hc, cfg) < 0) {
        return 2;
    }
    if (st->opt.clock == RUN_FREE && sc->drive.source == DRIVE_TRACE) {
        fprintf(stderr,
                "drillhil run: --clock free needs an internal drive.source (sine, torque or speed); "
                "replay a trace offline with drillhil batch\n");
        return 2;
    }
    st->sock.fd = -1; /* not open yet: nothing to close on an early exit */
    st->observe_sock.fd = -1;
    control_none(&st->control);
    /* only --duration ends a HIL run: a preset's sim.duration is for batch runs */
    st->duration_s = st->opt.src.duration != NULL ? sc->duration_s : HUGE_VAL;
    st->latency = calloc(1, sizeof *st->latency);
    drive internal;
    int rc = rig_open(&st->rig, sc, hc, st->opt.dbc_path, msg, sizeof msg);
    if (rc == 0 && st->opt.protocol == RUN_CIA402) {
        rc = rig_use_cia402(&st->rig, sc, hc, (unsigned)st->opt.node_id, false, msg,
                            sizeof msg); /* the I/O map stays for the observe bus */
    }
    if (rc == 0) {
        const bf_config fc = rig_fault_config(&st->rig, 1);
        (void)bf_init(&st->faults, &fc); /* the period checked by the rig */
        const control_target to = {&st->rig.db, cfg, sc->plant.model, &st->rig.lp, st->rig.plant, &st->faults};
        rc = control_open(&st->control, st->opt.control, &to, msg, sizeof msg);
    }
    if (rc < 0) {
        fprintf(stderr, "drillhil run: %s\n", msg);
        rc = rc == -ENOMEM ? 1 : 2;
    } else if (st->latency == NULL) {
        fprintf(stderr, "drillhil run: out of memory\n");
        rc = 1;
    } else if (check_period_cost(st, sc) < 0) {
        rc = 2;
    } else {
        (void)drive_init(&internal, &sc->drive); /* checked with the configuration */
        lat_init(st->latency);
        const int bus = open_bus(st, hc);
        rc = bus == -2 ? 2 : bus < 0 ? 1 : serve(st, &internal);
    }
    const int closed = cli_file_close(st->trace);
    if (closed < 0 && st->bus.fail.what != BD_FAIL_TRACE) {
        fprintf(stderr, "drillhil run: --trace %s: write failed: %s\n", st->opt.trace_path, cli_file_why(closed));
        rc = 1;
    }
    can_socket_close(&st->sock);
    can_socket_close(&st->observe_sock);
    control_close(&st->control);
    rig_close(&st->rig);
    free(st->latency);
    return rc;
}

int cmd_run(int argc, char **argv)
{
    return cli_run_with_state("drillhil run", sizeof(run_command), cmd_run_body, argc, argv);
}
