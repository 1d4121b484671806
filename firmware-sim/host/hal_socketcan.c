/*
 * hal_socketcan.c - see hal_socketcan.h.
 */
#include "hal_socketcan.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include <linux/can.h>
#include <linux/can/error.h>

#include "units.h"

static int need_signal(const dbc_message *m, const char *name, const dbc_signal **out, const char **missing)
{
    *out = dbc_signal_by_name(m, name);
    if (*out == NULL) {
        *missing = name;
        return -ENOMSG;
    }
    return 0;
}

static int need_message(const dbc_db *db, const char *name, const dbc_message **out, const char **missing)
{
    *out = dbc_message_by_name(db, name);
    /* e2e_protect works on 8 bytes and an 11-bit ID: anything else is a DBC
     * this firmware was not written for. */
    if (*out == NULL || (*out)->dlc != 8u || (*out)->extended || !(*out)->e2e) {
        *missing = name;
        return -ENOMSG;
    }
    return 0;
}

int hal_can_open(hal_can *h, const char *iface, const dbc_db *db, uint8_t max_delta, bool with_setpoint,
                 const char **missing)
{
    const char *dummy = NULL;
    if (missing == NULL) {
        missing = &dummy;
    }
    if (h == NULL || iface == NULL || db == NULL) {
        return -EINVAL;
    }
    memset(h, 0, sizeof *h);
    h->sock.fd = -1;
    int rc = need_message(db, "TD_CMD", &h->cmd, missing);
    if (rc == 0)
        rc = need_message(db, "TD_FB", &h->fb, missing);
    if (rc == 0)
        rc = need_signal(h->cmd, "TD_CmdMode", &h->cmd_mode, missing);
    if (rc == 0)
        rc = need_signal(h->cmd, "TD_TorqueCmd", &h->cmd_torque, missing);
    if (rc == 0)
        rc = need_signal(h->cmd, "TD_SpeedCmd", &h->cmd_speed, missing);
    if (rc == 0)
        rc = need_signal(h->fb, "TD_FbStatus", &h->fb_status, missing);
    if (rc == 0)
        rc = need_signal(h->fb, "TD_Speed", &h->fb_speed, missing);
    if (rc == 0)
        rc = need_signal(h->fb, "TD_Torque", &h->fb_torque, missing);
    if (rc != 0) {
        return rc;
    }
    bool have_torque = false;
    for (size_t i = 0; i < h->cmd_mode->n_values; i++) {
        if (strcmp(h->cmd_mode->values[i].name, "TORQUE") == 0) {
            h->mode_torque = (double)h->cmd_mode->values[i].value;
            have_torque = true;
            break;
        }
    }
    if (!have_torque) {
        *missing = "TD_CmdMode value TORQUE";
        return -ENOMSG;
    }
    h->max_delta = max_delta;
    e2e_rx_init(&h->rx);

    can_filter_rule rules[2] = {{.id = h->fb->id, .mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};
    if (with_setpoint) {
        h->setpoint = dbc_message_by_name(db, "TD_SETPOINT");
        if (h->setpoint == NULL || h->setpoint->extended) {
            *missing = "TD_SETPOINT";
            return -ENOMSG;
        }
        if (need_signal(h->setpoint, "TD_SetpointRpm", &h->setpoint_rpm, missing) != 0) {
            return -ENOMSG;
        }
        rules[1] = (can_filter_rule){.id = h->setpoint->id, .mask = rules[0].mask};
    }
    can_socket_opts o = can_socket_default_opts();
    o.filters = rules;
    o.n_filters = with_setpoint ? 2u : 1u;
    o.set_filters = true;
    /* Bus-off is counted and survived, controller state changes are received and
     * ignored (vcan never produces either; a bench can0 may, canerrsim injects them). */
    o.err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL;
    return can_socket_open(&h->sock, iface, &o);
}

int hal_can_send_cmd(hal_can *h, double torque_nm, double speed_ref_rad_s)
{
    if (h == NULL || isnan(torque_nm) || isnan(speed_ref_rad_s)) {
        return -EINVAL;
    }
    can_msg m = {.id = h->cmd->id, .len = 8, .flags = 0};
    int saturated = 0;
    int rc = dbc_signal_encode(h->cmd_mode, h->mode_torque, m.data, 8);
    if (rc >= 0) {
        rc = dbc_signal_encode(h->cmd_torque, torque_nm, m.data, 8);
        saturated |= rc == DBC_SATURATED;
    }
    if (rc >= 0) {
        rc = dbc_signal_encode(h->cmd_speed, speed_ref_rad_s * UNITS_RPM_PER_RAD_S, m.data, 8);
        saturated |= rc == DBC_SATURATED;
    }
    if (rc < 0) {
        return rc;
    }
    e2e_set_counter(m.data, h->tx_counter);
    e2e_protect((uint16_t)h->cmd->id, m.data);
    rc = can_socket_send(&h->sock, &m, HAL_SEND_WAIT_US);
    if (rc == -ENETDOWN) {
        h->net_down++;
    }
    if (rc < 0) {
        return rc;
    }
    h->tx_counter = (uint8_t)((h->tx_counter + 1u) & 0x0Fu);
    h->tx_frames++;
    h->tx_saturated += (uint64_t)saturated;
    return 0;
}

int hal_can_recv_fb(hal_can *h, hal_feedback *fb, int64_t timeout_us)
{
    if (h == NULL || fb == NULL) {
        return -EINVAL;
    }
    can_msg m;
    int rc = can_socket_recv(&h->sock, &m, NULL, timeout_us);
    if (rc == -ENETDOWN) {
        h->net_down++;
        return HAL_RX_BUS_EVENT;
    }
    if (rc <= 0) {
        return rc;
    }
    if (m.flags & CAN_MSG_ERR) {
        can_socket_error_info e;
        if (can_socket_error_decode(&m, &e) == 0 && e.bus_off) {
            h->bus_off++;
            return HAL_RX_BUS_EVENT;
        }
        return 0;
    }
    /* The kernel filter passes only the TD_FB identifier, and TD_SETPOINT when asked for. */
    if (h->setpoint != NULL && m.id == h->setpoint->id && (m.flags & CAN_MSG_RTR) == 0) {
        double rpm;
        if (dbc_signal_decode(h->setpoint_rpm, m.data, m.len, &rpm) == 0 && isfinite(rpm)) {
            h->last_setpoint_rpm = rpm;
            h->have_setpoint = true;
        }
        return 2;
    }
    memset(fb, 0, sizeof *fb);
    if (h->have_good && m.len == 8u && (m.flags & (CAN_MSG_FD | CAN_MSG_RTR | CAN_MSG_EXT)) == 0 &&
        memcmp(m.data, h->last_good, 8) == 0) {
        fb->verdict = HAL_FB_DUPLICATE; /* AUTOSAR E2E's REPEATED with the same data: no new data */
        fb->counter = e2e_counter(m.data);
        h->rx_duplicates++;
        return 1;
    }
    h->rx_frames++;
    if (m.len != 8u || (m.flags & (CAN_MSG_FD | CAN_MSG_RTR | CAN_MSG_EXT)) != 0) {
        fb->verdict = HAL_FB_BAD_LENGTH;
        h->rx_rejected++;
        return 1;
    }
    fb->counter = e2e_counter(m.data);
    switch (e2e_check(&h->rx, (uint16_t)h->fb->id, m.data, h->max_delta)) {
    case E2E_OK:
        fb->verdict = HAL_FB_OK;
        break;
    case E2E_BAD_CRC:
        fb->verdict = HAL_FB_BAD_CRC;
        break;
    case E2E_REPEATED:
        fb->verdict = HAL_FB_REPEATED;
        break;
    case E2E_WRONG_SEQUENCE:
        fb->verdict = HAL_FB_WRONG_SEQUENCE;
        break;
    default:
        fb->verdict = HAL_FB_BAD_CRC;
        break;
    }
    if (fb->verdict != HAL_FB_OK) {
        h->rx_rejected++;
        return 1;
    }
    memcpy(h->last_good, m.data, 8);
    h->have_good = true;
    uint64_t raw = 0;
    double rpm = 0.0;
    /* The signals lie inside the 8 bytes checked above: these cannot fail. */
    (void)dbc_signal_decode_raw(h->fb_status, m.data, 8, &raw);
    (void)dbc_signal_decode(h->fb_speed, m.data, 8, &rpm);
    (void)dbc_signal_decode(h->fb_torque, m.data, 8, &fb->torque_nm);
    fb->status = (unsigned)raw;
    fb->speed_rad_s = rpm / UNITS_RPM_PER_RAD_S;
    return 1;
}

void hal_can_close(hal_can *h)
{
    if (h != NULL) {
        can_socket_close(&h->sock);
    }
}

const char *hal_fb_verdict_name(hal_fb_verdict v)
{
    switch (v) {
    case HAL_FB_OK:
        return "OK";
    case HAL_FB_BAD_LENGTH:
        return "BAD_LENGTH";
    case HAL_FB_BAD_CRC:
        return "BAD_CRC";
    case HAL_FB_REPEATED:
        return "REPEATED";
    case HAL_FB_WRONG_SEQUENCE:
        return "WRONG_SEQUENCE";
    case HAL_FB_DUPLICATE:
        return "DUPLICATE";
    }
    return "?";
}
