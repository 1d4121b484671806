/*
 * cmd_decode.c - `drillhil decode`: candump -L log (file or stdin) to readable
 * lines, a wide CSV (one row per frame) or a long CSV (one row per value) through a DBC.
 *
 * Bad input lines do not stop the decoding: each one is reported on stderr as
 * file:line:col: message, shown raw on stdout when it held a frame, and counted;
 * the exit status is 2 when any line was bad.
 *
 * Speed (docs/performance.md): the trace is read in blocks (can_log_fd_read), the message of a
 * frame is found in constant time (an 11-bit ID's from a table), values are formatted without
 * snprintf (dbc_value_format; a classic frame's usual signal read as one word of its 8 bytes,
 * dbc_value_format_word), a row only touches the columns of its own message, and output goes
 * through a block buffer of its own (line by line only on a terminal or with --line-buffered,
 * for live pipes).
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "canbus/can_log.h"
#include "canbus/can_log_fd.h"
#include "canbus/can_socket.h"
#include "cli/cli_config.h"
#include "cli/cli_out.h"
#include "cli/commands.h"
#include "cli/decode_canopen.h"
#include "cli/decode_options.h"
#include "dbc/dbc.h"
#include "dbc/e2e.h"

/* One chosen signal of a message: its format (a copy: a frame's cells in few cache lines, 48
 * bytes each), the signal and its output column. */
typedef struct {
    dbc_value_fmt fmt;
    const dbc_signal *sig;
    uint32_t col; /* < n_cols, at most the catalog's signals */
    bool word;    /* always carried by a frame of 8 bytes or more, its value by dbc_value_format_word */
} col_entry;

/* What a column shows: a signal and the index of its message. */
typedef struct {
    const dbc_signal *sig;
    size_t msg;
} col_ref;

typedef struct {
    const dbc_db *db;
    out_format format;
    uint8_t max_delta;
    bool selected_only; /* --signals: frames without a chosen signal give no row */
    e2e_rx_state *e2e;  /* one per message */
    dbc_value_fmt *fmt; /* one per signal, in catalog order */
    size_t *base;       /* per message: catalog index of its first signal */
    size_t *name_len;   /* per message: strlen of its name (not measured per row) */
    col_entry *cols;    /* message i's chosen signals by column: cols[col_start[i] .. col_start[i+1]) */
    size_t *col_start;
    size_t n_cols;
    col_ref *col_sig; /* per column */
    cli_out *out;

    uint32_t *std_id; /* per 11-bit ID: dbc_message_by_id's answer (index + 1, 0: none), asked once */
} decoder;

#define CELL 64
#define STD_ID_MASK 0x7FFu
#define DECODE_BLOCK (1u << 20) /* reads of up to 1 MiB (a live pipe's read returns what came) */

/* Whether a chosen signal's value is read as one word of the frame (raw is not needed). */
static bool by_word(const col_entry *c, const can_msg *m)
{
    return c->word && m->len >= 8u;
}

/* The value of a chosen signal carried by m as text into the output; raw (from carried) unless
 * it is read by word. */
static void out_value(cli_out *o, const col_entry *c, const can_msg *m, uint64_t raw)
{
    char *at = cli_out_reserve(o, CELL);
    o->len += by_word(c, m) ? dbc_value_format_word(&c->fmt, m->data, at)
                            : dbc_value_format(&c->fmt, c->sig, raw, at, CELL);
}

static void out_frame_text(cli_out *o, const can_msg *m)
{
    char *at = cli_out_reserve(o, 160);
    int n = can_log_format_frame(m, at, 160);
    o->len += n > 0 ? (size_t)n : 0u;
}

static void out_error_frame(cli_out *o, const can_msg *m)
{
    can_socket_error_info e;
    if (can_socket_error_decode(m, &e) != 0) {
        cli_out_str(o, "ERROR (short error frame) ");
        out_frame_text(o, m);
        return;
    }
    cli_out_printf(o, "ERROR %s", can_socket_bus_state_name(e.state));
    const struct {
        bool on;
        const char *name;
    } flags[] = {
        {e.restarted, "restarted"},
        {e.tx_timeout, "tx-timeout"},
        {e.no_ack, "no-ack"},
        {e.bus_error, "bus-error"},
        {e.rx_warning, "rx-warning"},
        {e.tx_warning, "tx-warning"},
        {e.rx_passive, "rx-passive"},
        {e.tx_passive, "tx-passive"},
        {e.back_to_active, "back-to-active"},
        {e.rx_overflow, "rx-overflow"},
        {e.tx_overflow, "tx-overflow"},
        {e.lost_arbitration, "lost-arbitration"},
        {e.protocol_violation, "protocol-violation"},
        {e.transceiver, "transceiver"},
    };
    for (size_t i = 0; i < sizeof flags / sizeof flags[0]; i++) {
        if (flags[i].on) {
            cli_out_printf(o, " %s", flags[i].name);
        }
    }
    if (e.have_counters) {
        cli_out_printf(o, " tx_errors=%u rx_errors=%u", e.tx_errors, e.rx_errors);
    }
}

