/*
 * can_log_fd.h - a candump -L reader over a file descriptor in large blocks (prefix
 * can_log_fd_): the lines, records and errors of can_log_read (can_log.h) without a stdio call
 * or a copy per line. Each read(2) takes what the descriptor has, up to the buffer's room, so a
 * live pipe (candump -L vcan0 | drillhil decode) gets its lines as they come, as with fgets.
 *
 * Lines longer than CAN_LOG_LINE_MAX - 1 characters are refused as can_log_read refuses them
 * with a buffer of CAN_LOG_LINE_MAX (-EMSGSIZE, diag col CAN_LOG_LINE_MAX; consumed entirely).
 * Returns of can_log_fd_read: 1 a record, 0 end of input (comment and blank lines are skipped),
 * or a negative code with *diag filled (diag may be NULL):
 *   -EBADMSG   malformed line (can_log_parse's diag, line = its number); reading can go on
 *   -EMSGSIZE  a line too long (skipped whole); reading can go on
 *   -EIO       read error (diag sys_errno, line = the line it was reading)
 *   -EINVAL    NULL argument, fd < 0, or a buffer smaller than 2 x CAN_LOG_LINE_MAX
 * No allocation: the caller's buffer (1 MiB is plenty) holds the blocks.
 */
#ifndef DRILLHIL_CAN_LOG_FD_H
#define DRILLHIL_CAN_LOG_FD_H

#include <stdbool.h>
#include <stddef.h>

#include "canbus/can_log.h"

typedef struct {
    int fd;
    char *buf;
    size_t cap;
    size_t pos, end;    /* unread bytes are buf[pos..end) */
    bool eof;           /* read(2) returned 0 */
    const char *text;   /* the last line read, len bytes without its '\n': valid until the next read */
    size_t len;         /* (not NUL-terminated) */
    unsigned long line; /* its 1-based number */
} can_log_fd_reader;

/** Read fd through buf (cap bytes, at least 2 x CAN_LOG_LINE_MAX). */
void can_log_fd_init(can_log_fd_reader *r, int fd, char *buf, size_t cap);

/** The next record (returns above); r->text and r->len hold its line. */
int can_log_fd_read(can_log_fd_reader *r, can_log_record *rec, can_log_diag *diag);

#endif
