/*
 * cli_trace.c - trace reading and option parsing shared by the inspection commands.
 */
#include "cli/cli_trace.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_config.h"
#include "dbc/e2e.h"
#include "inspect/trace_reader.h"

#define READ_BUF (1u << 20)
#define NS_PER_S INT64_C(1000000000)

/* Where the trace's time ran backwards (the figures take such a record at the time before it). */
static void tell_reversals(const trace_reader *rd, const char *name)
{
    if (rd->reversals > 0) {
        fprintf(stderr,
                "%s:%lu: time runs backwards: %" PRId64 ".%09" PRId64 " s after %" PRId64 ".%09" PRId64 " s (%" PRIu64
                " time%s in the trace, the first here)\n",
                name, rd->first_reversal_line, rd->reversal_ns / NS_PER_S, rd->reversal_ns % NS_PER_S,
                rd->reversal_after_ns / NS_PER_S, rd->reversal_after_ns % NS_PER_S, rd->reversals,
                rd->reversals == 1 ? "" : "s");
    }
}

static int read_records(const char *prog, trace_reader *rd, const char *name, cli_trace_fn fn, void *ctx,
                        unsigned long *bad)
{
    for (;;) {
        can_log_record rec;
        can_log_diag diag;
        int64_t t_ns = 0;
        const int rc = trace_reader_next(rd, &rec, &t_ns, &diag);
        if (rc == 0) {
            tell_reversals(rd, name);
            return 0;
        }
        if (rc < 0) {
            char why[512];
            fprintf(stderr, "%s\n", can_log_diag_format(&diag, name, why, sizeof why));
            if (rc == -EIO || rc == -EINVAL) {
                fprintf(stderr, "%s: reading %s failed\n", prog, name);
                return 1;
            }
            (*bad)++;
            continue;
        }
        const int stop = fn(ctx, &rec, t_ns);
        if (stop != 0) {
            return stop;
        }
    }
}

static int read_all(const char *prog, FILE *in, const char *name, cli_trace_fn fn, void *ctx, unsigned long *bad)
{
    char *buf = malloc(READ_BUF); /* large: neither on the stack nor in .bss */
    if (buf == NULL) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return 1;
    }
    trace_reader rd;
    trace_reader_init(&rd, in, buf, READ_BUF);
    const int rc = read_records(prog, &rd, name, fn, ctx, bad);
    free(buf);
    return rc;
}

int cli_trace_each(const char *prog, const char *path, cli_trace_fn fn, void *ctx, unsigned long *bad)
{
    FILE *in = stdin;
    const char *name = "<stdin>";
    if (path != NULL && strcmp(path, "-") != 0) {
        in = fopen(path, "r");
        if (in == NULL) {
            fprintf(stderr, "%s: %s: %s\n", prog, path, strerror(errno));
            return 1;
        }
        name = path;
    }
    const int rc = read_all(prog, in, name, fn, ctx, bad);
    if (in != stdin) {
        fclose(in);
    }
    if (rc == 0 && *bad > 0) {
        fprintf(stderr, "%s: %lu bad line%s in %s\n", prog, *bad, *bad == 1 ? "" : "s", name);
    }
    return rc;
}

int cli_parse_long(const char *prog, const char *opt, const char *arg, long min, long max, long *out)
{
    char *end;
    errno = 0;
    const long v = strtol(arg, &end, 10);
    if (errno != 0 || end == arg || *end != '\0' || v < min || v > max) {
        fprintf(stderr, "%s: --%s '%s': expected %ld..%ld\n", prog, opt, arg, min, max);
        return -EINVAL;
    }
    *out = v;
    return 0;
}

int cli_parse_seconds(const char *prog, const char *opt, const char *arg, double *out)
{
    char *end;
    errno = 0;
    const double v = strtod(arg, &end);
    if (errno != 0 || end == arg || *end != '\0' || !isfinite(v) || v < 0.0) {
        fprintf(stderr, "%s: --%s '%s': expected seconds >= 0\n", prog, opt, arg);
        return -EINVAL;
    }
    *out = v;
    return 0;
}

int cli_trace_options(const char *prog, int argc, char **argv, const struct option *longopts, void (*usage)(FILE *out),
                      cli_trace_opt_fn take, void *args, cli_trace_common *common)
{
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, ":h", longopts, NULL)) != -1) {
        if (c == 'h') {
            usage(stdout);
            return 1;
        }
        if (c == CLI_TRACE_OPT_DBC) {
            common->dbc_path = optarg;
        } else if (c == CLI_TRACE_OPT_MAX_DELTA) {
            if (cli_parse_long(prog, "e2e-max-delta", optarg, 1, E2E_MAX_DELTA_LIMIT, &common->e2e_max_delta) != 0) {
                return 2;
            }
        } else if (c == '?' || c == ':') {
            cli_option_error(prog, c, argv, longopts);
            return 2;
        } else if (take(args, c, optarg) != 0) {
            return 2;
        }
    }
    return 0;
}
