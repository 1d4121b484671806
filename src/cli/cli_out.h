/*
 * cli_out.h - block-buffered output for commands that write many short lines (prefix cli_out_).
 *
 * Why not stdio: every fputs/putchar takes the stream's lock, which costs more than decoding a
 * frame. The buffer is flushed when full, by cli_out_flush, and after every line when line is
 * set (a terminal, or a live pipe that asked with --line-buffered).
 * Errors: the first failed write is kept in err (an errno); later writes are dropped.
 */
#ifndef DRILLHIL_CLI_OUT_H
#define DRILLHIL_CLI_OUT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#define CLI_OUT_CAP 1048576u /* 1 MiB: a wide CSV row is kilobytes, a write per 64 KiB was 34 000 calls a GB */

typedef struct {
    FILE *fp;
    bool line; /* flush after each line */
    int err;   /* errno of the first failed write, 0 while fine */
    size_t len;
    char buf[CLI_OUT_CAP];
} cli_out;

void cli_out_init(cli_out *o, FILE *fp, bool line);
void cli_out_flush(cli_out *o);
/** Room for n more bytes (n <= CLI_OUT_CAP) at the returned place; the caller adds to len. */
char *cli_out_reserve(cli_out *o, size_t n);
void cli_out_write(cli_out *o, const char *s, size_t n);
void cli_out_str(cli_out *o, const char *s);
void cli_out_char(cli_out *o, char c);
/** At most 511 bytes. */
void cli_out_printf(cli_out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/** '\n', and a flush when line-buffered. */
void cli_out_eol(cli_out *o);
/** n commas (empty CSV cells). */
void cli_out_commas(cli_out *o, size_t n);
/** A CSV cell: quoted (RFC 4180) when it holds a comma, a quote or a line break. */
void cli_out_csv_cell(cli_out *o, const char *s);

/** "%.*f" of v into buf, or "n/a" when v is NaN (not available: the SSI before its window is
 * full); returns buf. */
const char *cli_out_fixed(double v, int decimals, char *buf, size_t len);

#endif
