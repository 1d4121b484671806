/*
 * cmd_decode.c - `drillhil decode`: candump -L log (file or stdin) to readable
 * lines or CSV through a DBC.
 *
 * Bad input lines do not stop the decoding: each one is reported on stderr as
 * file:line:col: message, shown raw on stdout when it held a frame, and counted;
 * the exit status is 2 when any line was bad.
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "canbus/can_log.h"
#include "canbus/can_socket.h"
#include "cli/cli_config.h"
#include "cli/commands.h"
#include "dbc/dbc.h"
#include "dbc/e2e.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil decode --dbc FILE [--csv] [--e2e-max-delta N] [TRACE|-]\n"
            "\n"
            "Decode a candump -L log (TRACE, or stdin when TRACE is '-' or absent) through a DBC.\n"
            "Works live: candump -L vcan0 | drillhil decode --dbc dbc/drillstring.dbc\n"
            "\n"
            "  --dbc FILE          the catalog (required)\n"
            "  --csv               one CSV row per frame: t,message,<every signal of the DBC in\n"
            "                      catalog order>; cells of signals not in the frame are empty;\n"
            "                      enums as numbers; unknown frames: message = raw frame text\n"
            "  --e2e-max-delta N   largest accepted E2E counter step (default 1: any lost frame\n"
            "                      shows as WRONG_SEQUENCE)\n"
            "  -h, --help          this text\n"
            "\n"
            "Default output, one line per frame: time, interface, message name, then\n"
            "signal=value [unit] for each signal carried (enums by name), and E2E=<verdict> for\n"
            "E2E-protected messages (OK, BAD_CRC, REPEATED, WRONG_SEQUENCE). Unknown IDs are shown\n"
            "as '? <frame>', error frames as 'ERROR <state> ...'.\n"
            "Bad lines are reported on stderr as file:line:col: message and decoding goes on;\n"
            "exit status 0 all lines good, 1 I/O failure, 2 bad usage or any bad line.\n");
}

typedef struct {
    const dbc_db *db;
    bool csv;
    uint8_t max_delta;
    e2e_rx_state *e2e; /* one per message */
    size_t n_cols;
    const char **cells; /* CSV row under construction: n_cols entries, NULL = empty */
    char *cellbuf;      /* n_cols * CELL bytes */
} decoder;

#define CELL 48

/* Value text of one signal: integers exactly, others with the digits of one raw step. */
static void format_value(const dbc_signal *s, uint64_t raw, char *buf, size_t size)
{
    if (s->value_type == DBC_VT_INT && !islessgreater(s->factor, 1.0) && !islessgreater(s->offset, 0.0)) {
        if (s->is_signed) {
            snprintf(buf, size, "%" PRId64, dbc_raw_to_signed(s, raw));
        } else {
            snprintf(buf, size, "%" PRIu64, raw);
        }
        return;
    }
    double v = dbc_raw_to_physical(s, raw);
    int d = dbc_signal_decimals(s);
    if (d < 0) {
        snprintf(buf, size, "%.*g", s->value_type == DBC_VT_FLOAT32 ? 9 : 17, v);
    } else {
        snprintf(buf, size, "%.*f", d, v);
    }
}

static void print_frame_text(const can_msg *m, FILE *out)
{
    char f[160];
    if (can_log_format_frame(m, f, sizeof f) > 0) {
        fputs(f, out);
    }
}

static void print_error_frame(const can_msg *m)
{
    can_socket_error_info e;
    if (can_socket_error_decode(m, &e) != 0) {
        fputs("ERROR (short error frame) ", stdout);
        print_frame_text(m, stdout);
        return;
    }
    printf("ERROR %s", can_socket_bus_state_name(e.state));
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
            printf(" %s", flags[i].name);
        }
    }
    if (e.have_counters) {
        printf(" tx_errors=%u rx_errors=%u", e.tx_errors, e.rx_errors);
    }
}

/* One CSV row: time, message (or the raw frame when dm is NULL), then every signal's cell. */
static void csv_row(decoder *d, const can_msg *m, const dbc_message *dm, const char *tstr)
{
    printf("%s,", tstr);
    if (dm == NULL) {
        print_frame_text(m, stdout);
        for (size_t i = 0; i < d->n_cols; i++) {
            putchar(',');
        }
        putchar('\n');
        return;
    }
    fputs(dm->name, stdout);
    long base = dbc_signal_index(d->db, &dm->signals[0]);
    for (size_t i = 0; i < d->n_cols; i++) {
        d->cells[i] = NULL;
    }
    for (size_t k = 0; k < dm->n_signals; k++) {
        const dbc_signal *s = &dm->signals[k];
        uint64_t raw;
        if (!dbc_signal_active(dm, s, m->data, m->len) || dbc_signal_decode_raw(s, m->data, m->len, &raw) != 0) {
            continue;
        }
        size_t col = (size_t)base + k;
        format_value(s, raw, d->cellbuf + col * CELL, CELL);
        d->cells[col] = d->cellbuf + col * CELL;
    }
    for (size_t i = 0; i < d->n_cols; i++) {
        putchar(',');
        if (d->cells[i] != NULL) {
            fputs(d->cells[i], stdout);
        }
    }
    putchar('\n');
}

