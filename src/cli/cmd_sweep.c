/*
 * cmd_sweep.c - `drillhil sweep`: the stick-slip map of a preset over a grid of (rpm, WOB)
 * points, one offline co-simulation (run/cosim.h) per point, on local worker processes or
 * fanned out by a plan (GNU parallel, a Slurm job array) and merged (cli/sweep_map.h).
 *
 * Every way of running a point goes through run_point: the same configuration sources, the
 * same arithmetic for the point's rpm and WOB (from the axis and the point number, never from
 * a printed value), the same row text. So a point's row is the same bytes wherever it runs.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli_config.h"
#include "cli/cli_file.h"
#include "cli/cli_proc.h"
#include "cli/commands.h"
#include "cli/sweep_base.h"
#include "cli/sweep_map.h"
#include "dbc/catalog.h"
#include "run/cosim.h"
#include "units.h"

#define PROG "drillhil sweep"
#define SWEEP_MAX_LAWS 3
#define SWEEP_MAX_POINTS 10000 /* the point files are numbered in five digits */
#define SWEEP_MAX_JOBS 256
#define ARGS_MAX 4096

static void sweep_usage(FILE *out)
{
    fprintf(out,
            "usage: drillhil sweep --preset NAME --rpm A:B:STEP --wob A:B:STEP [--law pi|softtorque|ztorque]...\n"
            "                      [--config FILE] [--set K=V]... [--duration S] [--dbc FILE] [--jobs N] --out DIR\n"
            "       drillhil sweep ... --plan --out DIR       one command line per point on stdout\n"
            "       drillhil sweep ... --point K --out DIR    run point K (1..N) of the plan only\n"
            "       drillhil sweep --merge DIR                map.csv and map.png from the point files\n"
            "       (a run or --merge) --baseline BASE [--tolerance T]   compare the map with BASE/map.csv\n\n"
            "The stick-slip map: for every law, speed setpoint and WOB of the grid, one offline\n"
            "co-simulation of the preset's plant against the firmware core's law with the HIL loop's\n"
            "timing and TD_FB/TD_CMD quantisation (gains tuned from the plant data), metrics over the\n"
            "last sim.ssi_window seconds. The [loop] and [iomap] keys act as in drillhil run: the\n"
            "signals the ports fb_speed, fb_torque and torque_cmd are bound to carry the values.\n"
            "  --preset NAME   one of `drillhil presets` (required)\n"
            "  --rpm A:B:STEP  speed setpoints A, A+STEP, ... up to B [rpm], 0 < A <= B\n"
            "  --wob A:B:STEP  weights on bit [kN], 0 <= A <= B\n"
            "  --law L         controller law, repeatable (at most 3; default pi): one panel each\n"
            "  --config FILE, --set K=V, --duration S   as for drillhil batch (not drive.speed_rpm\n"
            "                  or bit.wob: the grid sets them; the duration at least sim.ssi_window)\n"
            "  --dbc FILE      message catalog (default dbc/drillstring.dbc, or the installed one)\n"
            "  --jobs N        local worker processes (default: the online CPUs), 1..%d\n"
            "  --out DIR       where the point files, map.csv, map.gp and map.png go (created; empty\n"
            "                  or holding the same sweep: a point of another one is refused)\n"
            "  --plan          print the plan (and write DIR/sweep.txt), run nothing\n"
            "  --point K       run point K of the plan, write DIR/point-K.csv\n"
            "  --merge DIR     check and merge DIR's point files (refuses missing, repeated and\n"
            "                  foreign points, naming the file)\n"
            "  --baseline BASE compare DIR/map.csv with a previous sweep's BASE/map.csv point by point:\n"
            "                  MOVED ... per point whose SSI moved by more than --tolerance (or that is\n"
            "                  in one map only), then a count; exit 1 when any moved\n"
            "  --tolerance T   absolute, on SSI (default %g)\n"
            "The grid holds at most %d points (laws x rpm x WOB). map.csv columns: [law,] rpm, wob_kn,\n"
            "ssi (nan: not available, the top drive below its gate), bit_rpm_min, bit_rpm_max,\n"
            "stuck_fraction (|bit speed| < sim.stuck_speed), rop_mean_m_h, torque_mean_nm (torque sub).\n"
            "Progress on stderr: a bar with ETA on a terminal, else a line every 5%%.\n"
            "Exit status: 0 ok, 1 runtime failure or points moved from the baseline, 2 bad usage,\n"
            "configuration, point files or maps.\n",
            SWEEP_MAX_JOBS, SWEEP_BASE_TOLERANCE, SWEEP_MAX_POINTS);
}

