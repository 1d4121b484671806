/* iomap.c - see iomap.h. */
#include "sim/iomap.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "units.h"

typedef enum {
    Q_NONE,          /* counts, enums, flags, ratios: no conversion */
    Q_ANGULAR_SPEED, /* SI rad/s */
    Q_TORQUE,        /* SI N.m */
    Q_FORCE,         /* SI N */
    Q_ANGLE,         /* SI rad */
    Q_TIME,          /* SI s */
    Q_LENGTH,        /* SI m */
    Q_VELOCITY,      /* SI m/s */
} quantity;

typedef struct {
    const char *name;
    const char *default_binding;
    quantity q;
    bool required;
} port_info;

static const port_info ports[IOMAP_PORT_COUNT] = {
    [IOMAP_CMD_MODE] = {"cmd_mode", "TD_CMD.TD_CmdMode", Q_NONE, false},
    [IOMAP_CMD_TORQUE] = {"torque_cmd", "TD_CMD.TD_TorqueCmd", Q_TORQUE, true},
    [IOMAP_CMD_SPEED] = {"speed_cmd", "TD_CMD.TD_SpeedCmd", Q_ANGULAR_SPEED, false},
    [IOMAP_CTRL_REQUEST] = {"ctrl_request", "EMU_CTRL.EMU_Request", Q_NONE, false},
    [IOMAP_CTRL_WOB] = {"ctrl_wob", "EMU_CTRL.EMU_WOBSetpoint", Q_FORCE, false},
    [IOMAP_CTRL_FRICTION] = {"ctrl_friction_scale", "EMU_CTRL.EMU_FrictionScale", Q_NONE, false},
    [IOMAP_CTRL_INJECT] = {"ctrl_fault_inject", "EMU_CTRL.EMU_FaultInject", Q_NONE, false},
    [IOMAP_CTRL_SEQ] = {"ctrl_seq", "EMU_CTRL.EMU_CtrlCounter", Q_NONE, false},
    [IOMAP_SETPOINT] = {"setpoint", "TD_SETPOINT.TD_SetpointRpm", Q_ANGULAR_SPEED, false},
    [IOMAP_SETPOINT_SEQ] = {"setpoint_seq", "TD_SETPOINT.TD_SetpointSeq", Q_NONE, false},
    [IOMAP_FB_STATUS] = {"fb_status", "TD_FB.TD_FbStatus", Q_NONE, false},
    [IOMAP_FB_SPEED] = {"fb_speed", "TD_FB.TD_Speed", Q_ANGULAR_SPEED, true},
    [IOMAP_FB_TORQUE] = {"fb_torque", "TD_FB.TD_Torque", Q_TORQUE, false},
    [IOMAP_POS_ANGLE] = {"pos_angle", "TD_POS.TD_Angle", Q_ANGLE, false},
    [IOMAP_POS_REVOLUTIONS] = {"pos_revolutions", "TD_POS.TD_Revolutions", Q_NONE, false},
    [IOMAP_BIT_SPEED] = {"bit_speed", "BIT_STATE.BIT_Speed", Q_ANGULAR_SPEED, false},
    [IOMAP_BIT_TORQUE] = {"bit_torque", "BIT_STATE.BIT_Torque", Q_TORQUE, false},
    [IOMAP_BIT_STUCK] = {"bit_stuck", "BIT_STATE.BIT_Stuck", Q_NONE, false},
    [IOMAP_BIT_SSI] = {"bit_ssi", "BIT_STATE.BIT_SSI", Q_NONE, false},
    [IOMAP_AXIAL_WOB] = {"wob", "AXIAL_STATE.BIT_WOB", Q_FORCE, false},
    [IOMAP_AXIAL_ROP] = {"rop", "AXIAL_STATE.BIT_ROP", Q_VELOCITY, false},
    [IOMAP_AXIAL_DEPTH] = {"depth", "AXIAL_STATE.BIT_Depth", Q_LENGTH, false},
    [IOMAP_AXIAL_HOOK_LOAD] = {"hook_load", "AXIAL_STATE.HOOK_Load", Q_FORCE, false},
    [IOMAP_STATUS_STATE] = {"status_state", "EMU_STATUS.EMU_State", Q_NONE, false},
    [IOMAP_STATUS_FAULTS] = {"status_faults", "EMU_STATUS.EMU_Faults", Q_NONE, false},
    [IOMAP_STATUS_SIM_TIME] = {"status_sim_time", "EMU_STATUS.EMU_SimTime", Q_TIME, false},
    [IOMAP_STATUS_OVERRUNS] = {"status_overruns", "EMU_STATUS.EMU_Overruns", Q_NONE, false},
    [IOMAP_STATUS_RX_REJECTED] = {"status_rx_rejected", "EMU_STATUS.EMU_RxRejected", Q_NONE, false},
};

