/* co_node.c - see co_node.h. */
#include "canopen/co_node.h"

#include <errno.h>
#include <string.h>

#define MAX_OUT_PER_PROCESS (CO_PDO_COUNT + CO_EMCY_QUEUE) /* TPDOs, EMCYs */
#define MAX_OUT_PER_TICK (1u + CO_EMCY_QUEUE + 1u)         /* SDO abort, EMCYs, heartbeat */

static void power_on(co_node *n)
{
    const co_node_config *c = &n->cfg;
    co_od_defaults(&n->od, c->node_id, c->cycle_us, c->rated_torque_mnm);
    co_sdo_init(&n->sdo, c->node_id, c->sdo_timeout_us);
    co_nmt_init(&n->nmt, c->node_id);
    co_pdo_init(&n->pdo);
    co_emcy_init(&n->emcy);
    const cia402_config dc = {c->velocity_unit_rpm};
    cia402_init(&n->drive, &dc, &n->od);
    n->booted = false;
    n->was_fault = false;
}

int co_node_init(co_node *n, const co_node_config *cfg)
{
    if (cfg->node_id < 1 || cfg->node_id > 127 || cfg->cycle_us == 0 || !(cfg->velocity_unit_rpm > 0.0) ||
        cfg->sdo_timeout_us == 0) {
        return -EINVAL;
    }
    memset(n, 0, sizeof *n);
    n->cfg = *cfg;
    power_on(n);
    return 0;
}

static size_t bootup(co_node *n, can_msg *out, size_t max)
{
    if (max == 0) {
        return 0;
    }
    co_nmt_bootup(&n->nmt, out);
    n->booted = true;
    return 1;
}

size_t co_node_reset(co_node *n, can_msg *out, size_t max)
{
    power_on(n);
    return bootup(n, out, max);
}

static size_t nmt(co_node *n, const can_msg *f, can_msg *out, size_t max)
{
    const co_nmt_state before = n->nmt.state;
    switch (co_nmt_command(&n->nmt, f)) {
    case CO_NMT_RESET_NODE:
        return co_node_reset(n, out, max);
    case CO_NMT_RESET_COMM:
        co_od_reset_comm(&n->od, n->cfg.node_id);
        co_sdo_reset(&n->sdo);
        co_pdo_init(&n->pdo);
        return bootup(n, out, max);
    case CO_NMT_CHANGED:
        if (n->nmt.state == CO_NMT_OPERATIONAL && before != CO_NMT_OPERATIONAL) {
            co_pdo_init(&n->pdo); /* fresh deadlines and event TPDOs */
        } else if (n->nmt.state != CO_NMT_OPERATIONAL && before == CO_NMT_OPERATIONAL) {
            cia402_disable_voltage(&n->drive, &n->od);
        }
        return 0;
    case CO_NMT_NONE:
        return 0;
    }
    return 0;
}

static bool sdo_served(const co_node *n)
{
    return n->nmt.state == CO_NMT_PREOP || n->nmt.state == CO_NMT_OPERATIONAL;
}

size_t co_node_rx(co_node *n, const can_msg *f, bool *sync, can_msg *out, size_t max)
{
    *sync = false;
    if ((f->flags & (CAN_MSG_EXT | CAN_MSG_ERR | CAN_MSG_FD)) != 0) {
        return 0;
    }
    if (f->id == CO_NMT_ID) {
        return nmt(n, f, out, max);
    }
    if (f->id == (n->od.sync_cob_id & 0x7FFu)) {
        *sync = true;
        n->syncs++;
        if (n->nmt.state == CO_NMT_OPERATIONAL) {
            co_pdo_sync(&n->pdo, &n->od);
        }
        cia402_control(&n->drive, &n->od);
        return 0;
    }
    if (f->id == CO_SDO_RX + n->cfg.node_id) {
        if (!sdo_served(n) || max == 0 || !co_sdo_request(&n->sdo, &n->od, f, out)) {
            return 0;
        }
        cia402_control(&n->drive, &n->od); /* a controlword written by SDO acts at once */
        return 1;
    }
    if (co_nmt_heartbeat_rx(&n->nmt, &n->od, f)) {
        return 0;
    }
    if (n->nmt.state != CO_NMT_OPERATIONAL) {
        return 0;
    }
    const int rpdo = co_pdo_rx(&n->pdo, &n->od, f);
    if (rpdo >= 0) {
        cia402_control(&n->drive, &n->od); /* event RPDOs act at once; synchronous ones changed nothing yet */
    } else if (rpdo == CO_PDO_RX_SHORT) {
        co_emcy_raise(&n->emcy, &n->od, n->cfg.node_id, CO_EMCY_PDO_LENGTH, CO_ERR_REG_COMM);
    }
    return 0;
}

loop_command co_node_command(co_node *n, double period_s)
{
    /* the ramps advance to the end of the period this SYNC starts, once per period of the plant */
    const uint64_t to = n->periods + 1u;
    const double elapsed_s = to > n->ramp_to ? (double)(to - n->ramp_to) * period_s : 0.0;
    n->ramp_to = to;
    return cia402_command(&n->drive, &n->od, elapsed_s);
}