/* Whether the frame carries a chosen signal; its raw value into *raw unless read by word. */
static bool carried(const dbc_message *dm, const col_entry *c, const can_msg *m, uint64_t *raw)
{
    *raw = 0;
    return by_word(c, m) ||
        ((c->sig->mux != DBC_MUX_MULTIPLEXED || dbc_signal_active(dm, c->sig, m->data, m->len)) &&
         dbc_signal_decode_raw(c->sig, m->data, m->len, raw) == 0);
}

/* One wide CSV row: time, message (or the raw frame when dm is NULL), then a cell per column;
 * only the message's own columns are visited, the others are runs of commas. */
static void csv_row(decoder *d, const can_msg *m, const dbc_message *dm, const char *t, size_t tlen)
{
    cli_out *o = d->out;
    if (dm == NULL) {
        if (!d->selected_only) {
            cli_out_write(o, t, tlen);
            cli_out_char(o, ',');
            out_frame_text(o, m);
            cli_out_commas(o, d->n_cols);
            cli_out_eol(o);
        }
        return;
    }
    const size_t mi = (size_t)(dm - d->db->messages);
    const col_entry *c = &d->cols[d->col_start[mi]], *end = &d->cols[d->col_start[mi + 1u]];
    if (d->selected_only && c == end) {
        return;
    }
    cli_out_write(o, t, tlen);
    cli_out_char(o, ',');
    cli_out_write(o, dm->name, d->name_len[mi]);
    size_t next = 0; /* the column the next comma opens */
    const bool word = m->len >= 8u;
    for (; c < end; c++) {
        uint64_t raw;
        if (word && c->word) { /* the usual cell, spelled out: carried, one load */
            cli_out_commas(o, c->col - next + 1u);
            char *at = cli_out_reserve(o, DBC_VALUE_WORD_MAX);
            o->len += dbc_value_format_word(&c->fmt, m->data, at);
        } else if (carried(dm, c, m, &raw)) {
            cli_out_commas(o, c->col - next + 1u);
            out_value(o, c, m, raw);
        } else {
            continue;
        }
        next = c->col + 1u;
    }
    cli_out_commas(o, d->n_cols - next);
    cli_out_eol(o);
}

/* One long CSV row per carried chosen signal: t,message,signal,value,unit. */
static void long_rows(decoder *d, const can_msg *m, const dbc_message *dm, const char *t, size_t tlen)
{
    cli_out *o = d->out;
    const size_t mi = (size_t)(dm - d->db->messages);
    for (size_t i = d->col_start[mi]; i < d->col_start[mi + 1u]; i++) {
        const col_entry *c = &d->cols[i];
        const dbc_signal *s = c->sig;
        uint64_t raw;
        if (!carried(dm, c, m, &raw)) {
            continue;
        }
        cli_out_write(o, t, tlen);
        cli_out_char(o, ',');
        cli_out_str(o, dm->name);
        cli_out_char(o, ',');
        cli_out_str(o, s->name);
        cli_out_char(o, ',');
        out_value(o, c, m, raw);
        cli_out_char(o, ',');
        cli_out_csv_cell(o, s->unit);
        cli_out_eol(o);
    }
}