typedef struct {
    quantity q;
    const char *unit;
    double per_si; /* units per SI unit */
} unit_info;

static const unit_info units[] = {
    {Q_ANGULAR_SPEED, "rad/s", 1.0},
    {Q_ANGULAR_SPEED, "rpm", 30.0 / UNITS_PI},
    {Q_ANGULAR_SPEED, "1/min", 30.0 / UNITS_PI},
    {Q_ANGULAR_SPEED, "deg/s", 180.0 / UNITS_PI},
    {Q_TORQUE, "N.m", 1.0},
    {Q_TORQUE, "Nm", 1.0},
    {Q_TORQUE, "N*m", 1.0},
    {Q_TORQUE, "kN.m", 1e-3},
    {Q_TORQUE, "kNm", 1e-3},
    {Q_TORQUE, "kN*m", 1e-3},
    {Q_TORQUE, "ft.lbf", 0.7375621492772654},
    {Q_TORQUE, "lbf.ft", 0.7375621492772654},
    {Q_TORQUE, "kft.lbf", 7.375621492772654e-4},
    {Q_FORCE, "N", 1.0},
    {Q_FORCE, "kN", 1e-3},
    {Q_FORCE, "lbf", 0.2248089430997105},
    {Q_FORCE, "klbf", 2.248089430997105e-4},
    {Q_ANGLE, "rad", 1.0},
    {Q_ANGLE, "deg", 180.0 / UNITS_PI},
    {Q_ANGLE, "rev", 1.0 / UNITS_TWO_PI},
    {Q_TIME, "s", 1.0},
    {Q_TIME, "ms", 1e3},
    {Q_LENGTH, "m", 1.0},
    {Q_LENGTH, "ft", 1.0 / 0.3048},
    {Q_VELOCITY, "m/s", 1.0},
    {Q_VELOCITY, "m/h", 3600.0},
    {Q_VELOCITY, "ft/h", 3600.0 / 0.3048},
};

const char *iomap_port_name(iomap_port p)
{
    return (unsigned)p < IOMAP_PORT_COUNT ? ports[p].name : "?";
}

const char *iomap_port_default(iomap_port p)
{
    return (unsigned)p < IOMAP_PORT_COUNT ? ports[p].default_binding : "";
}

int iomap_port_from_name(const char *name)
{
    for (int p = 0; p < (int)IOMAP_PORT_COUNT; p++) {
        if (strcmp(ports[p].name, name) == 0) {
            return p;
        }
    }
    return -1;
}

void iomap_config_default(iomap_config *cfg)
{
    *cfg = (iomap_config){.e2e_check = true, .e2e_max_delta = 1};
}

/* The table's row of unit (NULL when it has none: unit names are unique in it). */
static const unit_info *unit_row(const char *unit)
{
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        if (strcmp(units[i].unit, unit) == 0) {
            return &units[i];
        }
    }
    return NULL;
}

static int unit_factor(quantity q, const char *unit, double *per_si)
{
    if (q == Q_NONE) {
        *per_si = 1.0;
        return 0;
    }
    const unit_info *u = unit_row(unit);
    if (u == NULL || u->q != q) {
        return -EINVAL;
    }
    *per_si = u->per_si;
    return 0;
}

int iomap_unit_convert(double v, const char *from, const char *to, double *out)
{
    if (from == NULL || to == NULL || out == NULL) {
        return -EINVAL;
    }
    if (strcmp(from, to) == 0) {
        *out = v;
        return 0;
    }
    const unit_info *f = unit_row(from);
    const unit_info *t = unit_row(to);
    if (f == NULL || t == NULL) {
        return -ENOENT;
    }
    if (f->q != t->q) {
        return -EDOM;
    }
    *out = v / f->per_si * t->per_si;
    return 0;
}

