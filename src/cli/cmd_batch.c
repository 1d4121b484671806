/*
 * cmd_batch.c - `drillhil batch`: offline run of a preset (plus --config / --set overrides),
 * CSV of the state after every step, one-line summary on stderr.
 */
#include <errno.h>
#include <getopt.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli_config.h"
#include "cli/cli_out.h"
#include "cli/cli_file.h"
#include "cli/commands.h"
#include "config/config.h"
#include "dbc/catalog.h"
#include "config/hil.h"
#include "config/preset.h"
#include "run/batch.h"
#include "run/replay.h"
#include "sim/stuck.h"
#include "units.h"

static void batch_usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil batch --preset NAME [--config FILE] [--set section.key=value]...\n"
            "                      [--duration S] [--csv FILE|-] [--dbc FILE]\n\n"
            "Runs a plant model offline with its internal drive source, as fast as possible.\n"
            "With drive.source=trace the TD_CMD frames of the candump -L log drive.trace move\n"
            "the plant, one command period each, exactly as drillhil run --clock lockstep does.\n"
            "  --preset NAME   one of `drillhil presets` (default seed-lab)\n"
            "  --config FILE   INI file of overrides ([sim], [plant], [bit], [drive]; [loop] and\n"
            "                  [iomap] for a trace)\n"
            "  --dbc FILE      catalog for a trace (default dbc/drillstring.dbc, or the installed one)\n"
            "  --set K=V       one override, repeatable, applied after --config\n"
            "  --duration S    same as --set sim.duration=S (applied last)\n"
            "  --csv FILE|-    write t_s,phi_top_rad,phi_bit_rad,omega_top_rad_s,omega_bit_rad_s,\n"
            "                  torque_motor_nm,torque_string_nm,torque_bit_nm,wob_n,stuck after\n"
            "                  every step (each name ends in its unit; stuck: 1 while |omega_bit|\n"
            "                  < sim.stuck_speed); the axial models (rgd2dof, rgdwave) add\n"
            "                  depth_m,rop_m_h, and hook_load_n where hook.mode = driller\n"
            "A progress bar is drawn on a terminal stderr for runs longer than 2e6 steps.\n"
            "Prints a summary line: max/min top and bit speeds, the final and largest SSI (n/a\n"
            "until sim.ssi_window is full), the share of steps stuck and the longest time stuck.\n"
            "Exit status: 0 ok, 1 runtime failure, 2 bad usage or configuration.\n");
}

typedef struct csv_ctx {
    const char *path; /* --csv, NULL: none */
    FILE *csv;        /* stdout, or file.f */
    cli_file_tx file; /* --csv FILE: written whole, renamed over FILE when the run succeeded */
    int progress;
    int axial;                /* batch_axial: the depth and ROP columns */
    int hooked;               /* batch_hooked: the hook load column */
    double stuck_speed_rad_s; /* sim.stuck_speed: the stuck column (sim/stuck.h) */
    uint64_t next_tick;
    int err; /* -errno of the failed open or row write */
} csv_ctx;

/* Opened once the configuration is accepted (a refused one leaves FILE as it was). */
static int open_csv(csv_ctx *c)
{
    const bool to_stdout = strcmp(c->path, "-") == 0;
    c->err = to_stdout ? 0 : cli_file_begin(&c->file, c->path);
    if (c->err < 0) {
        fprintf(stderr, "drillhil batch: --csv %s: %s\n", c->path, cli_file_why(c->err));
        return -1;
    }
    c->csv = to_stdout ? stdout : c->file.f;
    fprintf(c->csv,
            "t_s,phi_top_rad,phi_bit_rad,omega_top_rad_s,omega_bit_rad_s,torque_motor_nm,torque_string_nm,"
            "torque_bit_nm,wob_n,stuck%s%s\n",
            c->axial ? ",depth_m,rop_m_h" : "", c->hooked ? ",hook_load_n" : "");
    return 0;
}

/* The CSV after the run: FILE replaced when it succeeded; when it failed, neither the partial
 * CSV nor an older FILE is left to look like its result. 0, or 1 after printing why not. */
static int close_csv(csv_ctx *c, bool failed)
{
    if (c->csv == stdout) {
        return fflush(stdout) != 0 || ferror(stdout) ? 1 : 0;
    }
    if (c->csv == NULL) {
        return 0;
    }
    if (failed) {
        if (!c->file.direct) {
            fprintf(stderr, "drillhil batch: --csv %s: not kept (the run failed)\n", c->path);
        }
        cli_file_abort(&c->file, true);
        return 0;
    }
    const int closed = cli_file_commit(&c->file);
    if (closed < 0) {
        fprintf(stderr, "drillhil batch: --csv %s: write failed: %s\n", c->path, cli_file_why(closed));
        return 1;
    }
    return 0;
}