/* The message name, signal=value [unit] for each chosen signal carried, and the E2E verdict. */
static void text_signals(decoder *d, const can_msg *m, const dbc_message *dm)
{
    cli_out *o = d->out;
    const size_t mi = (size_t)(dm - d->db->messages);
    cli_out_str(o, dm->name);
    for (size_t i = d->col_start[mi]; i < d->col_start[mi + 1u]; i++) {
        const col_entry *c = &d->cols[i];
        const dbc_signal *s = c->sig;
        uint64_t raw;
        if (!carried(dm, c, m, &raw)) {
            continue;
        }
        cli_out_char(o, ' ');
        cli_out_str(o, s->name);
        cli_out_char(o, '=');
        /* a signal with a value table is never read by word in this format (index_columns) */
        const char *name = s->value_type == DBC_VT_INT ? dbc_value_name(s, dbc_raw_to_signed(s, raw)) : NULL;
        if (name != NULL) {
            cli_out_str(o, name);
        } else {
            out_value(o, c, m, raw);
        }
        if (s->unit[0] != '\0') {
            cli_out_char(o, ' ');
            cli_out_str(o, s->unit);
        }
    }
    if (dm->e2e && m->len == 8) {
        e2e_verdict v = e2e_check(&d->e2e[mi], (uint16_t)m->id, m->data, d->max_delta);
        cli_out_str(o, " E2E=");
        cli_out_str(o, e2e_verdict_name(v));
    }
}

/* A frame whose message is not known (or whose length differs from the DBC's), as text. */
static void text_unknown(decoder *d, const can_msg *m)
{
    cli_out *o = d->out;
    const dbc_message *known = dbc_message_by_id(d->db, m->id, (m->flags & CAN_MSG_EXT) != 0);
    cli_out_str(o, known != NULL ? known->name : "?");
    cli_out_char(o, ' ');
    out_frame_text(o, m);
    if (known != NULL && (m->flags & CAN_MSG_RTR)) {
        cli_out_str(o, " RTR");
    } else if (known != NULL) {
        cli_out_printf(o, " (%u data bytes, the DBC says %u)", m->len, known->dlc);
    }
}

/* Returns false when the frame did not match its DBC message (reported by the caller). */
static bool decode_frame(decoder *d, const can_log_record *r, const char *t, size_t tlen, const char **why)
{
    const can_msg *m = &r->msg;
    const dbc_message *dm = NULL;
    if (!(m->flags & (CAN_MSG_ERR | CAN_MSG_RTR | CAN_MSG_EXT))) {
        const uint32_t at = d->std_id[m->id & STD_ID_MASK]; /* the parser refuses an 11-bit ID above it */
        dm = at != 0 ? &d->db->messages[at - 1u] : NULL;
    } else if (!(m->flags & (CAN_MSG_ERR | CAN_MSG_RTR))) {
        dm = dbc_message_by_id(d->db, m->id, true);
    }
    bool ok = true;
    if (dm != NULL && m->len != dm->dlc) {
        *why = "data length differs from the DBC's DLC";
        ok = false;
        dm = NULL;
    }
    if (d->format == FMT_CSV) {
        csv_row(d, m, dm, t, tlen);
        return ok;
    }
    if (d->format == FMT_LONG) {
        if (dm != NULL) {
            long_rows(d, m, dm, t, tlen);
        }
        return ok;
    }
    const size_t mi = dm != NULL ? (size_t)(dm - d->db->messages) : 0u;
    if (d->selected_only && (dm == NULL || d->col_start[mi] == d->col_start[mi + 1u])) {
        return ok;
    }
    cli_out *o = d->out;
    cli_out_write(o, t, tlen);
    cli_out_char(o, ' ');
    cli_out_str(o, r->iface);
    cli_out_char(o, ' ');
    if (m->flags & CAN_MSG_ERR) {
        out_error_frame(o, m);
    } else if (dm == NULL) {
        text_unknown(d, m);
    } else {
        text_signals(d, m, dm);
    }
    cli_out_eol(o);
    return ok;
}

/* The timestamp as written in the log, *len bytes (not NUL-terminated): the text between the
 * parentheses of the line just parsed (digits kept, as can_log_time promises), in the line
 * itself (no copy), else formatted from t into buf. A line that starts with '(' has it at once:
 * the digits can_log_parse counted, the point between them. */
static const char *time_text(const can_log_fd_reader *rd, const can_log_time *t, char *buf, size_t size, size_t *len)
{
    const size_t digits = (size_t)t->sec_digits + 1u + t->frac_digits;
    if (rd->len > digits + 1u && rd->text[0] == '(') {
        *len = digits;
        return rd->text + 1;
    }
    const char *open = memchr(rd->text, '(', rd->len);
    const char *close = open != NULL ? memchr(open, ')', rd->len - (size_t)(open - rd->text)) : NULL;
    if (close != NULL) {
        *len = (size_t)(close - open) - 1u;
        return open + 1;
    }
    int n = snprintf(buf, size, "%0*" PRIu64 ".%0*" PRIu32, (int)t->sec_digits, t->sec, (int)t->frac_digits, t->frac);
    *len = n > 0 ? (size_t)n : 0u;
    return buf;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(((const col_ref *)a)->sig->name, ((const col_ref *)b)->sig->name);
}