static int bind_port(iomap *m, const dbc_db *db, const iomap_config *cfg, iomap_port p, char *msg, size_t msg_len)
{
    const char *binding = cfg->binding[p][0] != '\0' ? cfg->binding[p] : ports[p].default_binding;
    iomap_binding *b = &m->port[p];
    *b = (iomap_binding){NULL, NULL, 0.0};
    if (strcmp(binding, "-") == 0) {
        if (ports[p].required) {
            snprintf(msg, msg_len, "iomap.%s: this port cannot be left unbound", ports[p].name);
            return -EINVAL;
        }
        return 0;
    }
    const char *dot = strchr(binding, '.');
    char msg_name[IOMAP_BINDING_MAX];
    if (dot == NULL || dot == binding || dot[1] == '\0' || (size_t)(dot - binding) >= sizeof msg_name) {
        snprintf(msg, msg_len, "iomap.%s = '%s': expected MESSAGE.SIGNAL", ports[p].name, binding);
        return -EINVAL;
    }
    memcpy(msg_name, binding, (size_t)(dot - binding));
    msg_name[dot - binding] = '\0';
    const bool explicit_binding = cfg->binding[p][0] != '\0';
    b->msg = dbc_message_by_name(db, msg_name);
    if (b->msg == NULL) {
        if (!explicit_binding && !ports[p].required) {
            return 0; /* a custom DBC without our optional message: the port stays unbound */
        }
        snprintf(msg, msg_len, "iomap.%s = '%s': the DBC has no message '%s'", ports[p].name, binding, msg_name);
        return -ENOENT;
    }
    b->sig = dbc_signal_by_name(b->msg, dot + 1);
    if (b->sig == NULL) {
        snprintf(msg, msg_len, "iomap.%s = '%s': message %s has no signal '%s'", ports[p].name, binding, msg_name,
                 dot + 1);
        return -ENOENT;
    }
    if (cfg->scale[p] > 0.0) {
        b->to_dbc = cfg->scale[p];
    } else if (unit_factor(ports[p].q, b->sig->unit, &b->to_dbc) < 0) {
        snprintf(msg, msg_len, "iomap.%s = '%s': unit '%s' has no known conversion; set iomap.%s_scale", ports[p].name,
                 binding, b->sig->unit, ports[p].name);
        return -EINVAL;
    }
    return 0;
}

/* All input ports of one kind must sit in one message: a frame is one event. */
static int input_message(const iomap *m, iomap_port first, iomap_port last, const dbc_message **out, char *msg,
                         size_t msg_len)
{
    *out = NULL;
    for (int p = (int)first; p <= (int)last; p++) {
        const dbc_message *pm = m->port[p].msg;
        if (pm == NULL) {
            continue;
        }
        if (*out != NULL && *out != pm) {
            snprintf(msg, msg_len, "iomap.%s: bound to %s, but the other ports of its kind are in %s", ports[p].name,
                     pm->name, (*out)->name);
            return -EINVAL;
        }
        *out = pm;
    }
    return 0;
}

static int add_tx(iomap *m, const dbc_message *tx_msg, double period_s, char *msg, size_t msg_len)
{
    for (size_t i = 0; i < m->n_tx; i++) {
        if (m->tx[i].msg == tx_msg) {
            return 0;
        }
    }
    if (m->n_tx == IOMAP_MAX_TX_MESSAGES) {
        snprintf(msg, msg_len, "iomap: more than %u output messages", IOMAP_MAX_TX_MESSAGES);
        return -EINVAL;
    }
    unsigned every = 1;
    if (tx_msg != m->fb_msg && tx_msg->cycle_time_ms > 0) {
        const double ratio = (double)tx_msg->cycle_time_ms * 1e-3 / period_s;
        const double whole = round(ratio);
        if (whole < 1.0 || fabs(ratio - whole) > 1e-9 * whole) {
            snprintf(msg, msg_len,
                     "iomap: message %s has GenMsgCycleTime %d ms, not a whole number of %.6g ms command periods",
                     tx_msg->name, tx_msg->cycle_time_ms, period_s * 1e3);
            return -EINVAL;
        }
        every = (unsigned)whole;
    }
    if (tx_msg->e2e && tx_msg->dlc != 8u) {
        snprintf(msg, msg_len, "iomap: E2E-protected message %s must have DLC 8", tx_msg->name);
        return -EINVAL;
    }
    const bool on_change = tx_msg == m->port[IOMAP_SETPOINT].msg;
    m->tx[m->n_tx++] = (iomap_tx){tx_msg, every, 0, on_change, NAN};
    return 0;
}

