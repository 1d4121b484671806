/*
 * cli_trace.h - what the trace inspection commands (stats, plot, monitor) share: reading a candump -L
 * trace (a file, or stdin for '-' or none) record by record with bad lines reported, and
 * their common options, checked numeric options.
 */
#ifndef DRILLHIL_CLI_TRACE_H
#define DRILLHIL_CLI_TRACE_H

#include <getopt.h>
#include <stdint.h>
#include <stdio.h>

#include "canbus/can_log.h"

/** Called for each record with its time stamp (ns since the epoch); nonzero stops the reading
 * and becomes cli_trace_each's return. */
typedef int (*cli_trace_fn)(void *ctx, const can_log_record *rec, int64_t t_ns);

/**
 * Feeds every record of path (NULL or "-": stdin) to fn. A bad line is reported on stderr as
 * "file:line:col: reason", counted into *bad and skipped. Returns 0 at the end of the trace,
 * 1 after an I/O failure (printed as "PROG: ..."), or fn's nonzero return.
 */
int cli_trace_each(const char *prog, const char *path, cli_trace_fn fn, void *ctx, unsigned long *bad);

/* The options every inspection command has (CLI_TRACE_OPTIONS), the E2E one of those that check
 * E2E (CLI_TRACE_E2E_OPTION); a command's own are numbered from CLI_TRACE_OPT_OWN. */
enum { CLI_TRACE_OPT_DBC = 256, CLI_TRACE_OPT_MAX_DELTA, CLI_TRACE_OPT_OWN };
// clang-format off
#define CLI_TRACE_OPTIONS {"help", no_argument, NULL, 'h'}, {"dbc", required_argument, NULL, CLI_TRACE_OPT_DBC}
#define CLI_TRACE_E2E_OPTION {"e2e-max-delta", required_argument, NULL, CLI_TRACE_OPT_MAX_DELTA}
// clang-format on

/* What those options set. */
typedef struct {
    const char *dbc_path; /* --dbc FILE */
    long e2e_max_delta;   /* --e2e-max-delta N, 1..E2E_MAX_DELTA_LIMIT; set the default before */
} cli_trace_common;

/** Takes one of a command's own options (getopt_long's c and optarg): 0, or nonzero after
 * printing why the value is refused. */
typedef int (*cli_trace_opt_fn)(void *args, int c, const char *arg);

/**
 * Runs getopt_long over argv with longopts (which start with CLI_TRACE_OPTIONS): -h/--help
 * prints usage on stdout, --dbc and --e2e-max-delta go into *common, every other option to
 * take. Returns 0 to go on (optind at the first operand), 1 after --help, 2 on bad usage
 * (printed).
 */
int cli_trace_options(const char *prog, int argc, char **argv, const struct option *longopts, void (*usage)(FILE *out),
                      cli_trace_opt_fn take, void *args, cli_trace_common *common);

/** Parses an integer option in [min, max]; prints "PROG: --OPT 'ARG': expected MIN..MAX" and
 * returns -EINVAL otherwise. */
int cli_parse_long(const char *prog, const char *opt, const char *arg, long min, long max, long *out);

/** Parses a finite number of seconds >= 0; prints "PROG: --OPT 'ARG': expected seconds >= 0"
 * and returns -EINVAL otherwise. */
int cli_parse_seconds(const char *prog, const char *opt, const char *arg, double *out);

#endif