typedef struct sweep_axis {
    const char *spec;
    double a, b, step;
    size_t n;
} sweep_axis;

enum sweep_mode { MODE_RUN, MODE_PLAN, MODE_POINT, MODE_MERGE };

/* A point's configuration, rebuilt for each point; large, so on the heap (neither on the stack nor in
 * .bss, which `drillhil run --rt`'s mlockall would lock whole). */
typedef struct sweep_scratch {
    config cfg;
    sim_config sc;
    hil_config hc;
} sweep_scratch;

typedef struct sweep {
    cli_sources src;
    sweep_axis rpm, wob;
    enum fw_law law[SWEEP_MAX_LAWS];
    size_t n_laws, n_points, point;
    const char *out, *merge_dir, *dbc_path; /* dbc_path: NULL = the default catalog */
    const char *baseline;                   /* --baseline: NULL = none */
    double tolerance;                       /* --tolerance (< 0 until given or defaulted) */
    long jobs;
    enum sweep_mode mode;
    char args[ARGS_MAX]; /* the canonical options: the plan's lines and the files' identity */
    dbc_db db;
    bool db_loaded;
    cosim_bus bus;
    sweep_scratch *scratch;
} sweep;

/* "A:B:STEP" with lo <= A (lo < A when positive) <= B <= hi, STEP > 0. 0, or -1 after printing. */
static int parse_axis(const char *opt, const char *spec, double lo, bool positive, double hi, sweep_axis *ax)
{
    char *end;
    errno = 0;
    ax->spec = spec;
    ax->a = strtod(spec, &end);
    int ok = *end == ':' && errno == 0;
    ax->b = ok ? strtod(end + 1, &end) : 0.0;
    ok = ok && *end == ':' && errno == 0;
    ax->step = ok ? strtod(end + 1, &end) : 0.0;
    ok = ok && *end == '\0' && errno == 0 && isfinite(ax->a) && isfinite(ax->b) && isfinite(ax->step);
    if (!ok) {
        fprintf(stderr, PROG ": %s '%s': want A:B:STEP (three numbers)\n", opt, spec);
        return -1;
    }
    if (ax->a < lo || (positive && !(ax->a > lo)) || ax->b > hi || ax->a > ax->b || !(ax->step > 0.0)) {
        fprintf(stderr, PROG ": %s '%s': want %g %s A <= B <= %g and STEP > 0\n", opt, spec, lo,
                positive ? "<" : "<=", hi);
        return -1;
    }
    const double n = floor((ax->b - ax->a) / ax->step * (1.0 + 1e-12)) + 1.0;
    if (n > SWEEP_MAX_POINTS) {
        fprintf(stderr, PROG ": %s '%s': %.0f values, at most %d\n", opt, spec, n, SWEEP_MAX_POINTS);
        return -1;
    }
    ax->n = (size_t)n;
    return 0;
}

static double axis_value(const sweep_axis *ax, size_t i)
{
    return ax->a + (double)i * ax->step;
}

enum {
    OPT_RPM = CLI_OPT_OWN,
    OPT_WOB,
    OPT_LAW,
    OPT_JOBS,
    OPT_OUT,
    OPT_PLAN,
    OPT_POINT,
    OPT_MERGE,
    OPT_DBC,
    OPT_BASELINE,
    OPT_TOLERANCE
};