/* The message name, signal=value [unit] for each signal carried, and the E2E verdict. */
static void text_signals(decoder *d, const can_msg *m, const dbc_message *dm)
{
    fputs(dm->name, stdout);
    for (size_t k = 0; k < dm->n_signals; k++) {
        const dbc_signal *s = &dm->signals[k];
        uint64_t raw;
        if (!dbc_signal_active(dm, s, m->data, m->len) || dbc_signal_decode_raw(s, m->data, m->len, &raw) != 0) {
            continue;
        }
        const char *name = s->value_type == DBC_VT_INT ? dbc_value_name(s, dbc_raw_to_signed(s, raw)) : NULL;
        char v[CELL];
        if (name != NULL) {
            snprintf(v, sizeof v, "%s", name);
        } else {
            format_value(s, raw, v, sizeof v);
        }
        printf(" %s=%s%s%s", s->name, v, s->unit[0] != '\0' ? " " : "", s->unit);
    }
    if (dm->e2e && m->len == 8) {
        size_t idx = (size_t)(dm - d->db->messages);
        e2e_verdict v = e2e_check(&d->e2e[idx], (uint16_t)m->id, m->data, d->max_delta);
        printf(" E2E=%s", e2e_verdict_name(v));
    }
}

/* Returns false when the frame did not match its DBC message (reported by the caller). */
static bool decode_frame(decoder *d, const can_log_record *r, const char *tstr, const char **why)
{
    const can_msg *m = &r->msg;
    const dbc_message *dm = NULL;
    if (!(m->flags & (CAN_MSG_ERR | CAN_MSG_RTR))) {
        dm = dbc_message_by_id(d->db, m->id, (m->flags & CAN_MSG_EXT) != 0);
    }
    bool ok = true;
    if (dm != NULL && m->len != dm->dlc) {
        *why = "data length differs from the DBC's DLC";
        ok = false;
        dm = NULL;
    }
    if (d->csv) {
        csv_row(d, m, dm, tstr);
        return ok;
    }
    printf("%s %s ", tstr, r->iface);
    if (m->flags & CAN_MSG_ERR) {
        print_error_frame(m);
    } else if (dm == NULL) {
        const dbc_message *known = dbc_message_by_id(d->db, m->id, (m->flags & CAN_MSG_EXT) != 0);
        printf("%s ", known != NULL ? known->name : "?");
        print_frame_text(m, stdout);
        if (known != NULL && (m->flags & CAN_MSG_RTR)) {
            fputs(" RTR", stdout);
        } else if (known != NULL) {
            printf(" (%u data bytes, the DBC says %u)", m->len, known->dlc);
        }
    } else {
        text_signals(d, m, dm);
    }
    putchar('\n');
    return ok;
}

static int run(decoder *d, FILE *in, const char *name)
{
    static char line[4096];
    can_log_reader rd;
    can_log_reader_init(&rd, in, line, sizeof line);
    unsigned long bad = 0;
    if (d->csv) {
        fputs("t,message", stdout);
        for (size_t i = 0; i < d->db->n_messages; i++) {
            for (size_t k = 0; k < d->db->messages[i].n_signals; k++) {
                printf(",%s", d->db->messages[i].signals[k].name);
            }
        }
        putchar('\n');
    }
    for (;;) {
        can_log_record r;
        can_log_diag diag;
        int rc = can_log_read(&rd, &r, &diag);
        if (rc == 0) {
            break;
        }
        if (rc < 0) {
            char why[512];
            fprintf(stderr, "%s\n", can_log_diag_format(&diag, name, why, sizeof why));
            if (rc == -EIO) {
                return 1;
            }
            bad++;
            continue;
        }
        char t[48];
        snprintf(t, sizeof t, "%0*" PRIu64 ".%0*" PRIu32, (int)r.t.sec_digits, r.t.sec, (int)r.t.frac_digits, r.t.frac);
        const char *why = NULL;
        if (!decode_frame(d, &r, t, &why)) {
            const dbc_message *dm = dbc_message_by_id(d->db, r.msg.id, (r.msg.flags & CAN_MSG_EXT) != 0);
            fprintf(stderr, "%s:%lu:1: %s (%s: %u bytes, DBC: %u)\n", name, rd.line, why, dm != NULL ? dm->name : "?",
                    r.msg.len, dm != NULL ? dm->dlc : 0u);
            bad++;
        }
    }
    if (bad > 0) {
        fprintf(stderr, "drillhil decode: %lu bad line%s in %s\n", bad, bad == 1 ? "" : "s", name);
        return 2;
    }
    return 0;
}

