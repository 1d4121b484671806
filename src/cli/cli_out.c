/* cli_out.c - see cli_out.h. */
#include "cli/cli_out.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <string.h>
#include <unistd.h>

void cli_out_init(cli_out *o, FILE *fp, bool line)
{
    o->fp = fp;
    o->line = line;
    o->err = 0;
    o->len = 0;
    o->piece = 0;
    o->n_iov = 0;
    memset(o->commas, ',', sizeof o->commas);
}

/* The buffer's bytes since the last piece as one more piece. */
static void close_piece(cli_out *o)
{
    if (o->len > o->piece) {
        o->iov[o->n_iov++] = (struct iovec){o->buf + o->piece, o->len - o->piece};
        o->piece = o->len;
    }
}

/* Every piece to the stream's descriptor, in writev calls, a short write resumed. */
static void write_pieces(cli_out *o)
{
    const int fd = fileno(o->fp);
    struct iovec *v = o->iov;
    size_t n = o->n_iov;
    if (fflush(o->fp) != 0 || fd < 0) { /* what went through the stream before comes first */
        o->err = errno != 0 ? errno : EIO;
        return;
    }
    while (n > 0) {
        const ssize_t w = writev(fd, v, (int)n);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            o->err = w < 0 ? errno : EIO;
            return;
        }
        size_t done = (size_t)w;
        for (; n > 0 && done >= v->iov_len; v++, n--) {
            done -= v->iov_len;
        }
        if (n > 0) { /* a short write: the rest of this piece next */
            v->iov_base = (char *)v->iov_base + done;
            v->iov_len -= done;
        }
    }
}

void cli_out_flush(cli_out *o)
{
    close_piece(o);
    if (o->n_iov > 0 && o->err == 0) {
        write_pieces(o);
    }
    o->len = 0;
    o->piece = 0;
    o->n_iov = 0;
}

void cli_out_str(cli_out *o, const char *s)
{
    cli_out_write(o, s, strlen(s));
}

void cli_out_printf(cli_out *o, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n > 0) {
        cli_out_write(o, tmp, (size_t)n < sizeof tmp ? (size_t)n : sizeof tmp - 1u);
    }
}

void cli_out_comma_run(cli_out *o, size_t n)
{
    while (n > 0) { /* pieces of the comma block between the buffer's */
        const size_t k = n < CLI_OUT_COMMAS ? n : CLI_OUT_COMMAS;
        if (o->n_iov + 3u > CLI_OUT_IOV) { /* its two pieces, and the flush's last one */
            cli_out_flush(o);
        }
        close_piece(o);
        o->iov[o->n_iov++] = (struct iovec){o->commas, k};
        n -= k;
    }
}

void cli_out_csv_cell(cli_out *o, const char *s)
{
    if (strpbrk(s, ",\"\r\n") == NULL) {
        cli_out_str(o, s);
        return;
    }
    cli_out_char(o, '"');
    for (; *s != '\0'; s++) {
        if (*s == '"') {
            cli_out_char(o, '"');
        }
        cli_out_char(o, *s);
    }
    cli_out_char(o, '"');
}

const char *cli_out_fixed(double v, int decimals, char *buf, size_t len)
{
    if (isnan(v)) {
        snprintf(buf, len, "n/a");
    } else {
        snprintf(buf, len, "%.*f", decimals, v);
    }
    return buf;
}
