/*
 * dfw_co.c - see dfw_co.h.
 */
#include "dfw_co.h"

#include <errno.h>
#include <inttypes.h>
#include <linux/can/error.h>
#include <math.h>
#include <string.h>

#include "canbus/can_socket.h"
#include "com_master.h"
#include "units.h"

/* Most frames taken at one realtime deadline (a period has 2 TPDOs, a heartbeat, maybe an
 * EMCY and an SDO response): a flooding sender must not hold the loop. */
#define CO_DRAIN_MAX 32

/* Longest wait for a frame before the master's timers are looked at again, outside the cyclic
 * phase [ns]: its SDO and boot timeouts are in milliseconds. */
#define CO_POLL_NS INT64_C(10000000)

/* How long a send may wait for TX queue space [us]: a tenth of a 10 ms period. */
#define CO_SEND_WAIT_US 1000

#define CO_FLAG_FB_FAULT 0x100u /* as DFW_FLAG_FB_FAULT: this period's feedback was stale */
#define CO_FLAG_DISABLED 0x200u /* the node was not in OPERATION ENABLED: the law did not run */

const char dfw_co_csv_header[] =
    "t_s,speed_ref_rpm,speed_meas_rpm,torque_meas_nm,torque_cmd_nm,target,statusword,flags\n";

static int64_t now_ns(const dfw_co *c)
{
    return c->clock->time.now_ns(c->clock->time.ctx);
}

static int bus_error(const char *what, int rc)
{
    fprintf(stderr, "drive-fw: %s: %s\n", what, strerror(-rc));
    return 1;
}

/* The frames queued since the last flush, in order, in one sendmmsg (can_socket_send_many: a
 * frame the queue refuses, or a short count, is retried alone for CO_SEND_WAIT_US); a dropped
 * frame (-ENOBUFS) is counted by the socket, any other failure is a bus error. 0, or 1. */
static int flush_out(dfw_co *c)
{
    int rcs[DFW_CO_OUT_MAX];
    const size_t n = c->n_out;
    c->n_out = 0;
    const size_t tried = n > 0 ? can_socket_send_many(&c->sock, c->out, n, CO_SEND_WAIT_US, rcs) : 0u;
    for (size_t i = 0; i < tried; i++) {
        if (rcs[i] < 0 && rcs[i] != -ENOBUFS) {
            return bus_error("sending", rcs[i]);
        }
        c->tx_frames += rcs[i] == 0;
    }
    return 0;
}

/* tx's frames queued for the next flush_out (the period's frames go out together); 0, or 1. */
static int send_all(dfw_co *c, const com_tx *tx)
{
    for (size_t i = 0; i < tx->n; i++) {
        if (c->n_out == DFW_CO_OUT_MAX && flush_out(c) != 0) {
            return 1;
        }
        c->out[c->n_out++] = tx->frames[i];
    }
    return 0;
}

/* The events worth a line; 1 when the master stopped (the reason on stderr). */
static int report(const dfw_co *c, unsigned ev)
{
    const com_master *m = &c->m;
    if ((ev & COM_EV_BOOTED) != 0u && m->reboots > 0) {
        printf("drive-fw: node %u booted again (reset, %" PRIu64 " so far) at t=%.3f s; configuring it again\n",
               m->cfg.node_id, m->reboots, c->t_s);
    } else if ((ev & COM_EV_BOOTED) != 0u && !c->o->quiet) {
        printf("drive-fw: node %u booted; configuring it by SDO\n", m->cfg.node_id);
    }
    if ((ev & COM_EV_STARTED) != 0u && !c->o->quiet) {
        printf("drive-fw: node %u configured (rated torque %.1f N.m, mode %s, heartbeat %u ms, consumer %u ms); "
               "NMT start\n",
               m->cfg.node_id, (double)m->rated_torque_mnm * 1e-3, m->cfg.mode == COM_MODE_CST ? "cst" : "csv",
               m->cfg.node_heartbeat_ms, m->cfg.consumer_ms);
    }
    if ((ev & COM_EV_EMCY) != 0u) {
        printf("drive-fw: EMCY 0x%04X (%s) error register 0x%02X at t=%.3f s\n", m->emcy_code,
               com_emcy_name(m->emcy_code), m->emcy_register, c->t_s);
    }
    if ((ev & COM_EV_FAULT) != 0u) {
        printf("drive-fw: node %u in FAULT at t=%.3f s (statusword 0x%04X): fault reset\n", m->cfg.node_id, c->t_s,
               m->fb.statusword);
    }
    if ((ev & COM_EV_ENABLED) != 0u) {
        printf("drive-fw: OPERATION ENABLED at t=%.3f s (after %" PRIu64 " SYNC)\n", c->t_s, m->syncs);
    }
    fflush(stdout);
    if ((ev & COM_EV_ERROR) != 0u) {
        char buf[200];
        fprintf(stderr, "drive-fw: CANopen: %s\n", com_error_text(m, buf, sizeof buf));
        return 1;
    }
    return 0;
}