enum { OPT_DBC = 256, OPT_CSV, OPT_MAX_DELTA };

static const struct option decode_options[] = {
    {"help", no_argument, NULL, 'h'},
    {"dbc", required_argument, NULL, OPT_DBC},
    {"csv", no_argument, NULL, OPT_CSV},
    {"e2e-max-delta", required_argument, NULL, OPT_MAX_DELTA},
    {NULL, 0, NULL, 0},
};

typedef struct decode_args {
    const char *dbc_path, *trace;
    bool csv;
    long max_delta;
} decode_args;

/* 0 to decode, 1 after --help, 2 on bad usage (message on stderr). Options and the one TRACE
 * may come in any order, as getopt_long permutes them. */
static int decode_options_parse(int argc, char **argv, decode_args *a)
{
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, ":h", decode_options, NULL)) != -1) {
        char *end;
        switch (c) {
        case 'h':
            usage(stdout);
            return 1;
        case OPT_DBC:
            a->dbc_path = optarg;
            break;
        case OPT_CSV:
            a->csv = true;
            break;
        case OPT_MAX_DELTA:
            errno = 0;
            a->max_delta = strtol(optarg, &end, 10);
            if (errno != 0 || *end != '\0' || a->max_delta < 1 || a->max_delta > (long)E2E_MAX_DELTA_LIMIT) {
                fprintf(stderr, "drillhil decode: --e2e-max-delta '%s': expected 1..%u\n", optarg, E2E_MAX_DELTA_LIMIT);
                return 2;
            }
            break;
        default:
            cli_option_error("drillhil decode", c, argv, decode_options);
            return 2;
        }
    }
    if (optind < argc) {
        a->trace = argv[optind];
    }
    if (optind + 1 < argc) {
        fprintf(stderr, "drillhil decode: more than one TRACE ('%s', '%s')\n", argv[optind], argv[optind + 1]);
        return 2;
    }
    return 0;
}

int cmd_decode(int argc, char **argv)
{
    decode_args a = {.max_delta = 1};
    const int parsed = decode_options_parse(argc, argv, &a);
    if (parsed != 0) {
        return parsed == 1 ? 0 : 2;
    }
    dbc_db db;
    if (cli_load_dbc("drillhil decode", a.dbc_path, &db) < 0) {
        return 2;
    }
    FILE *in = stdin;
    const char *name = "<stdin>";
    if (a.trace != NULL && strcmp(a.trace, "-") != 0) {
        in = fopen(a.trace, "r");
        if (in == NULL) {
            fprintf(stderr, "drillhil decode: %s: %s\n", a.trace, strerror(errno));
            dbc_free(&db);
            return 1;
        }
        name = a.trace;
    }
    size_t n_cols = 0;
    for (size_t i = 0; i < db.n_messages; i++) {
        n_cols += db.messages[i].n_signals;
    }
    int rc;
    decoder d = {.db = &db, .csv = a.csv, .max_delta = (uint8_t)a.max_delta, .n_cols = n_cols};
    d.e2e = calloc(db.n_messages + 1u, sizeof *d.e2e);
    d.cells = calloc(n_cols + 1u, sizeof *d.cells);
    d.cellbuf = calloc(n_cols + 1u, CELL);
    if (d.e2e == NULL || d.cells == NULL || d.cellbuf == NULL) {
        fprintf(stderr, "drillhil decode: out of memory\n");
        rc = 1;
    } else {
        setvbuf(stdout, NULL, _IOLBF, 0); /* live use behind candump: one line as soon as it is decoded */
        rc = run(&d, in, name);
    }
    if (fflush(stdout) != 0 && rc == 0) {
        fprintf(stderr, "drillhil decode: write error: %s\n", strerror(errno));
        rc = 1;
    }
    free(d.e2e);
    free(d.cells);
    free(d.cellbuf);
    if (in != stdin) {
        fclose(in);
    }
    dbc_free(&db);
    return rc;
}