/* The wide CSV header: a signal name, MESSAGE.SIGNAL where several columns share the name. */
static void csv_header(decoder *d)
{
    cli_out *o = d->out;
    col_ref *sorted = malloc((d->n_cols + 1u) * sizeof *sorted);
    if (sorted != NULL) {
        memcpy(sorted, d->col_sig, d->n_cols * sizeof *sorted);
        qsort(sorted, d->n_cols, sizeof *sorted, by_name);
    }
    cli_out_str(o, "t,message");
    for (size_t c = 0; c < d->n_cols; c++) {
        const col_ref *r = &d->col_sig[c];
        const col_ref *at = sorted != NULL ? bsearch(r, sorted, d->n_cols, sizeof *sorted, by_name) : NULL;
        const bool dup = at == NULL || (at > sorted && by_name(at - 1, r) == 0) ||
            (at + 1 < sorted + d->n_cols && by_name(at + 1, r) == 0);
        cli_out_char(o, ',');
        if (dup) {
            cli_out_str(o, d->db->messages[r->msg].name);
            cli_out_char(o, '.');
        }
        cli_out_str(o, r->sig->name);
    }
    cli_out_eol(o);
    free(sorted);
}

static void header(decoder *d)
{
    if (d->format == FMT_LONG) {
        cli_out_str(d->out, "t,message,signal,value,unit");
        cli_out_eol(d->out);
    } else if (d->format == FMT_CSV) {
        csv_header(d);
    }
}

/* The lines of rd, each decoded to d's output. */
static int read_lines(decoder *d, can_log_fd_reader *rd, const char *name)
{
    unsigned long bad = 0;
    header(d);
    for (;;) {
        can_log_record r;
        can_log_diag diag;
        int rc = can_log_fd_read(rd, &r, &diag);
        if (rc == 0) {
            break;
        }
        if (rc < 0 && rc != -EBADMSG && rc != -EMSGSIZE && rc != -EIO) { /* the reader itself refused */
            cli_out_flush(d->out);
            fprintf(stderr, "drillhil decode: %s: cannot read: %s\n", name, strerror(-rc));
            return 1;
        }
        if (rc < 0) {
            char why[512];
            cli_out_flush(d->out); /* the good lines before it first, for a reader of both */
            fprintf(stderr, "%s\n", can_log_diag_format(&diag, name, why, sizeof why));
            if (rc == -EIO) {
                return 1;
            }
            bad++;
            continue;
        }
        char buf[48];
        size_t tlen;
        const char *t = time_text(rd, &r.t, buf, sizeof buf, &tlen);
        const char *why = NULL;
        if (!decode_frame(d, &r, t, tlen, &why)) {
            const dbc_message *dm = dbc_message_by_id(d->db, r.msg.id, (r.msg.flags & CAN_MSG_EXT) != 0);
            fprintf(stderr, "%s:%lu:1: %s (%s: %u bytes, DBC: %u)\n", name, rd->line, why, dm != NULL ? dm->name : "?",
                    r.msg.len, dm != NULL ? dm->dlc : 0u);
            bad++;
        }
    }
    if (bad > 0) {
        cli_out_flush(d->out);
        fprintf(stderr, "drillhil decode: %lu bad line%s in %s\n", bad, bad == 1 ? "" : "s", name);
        return 2;
    }
    return 0;
}

static int run(decoder *d, FILE *in, const char *name)
{
    char *block = malloc(DECODE_BLOCK); /* on the heap, not in .bss (commands.h) */
    if (block == NULL) {
        fprintf(stderr, "drillhil decode: out of memory\n");
        return 1;
    }
    can_log_fd_reader rd;
    can_log_fd_init(&rd, fileno(in), block, DECODE_BLOCK); /* nothing read through in before */
    const int rc = read_lines(d, &rd, name);
    free(block);
    return rc;
}

#define NO_COL SIZE_MAX

/* Whether name (NUL-terminated) is s[0..n-1]. */
static bool name_is(const char *name, const char *s, size_t n)
{
    return strlen(name) == n && memcmp(name, s, n) == 0;
}

/* Give the next column to every signal that item (SIGNAL or MESSAGE.SIGNAL, n bytes) names;
 * 0, or 2 after a message. */
