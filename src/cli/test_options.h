/*
 * test_options.h - the command line of `drillhil test` (prefix to_): its options parsed and
 * checked against each other, its --help, and the --baseline file read before anything runs.
 * Part of the command layer: it prints its messages (on stderr, "drillhil test: ...").
 */
#ifndef DRILLHIL_CLI_TEST_OPTIONS_H
#define DRILLHIL_CLI_TEST_OPTIONS_H

#include <stdbool.h>

#include "run/values.h"

#define TO_MAX_SCENARIOS 256
#define TO_MAX_JOBS 64

typedef struct {
    const char *iface;
    const char *controller; /* --controller: overrides every scenario's */
    const char *junit;
    const char *out;
    const char *dbc;
    const char *values_out; /* --values-out */
    const char *baseline;   /* --baseline */
    val_set base;           /* the baseline's values, read before anything runs */
    const char *plan;       /* --plan DIR */
    const char *merge;      /* --merge DIR */
    unsigned jobs;          /* --jobs: scenarios at a time, each on a bus of its own (> 1) */
    bool netns;             /* --netns */
    bool list;              /* --list */
    bool print_controller;  /* --print-controller */
} test_options;
/**
 * Parses argv into *o (the scenarios are argv[optind..argc)). 0 parsed, 1 --help printed, -EINVAL
 * after a message: an unknown option, a bad --jobs, options that do not go together, no or too
 * many scenarios, a bad --baseline file.
 */
int to_parse(int argc, char **argv, test_options *o);

#endif
