/*
 * com_master.c - see com_master.h.
 */
#include "com_master.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "units.h"

/* CiA 301 function codes (COB-ID = code + node id) */
#define COB_NMT 0x000u
#define COB_SYNC 0x080u
#define COB_EMCY 0x080u
#define COB_TPDO1 0x180u
#define COB_RPDO1 0x200u
#define COB_TPDO2 0x280u
#define COB_RPDO2 0x300u
#define COB_SDO_TX 0x580u /* server -> client */
#define COB_SDO_RX 0x600u /* client -> server */
#define COB_HEARTBEAT 0x700u

#define NMT_START 0x01u
#define NMT_STATE_OPERATIONAL 0x05u
#define PDO_COB_INVALID 0x80000000u /* bit 31 of a PDO COB-ID: the PDO does not exist */

/* SDO command specifiers (byte 0) */
#define SDO_DOWNLOAD_EXP(n) ((uint8_t)(0x23u | ((4u - (n)) << 2))) /* expedited, size indicated */
#define SDO_DOWNLOAD_RESP 0x60u
#define SDO_UPLOAD_REQ 0x40u
#define SDO_CCS_MASK 0xE0u
#define SDO_UPLOAD_RESP 0x40u
#define SDO_EXPEDITED 0x02u
#define SDO_SIZE_SET 0x01u
#define SDO_ABORT 0x80u
#define SDO_ABORT_TIMEOUT 0x05040000u
#define SDO_ABORT_BAD_CS 0x05040001u

/* CiA 402 controlword commands */
#define CW_DISABLE_VOLTAGE 0x0000u
#define CW_SHUTDOWN 0x0006u
#define CW_SWITCH_ON 0x0007u
#define CW_ENABLE_OPERATION 0x000Fu
#define CW_FAULT_RESET 0x0080u

#define TPDO1_LEN 4u /* statusword u16, torque actual i16 */
#define TPDO2_LEN 6u /* statusword u16, velocity actual i32 */

/* One request of the configuration sequence. */
typedef struct sdo_req {
    uint16_t index;
    uint8_t subindex;
    uint8_t size; /* bytes of a download; 0 = an upload */
} sdo_req;

enum { STEP_RATED, STEP_PERIOD, STEP_HEARTBEAT, STEP_CONSUMER, STEP_UNUSED_RPDO, STEP_MODE, STEP_COUNT };

static const sdo_req sdo_seq[STEP_COUNT] = {
    [STEP_RATED] = {0x6076, 0, 0},    [STEP_PERIOD] = {0x1006, 0, 4},      [STEP_HEARTBEAT] = {0x1017, 0, 2},
    [STEP_CONSUMER] = {0x1016, 1, 4}, [STEP_UNUSED_RPDO] = {0x1400, 1, 4}, [STEP_MODE] = {0x6060, 0, 1},
};

void com_config_defaults(com_config *cfg, uint8_t node_id)
{
    /* timeouts [us]: boot-up 10 s, each SDO 1 s, the state walk 1 s */
    *cfg = (com_config){node_id, 127, COM_MODE_CST, 10000, 100, 100, 300, 10000000, 1000000, 1000000, 0.01};
}

static bool config_ok(const com_config *c)
{
    const bool ids = c->node_id >= 1 && c->node_id <= 127 && c->master_id >= 1 && c->master_id <= 127 &&
        c->master_id != c->node_id;
    const bool consumer = c->consumer_ms == 0 ||
        (c->master_heartbeat_ms > 0 && c->consumer_ms > c->master_heartbeat_ms);
    return ids && consumer && (c->mode == COM_MODE_CST || c->mode == COM_MODE_CSV) && c->period_us > 0 &&
        c->sdo_timeout_us > 0 && c->enable_timeout_us > 0 && isfinite(c->velocity_unit_rpm) &&
        c->velocity_unit_rpm > 0.0;
}

int com_init(com_master *m, const com_config *cfg)
{
    if (m == NULL || cfg == NULL || !config_ok(cfg)) {
        return -EINVAL;
    }
    memset(m, 0, sizeof *m);
    m->cfg = *cfg;
    m->phase = COM_PH_BOOT;
    m->walking = true;
    m->fb.state = COM_DS_UNKNOWN;
    return 0;
}