static int on_row(void *ctx, const plant_outputs *y, uint64_t step, uint64_t steps)
{
    csv_ctx *c = ctx;
    if (c->csv &&
        (fprintf(c->csv, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d", y->t_s, y->phi_top_rad,
                 y->phi_bit_rad, y->omega_top_rad_s, y->omega_bit_rad_s, y->torque_motor_nm, y->torque_string_nm,
                 y->torque_bit_nm, y->wob_n, stuck_below(y->omega_bit_rad_s, c->stuck_speed_rad_s) ? 1 : 0) < 0 ||
         (c->axial && fprintf(c->csv, ",%.17g,%.17g", y->depth_m, units_m_h(y->rop_m_s)) < 0) ||
         (c->hooked && fprintf(c->csv, ",%.17g", y->hook_load_n) < 0) || fputc('\n', c->csv) == EOF)) {
        c->err = -errno;
        fprintf(stderr, "drillhil batch: --csv %s: write failed: %s\n", c->path, cli_file_why(c->err));
        return 1;
    }
    if (c->progress && step >= c->next_tick) {
        const unsigned pct = (unsigned)(100u * (step + 1) / steps);
        fprintf(stderr, "\r[%-50.*s] %3u%%", (int)(pct / 2), "##################################################", pct);
        c->next_tick += steps / 200 + 1;
    }
    return 0;
}

enum { OPT_CSV = CLI_OPT_OWN, OPT_DBC };

static const struct option batch_options[] = {
    {"help", no_argument, NULL, 'h'},          CLI_SOURCE_OPTIONS, {"csv", required_argument, NULL, OPT_CSV},
    {"dbc", required_argument, NULL, OPT_DBC}, {NULL, 0, NULL, 0},
};

/* 0 to run, 1 after --help, 2 on bad usage (message and usage on stderr). */
static int batch_options_parse(int argc, char **argv, cli_sources *src, const char **csv_path, const char **dbc_path)
{
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, "+:h", batch_options, NULL)) != -1) {
        const int taken = cli_sources_option(src, "drillhil batch", c, optarg);
        if (taken < 0) {
            return 2;
        }
        if (c == 'h') {
            batch_usage(stdout);
            return 1;
        } else if (c == OPT_CSV) {
            *csv_path = optarg;
        } else if (c == OPT_DBC) {
            *dbc_path = optarg;
        } else if (!taken) {
            cli_option_error("drillhil batch", c, argv, batch_options);
            batch_usage(stderr);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "drillhil batch: unexpected argument '%s'\n", argv[optind]);
        batch_usage(stderr);
        return 2;
    }
    return 0;
}

/* The command's large state, on the heap (commands.h). */
typedef struct batch_command {
    cli_sources src;
    config cfg;
    hil_config hc;
} batch_command;

static int cmd_batch_body(void *state, int argc, char **argv)
{
    batch_command *const c = state;
    cli_sources *const src = &c->src;
    const char *csv_path = NULL;
    char catalog[600];
    const char *dbc_path = dbc_default_catalog(catalog, sizeof catalog);
    char msg[512];
    *src = (cli_sources){.preset = "seed-lab"};
    const int parsed = batch_options_parse(argc, argv, src, &csv_path, &dbc_path);
    if (parsed != 0) {
        return parsed == 1 ? 0 : 2;
    }
    sim_config sc;
    config *const cfg = &c->cfg;
    hil_config *const hc = &c->hc;
    if (cli_load_config("drillhil batch", src, &sc, hc, cfg) < 0) {
        return 2;
    }

    csv_ctx ctx = {.path = csv_path,
                   .axial = batch_axial(&sc),
                   .hooked = batch_hooked(&sc),
                   .stuck_speed_rad_s = sc.stuck_speed_rad_s};
    ctx.progress = isatty(STDERR_FILENO) && batch_steps(&sc) > 2000000u;
    if (csv_path != NULL && open_csv(&ctx) < 0) {
        return 1;
    }
    batch_summary s = {0};
    const int rc = sc.drive.source == DRIVE_TRACE ? replay_run(&sc, hc, dbc_path, on_row, &ctx, &s, msg, sizeof msg)
                                                  : batch_run(&sc, on_row, &ctx, &s, msg, sizeof msg);
    if (ctx.progress) {
        fprintf(stderr, "\r%60s\r", "");
    }
    if (rc < 0) {
        fprintf(stderr, "drillhil batch: %s\n", msg);
    } else if (rc == 0 && s.steps == 0) { /* a trace none of whose commands was accepted */
        fprintf(stderr, "drillhil batch: %s%s: no step was run (an empty run is an error)\n",
                sc.drive.source == DRIVE_TRACE ? "drive.trace " : "",
                sc.drive.source == DRIVE_TRACE ? sc.drive.trace : "");
    }
    const bool failed = rc != 0 || s.steps == 0;
    const int status = close_csv(&ctx, failed);
    if (rc != 0) {
        return rc > 0 || rc == -ENOMEM || rc == -EDOM ? 1 : 2; /* > 0: said by on_row; -EDOM: the plant diverged */
    }
    if (s.steps == 0) {
        return 1;
    }
    char ssi_end[16], ssi_max[16];
    fprintf(stderr,
            "%s: %s, %llu steps of %g s: top %.4f..%.4f rad/s, bit %.4f..%.4f rad/s, "
            "SSI %s (max %s), stuck %.1f%% (longest %.3f s)\n",
            src->preset, plant_model_name(sc.plant.model), (unsigned long long)s.steps, sc.dt_s, s.omega_top_min,
            s.omega_top_max, s.omega_bit_min, s.omega_bit_max, cli_out_fixed(s.ssi_end, 3, ssi_end, sizeof ssi_end),
            cli_out_fixed(s.ssi_max, 3, ssi_max, sizeof ssi_max), 100.0 * s.stuck_fraction, s.stuck_time_max_s);
    return status;
}

int cmd_batch(int argc, char **argv)
{
    return cli_run_with_state("drillhil batch", sizeof(batch_command), cmd_batch_body, argc, argv);
}