/* The law's command as the RPDO's target: the torque (CST), or the virtual drive's speed (CSV). */
static double target_of(dfw_co *c, double cmd_nm, const fw_output *out)
{
    if (c->m.cfg.mode == COM_MODE_CST) {
        return cmd_nm;
    }
    const double j = c->cfg->j_td_kgm2;
    const double tau_s_hat = c->meas.motor_torque_nm - j * out->accel_rad_s2;
    c->v_sp_rad_s += c->cfg->dt_s * (cmd_nm - tau_s_hat) / j;
    return c->v_sp_rad_s;
}

/* One SYNC period's control: fault NULL for fresh feedback in c->m.fb. Sets the RPDO's target. */
static void control(dfw_co *c, const char *fault)
{
    const com_feedback *fb = &c->m.fb;
    if (fault == NULL) {
        c->meas.speed_rad_s = fb->speed_rad_s;
        c->meas.motor_torque_nm = fb->motor_torque_nm;
        c->meas.motor_torque_valid = true;
    }
    fw_output out = {.flags = CO_FLAG_DISABLED, .speed_ref_rad_s = c->meas.speed_rad_s};
    double cmd = 0.0;
    double target = 0.0;
    if (com_enabled(&c->m)) {
        if (!c->law_running) { /* a fresh start: the integrator knows nothing of the time disabled */
            (void)fw_init(&c->law->fw, c->cfg, NULL);
            c->v_sp_rad_s = c->meas.speed_rad_s;
            c->law_running = true;
        }
        cmd = dfw_law_step(c->law, &c->meas, c->o->speed_rpm, c->t_s, fault, &out);
        target = target_of(c, cmd, &out);
    } else {
        c->law_running = false;
    }
    com_set_target(&c->m, target);
    if (c->csv != NULL) {
        const double shown = c->m.cfg.mode == COM_MODE_CST ? target : target * UNITS_RPM_PER_RAD_S;
        fprintf(c->csv, "%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,0x%04x,0x%03x\n", c->t_s,
                out.speed_ref_rad_s * UNITS_RPM_PER_RAD_S, c->meas.speed_rad_s * UNITS_RPM_PER_RAD_S,
                c->meas.motor_torque_nm, cmd, shown, fb->statusword, out.flags | (fault ? CO_FLAG_FB_FAULT : 0u));
    }
}

/* Ends a SYNC period (control from its feedback) and, unless the duration is reached, sends the
 * next RPDO + SYNC. 0, or 1 to stop. */
static int end_period(dfw_co *c, const char *fault, uint64_t n_periods)
{
    if (c->awaiting) {
        control(c, fault);
        c->periods++;
        c->t_s = (double)c->periods * c->cfg->dt_s;
    }
    if (n_periods > 0 && c->periods >= n_periods) {
        return 1;
    }
    com_tx tx;
    if (c->o->hb_sim) { /* the period's share of the heartbeat before its RPDO and SYNC: a fixed order */
        com_heartbeat(&c->m, c->m.cfg.period_us, &tx);
        if (send_all(c, &tx) != 0) {
            return -1;
        }
    }
    const unsigned ev = com_process(&c->m, c->m.cfg.period_us, &tx);
    if (send_all(c, &tx) != 0 || report(c, ev) != 0) {
        return -1;
    }
    c->awaiting = c->m.syncs > 0;
    c->sync_ns = now_ns(c);
    return 0;
}

/* The master's heartbeat on the wall clock, whatever paces the periods (--heartbeat-clock sim:
 * end_period's). 0, or 1 to stop. */
static int heartbeat(dfw_co *c)
{
    if (c->o->hb_sim) {
        return 0;
    }
    const int64_t now = now_ns(c);
    const int64_t dt_us = (now - c->hb_ns) / 1000;
    c->hb_ns += dt_us * 1000;
    com_tx tx;
    com_heartbeat(&c->m, (uint64_t)(dt_us > 0 ? dt_us : 0), &tx);
    return send_all(c, &tx);
}