static void put_le(uint8_t *p, uint32_t v, unsigned n)
{
    for (unsigned i = 0; i < n; i++) {
        p[i] = (uint8_t)(v >> (8u * i));
    }
}

static uint32_t get_le(const uint8_t *p, unsigned n)
{
    uint32_t v = 0;
    for (unsigned i = 0; i < n; i++) {
        v |= (uint32_t)p[i] << (8u * i);
    }
    return v;
}

/* Appends a classic frame of len bytes; returns its data for the caller to fill. */
static uint8_t *push(com_tx *tx, uint32_t id, uint8_t len)
{
    if (tx->n >= COM_TX_MAX) {
        return NULL; /* cannot happen: no call queues more than COM_TX_MAX */
    }
    can_msg *f = &tx->frames[tx->n++];
    memset(f, 0, sizeof *f);
    f->id = id;
    f->len = len;
    return f->data;
}

static void push_sdo(com_tx *tx, const com_master *m, uint8_t cs, const sdo_req *r, uint32_t value)
{
    uint8_t *d = push(tx, COB_SDO_RX + m->cfg.node_id, 8);
    if (d != NULL) {
        d[0] = cs;
        put_le(d + 1, r->index, 2);
        d[3] = r->subindex;
        put_le(d + 4, value, 4);
    }
}

static unsigned fail(com_master *m, com_error_kind kind, const sdo_req *r, uint32_t code)
{
    m->phase = COM_PH_ERROR;
    m->error = (com_error){.kind = kind, .abort_code = code, .state = m->fb.state};
    if (r != NULL) {
        m->error.index = r->index;
        m->error.subindex = r->subindex;
    }
    return COM_EV_ERROR;
}

/* The request of step k, its index adjusted where the mode decides it. */
static sdo_req step_req(const com_master *m, unsigned k)
{
    sdo_req r = sdo_seq[k];
    if (k == STEP_UNUSED_RPDO && m->cfg.mode == COM_MODE_CST) {
        r.index = 0x1401; /* CST uses RPDO1: RPDO2 is switched off, so it is not monitored */
    }
    return r;
}

static uint32_t step_value(const com_master *m, unsigned k)
{
    const com_config *c = &m->cfg;
    switch (k) {
    case STEP_PERIOD:
        return c->period_us;
    case STEP_HEARTBEAT:
        return c->node_heartbeat_ms;
    case STEP_CONSUMER:
        return ((uint32_t)c->master_id << 16) | c->consumer_ms;
    case STEP_UNUSED_RPDO:
        return PDO_COB_INVALID | ((c->mode == COM_MODE_CST ? COB_RPDO2 : COB_RPDO1) + c->node_id);
    case STEP_MODE:
        return (uint32_t)c->mode;
    default:
        return 0;
    }
}

static void send_sdo_step(com_master *m, com_tx *tx)
{
    const sdo_req r = step_req(m, m->sdo_step);
    if (r.size == 0) {
        push_sdo(tx, m, SDO_UPLOAD_REQ, &r, 0);
    } else {
        push_sdo(tx, m, SDO_DOWNLOAD_EXP(r.size), &r, step_value(m, m->sdo_step));
    }
    m->sdo_pending = true;
    m->sdo_wait_us = 0;
}

/* An upload's expedited data: 0 with *v, or -1 for a reply this client does not take. */
static int upload_value(const can_msg *f, uint32_t *v)
{
    const uint8_t cs = f->data[0];
    if ((cs & SDO_CCS_MASK) != SDO_UPLOAD_RESP || (cs & SDO_EXPEDITED) == 0u) {
        return -1; /* a segmented upload of a 4-byte object is legal, but not asked for here */
    }
    const unsigned n = (cs & SDO_SIZE_SET) != 0u ? 4u - ((cs >> 2) & 3u) : 4u;
    *v = get_le(f->data + 4, n);
    return 0;
}