static bool emcy_allowed(const co_node *n)
{
    return n->nmt.state == CO_NMT_PREOP || n->nmt.state == CO_NMT_OPERATIONAL;
}

/* A fault with code: its EMCY (queued, when the NMT state allows EMCYs), FAULT REACTION ACTIVE. */
static void fault(co_node *n, uint16_t code)
{
    if (emcy_allowed(n)) {
        co_emcy_raise(&n->emcy, &n->od, n->cfg.node_id, code, CO_ERR_REG_COMM);
    } else {
        n->od.error_code = code;
        n->od.error_register |= CO_ERR_REG_GENERIC | CO_ERR_REG_COMM;
    }
    cia402_fault(&n->drive, &n->od);
}

/* The error register's bit for an error code's class (CiA 301 table 21: 0x2xxx current, 0x3xxx
 * voltage, 0x4xxx temperature, 0x8xxx communication); the generic bit alone for the others. */
static uint8_t register_bit(uint16_t code)
{
    switch (code >> 12) {
    case 0x2:
        return CO_ERR_REG_CURRENT;
    case 0x3:
        return CO_ERR_REG_VOLTAGE;
    case 0x4:
        return CO_ERR_REG_TEMPERATURE;
    case 0x8:
        return CO_ERR_REG_COMM;
    default:
        return 0;
    }
}

void co_node_fault(co_node *n, uint16_t code, can_msg *out)
{
    n->od.error_code = code;
    n->od.error_register |= (uint8_t)(CO_ERR_REG_GENERIC | register_bit(code));
    co_emcy_frame(&n->od, n->cfg.node_id, code, out);
    co_emcy_sent(&n->emcy);
    cia402_fault(&n->drive, &n->od);
}

/* A lost heartbeat or RPDO: the EMCY, then the reaction 0x6007 asks for. */
static void connection_lost(co_node *n, uint16_t code)
{
    switch (n->od.abort_option) {
    case 1:
        fault(n, code);
        return;
    case 2:
        cia402_disable_voltage(&n->drive, &n->od);
        break;
    case 3:
        cia402_quick_stop(&n->drive, &n->od);
        break;
    default:
        break;
    }
    if (emcy_allowed(n)) {
        co_emcy_raise(&n->emcy, &n->od, n->cfg.node_id, code, CO_ERR_REG_COMM);
    }
}

/* The "no error" EMCY once the drive left FAULT (a fault reset by RPDO, SDO or NMT). */
static void fault_left(co_node *n)
{
    const bool in_fault = cia402_in_fault(&n->drive);
    if (n->was_fault && !in_fault && emcy_allowed(n)) {
        co_emcy_clear(&n->emcy, &n->od, n->cfg.node_id);
    }
    n->was_fault = in_fault;
}

size_t co_node_tick(co_node *n, uint32_t dt_us, can_msg *out, size_t max)
{
    if (!n->booted || max < MAX_OUT_PER_TICK) {
        return 0;
    }
    size_t k = 0;
    if (co_sdo_process(&n->sdo, dt_us, &out[k])) {
        k++;
    }
    can_msg hb;
    const unsigned ev = co_nmt_process(&n->nmt, &n->od, dt_us, &hb);
    if ((ev & CO_NMT_EV_HB_LOST) != 0) {
        connection_lost(n, CO_EMCY_HEARTBEAT);
    }
    cia402_wall(&n->drive, &n->od, dt_us, n->cfg.cycle_us);
    fault_left(n);
    k += co_emcy_process(&n->emcy, &n->od, dt_us, &out[k], max - k - 1u);
    if ((ev & CO_NMT_EV_HEARTBEAT) != 0) {
        out[k++] = hb;
    }
    return k;
}

size_t co_node_process(co_node *n, const loop_report *r, can_msg *out, size_t max)
{
    if (!n->booted) {
        return bootup(n, out, max);
    }
    n->periods++;
    cia402_actuals(&n->drive, &n->od, r);
    cia402_period_end(&n->drive, &n->od);
    if (max < MAX_OUT_PER_PROCESS) {
        return 0;
    }
    if (n->nmt.state == CO_NMT_OPERATIONAL) {
        const unsigned lost = co_pdo_rx_lost(&n->pdo, &n->od, n->cfg.cycle_us);
        if (lost != 0 && n->drive.state == CIA402_OP_ENABLED) {
            connection_lost(n, CO_EMCY_RPDO_TIMEOUT);
        }
    }
    fault_left(n);
    size_t k = co_emcy_process(&n->emcy, &n->od, 0, out, max);
    if (n->nmt.state == CO_NMT_OPERATIONAL) {
        k += co_pdo_tx(&n->pdo, &n->od, n->cfg.cycle_us, &out[k], max - k);
    }
    return k;
}
