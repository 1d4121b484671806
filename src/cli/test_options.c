/* test_options.c - see test_options.h. */
#include "cli/test_options.h"

#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli/cli_config.h"
#include "dbc/catalog.h"

#define PROG "drillhil test"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil test [--iface IFACE] [--controller CMD] [--junit FILE] [--out DIR] [--dbc FILE]\n"
            "                     [--values-out FILE] [--baseline FILE] [--print-controller]\n"
            "                     [--jobs N] [--netns] [--plan DIR] SCENARIO.ini...\n"
            "       drillhil test --merge DIR --junit FILE [--values-out FILE]\n"
            "       drillhil test --list\n\n"
            "Runs controller test scenarios against the emulator on a CAN interface and gives a verdict\n"
            "per check (docs/testing.md). For each scenario: the rig is set up, the controller started\n"
            "(its command line split into words, no shell; {iface}, {rpm}, {dbc}, {drive_fw} (the drive-fw\n"
            "next to drillhil) and {string} (drive-fw's string flags from the scenario's plant)\n"
            "substituted; in a process group of its own), the scenario run with its events, the controller's whole "
            "process group\n"
            "stopped (SIGTERM, SIGKILL after 2 s) and the checks evaluated on the recorded run. Prints\n"
            "EVENT SCENARIO/NAME fired at T|never per when event, PASS|FAIL SCENARIO/CHECK value=V limit=L\n"
            "per check (SKIP|FAIL SCENARIO/CHECK: event X never fired after one that did not fire; XFAIL|XPASS\n"
            "SCENARIO for one with expect = fail), then: scenarios: N passed, M failed, X xfailed, Y xpassed.\n"
            "A run ends in ERROR when no accepted TD_CMD came for 20 s of wall time while it waited for\n"
            "one, or at its wall-clock limit (docs/testing.md).\n\n"
            "  --iface IFACE     CAN interface (default vcan0)\n"
            "  --controller CMD  controller command line for every scenario (overrides [scenario]\n"
            "                    controller); without any, an external controller is waited for\n"
            "  --junit FILE      JUnit XML: a testsuite per scenario, a testcase per check\n"
            "  --out DIR         per scenario DIR/NAME/trace.log (candump -L), trace.csv, plot.png,\n"
            "                    controller.log; DIR/report.md with the verdict table\n"
            "  --dbc FILE        message catalog (default dbc/drillstring.dbc, or the installed one)\n"
            "  --values-out FILE every check's value, limit and tolerance as JSON (for --baseline)\n"
            "  --baseline FILE   compare each value with a previous run's --values-out: a value that\n"
            "                    moved by more than its check's tolerance (default 5 %% of |baseline|;\n"
            "                    of |limit| where the baseline is 0) is MOVED and fails the run\n"
            "  --print-controller print each scenario's controller command line as it would run, run none\n"
            "  --jobs N          run N scenarios at a time (1..64; default 1), each in a network\n"
            "                    namespace of its own with its own vcan named --iface (created and\n"
            "                    gone with the job): the same verdicts, traces and files as one at a\n"
            "                    time, the output in scenario order. Needs root or unprivileged user\n"
            "                    namespaces (refused with the reason before anything runs)\n"
            "  --netns           run in a network namespace of its own with its own vcan --iface\n"
            "  --plan DIR        print one command line per scenario (for GNU parallel, a Slurm array,\n"
            "                    a CI matrix), run none: each writes DIR/NNN-NAME.xml and .json (and\n"
            "                    with --out, OUT/NNN-NAME); plan with --netns for lines that run at\n"
            "                    the same time on one machine\n"
            "  --merge DIR       join DIR/*.xml (name order) into --junit FILE and DIR/*.json into\n"
            "                    --values-out FILE; exit 1 when the merged runs have a failure or error\n"
            "  --list            the stock scenarios (installed: PREFIX/share/drillhil/scenarios; in the\n"
            "                    source tree: tests/scenarios), one NAME PATH a line\n\n"
            "Every scenario is checked before anything runs: a bad one is reported as FILE:LINE.\n"
            "Exit status: 0 every scenario passed or failed as expected (XFAIL), 1 a check failed, a\n"
            "scenario with expect = fail passed (XPASS, strict), a value moved from the baseline or a\n"
            "run ended in ERROR (a controller that could not be started or died, a limit reached),\n"
            "2 bad usage, a bad scenario or a bad baseline file.\n");
}

enum {
    OPT_IFACE = 256,
    OPT_CONTROLLER,
    OPT_JUNIT,
    OPT_OUT,
    OPT_DBC,
    OPT_VALUES_OUT,
    OPT_BASELINE,
    OPT_PLAN,
    OPT_MERGE,
    OPT_LIST,
    OPT_PRINT,
    OPT_NETNS,
    OPT_JOBS
};