/* An SDO response to the request in flight; may queue the next step or NMT start. */
static unsigned on_sdo(com_master *m, const can_msg *f, com_tx *tx)
{
    const sdo_req r = step_req(m, m->sdo_step);
    if (m->phase != COM_PH_SDO || !m->sdo_pending) {
        return 0; /* not ours (another client) or late */
    }
    if (f->len != 8 || get_le(f->data + 1, 2) != r.index || f->data[3] != r.subindex) {
        return 0; /* a response to another client's request */
    }
    m->sdo_pending = false;
    if (f->data[0] == SDO_ABORT) {
        return fail(m, COM_ERR_SDO_ABORT, &r, get_le(f->data + 4, 4));
    }
    if (r.size == 0) {
        uint32_t v = 0;
        if (upload_value(f, &v) != 0 || v == 0u) {
            push_sdo(tx, m, SDO_ABORT, &r, SDO_ABORT_BAD_CS);
            return fail(m, COM_ERR_SDO_BAD_REPLY, &r, 0);
        }
        m->rated_torque_mnm = v;
    } else if (f->data[0] != SDO_DOWNLOAD_RESP) {
        push_sdo(tx, m, SDO_ABORT, &r, SDO_ABORT_BAD_CS);
        return fail(m, COM_ERR_SDO_BAD_REPLY, &r, 0);
    }
    m->sdo_step++;
    return 0;
}

com_drive_state com_state_of(uint16_t sw)
{
    if ((sw & 0x4Fu) == 0x00u) {
        return COM_DS_NOT_READY;
    }
    if ((sw & 0x4Fu) == 0x40u) {
        return COM_DS_SWITCH_ON_DISABLED;
    }
    if ((sw & 0x4Fu) == 0x0Fu) {
        return COM_DS_FAULT_REACTION;
    }
    if ((sw & 0x4Fu) == 0x08u) {
        return COM_DS_FAULT;
    }
    switch (sw & 0x6Fu) {
    case 0x21u:
        return COM_DS_READY;
    case 0x23u:
        return COM_DS_SWITCHED_ON;
    case 0x27u:
        return COM_DS_ENABLED;
    case 0x07u:
        return COM_DS_QUICK_STOP;
    default:
        return COM_DS_UNKNOWN;
    }
}

/* The complete feedback of a SYNC: state changes and the walk's timer. */
static unsigned on_feedback(com_master *m)
{
    const com_drive_state before = m->fb.state;
    m->fb.state = com_state_of(m->fb.statusword);
    unsigned ev = COM_EV_FEEDBACK;
    if (m->fb.state == COM_DS_ENABLED && m->walking) {
        m->walking = false;
        m->enables++;
        ev |= COM_EV_ENABLED;
    } else if (m->fb.state != COM_DS_ENABLED && !m->walking) {
        m->walking = true;
        m->phase_us = 0; /* the walk back gets its own enable timeout */
    }
    if (m->fb.state == COM_DS_FAULT && before != COM_DS_FAULT) {
        ev |= COM_EV_FAULT;
    }
    return ev;
}

static unsigned on_tpdo(com_master *m, const can_msg *f, bool second)
{
    if (f->len != (second ? TPDO2_LEN : TPDO1_LEN) || (f->flags & (CAN_MSG_RTR | CAN_MSG_FD)) != 0u) {
        m->rx_rejected++;
        return 0;
    }
    m->tpdo_rx++;
    m->fb.statusword = (uint16_t)get_le(f->data, 2);
    if (second) {
        const double raw = (double)(int32_t)get_le(f->data + 2, 4);
        m->fb.speed_rad_s = raw * m->cfg.velocity_unit_rpm / UNITS_RPM_PER_RAD_S;
        m->got_tpdo2 = true;
    } else {
        const double per_mille = (double)(int16_t)get_le(f->data + 2, 2);
        m->fb.motor_torque_nm = per_mille * (double)m->rated_torque_mnm * 1e-6;
        m->got_tpdo1 = true;
    }
    if (m->got_tpdo1 && m->got_tpdo2) {
        m->got_tpdo1 = m->got_tpdo2 = false;
        return on_feedback(m);
    }
    return 0;
}

static unsigned on_emcy(com_master *m, const can_msg *f)
{
    if (f->len < 3) {
        m->rx_rejected++;
        return 0;
    }
    m->emcy_code = (uint16_t)get_le(f->data, 2);
    m->emcy_register = f->data[2];
    m->emcys++;
    return COM_EV_EMCY;
}

