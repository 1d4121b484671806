/* rig.c - see rig.h. */
#include "run/rig.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "canopen/co_nmt.h"
#include "canopen/co_pdo.h"
#include "sim/frontend_dbc.h"

int rig_open(rig *r, const sim_config *sc, const hil_config *hc, const char *dbc_path, char *msg, size_t msg_len)
{
    memset(r, 0, sizeof *r);
    dbc_diag diag;
    int rc = dbc_load_file(&r->db, dbc_path, &diag);
    if (rc < 0) {
        dbc_diag_format(&diag, msg, msg_len);
        return rc;
    }
    r->db_loaded = true;
    if (r->db.n_messages == 0) {
        snprintf(msg, msg_len, "%s: the DBC defines no message (an empty catalog)", dbc_path);
        return -EINVAL;
    }
    iomap_config ic;
    loop_config lc;
    hil_iomap_config(hc, &ic);
    ic.torque_limit_nm = sc->drive.torque_max_nm; /* the emulated drive's limit */
    if ((rc = iomap_init(&r->map, &r->db, &ic, hc->cmd_period_s, msg, msg_len)) < 0 ||
        (rc = hil_loop_config(hc, sc, r->map.period_s, &lc, msg, msg_len)) < 0) {
        return rc;
    }
    plant_diag pd;
    if ((rc = plant_create(&sc->plant, sc->dt_s, &r->plant, &pd)) < 0) {
        plant_diag_format(&pd, msg, msg_len);
        return rc;
    }
    if ((rc = hil_check_work(lc.steps_per_period, plant_work(r->plant), msg, msg_len)) < 0) {
        return rc;
    }
    if ((rc = ssi_alloc(&r->meter, sc->ssi_window_s, r->map.period_s)) < 0) {
        snprintf(msg, msg_len,
                 rc == -ERANGE ? "sim.ssi_window = %g s is too many command periods of %g s"
                               : "out of memory for the SSI window (%g s of %g s periods)",
                 sc->ssi_window_s, r->map.period_s);
        return rc;
    }
    if ((rc = loop_init(&r->lp, &lc, r->plant, &r->meter)) < 0) {
        snprintf(msg, msg_len, "[loop]: values out of range for the loop");
        return rc;
    }
    frontend_dbc(&r->fe, &r->map);
    return 0;
}

int rig_use_cia402(rig *r, const sim_config *sc, const hil_config *hc, unsigned node_id, bool sim_supervision,
                   char *msg, size_t msg_len)
{
    const co_node_config cfg = {
        .node_id = (uint8_t)(node_id <= 127u ? node_id : 0u),
        .rated_torque_mnm = (uint32_t)llround(fmin(sc->drive.torque_max_nm * 1000.0, 4294967295.0)),
        .velocity_unit_rpm = hc->co_velocity_unit_rpm,
        .sdo_timeout_us = (uint32_t)llround(hc->co_sdo_timeout_s * 1e6),
    };
    const int rc = frontend_cia402(&r->fe, &r->co, cfg, r->map.period_s, sim_supervision);
    r->co_node_id = rc == 0 ? cfg.node_id : 0u;
    if (rc < 0) {
        snprintf(msg, msg_len, "--protocol cia402: node ID %u (1..127) or period %.9g s (whole microseconds) refused",
                 node_id, r->map.period_s);
    }
    return rc;
}

bf_config rig_fault_config(const rig *r, uint64_t seed)
{
    const iomap *map = &r->map;
    bf_config c = bf_config_of(map->fb_msg->id, frontend_period_s(&r->fe), seed);
    if (r->co_node_id != 0u) {
        c.fb_id = CO_TPDO1_ID + r->co_node_id;
        c.mute_id = CO_HEARTBEAT_ID + r->co_node_id;
        for (uint32_t i = 0; i < BF_RX_LOSS_IDS; i++) {
            c.rx_loss_id[i] = CO_RPDO1_ID + 0x100u * i + r->co_node_id;
        }
    } else if (map->port[IOMAP_BIT_SPEED].msg != NULL) {
        c.mute_id = map->port[IOMAP_BIT_SPEED].msg->id;
    }
    return c;
}

static int64_t monotonic_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t rig_period_cost_ns(const rig *r, const sim_config *sc)
{
    plant *p;
    plant_diag pd;
    const int rc = plant_create(&sc->plant, sc->dt_s, &p, &pd);
    if (rc < 0) {
        return rc;
    }
    const plant_input u = PLANT_INPUT_INIT;
    int64_t best = INT64_MAX;
    for (int k = 0; k < RIG_COST_PROBES; k++) {
        const int64_t t0 = monotonic_ns();
        for (unsigned i = 0; i < r->lp.cfg.steps_per_period; i++) {
            (void)plant_step(p, &u, sc->dt_s);
        }
        const int64_t t = monotonic_ns() - t0;
        best = t < best ? t : best;
    }
    plant_free(p);
    return best;
}

void rig_close(rig *r)
{
    plant_free(r->plant);
    ssi_free(&r->meter);
    if (r->db_loaded) {
        dbc_free(&r->db);
    }
    memset(r, 0, sizeof *r);
}