static const struct option long_options[] = {
    {"help", no_argument, NULL, 'h'},
    {"iface", required_argument, NULL, OPT_IFACE},
    {"controller", required_argument, NULL, OPT_CONTROLLER},
    {"junit", required_argument, NULL, OPT_JUNIT},
    {"out", required_argument, NULL, OPT_OUT},
    {"dbc", required_argument, NULL, OPT_DBC},
    {"values-out", required_argument, NULL, OPT_VALUES_OUT},
    {"baseline", required_argument, NULL, OPT_BASELINE},
    {"list", no_argument, NULL, OPT_LIST},
    {"print-controller", no_argument, NULL, OPT_PRINT},
    {"plan", required_argument, NULL, OPT_PLAN},
    {"merge", required_argument, NULL, OPT_MERGE},
    {"netns", no_argument, NULL, OPT_NETNS},
    {"jobs", required_argument, NULL, OPT_JOBS},
    {NULL, 0, NULL, 0},
};

/* --baseline is read before anything runs: a bad file is bad usage. */
static int load_baseline(test_options *o)
{
    if (o->baseline == NULL) {
        return 0;
    }
    val_diag d;
    const int rc = val_load(&o->base, o->baseline, &d);
    if (rc < 0 && d.line > 0) {
        fprintf(stderr, PROG ": --baseline %s:%d:%d: %s\n", o->baseline, d.line, d.column, d.msg);
    } else if (rc < 0) {
        fprintf(stderr, PROG ": --baseline %s: %s\n", o->baseline, d.msg);
    }
    return rc < 0 ? -EINVAL : 0;
}

static int parse_jobs(const char *text, unsigned *jobs)
{
    char *end;
    errno = 0;
    const long v = strtol(text, &end, 10);
    if (errno != 0 || end == text || *end != '\0' || v < 1 || v > TO_MAX_JOBS) {
        fprintf(stderr, PROG ": --jobs '%s': a whole number 1..%d\n", text, TO_MAX_JOBS);
        return -EINVAL;
    }
    *jobs = (unsigned)v;
    return 0;
}

/* --list and --merge take no scenario; --merge writes --junit and takes no run's options. */
static int check_alone(int argc, const test_options *o)
{
    const char *what = o->list ? "--list" : "--merge";
    if (optind < argc) {
        fprintf(stderr, PROG ": %s takes no scenario\n", what);
        return -EINVAL;
    }
    if (o->merge != NULL && (o->list || o->junit == NULL)) {
        fprintf(stderr, PROG ": --merge needs --junit FILE%s\n", o->list ? " and no --list" : "");
        return -EINVAL;
    }
    return 0;
}

/* --plan prints and --jobs runs: one of them; --print-controller runs nothing either. */
static int check_modes(const test_options *o)
{
    if (o->plan != NULL && (o->jobs > 1 || o->print_controller)) {
        fprintf(stderr, PROG ": --plan prints the runs: not with %s\n", o->jobs > 1 ? "--jobs" : "--print-controller");
        return -EINVAL;
    }
    if (o->jobs > 1 && o->netns) {
        fprintf(stderr, PROG ": --jobs already runs each scenario in a namespace of its own: drop --netns\n");
        return -EINVAL;
    }
    return 0;
}

/* 0 parsed, 1 --help printed, -EINVAL after a message. */
int to_parse(int argc, char **argv, test_options *o)
{
    static char catalog[600];
    *o = (test_options){.iface = "vcan0", .dbc = dbc_default_catalog(catalog, sizeof catalog), .jobs = 1};
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, "+:h", long_options, NULL)) != -1) {
        const char **value[] = {&o->iface,      &o->controller, &o->junit, &o->out,  &o->dbc,
                                &o->values_out, &o->baseline,   &o->plan,  &o->merge}; /* OPT_* order */
        if (c >= OPT_IFACE && c <= OPT_MERGE) {
            *value[c - OPT_IFACE] = optarg;
        } else if (c == OPT_LIST || c == OPT_PRINT || c == OPT_NETNS) {
            *(c == OPT_LIST ? &o->list : c == OPT_PRINT ? &o->print_controller : &o->netns) = true;
        } else if (c == OPT_JOBS) {
            if (parse_jobs(optarg, &o->jobs) < 0) {
                return -EINVAL;
            }
        } else if (c == 'h') {
            usage(stdout);
            return 1;
        } else {
            cli_option_error(PROG, c, argv, long_options);
            return -EINVAL;
        }
    }
    if (o->list || o->merge != NULL) {
        return check_alone(argc, o);
    }
    if (optind >= argc) {
        fprintf(stderr, PROG ": no scenario given (see --help)\n");
        return -EINVAL;
    }
    if (argc - optind > TO_MAX_SCENARIOS) {
        fprintf(stderr, PROG ": more than %d scenarios\n", TO_MAX_SCENARIOS);
        return -EINVAL;
    }
    return check_modes(o) < 0 ? -EINVAL : load_baseline(o);
}
