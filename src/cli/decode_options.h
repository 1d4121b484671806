/*
 * decode_options.h - the command line of `drillhil decode` (prefix decode_options_): its options
 * parsed into decode_args, and its --help. Part of the command layer: it prints its messages (on
 * stderr, "drillhil decode: ...").
 */
#ifndef DRILLHIL_CLI_DECODE_OPTIONS_H
#define DRILLHIL_CLI_DECODE_OPTIONS_H

#include <stdbool.h>

#include "cli/decode_canopen.h"

typedef enum { FMT_TEXT, FMT_CSV, FMT_LONG } out_format;

typedef struct decode_args {
    const char *dbc_path, *trace, *signals;
    out_format format;
    bool line_buffered, strict;
    long max_delta;
    decode_canopen_opts co;
} decode_args;

/** 0 to decode, 1 after --help (printed), 2 on bad usage (message on stderr). Options and the one
 * TRACE may come in any order, as getopt_long permutes them. */
int decode_options_parse(int argc, char **argv, decode_args *a);

#endif
