/*
 * cli_trace.h - what the trace inspection commands (stats, plot) share: reading a candump -L
 * trace (a file, or stdin for '-' or none) record by record with bad lines reported, and
 * checked numeric options.
 */
#ifndef DRILLHIL_CLI_TRACE_H
#define DRILLHIL_CLI_TRACE_H

#include <stdint.h>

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

/** Parses an integer option in [min, max]; prints "PROG: --OPT 'ARG': expected MIN..MAX" and
 * returns -EINVAL otherwise. */
int cli_parse_long(const char *prog, const char *opt, const char *arg, long min, long max, long *out);

/** Parses a finite number of seconds >= 0; prints "PROG: --OPT 'ARG': expected seconds >= 0"
 * and returns -EINVAL otherwise. */
int cli_parse_seconds(const char *prog, const char *opt, const char *arg, double *out);

#endif