static unsigned on_boot(com_master *m, const can_msg *f)
{
    if (f->len != 1 || f->data[0] != 0u) {
        return 0; /* a heartbeat: the state byte is not needed here */
    }
    if (m->phase != COM_PH_BOOT) { /* a reset node: configured again from the start (CiA 302-2's boot slave) */
        m->reboots++;
        m->walking = true;
        m->sync_due_now = false;
        m->got_tpdo1 = m->got_tpdo2 = false;
        m->fb.state = COM_DS_UNKNOWN;
    }
    m->phase = COM_PH_SDO;
    m->phase_us = 0;
    m->sdo_step = 0;
    m->sdo_pending = false;
    return COM_EV_BOOTED;
}

unsigned com_rx(com_master *m, const can_msg *f, com_tx *tx)
{
    tx->n = 0;
    if (m->phase == COM_PH_ERROR || (f->flags & (CAN_MSG_ERR | CAN_MSG_EXT)) != 0u) {
        return 0;
    }
    const uint32_t n = m->cfg.node_id;
    if (f->id == COB_HEARTBEAT + n) {
        return on_boot(m, f);
    }
    if (f->id == COB_SDO_TX + n) {
        return on_sdo(m, f, tx);
    }
    if (f->id == COB_EMCY + n) {
        return on_emcy(m, f);
    }
    if (m->phase == COM_PH_CYCLIC && (f->id == COB_TPDO1 + n || f->id == COB_TPDO2 + n)) {
        return on_tpdo(m, f, f->id == COB_TPDO2 + n);
    }
    return 0;
}

/* The controlword that moves the node one step towards OPERATION ENABLED. */
static uint16_t next_controlword(com_master *m)
{
    switch (m->fb.state) {
    case COM_DS_SWITCH_ON_DISABLED:
        return CW_SHUTDOWN;
    case COM_DS_READY:
        return CW_SWITCH_ON;
    case COM_DS_SWITCHED_ON:
    case COM_DS_ENABLED:
        return CW_ENABLE_OPERATION;
    case COM_DS_FAULT:
        if ((m->controlword & CW_FAULT_RESET) != 0u) {
            return CW_DISABLE_VOLTAGE; /* bit 7 low first: the reset is its rising edge */
        }
        m->fault_resets++;
        return CW_FAULT_RESET;
    case COM_DS_QUICK_STOP:
    case COM_DS_NOT_READY:
    case COM_DS_FAULT_REACTION:
    case COM_DS_UNKNOWN:
        break;
    }
    return CW_DISABLE_VOLTAGE;
}

static int32_t clamp_round(com_master *m, double v, double lo, double hi)
{
    if (!(v >= lo && v <= hi)) { /* NaN included: 0 would be as wrong, the limit is safer */
        m->saturated++;
        v = v > hi ? hi : lo;
    }
    return (int32_t)lround(v);
}

/* RPDO then SYNC: the RPDO acts in the period this SYNC starts. */
static void send_cycle(com_master *m, com_tx *tx)
{
    m->controlword = next_controlword(m);
    const bool on = m->fb.state == COM_DS_ENABLED;
    const uint32_t n = m->cfg.node_id;
    if (m->cfg.mode == COM_MODE_CST) {
        const double per_mille = on ? m->target * 1e6 / (double)m->rated_torque_mnm : 0.0;
        uint8_t *d = push(tx, COB_RPDO1 + n, 4);
        if (d != NULL) {
            put_le(d, m->controlword, 2);
            put_le(d + 2, (uint32_t)clamp_round(m, per_mille, INT16_MIN, INT16_MAX), 2);
        }
    } else {
        const double raw = on ? m->target * UNITS_RPM_PER_RAD_S / m->cfg.velocity_unit_rpm : 0.0;
        uint8_t *d = push(tx, COB_RPDO2 + n, 6);
        if (d != NULL) {
            put_le(d, m->controlword, 2);
            put_le(d + 2, (uint32_t)clamp_round(m, raw, INT32_MIN, INT32_MAX), 4);
        }
    }
    (void)push(tx, COB_SYNC, 0);
    m->got_tpdo1 = m->got_tpdo2 = false;
    m->syncs++;
}