int iomap_init(iomap *m, const dbc_db *db, const iomap_config *cfg, double period_s, char *msg, size_t msg_len)
{
    *m = (iomap){.e2e_check = cfg->e2e_check,
                 .e2e_max_delta = cfg->e2e_max_delta,
                 .torque_limit_nm = cfg->torque_limit_nm,
                 .last_ctrl_seq = -1};
    e2e_rx_init(&m->cmd_e2e);
    e2e_rx_init(&m->ctrl_e2e);
    m->cmd_e2e.resync_frames = E2E_RESYNC_FRAMES;
    if (!(cfg->torque_limit_nm >= 0.0) || !isfinite(cfg->torque_limit_nm)) {
        snprintf(msg, msg_len, "iomap: torque limit %g N.m: must be finite and >= 0", cfg->torque_limit_nm);
        return -EINVAL;
    }
    if (cfg->e2e_max_delta < 1u || cfg->e2e_max_delta > E2E_MAX_DELTA_LIMIT) {
        snprintf(msg, msg_len, "iomap.e2e_max_delta = %u: must be 1..%u", cfg->e2e_max_delta, E2E_MAX_DELTA_LIMIT);
        return -EINVAL;
    }
    for (int p = 0; p < (int)IOMAP_PORT_COUNT; p++) {
        const int rc = bind_port(m, db, cfg, (iomap_port)p, msg, msg_len);
        if (rc < 0) {
            return rc;
        }
    }
    int rc = input_message(m, IOMAP_CMD_MODE, IOMAP_CMD_SPEED, &m->cmd_msg, msg, msg_len);
    if (rc == 0) {
        rc = input_message(m, IOMAP_CTRL_REQUEST, IOMAP_CTRL_SEQ, &m->ctrl_msg, msg, msg_len);
    }
    if (rc < 0) {
        return rc;
    }
    if (!(period_s > 0.0)) {
        period_s = (double)m->cmd_msg->cycle_time_ms * 1e-3;
        if (!(period_s > 0.0)) {
            snprintf(msg, msg_len, "iomap: command message %s has no GenMsgCycleTime; set loop.cmd_period",
                     m->cmd_msg->name);
            return -EINVAL;
        }
    }
    m->period_s = period_s;
    if (m->cmd_msg == m->ctrl_msg) {
        snprintf(msg, msg_len, "iomap: command and control ports share message %s", m->cmd_msg->name);
        return -EINVAL;
    }
    m->fb_msg = m->port[IOMAP_FB_SPEED].msg;
    for (int p = IOMAP_FIRST_OUTPUT; p < (int)IOMAP_PORT_COUNT; p++) {
        const dbc_message *om = m->port[p].msg;
        if (om == m->cmd_msg || (om != NULL && om == m->ctrl_msg)) {
            snprintf(msg, msg_len, "iomap.%s: output bound to input message %s", ports[p].name, om->name);
            return -EINVAL;
        }
        if (om != NULL && (rc = add_tx(m, om, period_s, msg, msg_len)) < 0) {
            return rc;
        }
    }
    return 0;
}

iomap_rx_kind iomap_classify(const iomap *m, const can_msg *frame)
{
    if ((frame->flags & (CAN_MSG_ERR | CAN_MSG_RTR)) != 0) {
        return IOMAP_RX_OTHER;
    }
    const bool ext = (frame->flags & CAN_MSG_EXT) != 0;
    if (frame->id == m->cmd_msg->id && ext == m->cmd_msg->extended) {
        return IOMAP_RX_COMMAND;
    }
    if (m->ctrl_msg != NULL && frame->id == m->ctrl_msg->id && ext == m->ctrl_msg->extended) {
        return IOMAP_RX_CONTROL;
    }
    return IOMAP_RX_OTHER;
}

/* SI value of an input port, or fallback when unbound. */
static double read_port(const iomap *m, iomap_port p, const can_msg *frame, double fallback)
{
    const iomap_binding *b = &m->port[p];
    double v;
    if (b->sig == NULL || dbc_signal_decode(b->sig, frame->data, frame->len, &v) < 0) {
        return fallback;
    }
    return v / b->to_dbc;
}

/* An enumerated input port: its value if it is a whole number in [0, max], else -1. */
static int read_enum(const iomap *m, iomap_port p, const can_msg *frame, int fallback, int max)
{
    const double v = read_port(m, p, frame, (double)fallback);
    const double whole = round(v);
    if (!(fabs(v - whole) < 1e-9) || whole < 0.0 || whole > (double)max) {
        return -1;
    }
    return (int)whole;
}

