/*
 * can_bits.h - how many bit times a frame occupies on the bus, worst case (every
 * bit-stuffing opportunity taken), for bus-load figures.
 *
 * Classic CAN (ISO 11898-1), after Davis, Burns, Bril, Lukkien, "Controller Area
 * Network (CAN) schedulability analysis: Refuted, revisited and revised", Real-Time
 * Systems 35 (2007), eq. (3):
 *     bits = g + 8n + 13 + floor((g + 8n - 1) / 4)
 * n = data bytes (0 for a remote request), g = 34 for an 11-bit ID, 54 for a 29-bit ID.
 * g + 8n bits (SOF to the end of the CRC) are subject to stuffing: at most one stuff bit
 * per 4 bits after the first; the 13 are CRC delimiter, ACK slot and delimiter, 7 EOF and
 * the 3-bit interframe space. 8 bytes, 11-bit ID: 135 bits; 29-bit ID: 160 bits.
 *
 * CAN FD (ISO 11898-1:2015 field layout), an upper bound in the same spirit:
 *   arbitration phase (nominal rate): SOF, ID, RRS, IDE, FDF, res, BRS = 17 bits (11-bit ID)
 *     or 36 (29-bit: SOF, 11, SRR, IDE, 18, RRS, FDF, res, BRS);
 *   data phase (data rate when BRS is set): ESI, 4 DLC, 8n data; the dynamically stuffed
 *     part (arbitration + ESI + DLC + data) gets floor((bits - 1) / 4) stuff bits, counted
 *     in the data phase; then the 4-bit stuff count and the CRC (17 bits for n <= 16, 21
 *     above) with their fixed stuff bits (one before the stuff count and one after every
 *     4 bits: 6 for CRC-17, 7 for CRC-21);
 *   back at the nominal rate: CRC delimiter, ACK slot and delimiter, 7 EOF, 3 IFS = 13.
 * Without BRS the whole frame runs at the nominal rate.
 *
 * Error frames (CAN_MSG_ERR) are the controller's reports, not bus traffic: 0 bits.
 * Pure functions, no allocation.
 */
#ifndef DRILLHIL_CAN_BITS_H
#define DRILLHIL_CAN_BITS_H

#include <stdint.h>

#include "canbus/can_msg.h"

/** Bit counts of one frame: nominal at the arbitration bit rate, data at the data bit rate
 * (0 unless an FD frame with BRS). */
typedef struct {
    uint32_t nominal;
    uint32_t data;
} can_bits;

/** Worst-case bit counts of msg (formulas above). Returns 0, or -EINVAL on NULL or a length
 * the frame type cannot have (classic > 8, FD not one of 0..8, 12, 16, 20, 24, 32, 48, 64). */
int can_bits_frame(const can_msg *msg, can_bits *out);

/** Time on the bus in ns at the given bit rates (bit/s, both > 0): nominal / bitrate +
 * data / data_bitrate, rounded up. 0 when a rate is 0. */
uint64_t can_bits_time_ns(can_bits b, uint32_t bitrate, uint32_t data_bitrate);

#endif