static const struct option sweep_options[] = {
    {"help", no_argument, NULL, 'h'},
    CLI_SOURCE_OPTIONS,
    {"rpm", required_argument, NULL, OPT_RPM},
    {"wob", required_argument, NULL, OPT_WOB},
    {"law", required_argument, NULL, OPT_LAW},
    {"jobs", required_argument, NULL, OPT_JOBS},
    {"out", required_argument, NULL, OPT_OUT},
    {"plan", no_argument, NULL, OPT_PLAN},
    {"point", required_argument, NULL, OPT_POINT},
    {"merge", required_argument, NULL, OPT_MERGE},
    {"dbc", required_argument, NULL, OPT_DBC},
    {"baseline", required_argument, NULL, OPT_BASELINE},
    {"tolerance", required_argument, NULL, OPT_TOLERANCE},
    {NULL, 0, NULL, 0},
};

/* A whole decimal integer in [lo, hi]. 0, or -1 after printing. */
static int parse_count(const char *opt, const char *s, long lo, long hi, long *v)
{
    char *end;
    errno = 0;
    const long x = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno != 0 || x < lo || x > hi) {
        fprintf(stderr, PROG ": %s '%s': want a whole number in [%ld, %ld]\n", opt, s, lo, hi);
        return -1;
    }
    *v = x;
    return 0;
}

/* A finite number >= 0. 0, or -1 after printing. */
static int parse_tolerance(const char *s, double *v)
{
    char *end;
    errno = 0;
    const double x = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !isfinite(x) || x < 0.0) {
        fprintf(stderr, PROG ": --tolerance '%s': want a number >= 0 (absolute, on SSI)\n", s);
        return -1;
    }
    *v = x;
    return 0;
}

/* --plan, --point and --merge exclude each other. 0, or -1 after printing. */
static int set_mode(sweep *sw, enum sweep_mode mode)
{
    if (sw->mode != MODE_RUN && sw->mode != mode) {
        fprintf(stderr, PROG ": --plan, --point and --merge exclude each other\n");
        return -1;
    }
    sw->mode = mode;
    return 0;
}

/* One of this command's own options. 0, or -1 after printing. */
static int take_option(sweep *sw, int c, const char *arg)
{
    long v;
    switch (c) {
    case OPT_RPM:
        return parse_axis("--rpm", arg, 0.0, true, 10000.0, &sw->rpm);
    case OPT_WOB:
        return parse_axis("--wob", arg, 0.0, false, 1e5, &sw->wob);
    case OPT_LAW:
        if (sw->n_laws == SWEEP_MAX_LAWS || fw_law_from_name(arg, &sw->law[sw->n_laws]) < 0) {
            fprintf(stderr, PROG ": --law '%s': want pi, softtorque or ztorque, at most %d times\n", arg,
                    SWEEP_MAX_LAWS);
            return -1;
        }
        sw->n_laws++;
        return 0;
    case OPT_JOBS:
        return parse_count("--jobs", arg, 1, SWEEP_MAX_JOBS, &sw->jobs);
    case OPT_OUT:
        sw->out = arg;
        return 0;
    case OPT_DBC:
        sw->dbc_path = arg;
        return 0;
    case OPT_PLAN:
        return set_mode(sw, MODE_PLAN);
    case OPT_POINT:
        if (set_mode(sw, MODE_POINT) < 0) {
            return -1;
        }
        if (parse_count("--point", arg, 1, SWEEP_MAX_POINTS, &v) < 0) {
            return -1;
        }
        sw->point = (size_t)v;
        return 0;
    case OPT_MERGE:
        sw->merge_dir = arg;
        return set_mode(sw, MODE_MERGE);
    case OPT_BASELINE:
        sw->baseline = arg;
        return 0;
    case OPT_TOLERANCE:
        return parse_tolerance(arg, &sw->tolerance);
    default:
        return 1;
    }
}

