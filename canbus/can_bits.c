/*
 * can_bits.c - worst-case frame bit lengths (formulas and sources in can_bits.h).
 */
#include "canbus/can_bits.h"

#include <errno.h>
#include <stddef.h>

static int fd_len_valid(unsigned len)
{
    return len <= 8u || len == 12u || len == 16u || len == 20u || len == 24u || len == 32u || len == 48u || len == 64u;
}

static void classic_bits(const can_msg *msg, can_bits *out)
{
    const uint32_t g = (msg->flags & CAN_MSG_EXT) ? 54u : 34u;
    const uint32_t n = (msg->flags & CAN_MSG_RTR) ? 0u : msg->len;
    const uint32_t stuffed = g + 8u * n;
    out->nominal = stuffed + 13u + (stuffed - 1u) / 4u;
    out->data = 0;
}

static void fd_bits(const can_msg *msg, can_bits *out)
{
    const uint32_t arb = (msg->flags & CAN_MSG_EXT) ? 36u : 17u;
    const uint32_t body = 1u + 4u + 8u * msg->len; /* ESI, DLC, data */
    const uint32_t dyn_stuff = (arb + body - 1u) / 4u;
    const uint32_t crc = msg->len <= 16u ? 17u + 4u + 6u : 21u + 4u + 7u; /* with stuff count and fixed stuff bits */
    const uint32_t data_phase = body + dyn_stuff + crc;
    if (msg->flags & CAN_MSG_BRS) {
        out->nominal = arb + 13u;
        out->data = data_phase;
    } else {
        out->nominal = arb + data_phase + 13u;
        out->data = 0;
    }
}

int can_bits_frame(const can_msg *msg, can_bits *out)
{
    if (msg == NULL || out == NULL) {
        return -EINVAL;
    }
    if (msg->flags & CAN_MSG_ERR) {
        out->nominal = 0;
        out->data = 0;
        return 0;
    }
    if (msg->flags & CAN_MSG_FD) {
        if (!fd_len_valid(msg->len)) {
            return -EINVAL;
        }
        fd_bits(msg, out);
        return 0;
    }
    if (msg->len > 8u) {
        return -EINVAL;
    }
    classic_bits(msg, out);
    return 0;
}

uint64_t can_bits_time_ns(can_bits b, uint32_t bitrate, uint32_t data_bitrate)
{
    if (bitrate == 0 || data_bitrate == 0) {
        return 0;
    }
    /* Common denominator bitrate * data_bitrate keeps it exact before the one rounding. */
    const uint64_t den = (uint64_t)bitrate * data_bitrate;
    const uint64_t num = ((uint64_t)b.nominal * data_bitrate + (uint64_t)b.data * bitrate) * 1000000000u;
    return (num + den - 1u) / den;
}
