/*
 * cli_config.h - the configuration as every subcommand builds it: the preset, then --config FILE,
 * then each --set section.key=value in order, then --duration; the [sim]/[plant]/[bit]/[drive]
 * keys (config/preset.h) and the [loop]/[iomap] keys (config/hil.h), then the cross-field check.
 */
#ifndef DRILLHIL_CLI_CONFIG_H
#define DRILLHIL_CLI_CONFIG_H

#include <getopt.h>
#include <stddef.h>

#include "config/config.h"
#include "dbc/dbc.h"
#include "config/hil.h"
#include "config/preset.h"

/* Where a command's configuration comes from, collected while it parses its options. */
#define CLI_MAX_SETS 128
typedef struct cli_sources {
    const char *preset;             /* --preset NAME */
    const char *config_path;        /* --config FILE, NULL = none */
    const char *duration;           /* --duration S, NULL = the preset's sim.duration */
    const char *sets[CLI_MAX_SETS]; /* each --set section.key=value, in order */
    size_t n_sets;
} cli_sources;

/* The getopt_long rows of the options a cli_sources collects (values from 256 up); a command
 * numbers its own options from CLI_OPT_OWN. */
enum { CLI_OPT_PRESET = 256, CLI_OPT_CONFIG, CLI_OPT_DURATION, CLI_OPT_SET, CLI_OPT_OWN };
#define CLI_SOURCE_OPTIONS \
    {"preset", required_argument, NULL, CLI_OPT_PRESET}, {"config", required_argument, NULL, CLI_OPT_CONFIG}, \
        {"duration", required_argument, NULL, CLI_OPT_DURATION}, \
    { \
        "set", required_argument, NULL, CLI_OPT_SET \
    }

/**
 * Takes getopt_long's option c with its argument into src when it is one of
 * CLI_SOURCE_OPTIONS: 1 taken, 0 not one of them, -ENOSPC after printing "PROG: more than N
 * --set options".
 */
int cli_sources_option(cli_sources *src, const char *prog, int c, const char *arg);

/**
 * Fills sc, hc and cfg from src. On a problem prints "PROG: reason" (naming the file:line or
 * the option) on stderr and returns -EINVAL.
 */
int cli_load_config(const char *prog, const cli_sources *src, sim_config *sc, hil_config *hc, config *cfg);

/** A command's main over its large state (commands.h): body(state, argc, argv) with state a zeroed
 * heap block of size bytes, freed after. body's exit status, or 1 after "PROG: out of memory". */
int cli_run_with_state(const char *prog, size_t size, int (*body)(void *state, int argc, char **argv), int argc,
                       char **argv);

/** Prints what getopt_long refused as "PROG: reason" (config_getopt_error) on stderr. */
void cli_option_error(const char *prog, int c, char *const *argv, const struct option *longopts);

/**
 * Loads the catalog at path (NULL: prints "PROG: --dbc FILE is required"), leniently: every
 * problem is printed as "file:line:col: warning|error: reason", then a summary line; a file
 * with warnings only loads. 0, or -EINVAL after printing (*db then needs no dbc_free).
 */
int cli_load_dbc(const char *prog, const char *path, dbc_db *db);

/** As cli_load_dbc; strict: every warning is an error (the --strict option of a command). */
int cli_load_dbc_mode(const char *prog, const char *path, bool strict, dbc_db *db);

#endif
