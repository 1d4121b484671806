/*
 * cli_out.h - block-buffered output for commands that write many short lines (prefix cli_out_).
 *
 * Why not stdio: every fputs/putchar takes the stream's lock, which costs more than decoding a
 * frame. The buffer is flushed when full, by cli_out_flush, and after every line when line is
 * set (a terminal, or a live pipe that asked with --line-buffered). A long run of commas (the
 * empty cells of a wide CSV row, most of its bytes) is not copied: it goes out by writev from a
 * block of commas the struct holds, between the buffer's pieces.
 * Errors: the first failed write is kept in err (an errno); later writes are dropped.
 */
#ifndef DRILLHIL_CLI_OUT_H
#define DRILLHIL_CLI_OUT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <sys/uio.h>

#define CLI_OUT_CAP 1048576u /* 1 MiB: a wide CSV row is kilobytes, a write per 64 KiB was 34 000 calls a GB */
#define CLI_OUT_IOV 1024u    /* pieces per writev (IOV_MAX) */
#define CLI_OUT_COMMAS 4096u /* the comma block; runs at least CLI_OUT_COMMAS_MIN long are not copied */
#define CLI_OUT_COMMAS_MIN 256u

typedef struct {
    FILE *fp;
    bool line; /* flush after each line */
    int err;   /* errno of the first failed write, 0 while fine */
    size_t len;
    size_t piece; /* buf[piece .. len) is not yet in iov */
    size_t n_iov; /* < CLI_OUT_IOV between calls: room for the last piece a flush adds */
    struct iovec iov[CLI_OUT_IOV];
    char commas[CLI_OUT_COMMAS];
    char buf[CLI_OUT_CAP];
} cli_out;

void cli_out_init(cli_out *o, FILE *fp, bool line);
void cli_out_flush(cli_out *o);

/* The calls of every cell of every row: inline, not a call each. */

/** Room for n more bytes (n <= CLI_OUT_CAP) at the returned place; the caller adds to len. */
static inline char *cli_out_reserve(cli_out *o, size_t n)
{
    if (CLI_OUT_CAP - o->len < n) { /* the pieces are cli_out_comma_run's to count */
        cli_out_flush(o);
    }
    return o->buf + o->len;
}

static inline void cli_out_write(cli_out *o, const char *s, size_t n)
{
    while (n > 0) {
        const size_t k = n < CLI_OUT_CAP ? n : CLI_OUT_CAP;
        memcpy(cli_out_reserve(o, k), s, k);
        o->len += k;
        s += k;
        n -= k;
    }
}

static inline void cli_out_char(cli_out *o, char c)
{
    *cli_out_reserve(o, 1) = c;
    o->len++;
}

void cli_out_str(cli_out *o, const char *s);
/** At most 511 bytes. */
void cli_out_printf(cli_out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/** '\n', and a flush when line-buffered. */
static inline void cli_out_eol(cli_out *o)
{
    cli_out_char(o, '\n');
    if (o->line) {
        cli_out_flush(o);
    }
}
/** n >= CLI_OUT_COMMAS_MIN commas, not copied (cli_out_commas' long runs). */
void cli_out_comma_run(cli_out *o, size_t n);

/** n commas (empty CSV cells). */
static inline void cli_out_commas(cli_out *o, size_t n)
{
    if (n >= CLI_OUT_COMMAS_MIN) {
        cli_out_comma_run(o, n);
    } else if (n == 1) { /* the one comma between two cells of a row: no memset call */
        cli_out_char(o, ',');
    } else if (n > 0) {
        memset(cli_out_reserve(o, n), ',', n);
        o->len += n;
    }
}
/** A CSV cell: quoted (RFC 4180) when it holds a comma, a quote or a line break. */
void cli_out_csv_cell(cli_out *o, const char *s);

/** "%.*f" of v into buf, or "n/a" when v is NaN (not available: the SSI before its window is
 * full); returns buf. */
const char *cli_out_fixed(double v, int decimals, char *buf, size_t len);

#endif