/* 0 to go on, 1 after --help, 2 on bad usage (printed). */
static int sweep_parse(int argc, char **argv, sweep *sw)
{
    int c;
    optind = 0;
    while ((c = getopt_long(argc, argv, "+:h", sweep_options, NULL)) != -1) {
        const int taken = cli_sources_option(&sw->src, PROG, c, optarg);
        if (taken < 0) {
            return 2;
        }
        if (c == 'h') {
            sweep_usage(stdout);
            return 1;
        }
        const int own = taken ? 0 : take_option(sw, c, optarg);
        if (own < 0) {
            return 2;
        }
        if (own > 0) {
            cli_option_error(PROG, c, argv, sweep_options);
            sweep_usage(stderr);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, PROG ": unexpected argument '%s'\n", argv[optind]);
        sweep_usage(stderr);
        return 2;
    }
    return 0;
}

/* A word the shell reads back as itself: single-quoted unless it is plainly safe. */
static void append_word(char *buf, size_t len, const char *w)
{
    size_t n = strlen(buf);
    const int plain = w[0] != '\0' &&
        strspn(w,
               "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_"
               "./:=,+-@%") == strlen(w);
    n += (size_t)snprintf(buf + n, len - n, n > 0 ? " " : "");
    if (plain) {
        snprintf(buf + n, len - n, "%s", w);
        return;
    }
    n += (size_t)snprintf(buf + n, len - n, "'");
    for (; *w != '\0' && n + 5 < len; w++) {
        n += (size_t)(*w == '\'' ? snprintf(buf + n, len - n, "'\\''") : snprintf(buf + n, len - n, "%c", *w));
    }
    snprintf(buf + n, len - n, "'");
}

static void append_option(char *buf, size_t len, const char *opt, const char *value)
{
    append_word(buf, len, opt);
    append_word(buf, len, value);
}

/* The canonical options of the sweep (not --jobs, --out or the mode). */
static int build_args(sweep *sw)
{
    char *b = sw->args;
    const size_t len = sizeof sw->args;
    b[0] = '\0';
    append_option(b, len, "--preset", sw->src.preset);
    if (sw->src.config_path != NULL) {
        append_option(b, len, "--config", sw->src.config_path);
    }
    append_option(b, len, "--rpm", sw->rpm.spec);
    append_option(b, len, "--wob", sw->wob.spec);
    for (size_t i = 0; i < sw->n_laws; i++) {
        append_option(b, len, "--law", fw_law_name(sw->law[i]));
    }
    if (sw->src.duration != NULL) {
        append_option(b, len, "--duration", sw->src.duration);
    }
    if (sw->dbc_path != NULL) {
        append_option(b, len, "--dbc", sw->dbc_path);
    }
    for (size_t i = 0; i < sw->src.n_sets; i++) {
        append_option(b, len, "--set", sw->src.sets[i]);
    }
    if (strlen(b) + 1 >= len - 64) {
        fprintf(stderr, PROG ": the options are too long for a plan line (%zu bytes at most)\n", len - 64);
        return -1;
    }
    return 0;
}

/* The grid sets the speed setpoint and the WOB: a --set of either would be silently lost. */
static int check_sets(const sweep *sw)
{
    const char *const owned[] = {sim_config_key_name(offsetof(sim_config, drive.speed_rpm)),
                                 sim_config_key_name(offsetof(sim_config, wob_n))};
    for (size_t i = 0; i < sw->src.n_sets; i++) {
        const char *s = sw->src.sets[i] + strspn(sw->src.sets[i], " \t");
        for (size_t j = 0; j < 2; j++) {
            const size_t n = strlen(owned[j]);
            if (strncmp(s, owned[j], n) == 0 && (s[n] == '=' || s[n] == ' ' || s[n] == '\t')) {
                fprintf(stderr, PROG ": --set %s: the grid sets %s (--%s)\n", sw->src.sets[i], owned[j],
                        j == 0 ? "rpm" : "wob");
                return -1;
            }
        }
    }
    return 0;
}

/* Point k (1-based): law-major, then rpm, then WOB, as map.csv lists them. */
static void point_of(const sweep *sw, size_t k, enum fw_law *law, double *rpm, double *wob_kn)
{
    const size_t per_law = sw->rpm.n * sw->wob.n, idx = k - 1, rem = idx % per_law;
    *law = sw->law[idx / per_law];
    *rpm = axis_value(&sw->rpm, rem / sw->wob.n);
    *wob_kn = axis_value(&sw->wob, rem % sw->wob.n);
}

