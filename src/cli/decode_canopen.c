/* decode_canopen.c - see decode_canopen.h. */
#include "cli/decode_canopen.h"

#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "canbus/can_log.h"
#include "cli/cli_out.h"
#include "cli/cli_trace.h"
#include "inspect/co_decode.h"
#include "inspect/co_dict.h"

#define PROG "drillhil decode"

int decode_canopen_option(const char *prog, int k, const char *arg, decode_canopen_opts *o)
{
    if (k == 0) {
        o->on = true;
    } else if (k == 1) {
        o->eds = arg;
    } else {
        return cli_parse_long(prog, "node-id", arg, 1, 127, &o->node_id) == 0 ? 0 : 2;
    }
    return 0;
}

int decode_canopen_dict(const char *prog, const char *eds, co_dict *dict, co_dict_obj *store)
{
    if (eds == NULL) {
        return co_dict_from_node(dict, store, CO_DICT_MAX) == 0 ? 0 : 2;
    }
    FILE *fp = fopen(eds, "r");
    if (fp == NULL) {
        fprintf(stderr, "%s: --eds %s: %s\n", prog, eds, strerror(errno));
        return 2;
    }
    co_dict_diag diag;
    const int rc = co_dict_from_eds(dict, store, CO_DICT_MAX, fp, &diag);
    fclose(fp);
    if (rc < 0) {
        fprintf(stderr, "%s: %s:%lu: %s\n", prog, eds, diag.line, diag.msg);
        return 2;
    }
    return 0;
}

static void out_time(cli_out *o, const can_log_time *t)
{
    cli_out_printf(o, "%0*" PRIu64 ".%0*" PRIu32, (int)t->sec_digits, t->sec, (int)t->frac_digits, t->frac);
}

/* The service with its PDO number: TPDO1. */
static void out_service(cli_out *o, const co_decode_result *r)
{
    cli_out_str(o, co_decode_service_name(r->service));
    if (r->pdo != 0) {
        cli_out_printf(o, "%u", r->pdo);
    }
}

static void out_frame(cli_out *o, const decode_canopen_args *a, const can_log_record *rec, const co_decode_result *r)
{
    char raw[160];
    const bool other = r->service == CO_DECODE_OTHER;
    if (other && can_log_format_frame(&rec->msg, raw, sizeof raw) < 0) {
        raw[0] = '\0';
    }
    out_time(o, &rec->t);
    if (a->csv) {
        cli_out_char(o, ',');
        out_service(o, r);
        cli_out_printf(o, ",%u,", r->node);
        cli_out_csv_cell(o, other ? raw : r->text);
    } else {
        cli_out_printf(o, " %s ", rec->iface);
        out_service(o, r);
        if (r->node != 0) {
            cli_out_printf(o, " node %u", r->node);
        }
        if (other || r->text[0] != '\0') {
            cli_out_char(o, ' ');
            cli_out_str(o, other ? raw : r->text);
        }
    }
    cli_out_eol(o);
}

static int run(cli_out *o, const decode_canopen_args *a, co_decode *d, FILE *in, const char *name)
{
    static char line[4096];
    can_log_reader rd;
    can_log_reader_init(&rd, in, line, sizeof line);
    unsigned long bad = 0;
    if (a->csv) {
        cli_out_str(o, "t,service,node,text");
        cli_out_eol(o);
    }
    for (;;) {
        can_log_record rec;
        can_log_diag diag;
        const int rc = can_log_read(&rd, &rec, &diag);
        if (rc == 0) {
            break;
        }
        if (rc < 0) {
            char why[512];
            cli_out_flush(o);
            fprintf(stderr, "%s\n", can_log_diag_format(&diag, name, why, sizeof why));
            if (rc == -EIO) {
                return 1;
            }
            bad++;
            continue;
        }
        static co_decode_result r;
        co_decode_frame(d, &rec.msg, &r);
        out_frame(o, a, &rec, &r);
    }
    if (bad > 0) {
        cli_out_flush(o);
        fprintf(stderr, PROG ": %lu bad line%s in %s\n", bad, bad == 1 ? "" : "s", name);
        return 2;
    }
    return 0;
}

/* The command's large state, on the heap (commands.h). */
typedef struct decode_canopen_state {
    co_dict_obj store[CO_DICT_MAX];
    co_dict dict;
    co_decode d;
    cli_out o;
} decode_canopen_state;

static int decode_canopen_body(decode_canopen_state *c, const decode_canopen_args *a, FILE *in, const char *name)
{
    co_dict_obj *const store = c->store;
    co_dict *const dict = &c->dict;
    co_decode *const d = &c->d;
    cli_out *const o = &c->o;
    const int lrc = decode_canopen_dict(PROG, a->eds, dict, store);
    if (lrc != 0) {
        return lrc;
    }
    co_decode_init(d, dict, (uint8_t)a->node_id);
    cli_out_init(o, stdout, a->line_buffered || isatty(STDOUT_FILENO));
    setvbuf(stdout, NULL, _IONBF, 0); /* the buffer is ours */
    int rc = run(o, a, d, in, name);
    cli_out_flush(o);
    if ((o->err != 0 || fflush(stdout) != 0) && rc == 0) {
        fprintf(stderr, PROG ": write error: %s\n", strerror(o->err != 0 ? o->err : errno));
        rc = 1;
    }
    return rc;
}

int decode_canopen(const decode_canopen_args *a, FILE *in, const char *name)
{
    decode_canopen_state *c = calloc(1, sizeof *c);
    if (c == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        return 1;
    }
    const int rc = decode_canopen_body(c, a, in, name);
    free(c);
    return rc;
}