/* An input port's value in DBC units inside its signal's [min|max] (a [0|0] range means none). */
static bool in_range(const iomap *m, iomap_port p, double si)
{
    const iomap_binding *b = &m->port[p];
    if (!isfinite(si)) {
        return false;
    }
    if (b->sig == NULL || !(b->sig->max > b->sig->min)) {
        return true;
    }
    const double v = si * b->to_dbc;
    const double tol = 1e-9 * fmax(fabs(b->sig->min), fabs(b->sig->max)); /* the bounds' own rounding */
    return v >= b->sig->min - tol && v <= b->sig->max + tol;
}

/* The checks on a command's values, in the order of iomap_reject. */
static iomap_reject check_values(const iomap *m, const can_msg *frame, loop_command *cmd)
{
    const int mode = read_enum(m, IOMAP_CMD_MODE, frame, LOOP_MODE_TORQUE, LOOP_MODE_SPEED);
    if (mode < 0) {
        return IOMAP_REJECT_MODE;
    }
    cmd->mode = (loop_mode)mode;
    cmd->torque_nm = read_port(m, IOMAP_CMD_TORQUE, frame, 0.0);
    cmd->speed_rad_s = read_port(m, IOMAP_CMD_SPEED, frame, 0.0);
    if (!in_range(m, IOMAP_CMD_TORQUE, cmd->torque_nm) || !in_range(m, IOMAP_CMD_SPEED, cmd->speed_rad_s)) {
        return IOMAP_REJECT_RANGE;
    }
    if (m->torque_limit_nm > 0.0 && fabs(cmd->torque_nm) > m->torque_limit_nm) {
        return IOMAP_REJECT_LIMIT;
    }
    return IOMAP_REJECT_NONE;
}

static iomap_reject verdict_reject(e2e_verdict v)
{
    switch (v) {
    case E2E_BAD_CRC:
        return IOMAP_REJECT_CRC;
    case E2E_REPEATED:
        return IOMAP_REJECT_REPEATED;
    case E2E_WRONG_SEQUENCE:
        return IOMAP_REJECT_SEQUENCE;
    case E2E_OK:
        break;
    }
    return IOMAP_REJECT_NONE;
}

/* The cause of rejection of one command frame (NONE: accepted); the E2E state moves only
 * when the values pass (a trial copy is checked first). */
static iomap_reject command_verdict(iomap *m, const can_msg *frame, loop_command *cmd, e2e_verdict *verdict)
{
    if (frame->len < m->cmd_msg->dlc) {
        return IOMAP_REJECT_DLC;
    }
    e2e_rx_state trial = m->cmd_e2e;
    const bool protect = m->cmd_msg->e2e && m->e2e_check;
    if (protect) {
        *verdict = e2e_check(&trial, (uint16_t)frame->id, frame->data, m->e2e_max_delta);
        if (*verdict == E2E_BAD_CRC) {
            return IOMAP_REJECT_CRC;
        }
    }
    const iomap_reject values = check_values(m, frame, cmd);
    if (values != IOMAP_REJECT_NONE) {
        *verdict = E2E_OK; /* rejected for its values: the E2E state has not moved */
        return values;
    }
    m->cmd_e2e = trial;
    return verdict_reject(*verdict);
}

bool iomap_decode_command(iomap *m, const can_msg *frame, loop_command *cmd, e2e_verdict *verdict)
{
    *verdict = E2E_OK;
    m->last_reject = command_verdict(m, frame, cmd, verdict);
    m->rejects[m->last_reject]++;
    return m->last_reject == IOMAP_REJECT_NONE;
}

const char *iomap_reject_name(iomap_reject r)
{
    static const char *const names[IOMAP_REJECT_COUNT] = {"none",     "dlc",  "crc",   "repeated",
                                                          "sequence", "mode", "range", "limit"};
    return (unsigned)r < IOMAP_REJECT_COUNT ? names[r] : "?";
}

/* A control value: NaN (keep) when unbound or above its signal's maximum (the "keep" code). */
static double read_keep(const iomap *m, iomap_port p, const can_msg *frame)
{
    const iomap_binding *b = &m->port[p];
    const double v = read_port(m, p, frame, NAN);
    return b->sig != NULL && v * b->to_dbc > b->sig->max ? (double)NAN : v;
}