/* The configuration of point k. 0, or 2 after printing. */
static int point_config(const sweep *sw, size_t k, sim_config *sc, hil_config *hc)
{
    config *const cfg = &sw->scratch->cfg;
    cli_sources src = sw->src;
    char rpm_set[64], wob_set[64];
    enum fw_law law;
    double rpm, wob_kn;
    point_of(sw, k, &law, &rpm, &wob_kn);
    snprintf(rpm_set, sizeof rpm_set, "%s=%.17g", sim_config_key_name(offsetof(sim_config, drive.speed_rpm)), rpm);
    snprintf(wob_set, sizeof wob_set, "%s=%.17g", sim_config_key_name(offsetof(sim_config, wob_n)), wob_kn * 1e3);
    src.sets[src.n_sets++] = rpm_set;
    src.sets[src.n_sets++] = wob_set;
    if (cli_load_config(PROG, &src, sc, hc, cfg) < 0) {
        return 2;
    }
    if (sc->duration_s < sc->ssi_window_s) { /* the SSI is not available until its window is full */
        fprintf(stderr, PROG ": --duration %g s is shorter than sim.ssi_window = %g s\n", sc->duration_s,
                sc->ssi_window_s);
        return 2;
    }
    return 0;
}

/* The configuration and tuning of point k, at the bus's command period. 0, or 2 after printing. */
static int point_setup(const sweep *sw, size_t k, sim_config *sc, hil_config *hc, cosim_tuning *t)
{
    char msg[512];
    enum fw_law law;
    double rpm, wob_kn;
    point_of(sw, k, &law, &rpm, &wob_kn);
    if (point_config(sw, k, sc, hc) != 0) {
        return 2;
    }
    cosim_options o;
    cosim_options_default(&o);
    o.law = law;
    o.period_s = sw->bus.map.period_s;
    cosim_diag d;
    plant_diag pd;
    if (cosim_tune(sc, &o, t, &d) < 0) {
        fprintf(stderr, PROG ": --preset %s, --law %s: %s\n", sw->src.preset, fw_law_name(law),
                cosim_diag_format(&d, msg, sizeof msg));
        return 2;
    }
    if (plant_validate(&sc->plant, sc->dt_s, &pd) < 0) {
        plant_diag_format(&pd, msg, sizeof msg);
        fprintf(stderr, PROG ": %s\n", msg);
        return 2;
    }
    return 0;
}

/* Runs point k into row. 0, or 1/2 after printing. */
static int run_point(const sweep *sw, size_t k, char *row, size_t len)
{
    sim_config *const sc = &sw->scratch->sc;
    hil_config *const hc = &sw->scratch->hc;
    cosim_tuning t;
    const int rc = point_setup(sw, k, sc, hc, &t);
    if (rc != 0) {
        return rc;
    }
    enum fw_law law;
    double rpm, wob_kn;
    point_of(sw, k, &law, &rpm, &wob_kn);
    cosim_result r;
    cosim_diag d;
    char msg[512];
    if (cosim_run(sc, hc, &t.fc, &sw->bus, NULL, NULL, &r, &d) != 0) {
        fprintf(stderr, PROG ": point %zu (%s, %g rpm, %g kN): %s\n", k, fw_law_name(law), rpm, wob_kn,
                cosim_diag_format(&d, msg, sizeof msg));
        return d.reason == COSIM_PLANT || d.reason == COSIM_PERIOD || d.reason == COSIM_FW_INIT ||
                d.reason == COSIM_LOOP
            ? 2
            : 1;
    }
    const int n = sw->n_laws > 1 ? snprintf(row, len, "%s,", fw_law_name(law)) : 0;
    snprintf(row + n, len - (size_t)n, "%.6g,%.6g,%.4f,%.2f,%.2f,%.4f,%.4f,%.1f", rpm, wob_kn, r.ssi, r.bit_rpm_min,
             r.bit_rpm_max, r.stuck_fraction, units_m_h(r.rop_mean_m_s), r.torque_mean_nm);
    return 0;
}