/* The configuration's timers; queues the next request or NMT start. */
static unsigned process_sdo(com_master *m, com_tx *tx)
{
    if (m->sdo_pending) {
        if (m->sdo_wait_us >= m->cfg.sdo_timeout_us) {
            const sdo_req r = step_req(m, m->sdo_step);
            push_sdo(tx, m, SDO_ABORT, &r, SDO_ABORT_TIMEOUT);
            return fail(m, COM_ERR_SDO_TIMEOUT, &r, SDO_ABORT_TIMEOUT);
        }
        return 0;
    }
    if (m->sdo_step < STEP_COUNT) {
        send_sdo_step(m, tx);
        return 0;
    }
    uint8_t *d = push(tx, COB_NMT, 2);
    if (d != NULL) {
        d[0] = NMT_START;
        d[1] = m->cfg.node_id;
    }
    m->phase = COM_PH_CYCLIC;
    m->phase_us = 0;
    m->sync_due_now = true;
    return COM_EV_STARTED;
}

void com_heartbeat(com_master *m, uint64_t dt_us, com_tx *tx)
{
    tx->n = 0;
    const uint64_t hb_us = (uint64_t)m->cfg.master_heartbeat_ms * 1000u;
    if (hb_us == 0 || m->phase == COM_PH_BOOT || m->phase == COM_PH_ERROR) {
        return;
    }
    m->since_hb_us += dt_us;
    if (m->since_hb_us >= hb_us) {
        m->since_hb_us %= hb_us;
        uint8_t *d = push(tx, COB_HEARTBEAT + m->cfg.master_id, 1);
        if (d != NULL) {
            d[0] = NMT_STATE_OPERATIONAL;
        }
    }
}

unsigned com_process(com_master *m, uint64_t dt_us, com_tx *tx)
{
    tx->n = 0;
    if (m->phase == COM_PH_ERROR) {
        return 0;
    }
    m->phase_us += dt_us;
    m->sdo_wait_us += dt_us;
    switch (m->phase) {
    case COM_PH_BOOT:
        return m->cfg.boot_timeout_us > 0 && m->phase_us >= m->cfg.boot_timeout_us
            ? fail(m, COM_ERR_BOOT_TIMEOUT, NULL, 0)
            : 0;
    case COM_PH_SDO:
        return process_sdo(m, tx);
    case COM_PH_CYCLIC:
        break;
    case COM_PH_ERROR:
        return 0;
    }
    if (m->walking && m->phase_us > m->cfg.enable_timeout_us) {
        return fail(m, COM_ERR_ENABLE_TIMEOUT, NULL, 0);
    }
    m->since_sync_us += dt_us;
    if (m->sync_due_now || m->since_sync_us >= m->cfg.period_us) {
        m->sync_due_now = false;
        m->since_sync_us = m->since_sync_us >= m->cfg.period_us ? m->since_sync_us - m->cfg.period_us : 0;
        send_cycle(m, tx);
    }
    return 0;
}

void com_set_target(com_master *m, double value)
{
    m->target = value;
}

bool com_enabled(const com_master *m)
{
    return m->phase == COM_PH_CYCLIC && m->fb.state == COM_DS_ENABLED;
}

const char *com_state_name(com_drive_state s)
{
    switch (s) {
    case COM_DS_NOT_READY:
        return "NOT READY TO SWITCH ON";
    case COM_DS_SWITCH_ON_DISABLED:
        return "SWITCH ON DISABLED";
    case COM_DS_READY:
        return "READY TO SWITCH ON";
    case COM_DS_SWITCHED_ON:
        return "SWITCHED ON";
    case COM_DS_ENABLED:
        return "OPERATION ENABLED";
    case COM_DS_QUICK_STOP:
        return "QUICK STOP ACTIVE";
    case COM_DS_FAULT_REACTION:
        return "FAULT REACTION ACTIVE";
    case COM_DS_FAULT:
        return "FAULT";
    case COM_DS_UNKNOWN:
        break;
    }
    return "no statusword";
}

typedef struct code_name {
    uint32_t code;
    const char *name;
} code_name;