/* One received frame through the master; bus-off is a bus error. Returns the events, or -1. */
static int take_frame(dfw_co *c, const can_msg *f, unsigned *ev)
{
    if ((f->flags & CAN_MSG_ERR) != 0u) {
        can_socket_error_info e;
        if (can_socket_error_decode(f, &e) == 0 && e.bus_off) {
            return bus_error("receiving", -ENETUNREACH);
        }
        return 0;
    }
    com_tx tx;
    const unsigned got = com_rx(&c->m, f, &tx);
    if ((got & COM_EV_BOOTED) != 0u) { /* (again, after a reset): no SYNC of the old node awaited */
        c->awaiting = false;
        c->law_running = false;
    }
    if (send_all(c, &tx) != 0 || report(c, got) != 0) {
        return 1;
    }
    *ev |= got;
    return 0;
}

/* Lockstep pacing: wall time drives boot-up and SDO; in the cyclic phase each complete feedback
 * (or a feedback timeout) ends a period and the next SYNC goes out at once. */
static int run_lockstep(dfw_co *c, uint64_t n_periods)
{
    const int64_t fb_timeout_ns = llround(c->o->fb_timeout_ms * 1e6);
    int64_t last_ns = now_ns(c);
    char reason[96];
    while (!*c->stop) {
        const bool cyclic = c->m.phase == COM_PH_CYCLIC;
        const int64_t wait_ns = cyclic && c->awaiting ? c->sync_ns + fb_timeout_ns - now_ns(c) : CO_POLL_NS;
        can_msg f;
        const int rc = can_socket_recv(&c->sock, &f, NULL, wait_ns > 0 ? (wait_ns + 999) / 1000 : 0);
        if (rc < 0) {
            return bus_error("receiving", rc);
        }
        unsigned ev = 0;
        if ((rc == 1 && take_frame(c, &f, &ev) != 0) || heartbeat(c) != 0) {
            return 1;
        }
        int end = 0;
        if (c->m.phase != COM_PH_CYCLIC) { /* again after the frame: a node's reset ends the cyclic phase */
            const int64_t t = now_ns(c);
            com_tx tx;
            const unsigned pev = com_process(&c->m, (uint64_t)((t - last_ns) / 1000), &tx);
            last_ns = t;
            end = send_all(c, &tx) != 0 || report(c, pev) != 0 ? -1 : 0;
        } else if ((ev & COM_EV_FEEDBACK) != 0u || !c->awaiting) {
            end = end_period(c, NULL, n_periods);
        } else if (now_ns(c) - c->sync_ns >= fb_timeout_ns) {
            c->stale++;
            snprintf(reason, sizeof reason, "stale TPDO (none for %.0f ms)", c->o->fb_timeout_ms);
            end = end_period(c, reason, n_periods);
        }
        if (end != 0) {
            return end < 0 || flush_out(c) != 0;
        }
        if (flush_out(c) != 0) { /* the turn's frames in one call, before the next wait */
            return 1;
        }
    }
    return 0;
}

/* Realtime pacing: at each deadline the frames since the last, then one master period. */
static int run_realtime(dfw_co *c, uint64_t n_periods)
{
    const int64_t fb_timeout_ns = llround(c->o->fb_timeout_ms * 1e6);
    char reason[96];
    clk_start(c->clock);
    c->last_good_ns = c->clock->start_ns;
    while (!*c->stop) {
        if (clk_sleep(c->clock) != 0) {
            continue; /* a signal: re-check the stop flag */
        }
        const clk_tick t = clk_wake(c->clock);
        if (heartbeat(c) != 0) {
            return 1;
        }
        unsigned ev = 0;
        for (int i = 0; i < CO_DRAIN_MAX; i++) {
            can_msg f;
            const int rc = can_socket_recv(&c->sock, &f, NULL, 0);
            if (rc < 0) {
                return bus_error("receiving", rc);
            }
            if (rc == 0) {
                break;
            }
            if (take_frame(c, &f, &ev) != 0) {
                return 1;
            }
        }
        int end = 0;
        if (c->m.phase != COM_PH_CYCLIC) {
            com_tx tx;
            const unsigned pev = com_process(&c->m, c->m.cfg.period_us, &tx);
            end = send_all(c, &tx) != 0 || report(c, pev) != 0 ? -1 : 0;
        } else {
            c->last_good_ns = (ev & COM_EV_FEEDBACK) != 0u || !c->awaiting ? t.now_ns : c->last_good_ns;
            const char *fault = NULL;
            if (t.now_ns - c->last_good_ns > fb_timeout_ns) {
                c->stale++;
                snprintf(reason, sizeof reason, "stale TPDO (none for %.0f ms)", c->o->fb_timeout_ms);
                fault = reason;
            }
            end = end_period(c, fault, n_periods);
        }
        if (end != 0) {
            return end < 0 || flush_out(c) != 0;
        }
        if (flush_out(c) != 0) { /* the wake-up's heartbeat, RPDO and SYNC in one call */
            return 1;
        }
        (void)clk_work_done(c->clock);
    }
    return 0;
}