static int one_point(const sweep *sw, size_t k)
{
    char row[512];
    const int rc = run_point(sw, k, row, sizeof row);
    return rc != 0 ? rc : sweep_write_point(sw->out, sw->args, k, sw->n_points, sw->n_laws > 1, row);
}

typedef struct progress {
    bool tty;
    size_t done, total, shown;
    struct timespec t0;
} progress;

static void progress_show(progress *p)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    const double elapsed = (double)(now.tv_sec - p->t0.tv_sec) + 1e-9 * (double)(now.tv_nsec - p->t0.tv_nsec);
    const double eta = p->done > 0 ? elapsed * (double)(p->total - p->done) / (double)p->done : 0.0;
    if (p->tty) {
        const int bar = (int)(40 * p->done / p->total);
        fprintf(stderr, "\r[%-40.*s] %zu/%zu points, %.0f s, ETA %.0f s ", bar,
                "########################################", p->done, p->total, elapsed, eta);
        if (p->done == p->total) {
            fputc('\n', stderr);
        }
    } else if (20 * p->done / p->total > p->shown || p->done == p->total) {
        p->shown = 20 * p->done / p->total;
        fprintf(stderr, PROG ": %zu/%zu points, %.0f s, ETA %.0f s\n", p->done, p->total, elapsed, eta);
    }
}

/* Worker w of n: points w+1, w+1+n, ...; each one done is reported on fd. Its exit status. */
static int worker(const sweep *sw, size_t w, size_t n, int fd)
{
    for (size_t k = w + 1; k <= sw->n_points; k += n) {
        const int rc = one_point(sw, k);
        const uint32_t done = (uint32_t)k;
        if (rc != 0) {
            return rc;
        }
        if (write(fd, &done, sizeof done) != (ssize_t)sizeof done) {
            return 1;
        }
    }
    return 0;
}

/* The points on sw->jobs processes. The worst exit status of the workers. */
static int run_workers(const sweep *sw)
{
    static pid_t pid[SWEEP_MAX_JOBS];
    const size_t n = (size_t)sw->jobs < sw->n_points ? (size_t)sw->jobs : sw->n_points;
    int fds[2];
    if (pipe(fds) != 0) {
        fprintf(stderr, PROG ": pipe: %s\n", strerror(errno));
        return 1;
    }
    progress p = {.tty = isatty(STDERR_FILENO) != 0, .total = sw->n_points};
    clock_gettime(CLOCK_MONOTONIC, &p.t0);
    fflush(NULL);
    size_t started = 0;
    for (; started < n; started++) {
        pid[started] = fork();
        if (pid[started] < 0) {
            fprintf(stderr, PROG ": fork: %s\n", strerror(errno));
            break;
        }
        if (pid[started] == 0) {
            close(fds[0]);
            _exit(worker(sw, started, n, fds[1]));
        }
    }
    close(fds[1]);
    uint32_t k;
    while (read(fds[0], &k, sizeof k) == (ssize_t)sizeof k) {
        p.done++;
        progress_show(&p);
    }
    close(fds[0]);
    int worst = started < n ? 1 : 0;
    for (size_t i = 0; i < started; i++) {
        const int st = cli_proc_wait(pid[i]);
        const int rc = st >= 0 && st <= 2 ? st : 1; /* killed, or waitpid failed: a runtime failure */
        worst = rc > worst ? rc : worst;
    }
    return worst;
}

/* DIR exists (created if not; a symbolic link refused, cli/cli_file.h) and takes files. 0, or 2
 * after printing. */
static int ensure_out(const char *dir)
{
    const int fd = cli_file_dir_open(dir, true);
    if (fd < 0) {
        fprintf(stderr, PROG ": --out %s: %s\n", dir, cli_file_why(fd));
        return 2;
    }
    close(fd);
    if (access(dir, W_OK | X_OK) != 0) {
        fprintf(stderr, PROG ": --out %s: not a writable directory\n", dir);
        return 2;
    }
    return 0;
}

