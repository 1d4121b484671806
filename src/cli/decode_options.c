/*
 * decode_options.c - `drillhil decode`'s command line (decode_options.h).
 */
#include "cli/decode_options.h"

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_config.h"
#include "dbc/e2e.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil decode --dbc FILE [--format text|csv|long] [--signals LIST]\n"
            "                       [--line-buffered] [--strict] [--e2e-max-delta N] [TRACE|-]\n"
            "       drillhil decode --canopen [--eds FILE] [--node-id N] [--csv] [--line-buffered] [TRACE|-]\n"
            "\n"
            "Decode a candump -L log (TRACE, or stdin when TRACE is '-' or absent) through a DBC.\n"
            "Works live: candump -L vcan0 | drillhil decode --dbc dbc/drillstring.dbc\n"
            "\n"
            "  --dbc FILE          the catalog (required); loaded leniently: every problem is\n"
            "                      reported as FILE:LINE:COL: warning|error: ..., a file with\n"
            "                      warnings only is decoded (rules: docs/traces.md)\n"
            "  --strict            refuse a DBC with any warning (exit 2)\n"
            "  --format text       (default) one line per frame, see below\n"
            "  --format csv        one CSV row per frame: t,message,<one column per signal>;\n"
            "                      cells of signals not in the frame are empty; enums as numbers;\n"
            "                      unknown frames: message = raw frame text. A signal name that\n"
            "                      occurs in several messages is headed MESSAGE.SIGNAL\n"
            "  --csv               the same as --format csv\n"
            "  --format long       one CSV row per signal value: t,message,signal,value,unit\n"
            "                      (tidy data); frames of unknown IDs give no row\n"
            "  --signals LIST      only these signals, in this order (comma-separated; SIGNAL\n"
            "                      takes it from every message that has one, MESSAGE.SIGNAL one);\n"
            "                      frames without any of them give no row\n"
            "  --line-buffered     write each line at once (default: only on a terminal;\n"
            "                      files and pipes get block-buffered output)\n"
            "  --e2e-max-delta N   largest accepted E2E counter step (default 1: any lost frame\n"
            "                      shows as WRONG_SEQUENCE)\n"
            "  --canopen           CANopen instead of a DBC: every frame by service (NMT, SYNC, TIME,\n"
            "                      EMCY, HEARTBEAT, SDO_REQ/SDO_RESP with index:sub, name and value,\n"
            "                      segmented transfers reassembled, aborts named; RPDOn/TPDOn by their\n"
            "                      mapping, following the mapping SDOs of the trace); docs/canopen.md\n"
            "  --eds FILE          --canopen: names, types and PDO defaults from this EDS (default: the\n"
            "                      dictionary of drillhil's own CiA 402 node)\n"
            "  --node-id N         --canopen: only node N's frames (1..127; default every node)\n"
            "  -h, --help          this text\n"
            "\n"
            "Default output, one line per frame: time, interface, message name, then\n"
            "signal=value [unit] for each signal carried (enums by name; multiplexed signals\n"
            "when their switches select them, SG_MUL_VAL_ included), and E2E=<verdict> for\n"
            "E2E-protected messages (OK, BAD_CRC, REPEATED, WRONG_SEQUENCE). Unknown IDs are shown\n"
            "as '? <frame>', error frames as 'ERROR <state> ...'.\n"
            "Bad lines are reported on stderr as file:line:col: message and decoding goes on;\n"
            "exit status 0 all lines good, 1 I/O failure, 2 bad usage or any bad line.\n");
}

enum {
    OPT_DBC = 256,
    OPT_CSV,
    OPT_MAX_DELTA,
    OPT_FORMAT,
    OPT_SIGNALS,
    OPT_LINEBUF,
    OPT_CANOPEN,
    OPT_EDS,
    OPT_NODE,
    OPT_STRICT
};

static const struct option decode_options[] = {
    {"help", no_argument, NULL, 'h'},
    {"dbc", required_argument, NULL, OPT_DBC},
    {"csv", no_argument, NULL, OPT_CSV},
    {"format", required_argument, NULL, OPT_FORMAT},
    {"signals", required_argument, NULL, OPT_SIGNALS},
    {"line-buffered", no_argument, NULL, OPT_LINEBUF},
    {"strict", no_argument, NULL, OPT_STRICT},
    {"e2e-max-delta", required_argument, NULL, OPT_MAX_DELTA},
    DECODE_CANOPEN_OPTIONS(OPT_CANOPEN),
    {NULL, 0, NULL, 0},
};

/* One option of decode's own: 0 taken, 2 bad usage (message on stderr). */
static int decode_option(int c, const char *arg, decode_args *a)
{
    char *end;
    switch (c) {
    case OPT_DBC:
        a->dbc_path = arg;
        return 0;
    case OPT_CSV:
        a->format = FMT_CSV;
        return 0;
    case OPT_FORMAT:
        if (strcmp(arg, "text") == 0 || strcmp(arg, "csv") == 0 || strcmp(arg, "long") == 0) {
            a->format = arg[0] == 't' ? FMT_TEXT : arg[0] == 'c' ? FMT_CSV : FMT_LONG;
            return 0;
        }
        fprintf(stderr, "drillhil decode: --format '%s': expected text, csv or long\n", arg);
        return 2;
    case OPT_SIGNALS:
        a->signals = arg;
        return 0;
    case OPT_LINEBUF:
        a->line_buffered = true;
        return 0;
    case OPT_STRICT:
        a->strict = true;
        return 0;
    case OPT_CANOPEN:
    case OPT_EDS:
    case OPT_NODE:
        return decode_canopen_option("drillhil decode", c - OPT_CANOPEN, arg, &a->co);
    default: /* OPT_MAX_DELTA */
        errno = 0;
        a->max_delta = strtol(arg, &end, 10);
        if (errno != 0 || *end != '\0' || a->max_delta < 1 || a->max_delta > (long)E2E_MAX_DELTA_LIMIT) {
            fprintf(stderr, "drillhil decode: --e2e-max-delta '%s': expected 1..%u\n", arg, E2E_MAX_DELTA_LIMIT);
            return 2;
        }
        return 0;
    }
}

int decode_options_parse(int argc, char **argv, decode_args *a)
{
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, ":h", decode_options, NULL)) != -1) {
        if (c == 'h') {
            usage(stdout);
            return 1;
        }
        if (c < OPT_DBC || c > OPT_STRICT) {
            cli_option_error("drillhil decode", c, argv, decode_options);
            return 2;
        }
        if (decode_option(c, optarg, a) != 0) {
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
