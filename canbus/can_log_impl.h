/*
 * can_log_impl.h - what the two halves of the candump -L parser share; not a public header
 * (callers use can_log.h). can_log.c holds the careful parser (every diagnostic), the
 * formatters and the stream reader; can_log_canonical.c the fast path for the line as candump
 * writes it, which can_log_parse tries first.
 */
#ifndef DRILLHIL_CAN_LOG_IMPL_H
#define DRILLHIL_CAN_LOG_IMPL_H

#include <stdbool.h>
#include <stdint.h>

#include "canbus/can_log.h"

#define CAN_LOG_ERR_FLAG 0x20000000u /* CAN_ERR_FLAG as candump writes it into the ID */
#define CAN_LOG_EFF_MASK 0x1FFFFFFFu
/* the largest time stamp, as int64 nanoseconds hold it: 9223372036.854775807 s */
#define CAN_LOG_MAX_SEC ((uint64_t)(INT64_MAX / 1000000000))
#define CAN_LOG_MAX_FRAC_NS ((uint32_t)(INT64_MAX - (int64_t)CAN_LOG_MAX_SEC * 1000000000))

/* A hex digit's value, -1 for any other byte: one load per digit (decode parses every data digit). */
static const signed char CAN_LOG_HEX[256] = {
    ['0'] = 1,  ['1'] = 2,  ['2'] = 3,  ['3'] = 4,  ['4'] = 5,  ['5'] = 6,  ['6'] = 7,  ['7'] = 8,
    ['8'] = 9,  ['9'] = 10, ['A'] = 11, ['B'] = 12, ['C'] = 13, ['D'] = 14, ['E'] = 15, ['F'] = 16,
    ['a'] = 11, ['b'] = 12, ['c'] = 13, ['d'] = 14, ['e'] = 15, ['f'] = 16,
}; /* value + 1: the table's zeros are the non-digits */

static inline int can_log_hexval(char c)
{
    return CAN_LOG_HEX[(unsigned char)c] - 1;
}

/* The fraction of a time stamp in nanoseconds. */
static inline uint32_t can_log_frac_ns(const can_log_time *t)
{
    return t->frac_digits == 9 ? t->frac : t->frac * 1000u;
}

/* Whether a parsed time stamp is within int64 nanoseconds. */
static inline bool can_log_time_in_range(const can_log_time *t)
{
    return t->sec < CAN_LOG_MAX_SEC || (t->sec == CAN_LOG_MAX_SEC && can_log_frac_ns(t) <= CAN_LOG_MAX_FRAC_NS);
}

#endif