static int print_plan(const sweep *sw)
{
    char out[ARGS_MAX] = "";
    append_word(out, sizeof out, sw->out);
    for (size_t k = 1; k <= sw->n_points; k++) {
        printf("drillhil sweep %s --point %zu --out %s\n", sw->args, k, out);
    }
    return fflush(stdout) != 0 ? 1 : 0;
}

/* The options a mode needs, the grid's size. 0, or 2 after printing. */
static int check_usage(sweep *sw)
{
    if (sw->baseline == NULL && sw->tolerance >= 0.0) {
        fprintf(stderr, PROG ": --tolerance needs --baseline BASE\n");
        return 2;
    }
    sw->tolerance = sw->tolerance < 0.0 ? SWEEP_BASE_TOLERANCE : sw->tolerance;
    if (sw->baseline != NULL && (sw->mode == MODE_PLAN || sw->mode == MODE_POINT)) {
        fprintf(stderr, PROG ": --baseline goes with a run or --merge (the map it compares), not --plan or --point\n");
        return 2;
    }
    if (sw->mode == MODE_MERGE) {
        if (sw->src.preset != NULL || sw->rpm.spec != NULL || sw->wob.spec != NULL || sw->out != NULL ||
            sw->dbc_path != NULL) {
            fprintf(stderr, PROG ": --merge DIR takes no other option (the sweep is in DIR/sweep.txt)\n");
            return 2;
        }
        return 0;
    }
    const char *missing = sw->src.preset == NULL ? "--preset NAME"
        : sw->rpm.spec == NULL                   ? "--rpm A:B:STEP"
        : sw->wob.spec == NULL                   ? "--wob A:B:STEP"
        : sw->out == NULL                        ? "--out DIR"
                                                 : NULL;
    if (missing != NULL) {
        fprintf(stderr, PROG ": %s is required\n", missing);
        sweep_usage(stderr);
        return 2;
    }
    if (sw->n_laws == 0) {
        sw->law[sw->n_laws++] = FW_LAW_PI;
    }
    const double n = (double)sw->n_laws * (double)sw->rpm.n * (double)sw->wob.n;
    if (n > SWEEP_MAX_POINTS) {
        fprintf(stderr, PROG ": %zu law(s) x %zu rpm x %zu WOB = %.0f points, at most %d\n", sw->n_laws, sw->rpm.n,
                sw->wob.n, n, SWEEP_MAX_POINTS);
        return 2;
    }
    sw->n_points = (size_t)n;
    if (sw->mode == MODE_POINT && sw->point > sw->n_points) {
        fprintf(stderr, PROG ": --point %zu: the sweep has %zu points\n", sw->point, sw->n_points);
        return 2;
    }
    if (sw->src.n_sets + 2 > CLI_MAX_SETS) {
        fprintf(stderr, PROG ": more than %d --set options\n", CLI_MAX_SETS - 2);
        return 2;
    }
    return check_sets(sw) < 0 || build_args(sw) < 0 ? 2 : 0;
}

/* The fastest top speed the feedback carries [rpm]: a huge speed through the map's fb_speed port
 * (clamped by the encoder to its signal's [min|max] and raw field, decoded back), as every
 * TD_FB of the point would carry it. */
static double speed_carried(const cosim_bus *bus)
{
    return units_rpm(iomap_port_through(&bus->map, IOMAP_FB_SPEED, 1e300));
}

/* A setpoint the feedback cannot carry makes every row above it the same saturated runaway:
 * refused, with the signal's own range. 0, or -1 after printing. */
static int check_rpm_carried(const sweep *sw)
{
    const double top = speed_carried(&sw->bus), b = axis_value(&sw->rpm, sw->rpm.n - 1);
    if (b > top * (1.0 + 1e-12)) { /* the round trip through rad/s may lose the last bit of the range's end */
        fprintf(stderr, PROG ": --rpm %s: %g rpm is beyond what %s carries (at most %g rpm)\n", sw->rpm.spec, b,
                sw->bus.map.port[IOMAP_FB_SPEED].sig->name, top);
        return -1;
    }
    return 0;
}

