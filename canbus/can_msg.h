/*
 * can_msg.h - one CAN frame as drillhil's bus and log layers pass it around
 * (classic, FD, RTR or error frame), independent of the kernel's structs.
 */
#ifndef DRILLHIL_CAN_MSG_H
#define DRILLHIL_CAN_MSG_H

#include <stdint.h>

#define CAN_MSG_EXT 0x01u /* 29-bit identifier */
#define CAN_MSG_RTR 0x02u /* remote request (classic only); len = requested DLC */
#define CAN_MSG_FD 0x04u  /* CAN FD frame (len 0..8, 12, 16, 20, 24, 32, 48, 64) */
#define CAN_MSG_BRS 0x08u /* FD: bit-rate switch */
#define CAN_MSG_ESI 0x10u /* FD: error state indicator */
#define CAN_MSG_ERR 0x20u /* error frame: id holds the CAN_ERR_* class bits, data the details */

#define CAN_MSG_MAX_LEN 64u

typedef struct {
    uint32_t id;   /* 11- or 29-bit identifier; error frames: class bits (linux/can/error.h) */
    uint8_t len;   /* data bytes: 0..8 classic, FD lengths as above */
    uint8_t flags; /* CAN_MSG_* */
    uint8_t data[CAN_MSG_MAX_LEN];
} can_msg;

#endif