/* CiA 301, 7.2.4.3.17 */
static const code_name abort_names[] = {
    {0x05030000, "toggle bit not alternated"},
    {0x05040000, "SDO protocol timed out"},
    {0x05040001, "client/server command specifier not valid or unknown"},
    {0x05040005, "out of memory"},
    {0x06010000, "unsupported access to an object"},
    {0x06010001, "attempt to read a write-only object"},
    {0x06010002, "attempt to write a read-only object"},
    {0x06020000, "object does not exist in the object dictionary"},
    {0x06040041, "object cannot be mapped to the PDO"},
    {0x06040042, "the mapped objects would exceed the PDO length"},
    {0x06040043, "general parameter incompatibility"},
    {0x06040047, "general internal incompatibility in the device"},
    {0x06060000, "access failed due to a hardware error"},
    {0x06070010, "data type does not match, length of service parameter does not match"},
    {0x06070012, "data type does not match, length of service parameter too high"},
    {0x06070013, "data type does not match, length of service parameter too low"},
    {0x06090011, "sub-index does not exist"},
    {0x06090030, "invalid value for parameter"},
    {0x06090031, "value of parameter written too high"},
    {0x06090032, "value of parameter written too low"},
    {0x06090036, "maximum value is less than minimum value"},
    {0x060A0023, "resource not available: SDO connection"},
    {0x08000000, "general error"},
    {0x08000020, "data cannot be transferred or stored to the application"},
    {0x08000021, "data cannot be transferred or stored to the application because of local control"},
    {0x08000022, "data cannot be transferred or stored to the application because of the present device state"},
    {0x08000023, "no object dictionary present"},
};

/* CiA 301 / CiA 402 error codes a drive node sends */
static const code_name emcy_names[] = {
    {0x0000, "error reset or no error"},
    {0x8110, "CAN overrun"},
    {0x8120, "CAN in error passive mode"},
    {0x8130, "life guard or heartbeat error"},
    {0x8140, "recovered from bus-off"},
    {0x8210, "PDO not processed due to length error"},
    {0x8250, "RPDO timeout"},
    {0x8611, "following error"},
    {0x7500, "communication"},
    {0x6000, "software"},
    {0x5000, "device hardware"},
    {0x4000, "temperature"},
    {0x3000, "voltage"},
    {0x2000, "current"},
    {0x1000, "generic error"},
};

static const char *lookup(const code_name *t, size_t n, uint32_t code)
{
    for (size_t i = 0; i < n; i++) {
        if (t[i].code == code) {
            return t[i].name;
        }
    }
    return NULL;
}

const char *com_abort_name(uint32_t code)
{
    const char *s = lookup(abort_names, sizeof abort_names / sizeof abort_names[0], code);
    return s != NULL ? s : "unknown abort code";
}

const char *com_emcy_name(uint16_t code)
{
    const size_t n = sizeof emcy_names / sizeof emcy_names[0];
    const char *s = lookup(emcy_names, n, code);
    if (s == NULL) {
        s = lookup(emcy_names, n, code & 0xF000u); /* the class: the code's high nibble */
    }
    return s != NULL ? s : "device specific";
}

char *com_error_text(const com_master *m, char *buf, size_t size)
{
    const com_error *e = &m->error;
    switch (e->kind) {
    case COM_ERR_BOOT_TIMEOUT:
        snprintf(buf, size, "no boot-up of node %u", m->cfg.node_id);
        break;
    case COM_ERR_SDO_TIMEOUT:
        snprintf(buf, size, "no SDO response for 0x%04X:%02X (aborted with 0x%08X)", e->index, e->subindex,
                 SDO_ABORT_TIMEOUT);
        break;
    case COM_ERR_SDO_ABORT:
        snprintf(buf, size, "SDO abort 0x%08X (%s) on 0x%04X:%02X", (unsigned)e->abort_code,
                 com_abort_name(e->abort_code), e->index, e->subindex);
        break;
    case COM_ERR_SDO_BAD_REPLY:
        snprintf(buf, size, "SDO response for 0x%04X:%02X not usable (not expedited, or a zero rated torque)", e->index,
                 e->subindex);
        break;
    case COM_ERR_ENABLE_TIMEOUT:
        snprintf(buf, size, "OPERATION ENABLED not reached within %u ms (stuck in %s)",
                 (unsigned)(m->cfg.enable_timeout_us / 1000u), com_state_name(e->state));
        break;
    case COM_ERR_NONE:
        snprintf(buf, size, "no error");
        break;
    }
    return buf;
}