/* A control frame that is neither corrupted nor a repetition: with E2E its CRC and counter
 * (any step but 0 is a new request: a tool sends on demand), else the sequence port. */
static bool control_fresh(iomap *m, const can_msg *frame)
{
    if (m->ctrl_msg->e2e && m->e2e_check) {
        switch (e2e_check(&m->ctrl_e2e, (uint16_t)frame->id, frame->data, E2E_MAX_DELTA_LIMIT)) {
        case E2E_BAD_CRC:
            m->ctrl_rejected++;
            return false;
        case E2E_REPEATED:
            m->ctrl_repeats++;
            return false;
        case E2E_OK:
        case E2E_WRONG_SEQUENCE:
            return true;
        }
    }
    if (m->port[IOMAP_CTRL_SEQ].sig != NULL) {
        const int seq = read_enum(m, IOMAP_CTRL_SEQ, frame, 0, INT32_MAX);
        if (seq == m->last_ctrl_seq) {
            m->ctrl_repeats++;
            return false;
        }
        m->last_ctrl_seq = seq;
    }
    return true;
}

bool iomap_decode_control(iomap *m, const can_msg *frame, loop_control *ctrl)
{
    if (m->ctrl_msg == NULL || frame->len < m->ctrl_msg->dlc) {
        return false;
    }
    const int request = read_enum(m, IOMAP_CTRL_REQUEST, frame, LOOP_REQ_NOP, LOOP_REQ_PAUSE);
    const int inject = read_enum(m, IOMAP_CTRL_INJECT, frame, LOOP_INJECT_NONE, LOOP_INJECT_FREEZE_COUNTER);
    if (request < 0 || inject < 0) {
        return false;
    }
    if (!control_fresh(m, frame)) {
        return false;
    }
    ctrl->request = (loop_request)request;
    ctrl->fault_inject = (loop_fault_inject)inject;
    ctrl->wob_n = read_keep(m, IOMAP_CTRL_WOB, frame);
    ctrl->friction_scale = read_keep(m, IOMAP_CTRL_FRICTION, frame);
    return true;
}

static double port_value(iomap_port p, const loop_report *r)
{
    switch (p) {
    case IOMAP_SETPOINT:
        return plant_rad_s(r->setpoint_rpm);
    case IOMAP_FB_STATUS:
        return (double)r->fb_status;
    case IOMAP_FB_SPEED:
        return r->meas_speed_rad_s;
    case IOMAP_FB_TORQUE:
        return r->meas_torque_nm;
    case IOMAP_POS_ANGLE:
        return r->top_angle_rad;
    case IOMAP_POS_REVOLUTIONS:
        return (double)r->top_revolutions;
    case IOMAP_BIT_SPEED:
        return r->bit_speed_rad_s;
    case IOMAP_BIT_TORQUE:
        return r->bit_torque_nm;
    case IOMAP_BIT_STUCK:
        return r->bit_stuck ? 1.0 : 0.0;
    case IOMAP_BIT_SSI: /* the catalog has no not-available code for it: 0 while n/a (NaN) */
        return isnan(r->ssi) ? 0.0 : r->ssi;
    case IOMAP_AXIAL_WOB:
        return r->wob_n;
    case IOMAP_AXIAL_ROP:
        return r->rop_m_s;
    case IOMAP_AXIAL_DEPTH:
        return r->depth_m;
    case IOMAP_AXIAL_HOOK_LOAD:
        return r->hook_load_n;
    case IOMAP_STATUS_STATE:
        return (double)r->state;
    case IOMAP_STATUS_FAULTS:
        return (double)r->faults;
    case IOMAP_STATUS_SIM_TIME:
        return r->t_s;
    case IOMAP_STATUS_OVERRUNS:
        return (double)r->overruns;
    case IOMAP_STATUS_RX_REJECTED:
        return (double)r->rx_rejected;
    case IOMAP_SETPOINT_SEQ: /* the frame counter: encode_message's */
    case IOMAP_CMD_MODE:
    case IOMAP_CMD_TORQUE:
    case IOMAP_CMD_SPEED:
    case IOMAP_CTRL_REQUEST:
    case IOMAP_CTRL_WOB:
    case IOMAP_CTRL_FRICTION:
    case IOMAP_CTRL_INJECT:
    case IOMAP_CTRL_SEQ:
    case IOMAP_PORT_COUNT:
        break;
    }
    return 0.0;
}

