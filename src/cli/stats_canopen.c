/* stats_canopen.c - see stats_canopen.h. */
#include "cli/stats_canopen.h"

#include <inttypes.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_trace.h"
#include "cli/decode_canopen.h"
#include "inspect/co_decode.h"
#include "inspect/co_stats.h"

#define PROG "drillhil stats"

static int add(void *ctx, const can_log_record *rec, int64_t t_ns)
{
    co_stats_add(ctx, t_ns, &rec->msg);
    return 0;
}

static double ms(double ns)
{
    return ns / 1e6;
}

/* Seconds from the trace's first frame. */
static double at_s(const co_stats *st, int64_t t_ns)
{
    return (double)(t_ns - st->first_ns) / 1e9;
}

static void print_counts(const co_stats *st)
{
    printf("%-6s", "node");
    for (unsigned s = 1; s < CO_STATS_SERVICES; s++) {
        printf(" %9s", co_decode_service_name((co_decode_service)s));
    }
    printf(" %9s\n", "other");
    for (size_t n = 0; n < CO_DECODE_NODES; n++) {
        uint64_t any = 0;
        for (unsigned s = 0; s < CO_STATS_SERVICES; s++) {
            any += st->count[n][s];
        }
        if (any == 0) {
            continue;
        }
        if (n == 0) {
            printf("%-6s", "-");
        } else {
            printf("%-6zu", n);
        }
        for (unsigned s = 1; s < CO_STATS_SERVICES; s++) {
            printf(" %9" PRIu64, st->count[n][s]);
        }
        printf(" %9" PRIu64 "\n", st->count[n][CO_DECODE_OTHER]);
    }
}

static void print_period(const char *what, const co_stats *st, const co_stats_period *p)
{
    printf("%s: %" PRIu64 " periods, mean %.3f ms, std %.3f ms, min %.3f ms, max %.3f ms at %.3f s\n", what, p->n,
           ms(p->mean_ns), ms(co_stats_std_ns(p)), ms((double)p->min_ns), ms((double)p->max_ns),
           at_s(st, p->max_at_ns));
}

static void print_timing(const co_stats *st)
{
    if (st->sync.n > 0) {
        print_period("SYNC period", st, &st->sync);
    } else {
        printf("SYNC period: fewer than 2 SYNCs\n");
    }
    if (st->lat_n > 0) {
        printf("SYNC -> TPDO latency: %" PRIu64 " TPDOs, p50 %.0f us, p99 %.0f us, max %.0f us\n", st->lat_n,
               co_stats_latency_us(st, 0.5), co_stats_latency_us(st, 0.99), (double)st->lat_max_ns / 1e3);
    } else {
        printf("SYNC -> TPDO latency: no TPDO after a SYNC\n");
    }
    for (size_t n = 1; n < CO_DECODE_NODES; n++) {
        if (st->heartbeat[n].n > 0) {
            char what[48];
            snprintf(what, sizeof what, "heartbeat node %zu", n);
            print_period(what, st, &st->heartbeat[n]);
        }
    }
}

static void print_emcys(const co_stats *st)
{
    printf("EMCY: %" PRIu64 "\n", st->emcy_n);
    for (uint64_t i = 0; i < st->emcy_n && i < CO_STATS_EMCY_KEPT; i++) {
        const co_stats_emcy *e = &st->emcy[i];
        printf("  %.6f s node %u 0x%04X %s, error register 0x%02X\n", at_s(st, e->t_ns), e->node, e->code,
               co_decode_emcy_name(e->code), e->reg);
    }
    if (st->emcy_n > CO_STATS_EMCY_KEPT) {
        printf("  ... %" PRIu64 " more\n", st->emcy_n - CO_STATS_EMCY_KEPT);
    }
}

/* A period series as JSON (seconds), or null with fewer than 2 events. */
static json_t *json_period(const co_stats *st, const co_stats_period *p)
{
    if (p->n == 0) {
        return json_null();
    }
    return json_pack("{s:I, s:f, s:f, s:f, s:f, s:f}", "periods", (json_int_t)p->n, "mean_s", p->mean_ns / 1e9, "std_s",
                     co_stats_std_ns(p) / 1e9, "min_s", (double)p->min_ns / 1e9, "max_s", (double)p->max_ns / 1e9,
                     "max_at_s", at_s(st, p->max_at_ns));
}

/* Per node (null: frames of no node) the frames per service, nodes with none left out. */
static json_t *json_counts(const co_stats *st)
{
    json_t *a = json_array();
    for (size_t n = 0; a != NULL && n < CO_DECODE_NODES; n++) {
        uint64_t any = 0;
        for (unsigned s = 0; s < CO_STATS_SERVICES; s++) {
            any += st->count[n][s];
        }
        if (any == 0) {
            continue;
        }
        json_t *c = json_object();
        for (unsigned s = 1; c != NULL && s < CO_STATS_SERVICES; s++) {
            json_object_set_new(c, co_decode_service_name((co_decode_service)s),
                                json_integer((json_int_t)st->count[n][s]));
        }
        json_object_set_new(c, "other", json_integer((json_int_t)st->count[n][CO_DECODE_OTHER]));
        json_array_append_new(
            a, json_pack("{s:o, s:o}", "node", n == 0 ? json_null() : json_integer((json_int_t)n), "frames", c));
    }
    return a;
}