/* The catalogue bound as the configuration's [iomap] says, and each law's corner points configured
 * and tuned. 0 or 2 (a run that cannot start is a configuration error). */
static int prepare(sweep *sw)
{
    sim_config *const sc = &sw->scratch->sc;
    hil_config *const hc = &sw->scratch->hc;
    char catalog[600], msg[512];
    const char *path = sw->dbc_path != NULL ? sw->dbc_path : dbc_default_catalog(catalog, sizeof catalog);
    cosim_diag d;
    if (cli_load_dbc(PROG, path, &sw->db) < 0) {
        return 2;
    }
    sw->db_loaded = true;
    if (point_config(sw, 1, sc, hc) != 0) {
        return 2;
    }
    if (cosim_bus_bind(&sw->bus, &sw->db, hc, hc->cmd_period_s, &d) < 0) {
        fprintf(stderr, PROG ": %s: %s\n", path, cosim_diag_format(&d, msg, sizeof msg));
        return 2;
    }
    if (check_rpm_carried(sw) < 0) {
        return 2;
    }
    const size_t per_law = sw->rpm.n * sw->wob.n;
    for (size_t i = 0; i < sw->n_laws; i++) {
        cosim_tuning t;
        if (point_setup(sw, i * per_law + 1, sc, hc, &t) != 0 || point_setup(sw, (i + 1) * per_law, sc, hc, &t) != 0) {
            return 2;
        }
    }
    return 0;
}

/* The merge's status, then (after a merge that went well) the comparison with --baseline; the
 * points that moved ringed on map.png by merging again (the same map.csv, a new map.png). */
static int with_baseline(const sweep *sw, const char *dir, int merged)
{
    if (merged != 0 || sw->baseline == NULL) {
        return merged;
    }
    static bool moved[SWEEP_BASE_MAX_POINTS];
    size_t n_rows;
    const int rc = sweep_base_compare(dir, sw->baseline, sw->tolerance, moved, &n_rows);
    return rc == 1 && sweep_merge_marked(dir, moved, n_rows) != 0 ? 1 : rc;
}

static int run_mode(const sweep *sw)
{
    switch (sw->mode) {
    case MODE_PLAN:
        return sweep_write_description(sw->out, sw->args, sw->n_points, sw->n_laws > 1) != 0 ? 1 : print_plan(sw);
    case MODE_POINT:
        return one_point(sw, sw->point);
    case MODE_RUN:
        if (sweep_write_description(sw->out, sw->args, sw->n_points, sw->n_laws > 1) != 0) {
            return 1;
        }
        {
            const int rc = run_workers(sw);
            return rc != 0 ? rc : with_baseline(sw, sw->out, sweep_merge(sw->out));
        }
    case MODE_MERGE:
        return with_baseline(sw, sw->merge_dir, sweep_merge(sw->merge_dir));
    }
    return 2;
}

static int cmd_sweep_in(sweep *sw, int argc, char **argv)
{
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    sw->tolerance = -1.0; /* not given */
    sw->jobs = cpus < 1 ? 1 : cpus > SWEEP_MAX_JOBS ? SWEEP_MAX_JOBS : cpus;
    const int parsed = sweep_parse(argc, argv, sw);
    if (parsed != 0) {
        return parsed == 1 ? 0 : 2;
    }
    int rc = check_usage(sw);
    if (rc == 0 && sw->mode != MODE_MERGE) {
        rc = prepare(sw);
        rc = rc != 0 ? rc : ensure_out(sw->out);
    }
    rc = rc != 0 ? rc : run_mode(sw);
    if (sw->db_loaded) {
        dbc_free(&sw->db);
    }
    return rc;
}

int cmd_sweep(int argc, char **argv)
{
    sweep *sw = calloc(1, sizeof *sw);
    sweep_scratch *scratch = calloc(1, sizeof *scratch);
    int rc = 1;
    if (sw == NULL || scratch == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
    } else {
        sw->scratch = scratch;
        rc = cmd_sweep_in(sw, argc, argv);
    }
    free(scratch);
    free(sw);
    return rc;
}