/* Whether the angle within the revolution, [0, 2 pi) rad, is within half a raw step of a whole turn
 * on the wire: then it is sent as the next turn's start, angle 0 and one revolution more (the raw
 * value of the turn is out of a [0|turn) range: it was counted as saturated where the angle simply
 * wrapped, as a string resting a hair below 0 rad gives). Both ports follow the one decision,
 * whichever messages carry them. */
static bool angle_wraps(const iomap *m, const loop_report *r)
{
    const iomap_binding *b = &m->port[IOMAP_POS_ANGLE];
    if (b->msg == NULL) {
        return false;
    }
    const double turn = UNITS_TWO_PI * b->to_dbc;
    return fabs(turn - r->top_angle_rad * b->to_dbc) < 0.5 * fabs(b->sig->factor);
}

static void encode_message(iomap *m, iomap_tx *tx, const loop_report *r, can_msg *frame)
{
    *frame = (can_msg){.id = tx->msg->id,
                       .len = (uint8_t)tx->msg->dlc,
                       .flags = tx->msg->extended ? (uint8_t)CAN_MSG_EXT : (uint8_t)0};
    if (tx->on_change) {
        tx->counter = (uint8_t)(tx->counter + 1u); /* TD_SetpointSeq: modulo 256 */
    }
    const bool wrapped = angle_wraps(m, r);
    for (int p = IOMAP_FIRST_OUTPUT; p < (int)IOMAP_PORT_COUNT; p++) {
        const iomap_binding *b = &m->port[p];
        if (b->msg != tx->msg) {
            continue;
        }
        double v = p == IOMAP_SETPOINT_SEQ ? (double)tx->counter : port_value((iomap_port)p, r);
        if (wrapped && (p == IOMAP_POS_ANGLE || p == IOMAP_POS_REVOLUTIONS)) {
            v = p == IOMAP_POS_ANGLE ? 0.0 : v + 1.0;
        }
        if (dbc_signal_encode(b->sig, v * b->to_dbc, frame->data, frame->len) == DBC_SATURATED) {
            m->saturated++;
        }
    }
    if (!tx->msg->e2e) {
        return;
    }
    const bool is_fb = tx->msg == m->fb_msg;
    if (!(is_fb && r->fault_inject == LOOP_INJECT_FREEZE_COUNTER)) {
        tx->counter = (uint8_t)((tx->counter + 1u) & 0x0Fu);
    }
    e2e_set_counter(frame->data, tx->counter);
    e2e_protect((uint16_t)frame->id, frame->data);
    if (is_fb && r->fault_inject == LOOP_INJECT_CORRUPT_CRC) {
        frame->data[0] ^= 0xFFu;
    }
}

size_t iomap_encode_due(iomap *m, const loop_report *report, can_msg *out, size_t max)
{
    size_t n = 0;
    for (size_t i = 0; i < m->n_tx && n < max; i++) {
        iomap_tx *tx = &m->tx[i];
        const bool changed = tx->on_change &&
            (isnan(tx->last_setpoint_rpm) || fabs(report->setpoint_rpm - tx->last_setpoint_rpm) > 0.0);
        if (report->tick % tx->every_periods != 0 && !changed) {
            continue;
        }
        tx->last_setpoint_rpm = report->setpoint_rpm;
        if (tx->msg == m->fb_msg && report->fault_inject == LOOP_INJECT_DROP_FB) {
            continue;
        }
        encode_message(m, tx, report, &out[n++]);
    }
    return n;
}

const dbc_message *iomap_status_message(const iomap *m)
{
    return m->port[IOMAP_STATUS_STATE].msg;
}

bool iomap_encode_message(iomap *m, const dbc_message *msg, const loop_report *report, can_msg *out)
{
    for (size_t i = 0; i < m->n_tx; i++) {
        if (m->tx[i].msg == msg) {
            encode_message(m, &m->tx[i], report, out);
            return true;
        }
    }
    return false;
}

double iomap_port_through(const iomap *m, iomap_port p, double si)
{
    const iomap_binding *b = &m->port[p];
    uint8_t data[CAN_MSG_MAX_LEN] = {0};
    double v;
    if (b->sig == NULL || dbc_signal_encode(b->sig, si * b->to_dbc, data, sizeof data) < 0 ||
        dbc_signal_decode(b->sig, data, sizeof data, &v) < 0) {
        return si;
    }
    return v / b->to_dbc;
}