static int open_socket(dfw_co *c)
{
    const uint32_t n = c->m.cfg.node_id;
    /* the node's EMCY, TPDO1, TPDO2, SDO responses and heartbeat; exact 11-bit IDs */
    const can_filter_rule rules[] = {
        {0x080 + n, 0x7FF}, {0x180 + n, 0x7FF}, {0x280 + n, 0x7FF}, {0x580 + n, 0x7FF}, {0x700 + n, 0x7FF}};
    can_socket_opts so = can_socket_default_opts();
    so.filters = rules;
    so.n_filters = sizeof rules / sizeof rules[0];
    so.set_filters = true;
    so.err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL;
    return can_socket_open(&c->sock, c->o->iface, &so);
}

static void print_summary(const dfw_co *c)
{
    const com_master *m = &c->m;
    printf("drive-fw: summary syncs=%" PRIu64 " sent=%" PRIu64 " tpdo=%" PRIu64 " rejected=%" PRIu64 " stale=%" PRIu64
           " emcy=%" PRIu64 " fault_resets=%" PRIu64 " enables=%" PRIu64 " safe_entries=%" PRIu64 " resets=%" PRIu64
           " overruns=%" PRIu64 " tx_dropped=%" PRIu64 " t=%.3f s final_speed=%.2f rpm "
           "final_torque=%.1f N.m statusword=0x%04X %s%s\n",
           m->syncs, c->tx_frames, m->tpdo_rx, m->rx_rejected, c->stale, m->emcys, m->fault_resets, m->enables,
           c->law->safe_entries, c->law->resets, c->clock->overruns, c->sock.tx_dropped, c->t_s,
           c->meas.speed_rad_s * UNITS_RPM_PER_RAD_S, c->meas.motor_torque_nm, m->fb.statusword,
           com_state_name(m->fb.state), fw_in_safe_state(&c->law->fw) ? " SAFE" : "");
}

int dfw_co_open(dfw_co *c, const dfw_opts *o, dfw_law *law, const fw_config *cfg, clk_state *clock, FILE *csv,
                const volatile sig_atomic_t *stop)
{
    memset(c, 0, sizeof *c);
    *c = (dfw_co){.o = o, .law = law, .cfg = cfg, .clock = clock, .csv = csv, .stop = stop};
    c->hb_ns = now_ns(c);
    c->sock.fd = -1;
    com_config cc;
    com_config_defaults(&cc, (uint8_t)o->node_id);
    cc.master_id = (uint8_t)o->master_id;
    cc.mode = o->co_mode == DFW_CO_CSV ? COM_MODE_CSV : COM_MODE_CST;
    cc.period_us = (uint32_t)llround(cfg->dt_s * 1e6);
    cc.boot_timeout_us = (uint32_t)llround(o->start_timeout_ms * 1e3);
    if (com_init(&c->m, &cc) != 0) {
        fprintf(stderr, "drive-fw: --period-ms / --node-id: not a valid CANopen master set-up\n");
        return 2;
    }
    const int rc = open_socket(c);
    if (rc < 0) {
        char why[160];
        fprintf(stderr, "drive-fw: --iface %s: %s\n", o->iface, can_socket_open_why(rc, o->iface, why, sizeof why));
        return 1;
    }
    return 0;
}

int dfw_co_run(dfw_co *c)
{
    const dfw_opts *o = c->o;
    const uint64_t n_periods = o->duration_s > 0.0 ? (uint64_t)llround(o->duration_s / c->cfg->dt_s) : 0;
    const int status = o->lockstep ? run_lockstep(c, n_periods) : run_realtime(c, n_periods);
    if (!o->quiet) {
        print_summary(c);
    }
    can_socket_close(&c->sock);
    return status;
}
