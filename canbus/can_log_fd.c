/* can_log_fd.c - block reader of candump -L lines over a file descriptor (see can_log_fd.h). */
#include "canbus/can_log_fd.h"

#include <errno.h>
#include <string.h>
#include <unistd.h>

void can_log_fd_init(can_log_fd_reader *r, int fd, char *buf, size_t cap)
{
    memset(r, 0, sizeof *r);
    r->fd = fd;
    r->buf = buf;
    r->cap = cap;
}

/* The unread bytes to the front, then one read(2) after them: 0 (r->eof set when it returned 0),
 * or -EIO with errno. */
static int refill(can_log_fd_reader *r)
{
    memmove(r->buf, r->buf + r->pos, r->end - r->pos);
    r->end -= r->pos;
    r->pos = 0;
    for (;;) {
        const ssize_t got = read(r->fd, r->buf + r->end, r->cap - r->end);
        if (got > 0) {
            r->end += (size_t)got;
            return 0;
        }
        if (got == 0) {
            r->eof = true;
            return 0;
        }
        if (errno != EINTR) {
            return -EIO;
        }
    }
}

/* The next line into r->text / r->len: 1, 0 at the end, -EMSGSIZE (too long: its start is
 * dropped while its end is looked for), -EIO. */
static int next_line(can_log_fd_reader *r)
{
    bool toolong = false;
    size_t scanned = 0; /* bytes after pos known to hold no '\n' */
    for (;;) {
        const char *start = r->buf + r->pos;
        const size_t have = r->end - r->pos;
        const char *nl = memchr(start + scanned, '\n', have - scanned);
        if (nl != NULL || (r->eof && (have > 0 || toolong))) {
            r->text = start;
            r->len = nl != NULL ? (size_t)(nl - start) : have;
            r->pos += r->len + (nl != NULL ? 1u : 0u);
            r->line++;
            return toolong || r->len >= CAN_LOG_LINE_MAX ? -EMSGSIZE : 1;
        }
        if (r->eof) {
            return 0;
        }
        if (have >= CAN_LOG_LINE_MAX) { /* too long already: room for the rest of it */
            toolong = true;
            r->pos = r->end;
            scanned = 0;
        } else {
            scanned = have;
        }
        if (refill(r) != 0) {
            return -EIO;
        }
    }
}

int can_log_fd_read(can_log_fd_reader *r, can_log_record *rec, can_log_diag *diag)
{
    if (diag != NULL) {
        memset(diag, 0, sizeof *diag);
    }
    if (r == NULL || r->buf == NULL || r->fd < 0 || r->cap < (size_t)2 * CAN_LOG_LINE_MAX || rec == NULL) {
        return -EINVAL;
    }
    for (;;) {
        const int got = next_line(r); /* -EIO: errno is read(2)'s */
        if (got == 0) {
            return 0;
        }
        if (got == -EIO) {
            if (diag != NULL) {
                *diag = (can_log_diag){.kind = CAN_LOG_DIAG_READ, .line = r->line + 1u, .sys_errno = errno};
            }
            return -EIO;
        }
        if (got == -EMSGSIZE) {
            if (diag != NULL) {
                *diag = (can_log_diag){.kind = CAN_LOG_DIAG_TOOLONG, .line = r->line, .col = CAN_LOG_LINE_MAX};
            }
            return -EMSGSIZE;
        }
        /* the usual line at once, without can_log_parse's entry (diag is clear already) */
        const int rc = can_log_parse_canonical(r->text, r->len, rec) == 1 ? 1
                                                                          : can_log_parse(r->text, r->len, rec, diag);
        if (rc < 0 && diag != NULL) {
            diag->line = r->line;
        }
        if (rc != 0) {
            return rc;
        }
    }
}
