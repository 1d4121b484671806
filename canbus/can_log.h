/*
 * can_log.h - candump -L log lines <-> frames.
 *
 * Format (can-utils candump -L, accepted by canplayer):
 *   (1436509052.249713) vcan0 123#DEADBEEF
 *   (SECONDS.FRACTION) IFACE FRAME
 * FRAME is one of
 *   123#11223344        classic, 3 hex digits = 11-bit ID, 0..8 data bytes
 *   1ABCDEF0#11         8 hex digits = 29-bit ID
 *   123#R   123#R5      remote request, optional DLC digit 0..8
 *   123##1112233        CAN FD: one flags nibble (1 BRS, 2 ESI, 4 FDF) then data
 *   20000040#0000000000000000   error frame: ID with CAN_ERR_FLAG 0x20000000
 * Data bytes may be separated by '.' on input (as cansend accepts); output has none.
 * The fraction has 6 or 9 digits, kept so that a line formats back identically;
 * so are the seconds' digits (candump writes 10). A time stamp must fit int64
 * nanoseconds (at most 9223372036.854775807 s, year 2262): every tool reads the same
 * stamps (can_log_time_ns) and refuses the same ones.
 *
 * Policy: empty lines and lines whose first non-blank character is '#' are
 * comments (no record); trailing blanks and a CR are ignored; anything else
 * after the frame is an error, and so is a NUL byte anywhere in the line. The
 * readers (can_log_read, src/inspect/trace_reader) refuse a line longer than
 * CAN_LOG_LINE_MAX - 1 characters alike.
 *
 * Return values: a count of records or a negative errno, never both in one:
 *   can_log_parse   1 record, 0 comment or blank line, < 0 error
 *   can_log_read    1 record, 0 end of file (comment lines are skipped), < 0 error
 *   can_log_format* the length written, < 0 error
 * Error codes:
 *   -EBADMSG   malformed line: the can_log_diag says which problem, at which column
 *   -EMSGSIZE  can_log_read: a line longer than the reader's buffer (consumed entirely)
 *   -EIO       can_log_read: read error of the stream (the diag holds its errno)
 *   -ENOSPC    can_log_format*: the buffer is too small
 *   -EINVAL    a NULL argument, a reader without a buffer, or a record that cannot be written
 *
 * No allocation: parse and format work on caller buffers.
 */
#ifndef DRILLHIL_CAN_LOG_H
#define DRILLHIL_CAN_LOG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "canbus/can_msg.h"

/** What is wrong with a line (can_log_diag.kind). */
typedef enum {
    CAN_LOG_DIAG_NONE,       /* no problem (the call succeeded) */
    CAN_LOG_DIAG_TIME,       /* missing or malformed "(seconds.fraction)" */
    CAN_LOG_DIAG_IFACE,      /* missing or too long interface name */
    CAN_LOG_DIAG_ID,         /* ID not 3 or 8 hex digits, or out of range */
    CAN_LOG_DIAG_SEP,        /* no '#' after the ID */
    CAN_LOG_DIAG_HEX,        /* bad hex digit or odd number of data digits */
    CAN_LOG_DIAG_LEN,        /* too many data bytes / invalid FD length / bad RTR DLC */
    CAN_LOG_DIAG_TRAILING,   /* characters after the frame */
    CAN_LOG_DIAG_NUL,        /* a NUL byte in the line */
    CAN_LOG_DIAG_TOOLONG,    /* line longer than the reader's buffer (-EMSGSIZE) */
    CAN_LOG_DIAG_READ,       /* read error of the stream (-EIO) */
    CAN_LOG_DIAG_TIME_RANGE, /* a time stamp beyond int64 nanoseconds */
} can_log_diag_kind;