static int select_item(decoder *d, const char *item, size_t n, size_t *col_of, const char *path)
{
    const char *dot = memchr(item, '.', n);
    const char *sig = dot != NULL ? dot + 1 : item;
    const size_t sig_len = n - (size_t)(sig - item);
    size_t matched = 0;
    for (size_t i = 0; i < d->db->n_messages; i++) {
        const dbc_message *m = &d->db->messages[i];
        if (dot != NULL && !name_is(m->name, item, (size_t)(dot - item))) {
            continue;
        }
        for (size_t k = 0; k < m->n_signals; k++) {
            if (!name_is(m->signals[k].name, sig, sig_len)) {
                continue;
            }
            if (col_of[d->base[i] + k] != NO_COL) {
                fprintf(stderr, "drillhil decode: --signals: %s.%s chosen twice\n", m->name, m->signals[k].name);
                return 2;
            }
            col_of[d->base[i] + k] = d->n_cols;
            d->col_sig[d->n_cols++] = (col_ref){&m->signals[k], i};
            matched++;
        }
    }
    if (matched == 0) {
        fprintf(stderr, "drillhil decode: --signals: no signal '%.*s' in %s\n", (int)n, item, path);
        return 2;
    }
    return 0;
}

/* The --signals list, items separated by commas. */
static int select_signals(decoder *d, const char *list, size_t *col_of, const char *path)
{
    for (const char *item = list;;) {
        const char *comma = strchr(item, ',');
        const size_t n = comma != NULL ? (size_t)(comma - item) : strlen(item);
        if (n == 0) {
            fprintf(stderr, "drillhil decode: --signals '%s': empty name\n", list);
            return 2;
        }
        if (select_item(d, item, n, col_of, path) != 0) {
            return 2;
        }
        if (comma == NULL) {
            return 0;
        }
        item = comma + 1;
    }
}

/* Each message's chosen signals, sorted by column (insertion: a message has few). */
static void index_columns(decoder *d, const size_t *col_of)
{
    size_t n = 0;
    for (size_t i = 0; i < d->db->n_messages; i++) {
        d->col_start[i] = n;
        for (size_t k = 0; k < d->db->messages[i].n_signals; k++) {
            const size_t col = col_of[d->base[i] + k];
            if (col == NO_COL) {
                continue;
            }
            size_t at = n++;
            while (at > d->col_start[i] && d->cols[at - 1u].col > col) {
                d->cols[at] = d->cols[at - 1u];
                at--;
            }
            const dbc_signal *s = &d->db->messages[i].signals[k];
            const dbc_value_fmt *f = &d->fmt[d->base[i] + k];
            const bool word = f->word && s->mux != DBC_MUX_MULTIPLEXED && (d->format != FMT_TEXT || s->n_values == 0);
            d->cols[at] = (col_entry){*f, s, (uint32_t)col, word};
        }
    }
    d->col_start[d->db->n_messages] = n;
}

/* The per-message and per-signal tables; 0, 1 out of memory, 2 a bad --signals (message
 * printed). */
static int decoder_init(decoder *d, const char *signals, const char *path)
{
    const dbc_db *db = d->db;
    size_t total = 0;
    d->base = calloc(db->n_messages + 1u, sizeof *d->base);
    d->name_len = calloc(db->n_messages + 1u, sizeof *d->name_len);
    for (size_t i = 0; d->base != NULL && d->name_len != NULL && i < db->n_messages; i++) {
        d->base[i] = total;
        d->name_len[i] = strlen(db->messages[i].name);
        total += db->messages[i].n_signals;
    }
    d->std_id = calloc(STD_ID_MASK + 1u, sizeof *d->std_id);
    for (uint32_t id = 0; d->std_id != NULL && id <= STD_ID_MASK; id++) {
        const dbc_message *m = dbc_message_by_id(db, id, false);
        d->std_id[id] = m != NULL ? (uint32_t)(m - db->messages) + 1u : 0u;
    }
    d->e2e = calloc(db->n_messages + 1u, sizeof *d->e2e);
    d->fmt = calloc(total + 1u, sizeof *d->fmt);
    d->cols = calloc(total + 1u, sizeof *d->cols);
    d->col_start = calloc(db->n_messages + 1u, sizeof *d->col_start);
    d->col_sig = calloc(total + 1u, sizeof *d->col_sig);
    size_t *col_of = calloc(total + 1u, sizeof *col_of);
    if (d->base == NULL || d->name_len == NULL || d->std_id == NULL || d->e2e == NULL || d->fmt == NULL ||
        d->cols == NULL || d->col_start == NULL || d->col_sig == NULL || col_of == NULL) {
        free(col_of);
        fprintf(stderr, "drillhil decode: out of memory\n");
        return 1;
    }
    for (size_t i = 0; i < db->n_messages; i++) {
        for (size_t k = 0; k < db->messages[i].n_signals; k++) {
            dbc_value_format_init(&d->fmt[d->base[i] + k], &db->messages[i].signals[k]);
            col_of[d->base[i] + k] = signals != NULL ? NO_COL : d->base[i] + k;
            d->col_sig[d->base[i] + k] = (col_ref){&db->messages[i].signals[k], i};
        }
    }
    d->n_cols = signals != NULL ? 0u : total;
    d->selected_only = signals != NULL;
    int rc = signals != NULL ? select_signals(d, signals, col_of, path) : 0;
    if (rc == 0) {
        index_columns(d, col_of);
    }
    free(col_of);
    return rc;
}