static json_t *json_timing(const co_stats *st)
{
    json_t *hb = json_array();
    for (size_t n = 1; hb != NULL && n < CO_DECODE_NODES; n++) {
        if (st->heartbeat[n].n > 0) {
            json_array_append_new(
                hb, json_pack("{s:I, s:o}", "node", (json_int_t)n, "period", json_period(st, &st->heartbeat[n])));
        }
    }
    json_t *lat = st->lat_n == 0
        ? json_null()
        : json_pack("{s:I, s:f, s:f, s:f}", "tpdos", (json_int_t)st->lat_n, "p50_us", co_stats_latency_us(st, 0.5),
                    "p99_us", co_stats_latency_us(st, 0.99), "max_us", (double)st->lat_max_ns / 1e3);
    return json_pack("{s:o, s:o, s:o}", "sync_period", json_period(st, &st->sync), "sync_tpdo_latency", lat,
                     "heartbeat", hb);
}

static json_t *json_emcys(const co_stats *st)
{
    json_t *a = json_array();
    for (uint64_t i = 0; a != NULL && i < st->emcy_n && i < CO_STATS_EMCY_KEPT; i++) {
        const co_stats_emcy *e = &st->emcy[i];
        json_array_append_new(a,
                              json_pack("{s:f, s:i, s:i, s:s, s:i}", "t_s", at_s(st, e->t_ns), "node", e->node, "code",
                                        e->code, "name", co_decode_emcy_name(e->code), "error_register", e->reg));
    }
    return json_pack("{s:I, s:o}", "count", (json_int_t)st->emcy_n, "first", a);
}

/* The figures as one JSON object on stdout: 0, or 1 (out of memory or a write error, printed). */
static int print_json(const co_stats *st)
{
    const double dur = st->frames > 1 ? (double)(st->last_ns - st->first_ns) / 1e9 : 0.0;
    json_t *root = json_pack("{s:I, s:f, s:I, s:o, s:o, s:o}", "frames", (json_int_t)st->frames, "duration_s", dur,
                             "time_reversals", (json_int_t)st->time_reversals, "counts", json_counts(st), "timing",
                             json_timing(st), "emcy", json_emcys(st));
    const int rc = root == NULL || json_dumpf(root, stdout, JSON_INDENT(2) | JSON_REAL_PRECISION(17)) != 0 ? 1 : 0;
    json_decref(root);
    if (rc != 0) {
        fprintf(stderr, PROG ": --json: out of memory or a write error\n");
        return 1;
    }
    putchar('\n');
    return 0;
}

/* The command's large state, on the heap (commands.h). */
typedef struct stats_canopen_state {
    co_dict_obj store[CO_DICT_MAX];
    co_dict dict;
    co_stats st;
} stats_canopen_state;

static int stats_canopen_body(stats_canopen_state *c, const char *trace, const char *eds, long node_id, bool json)
{
    co_dict_obj *const store = c->store;
    co_dict *const dict = &c->dict;
    co_stats *const st = &c->st;
    if (decode_canopen_dict(PROG, eds, dict, store) != 0) {
        return 2;
    }
    co_stats_init(st, dict, (uint8_t)node_id);
    unsigned long bad = 0;
    const int rc = cli_trace_each(PROG, trace, add, st, &bad);
    if (rc != 0) {
        return rc;
    }
    if (json) {
        const int jrc = print_json(st);
        return jrc != 0 ? jrc : bad > 0 ? 2 : 0;
    }
    const double dur = st->frames > 1 ? (double)(st->last_ns - st->first_ns) / 1e9 : 0.0;
    printf("CANopen: %" PRIu64 " frames in %.3f s (%s)%s\n\n", st->frames, dur,
           trace != NULL && strcmp(trace, "-") != 0 ? trace : "<stdin>",
           st->time_reversals > 0 ? ", time stamps going back: excluded from the timing" : "");
    print_counts(st);
    putchar('\n');
    print_timing(st);
    print_emcys(st);
    return bad > 0 ? 2 : 0;
}

int stats_canopen(const char *trace, const char *eds, long node_id, bool json)
{
    stats_canopen_state *c = calloc(1, sizeof *c);
    if (c == NULL) {
        fprintf(stderr, "drillhil stats: out of memory\n");
        return 1;
    }
    const int rc = stats_canopen_body(c, trace, eds, node_id, json);
    free(c);
    return rc;
}