/** Where and why a line was refused; line and col are 1-based, 0 when unknown. */
typedef struct {
    can_log_diag_kind kind;
    unsigned long line; /* can_log_read: the line's number; can_log_parse leaves it 0 */
    size_t col;         /* the column of the problem; 0 for CAN_LOG_DIAG_READ */
    int sys_errno;      /* CAN_LOG_DIAG_READ: errno of the failed read, else 0 */
} can_log_diag;

#define CAN_LOG_IFNAME_MAX 16u /* IFNAMSIZ, NUL included */
#define CAN_LOG_LINE_MAX 4096u /* a reader's line buffer, NUL included: longer lines are errors */

/** Timestamp as written: sec . frac with frac_digits (6 or 9) and sec_digits (leading zeros kept). */
typedef struct {
    uint64_t sec;
    uint32_t frac;
    uint8_t frac_digits;
    uint8_t sec_digits;
} can_log_time;

typedef struct {
    can_log_time t;
    char iface[CAN_LOG_IFNAME_MAX];
    can_msg msg;
} can_log_record;

/** Seconds as a double (loses sub-microsecond digits of large epochs; display only). */
double can_log_time_seconds(const can_log_time *t);

/** Nanoseconds since the epoch, exactly, of a time stamp can_log_parse accepted (any such
 * stamp fits); INT64_MAX for one beyond that (not a parsed one). */
int64_t can_log_time_ns(const can_log_time *t);

/**
 * Parse one line (len bytes, no need for a NUL; a trailing '\n' is allowed).
 * Returns 1 (rec filled), 0 for a comment or blank line, -EBADMSG with *diag
 * filled (line 0), or -EINVAL on NULL line or rec. diag may be NULL.
 */
int can_log_parse(const char *line, size_t len, can_log_record *rec, can_log_diag *diag);

/**
 * The fast path can_log_parse takes first: the line as candump -L writes it (a data frame, no
 * blank but one space after the time stamp and one after the interface, an optional '\n' and
 * nothing else) gives 1 and rec filled exactly as can_log_parse fills it; any other line gives
 * 0 (rec undefined), can_log_parse's careful path then says what it is.
 */
int can_log_parse_canonical(const char *line, size_t len, can_log_record *rec);

/**
 * Format rec as one line without '\n' into buf (NUL-terminated).
 * Returns the length, -ENOSPC or -EINVAL.
 */
int can_log_format(const can_log_record *rec, char *buf, size_t size);

/** Only the FRAME part ("123#DEADBEEF"), same returns as can_log_format. */
int can_log_format_frame(const can_msg *msg, char *buf, size_t size);

/** Text for a diagnostic kind ("bad hex digit ...", "line too long", ...). */
const char *can_log_diag_text(can_log_diag_kind kind);

/**
 * "name:line:col: text" into buf ("name:line: text: strerror" for a read error; the
 * line and column are left out when 0). Always NUL-terminated when size > 0. Returns buf.
 */
char *can_log_diag_format(const can_log_diag *diag, const char *name, char *buf, size_t size);

/** Line reader over a stream with a caller buffer; counts lines for diagnostics. */
typedef struct {
    FILE *fp;
    char *buf;
    size_t cap;
    size_t len;         /* of the current line, without '\n' */
    size_t dirty;       /* bytes of buf the last line wrote (read_line refills them) */
    unsigned long line; /* 1-based number of the current line */
} can_log_reader;

void can_log_reader_init(can_log_reader *r, FILE *fp, char *buf, size_t cap);

/**
 * Read lines up to the next record and parse it, skipping comment and blank lines.
 * Returns 1 (rec filled), 0 at end of file, or a negative code with *diag filled
 * (diag may be NULL): -EBADMSG malformed line, -EMSGSIZE a line longer than cap-1
 * (consumed entirely; diag col = cap), -EIO read error, -EINVAL bad reader.
 * Reading can go on with the next line after -EBADMSG and -EMSGSIZE.
 */
int can_log_read(can_log_reader *r, can_log_record *rec, can_log_diag *diag);

#endif