static void decoder_free(decoder *d)
{
    free(d->base);
    free(d->name_len);
    free(d->std_id);
    free(d->e2e);
    free(d->fmt);
    free(d->cols);
    free(d->col_start);
    free(d->col_sig);
}

/* Decode from in with the output set up: block-buffered unless on a terminal or asked. */
static int decode_stream(decoder *d, const decode_args *a, FILE *in, const char *name)
{
    cli_out *o = malloc(sizeof *o);
    if (o == NULL) {
        fprintf(stderr, "drillhil decode: out of memory\n");
        return 1;
    }
    cli_out_init(o, stdout, a->line_buffered || isatty(STDOUT_FILENO));
    d->out = o;
    setvbuf(stdout, NULL, _IONBF, 0); /* the buffer is ours */
    int rc = run(d, in, name);
    cli_out_flush(o);
    if ((o->err != 0 || fflush(stdout) != 0) && rc == 0) {
        fprintf(stderr, "drillhil decode: write error: %s\n", strerror(o->err != 0 ? o->err : errno));
        rc = 1;
    }
    free(o);
    return rc;
}

/* --canopen: the options that go with it, then the trace to decode_canopen. */
static int decode_canopen_trace(const decode_args *a)
{
    if (a->dbc_path != NULL || a->signals != NULL || a->format == FMT_LONG || a->strict) {
        fprintf(stderr, "drillhil decode: --canopen takes no --dbc, --signals, --format long or --strict\n");
        return 2;
    }
    const decode_canopen_args ca = {a->co.eds, a->co.node_id, a->format == FMT_CSV, a->line_buffered};
    FILE *in = a->trace != NULL && strcmp(a->trace, "-") != 0 ? fopen(a->trace, "r") : stdin;
    if (in == NULL) {
        fprintf(stderr, "drillhil decode: %s: %s\n", a->trace, strerror(errno));
        return 1;
    }
    const int rc = decode_canopen(&ca, in, in == stdin ? "<stdin>" : a->trace);
    if (in != stdin) {
        fclose(in);
    }
    return rc;
}

int cmd_decode(int argc, char **argv)
{
    decode_args a = {.max_delta = 1, .format = FMT_TEXT};
    const int parsed = decode_options_parse(argc, argv, &a);
    if (parsed != 0) {
        return parsed == 1 ? 0 : 2;
    }
    if (a.co.on) {
        return decode_canopen_trace(&a);
    }
    if (a.co.eds != NULL || a.co.node_id != 0) {
        fprintf(stderr, "drillhil decode: --eds and --node-id go with --canopen\n");
        return 2;
    }
    dbc_db db;
    if (cli_load_dbc_mode("drillhil decode", a.dbc_path, a.strict, &db) < 0) {
        return 2;
    }
    decoder d = {.db = &db, .format = a.format, .max_delta = (uint8_t)a.max_delta};
    int rc = decoder_init(&d, a.signals, a.dbc_path);
    FILE *in = stdin;
    const char *name = "<stdin>";
    if (rc == 0 && a.trace != NULL && strcmp(a.trace, "-") != 0) {
        in = fopen(a.trace, "r");
        if (in == NULL) {
            fprintf(stderr, "drillhil decode: %s: %s\n", a.trace, strerror(errno));
            in = stdin;
            rc = 1;
        }
        name = a.trace;
    }
    if (rc == 0) {
        rc = decode_stream(&d, &a, in, name);
    }
    if (in != stdin) {
        fclose(in);
    }
    decoder_free(&d);
    dbc_free(&db);
    return rc;
}
