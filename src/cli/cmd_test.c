/*
 * cmd_test.c - `drillhil test`: controller test scenarios with verdicts (docs/testing.md).
 *
 * Every scenario is read and checked first (run/scenario.h; a bad one stops everything
 * with FILE:LINE: message, exit 2); then each runs in turn: the rig set up as `drillhil
 * run` sets it up (run/rig.h), the controller started (cli/test_proc.h), the run on the bus
 * (cli/test_bench.h), the controller stopped, the checks evaluated on the recorded run
 * (run/verdict.h) and reported (one line per check, cli/test_report.h for the files).
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <dirent.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/cli_config.h"
#include "cli/cli_file.h"
#include "cli/commands.h"
#include "cli/cli_netns.h"
#include "cli/test_bench.h"
#include "cli/test_jobs.h"
#include "cli/test_options.h"
#include "cli/test_place.h"
#include "cli/test_plan.h"
#include "cli/test_proc.h"
#include "cli/test_report.h"
#include "cli/test_values.h"
#include "canbus/can_socket.h"
#include "dbc/catalog.h"
#include "run/rig.h"
#include "run/scenario.h"
#include "run/trigger.h"
#include "run/verdict.h"

#define PROG "drillhil test"

#define READY_TIMEOUT_S 30.0
#define STALL_S 20.0

static volatile sig_atomic_t stop_signal; /* the signal that asked to stop; 0 = none */

static void on_signal(int sig)
{
    stop_signal = sig;
}

/* One scenario with the configuration it runs with. */
typedef struct {
    scenario scn;
    sim_config sc;
    hil_config hc;
    config cfg;
    char controller[TP_LINE_MAX]; /* the command line, {string} put in */
} test_case;

/* The [scenario] keys that are configuration: the setpoint goes on the bus in every test. */
static int scenario_config(test_case *t, char *msg, size_t len)
{
    char rpm[32], origin[CONFIG_ORIGIN_MAX];
    snprintf(rpm, sizeof rpm, "%.17g", t->scn.setpoint_rpm);
    snprintf(origin, sizeof origin, "%.*s: [scenario] setpoint_rpm", (int)(sizeof origin - 32u), t->scn.path);
    if (config_set(&t->cfg, hil_config_key_name(offsetof(hil_config, setpoint_tx)), "yes", origin, msg, len) < 0 ||
        config_set(&t->cfg, hil_config_key_name(offsetof(hil_config, setpoint_rpm)), rpm, origin, msg, len) < 0) {
        return -EINVAL;
    }
    return 0;
}

/* The controller's command line with {string} put in (several words: before the line is split). */
static int controller_line(test_case *t, const test_options *o, char *msg, size_t len)
{
    const char *cmd = o->controller != NULL ? o->controller : t->scn.controller;
    char flags[1024] = "";
    if (strstr(cmd, "{string}") != NULL && tpl_string_flags(&t->sc, flags, sizeof flags, msg, len) < 0) {
        return -EINVAL;
    }
    if (tpl_expand(cmd, "string", flags, t->controller, sizeof t->controller) < 0) {
        snprintf(msg, len, "longer than %u characters with {string} put in", TP_LINE_MAX - 1u);
        return -EINVAL;
    }
    return 0;
}

/* Reads, configures and trial-opens one scenario; prints FILE:LINE: message on a problem. */
/* The rig as `drillhil run` sets it up, with the scenario's bus protocol: the catalog's frames,
 * or a CiA 402 node whose supervision runs on simulated time in lockstep (a reproducible run). */
static int open_rig(rig *rg, const test_case *t, const test_options *o, char *msg, size_t len)
{
    int rc = rig_open(rg, &t->sc, &t->hc, o->dbc, msg, len);
    if (rc == 0 && t->scn.protocol == SCN_PROTOCOL_CIA402) {
        rc = rig_use_cia402(rg, &t->sc, &t->hc, (unsigned)t->scn.node_id, t->scn.clock == SCN_CLOCK_LOCKSTEP, msg, len);
    }
    return rc;
}

typedef struct trial_rig {
    rig rg;
    trg_set conditions;
} trial_rig;

static int prepare(test_case *t, const char *path, const test_options *o)
{
    scn_diag d;
    char msg[600];
    if (scn_load(&t->scn, path, &d) < 0) {
        fprintf(stderr, "%s\n", scn_diag_format(&d, msg, sizeof msg));
        return -EINVAL;
    }
    if (!cli_file_is_name(t->scn.name)) { /* it names the directory --out DIR/NAME */
        fprintf(stderr, "%s: [scenario] name = '%s': not a file name (no '/', not '.' or '..')\n", path, t->scn.name);
        return -EINVAL;
    }
    if (preset_apply(t->scn.preset, &t->sc) < 0) {
        fprintf(stderr, "%s: [scenario] preset = %s: unknown preset (see drillhil presets)\n", path, t->scn.preset);
        return -EINVAL;
    }
    hil_config_default(&t->hc);
    config_init(&t->cfg);
    if (sim_config_register(&t->cfg, &t->sc) < 0 || hil_config_register(&t->cfg, &t->hc) < 0 ||
        scenario_config(t, msg, sizeof msg) < 0) {
        fprintf(stderr, "%s: %s\n", path, msg);
        return -EINVAL;
    }
    if (scn_resolve(&t->scn, &t->cfg, &t->sc, &d) < 0) {
        fprintf(stderr, "%s\n", scn_diag_format(&d, msg, sizeof msg));
        return -EINVAL;
    }
    if (controller_line(t, o, msg, sizeof msg) < 0) {
        fprintf(stderr, "%s: [scenario] controller: %s\n", path, msg);
        return -EINVAL;
    }
    /* the conditions bound once here for the refusals: FILE:LINE before anything runs */
    trial_rig *trial = calloc(1, sizeof *trial); /* large: neither on the stack nor in .bss */
    if (trial == NULL) {
        fprintf(stderr, "%s: out of memory\n", path);
        return -ENOMEM;
    }
    const int rc = open_rig(&trial->rg, t, o, msg, sizeof msg);
    const int trc = rc == 0 ? trg_init(&trial->conditions, &t->scn, &trial->rg.db, &d) : 0;
    rig_close(&trial->rg);
    free(trial);
    if (rc < 0) {
        fprintf(stderr, "%s: %s\n", path, msg);
        return -EINVAL;
    }
    if (trc < 0) {
        fprintf(stderr, "%s\n", scn_diag_format(&d, msg, sizeof msg));
        return -EINVAL;
    }
    return 0;
}

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* DIR/NAME (created) and its files; without --out the controller log goes to a temporary file. */
typedef struct {
    char dir[SCN_PATH_MAX + SCN_NAME_MAX + 2];
    char trace[SCN_PATH_MAX + SCN_NAME_MAX + 32];
    char ctl_log[SCN_PATH_MAX + SCN_NAME_MAX + 32];
    bool temp_log;
    int dir_fd; /* DIR/NAME, opened without following a link; -1 without --out */
} run_files;

static int make_files(const test_options *o, const scenario *s, run_files *rf, char *err, size_t len)
{
    memset(rf, 0, sizeof *rf);
    rf->dir_fd = -1;
    if (o->out == NULL) {
        const char *tmp = getenv("TMPDIR");
        snprintf(rf->ctl_log, sizeof rf->ctl_log, "%s/drillhil-test-XXXXXX", tmp != NULL ? tmp : "/tmp");
        const int fd = mkstemp(rf->ctl_log);
        if (fd < 0) {
            snprintf(err, len, "%s: %s", rf->ctl_log, strerror(errno));
            return -errno;
        }
        close(fd);
        rf->temp_log = true;
        return 0;
    }
    snprintf(rf->dir, sizeof rf->dir, "%s/%s", o->out, s->name);
    const int out_fd = cli_file_dir_open(o->out, true);
    const int fd = out_fd < 0 ? out_fd : cli_file_dir_open_at(out_fd, s->name, true);
    if (out_fd >= 0) {
        close(out_fd);
    }
    if (fd < 0) {
        snprintf(err, len, "--out %s: %s", out_fd < 0 ? o->out : rf->dir, cli_file_why(fd));
        return fd;
    }
    rf->dir_fd = fd;
    snprintf(rf->trace, sizeof rf->trace, "%s/trace.log", rf->dir);
    snprintf(rf->ctl_log, sizeof rf->ctl_log, "%s/controller.log", rf->dir);
    return 0;
}

/* The controller's words with every placeholder put in. */
static int controller_argv(const test_case *t, const test_options *o, char buf[TP_LINE_MAX],
                           char *argv[TP_MAX_WORDS + 1u], char *err, size_t len)
{
    char rpm[32], drive_fw[4096];
    snprintf(rpm, sizeof rpm, "%g", t->scn.setpoint_rpm);
    const int rc = tpl_sibling("drive-fw", drive_fw, sizeof drive_fw, err, len);
    if (rc < 0) {
        return rc;
    }
    const tp_subst subst[] = {{"iface", o->iface}, {"rpm", rpm}, {"dbc", o->dbc}, {"drive_fw", drive_fw}};
    if (tp_split(t->controller, subst, sizeof subst / sizeof subst[0], buf, TP_LINE_MAX, argv) < 0) {
        snprintf(err, len, "%s: a bad controller command line (empty, too long or an unmatched quote)", t->scn.path);
        return -EINVAL;
    }
    return 0;
}

/* --print-controller: each scenario's command line as it would run, words blank-separated. */
static int print_controllers(const test_case *cases, size_t n, const test_options *o)
{
    for (size_t k = 0; k < n; k++) {
        char buf[TP_LINE_MAX], *argv[TP_MAX_WORDS + 1u], err[600];
        if (cases[k].controller[0] == '\0') {
            printf("%s:\n", cases[k].scn.name);
            continue;
        }
        if (controller_argv(&cases[k], o, buf, argv, err, sizeof err) < 0) {
            fprintf(stderr, PROG ": %s\n", err);
            return 2;
        }
        printf("%s:", cases[k].scn.name);
        for (char **w = argv; *w != NULL; w++) {
            printf(" %s", *w);
        }
        printf("\n");
    }
    return 0;
}

/* --list: NAME PATH of each stock scenario, in the order of their file names. */
/* The scenarios of dir, NAME PATH a line, in name order (files that do not load are not named). */
static int list_dir(const char *dir)
{
    struct dirent **names;
    const int n = scandir(dir, &names, NULL, alphasort);
    if (n < 0) {
        fprintf(stderr, PROG ": %s: %s\n", dir, strerror(errno));
        return 2;
    }
    scenario *scn = malloc(sizeof *scn); /* large: neither on the stack nor in .bss */
    for (int k = 0; k < n; k++) {
        const size_t l = strlen(names[k]->d_name);
        scn_diag d;
        char path[4096 + 256];
        snprintf(path, sizeof path, "%s/%s", dir, names[k]->d_name);
        if (scn != NULL && l > 4 && strcmp(names[k]->d_name + l - 4, ".ini") == 0 && scn_load(scn, path, &d) == 0) {
            printf("%s %s\n", scn->name, path);
        }
        free(names[k]);
    }
    free(names);
    free(scn);
    if (scn == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        return 1;
    }
    return 0;
}

/* The stock scenarios, then the fault catalogue's (DIR/faults). */
static int list_scenarios(void)
{
    char dir[4096], err[600];
    if (tpl_scenario_dir(dir, sizeof dir, err, sizeof err) < 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 2;
    }
    char faults[4096 + 8];
    snprintf(faults, sizeof faults, "%s/faults", dir);
    const int rc = list_dir(dir);
    return rc != 0 ? rc : list_dir(faults);
}

/* Starts the controller (if any) and waits for its ready line. */
static int start_controller(const test_case *t, const test_options *o, const run_files *rf, pid_t *pid, char *err,
                            size_t len)
{
    *pid = 0;
    if (t->controller[0] == '\0') {
        return 0;
    }
    char buf[TP_LINE_MAX], *argv[TP_MAX_WORDS + 1u];
    int rc = controller_argv(t, o, buf, argv, err, len);
    rc = rc < 0 ? rc : tp_spawn(argv, rf->ctl_log, pid, err, len);
    if (rc == 0 && t->scn.ready[0] != '\0' &&
        (rc = tp_wait_ready(*pid, rf->ctl_log, t->scn.ready, READY_TIMEOUT_S, err, len)) < 0) {
        int status;
        (void)tp_stop(*pid, &status, err + strlen(err), 0);
        *pid = 0;
    }
    return rc;
}

/* The bus driver's counts of the run, as drillhil run's summary gives them. */
static void keep_stats(const tb_run *run, tr_outcome *out)
{
    const loop *lp = &run->rig->lp; /* its counts, not the last report's: a run may end before a period */
    tr_stats *st = &out->stats;
    *st = (tr_stats){.have = true,
                     .realtime = run->scn->clock == SCN_CLOCK_REALTIME,
                     .commands = lp->rx_commands,
                     .rejected = lp->rx_rejected,
                     .watchdog_trips = lp->watchdog_trips,
                     .tx_dropped = run->counts.tx_dropped,
                     .bus_errors = run->counts.bus_errors};
    if (st->realtime) {
        bd_stall_format(&run->stall, st->stall, sizeof st->stall);
    }
}

/* The run itself between the rig and its records; fills o->error / o->why. */
static void run_one(test_case *t, const test_options *o, const run_files *rf, rig *rg, vrd_record *rec, trg_set *trig,
                    tr_outcome *out)
{
    int rc = 0;
    FILE *trace = rf->trace[0] != '\0' ? cli_file_open(rf->trace, &rc) : NULL;
    pid_t pid = 0;
    if (rc < 0) {
        snprintf(out->why, sizeof out->why, "%s: %s", rf->trace, cli_file_why(rc));
    } else {
        rc = start_controller(t, o, rf, &pid, out->why, sizeof out->why);
    }
    if (rc == 0) {
        tb_run run = {.scn = &t->scn,
                      .rig = rg,
                      .iface = o->iface,
                      .trace = trace,
                      .rec = rec,
                      .trig = trig,
                      .controller_pid = pid,
                      .stall_s = STALL_S,
                      .overrun = (clk_overrun_policy)t->hc.overrun,
                      .stop = &stop_signal};
        rc = tb_run_scenario(&run, out->why, sizeof out->why);
        keep_stats(&run, out);
        if (run.controller_reaped) {
            tp_end_group(pid); /* what it left behind */
            pid = 0;
        }
    }
    if (pid > 0) {
        int status;
        char why[300];
        const int src = tp_stop(pid, &status, why, sizeof why);
        if (rc == 0 && src < 0) {
            snprintf(out->why, sizeof out->why, "%s", why);
            rc = src;
        }
    }
    const int closed = cli_file_close(trace);
    if (rc == 0 && closed < 0) {
        snprintf(out->why, sizeof out->why, "%s: write failed: %s", rf->trace, cli_file_why(closed));
        rc = closed;
    }
    out->error = rc < 0;
}

static void print_stats(const tr_outcome *o)
{
    const tr_stats *st = &o->stats;
    if (!st->have) {
        return;
    }
    printf(PROG ": %s: commands=%" PRIu64 " rejected=%" PRIu64 " watchdog_trips=%" PRIu64 " tx_dropped=%" PRIu64
                " bus_errors=%" PRIu64 "\n",
           o->scn->name, st->commands, st->rejected, st->watchdog_trips, st->tx_dropped, st->bus_errors);
    if (st->realtime) {
        printf(PROG ": %s: stall %s\n", o->scn->name, st->stall);
    }
}

static void print_verdicts(const tr_outcome *o)
{
    const scenario *s = o->scn;
    print_stats(o);
    if (o->error) {
        printf("ERROR %s: %s\n", s->name, o->why);
        fflush(stdout);
        return;
    }
    for (size_t i = 0; i < s->n_events; i++) {
        char times[TRG_MAX_FIRES * 16];
        if (s->events[i].trig.when[0] != '\0') {
            printf("EVENT %s/%s %s%s\n", s->name, s->events[i].name, o->fired[i].n > 0 ? "fired at " : "",
                   tr_fired_text(&o->fired[i], times, sizeof times));
        }
    }
    for (size_t i = 0; i < s->n_checks; i++) {
        char v[32], l[32];
        const vrd_result *r = &o->res[i];
        if (r->unfired) {
            printf("%s %s/%s: event %s never fired\n", r->pass ? "SKIP" : "FAIL", s->name, s->checks[i].name,
                   s->events[s->checks[i].after_event].name);
            continue;
        }
        printf("%s %s/%s value=%s limit=%s\n", r->pass ? "PASS" : "FAIL", s->name, s->checks[i].name,
               tr_num(r->value, v, sizeof v), tr_num(r->limit, l, sizeof l));
    }
    const tr_verdict verdict = tr_verdict_of(o);
    if (verdict == TR_XFAIL || verdict == TR_XPASS) {
        printf("%s %s (expect = fail%s%s)\n", verdict == TR_XFAIL ? "XFAIL" : "XPASS", s->name,
               s->reason[0] != '\0' ? ": " : "", s->reason);
    }
    fflush(stdout);
}

/* The files of --out for one scenario; a failure to write them is an error of the run. */
static void write_files(const run_files *rf, const vrd_record *rec, tr_outcome *out)
{
    if (rf->dir_fd < 0) { /* no --out, or DIR/NAME refused: never the bare names in the working directory */
        return;
    }
    char why[300];
    if (tr_write_csv(rf->dir_fd, rf->dir, rec, why, sizeof why) < 0 ||
        tr_write_events(rf->dir_fd, rf->dir, out, why, sizeof why) < 0 ||
        tr_write_plot(rf->dir_fd, rf->dir, out, why, sizeof why) < 0) {
        fprintf(stderr, PROG ": %s: %s\n", out->scn->name, why);
        if (!out->error) {
            out->error = true;
            snprintf(out->why, sizeof out->why, "%s", why);
        }
    }
}

static void test_scenario_in(trial_rig *w, test_case *t, const test_options *o, tr_outcome *out)
{
    rig *const rg = &w->rg;
    trg_set *const trig = &w->conditions;
    scn_diag d;
    vrd_record rec = {0};
    run_files rf;
    char msg[512];
    const double t0 = wall_s();
    *out = (tr_outcome){.scn = &t->scn};
    int rc = make_files(o, &t->scn, &rf, out->why, sizeof out->why);
    if (rc == 0 && (rc = open_rig(rg, t, o, msg, sizeof msg)) < 0) {
        snprintf(out->why, sizeof out->why, "%s", msg);
    }
    if (rc == 0 && (rc = vrd_init(&rec, tb_capacity(t->scn.duration_s, rg->map.period_s), rg->map.period_s)) < 0) {
        snprintf(out->why, sizeof out->why, "out of memory for the record");
    }
    if (rc == 0 && (rc = trg_init(trig, &t->scn, &rg->db, &d)) < 0) {
        scn_diag_format(&d, out->why, sizeof out->why);
    }
    if (rc == 0) {
        run_one(t, o, &rf, rg, &rec, trig, out);
        memcpy(out->fired, trig->fired, sizeof out->fired);
    }
    out->error |= rc < 0;
    out->wall_s = wall_s() - t0;
    for (size_t i = 0; !out->error && i < t->scn.n_checks; i++) {
        out->res[i] = trg_evaluate(&t->scn, out->fired, &t->scn.checks[i], &rec);
    }
    write_files(&rf, &rec, out);
    print_verdicts(out);
    if (rf.temp_log) {
        unlink(rf.ctl_log);
    }
    if (rf.dir_fd >= 0) {
        close(rf.dir_fd);
    }
    vrd_free(&rec);
    rig_close(rg);
}

static void test_scenario(test_case *t, const test_options *o, tr_outcome *out)
{
    trial_rig *w = calloc(1, sizeof *w); /* large: neither on the stack nor in .bss */
    if (w == NULL) {
        *out = (tr_outcome){.scn = &t->scn, .error = true};
        snprintf(out->why, sizeof out->why, "out of memory");
        print_verdicts(out);
        return;
    }
    test_scenario_in(w, t, o, out);
    free(w);
}

/* --iface before any controller starts: a wrong name is bad usage (2), like drillhil run's. */
static int check_iface(const char *iface)
{
    can_socket s;
    const int rc = can_socket_open(&s, iface, NULL);
    if (rc < 0) {
        char why[160];
        fprintf(stderr, PROG ": --iface %s: %s\n", iface, can_socket_open_why(rc, iface, why, sizeof why));
        return rc == -EMEDIUMTYPE || rc == -ENODEV ? 2 : 1;
    }
    can_socket_close(&s);
    return 0;
}

/* The JUnit file as it stands (the scenarios not run yet as errors "not run: interrupted"),
 * replaced whole before the first scenario and after each: a run killed by SIGKILL leaves a
 * file of this run, never a part of one or the previous run's. 0, or 1 after printing why not. */
static int junit_progress(const test_options *o, const tr_outcome *out, size_t n)
{
    char why[300];
    if (o->junit != NULL && tr_write_junit(o->junit, out, n, why, sizeof why) < 0) {
        fprintf(stderr, PROG ": --junit %s\n", why);
        return 1;
    }
    return 0;
}

static int report(const test_options *o, tr_outcome *out, size_t n)
{
    size_t counts[TR_VERDICT_COUNT];
    char summary[160];
    tr_count(out, n, counts);
    printf("%s\n", tr_summary(counts, summary, sizeof summary));
    char why[300];
    const size_t moved = o->baseline != NULL ? tv_compare(&o->base, out, n) : 0u;
    int rc = junit_progress(o, out, n);
    if (o->values_out != NULL && tv_write(o->values_out, out, n, why, sizeof why) < 0) {
        fprintf(stderr, PROG ": --values-out %s\n", why);
        rc = 1;
    }
    const int out_fd = o->out != NULL ? cli_file_dir_open(o->out, true) : -1;
    if (o->out != NULL && (out_fd < 0 || tr_write_report(out_fd, o->out, out, n, why, sizeof why) < 0)) {
        fprintf(stderr, PROG ": --out %s%s%s\n", out_fd < 0 ? o->out : why, out_fd < 0 ? ": " : "",
                out_fd < 0 ? cli_file_why(out_fd) : "");
        rc = 1;
    }
    if (out_fd >= 0) {
        close(out_fd);
    }
    const bool ok = counts[TR_FAIL] + counts[TR_ERROR] + counts[TR_XPASS] + moved == 0;
    return ok ? rc : 1;
}

/* The scenarios of one run, for the jobs (cli/test_jobs.h): the outcomes are shared memory. */
typedef struct {
    test_case *cases;
    const test_options *o;
    tr_outcome *out;
    size_t n;
} run_set;

static int job_run(size_t k, void *ctx)
{
    run_set *r = ctx;
    (void)tp_become_subreaper(); /* not inherited across fork */
    test_scenario(&r->cases[k], r->o, &r->out[k]);
    return 0;
}

/* A job that did not end by returning has no outcome of its own: say how it ended. */
static void job_done(size_t k, int status, void *ctx)
{
    run_set *r = ctx;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        tr_outcome *out = &r->out[k];
        *out = (tr_outcome){.scn = &r->cases[k].scn, .error = true};
        if (WIFEXITED(status) && WEXITSTATUS(status) == TJ_EXIT_NETNS) {
            snprintf(out->why, sizeof out->why, "its network namespace could not be set up (see the message above)");
        } else if (WIFSIGNALED(status)) {
            snprintf(out->why, sizeof out->why, "the job's process was killed by signal %d (%s)", WTERMSIG(status),
                     strsignal(WTERMSIG(status)));
        } else {
            snprintf(out->why, sizeof out->why, "the job's process exited with status %d", WEXITSTATUS(status));
        }
    }
    (void)junit_progress(r->o, r->out, r->n);
}

/* Where the runs take place: this process's own namespace (--netns), one per job (--jobs,
 * asked of a child first), or the interface as it is (checked). 0, or the exit status. */
static int check_bus(const test_options *o)
{
    char why[300];
    if (o->netns && cli_netns_enter(o->iface, why, sizeof why) < 0) {
        fprintf(stderr, PROG ": --netns: %s\n", why);
        return 2;
    }
    if (o->jobs > 1) {
        if (cli_netns_probe(o->iface, why, sizeof why) < 0) {
            fprintf(stderr, PROG ": --jobs %u: %s\n", o->jobs, why);
            return 2;
        }
        return 0;
    }
    return check_iface(o->iface);
}

static int run_all(run_set *r)
{
    (void)tp_become_subreaper(); /* without it (not Linux), orphans go to init: the group still ends them */
    struct sigaction sa = {.sa_handler = on_signal};
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    for (size_t k = 0; k < r->n; k++) {
        r->out[k] = (tr_outcome){.scn = &r->cases[k].scn, .error = true, .why = "not run: interrupted"};
    }
    int rc = junit_progress(r->o, r->out, r->n);
    if (rc == 0 && r->o->jobs > 1) {
        const tj_plan plan = {r->n, r->o->jobs, r->o->iface, job_run, job_done, r, &stop_signal};
        char why[300];
        if (tj_run(&plan, why, sizeof why) < 0) {
            fprintf(stderr, PROG ": --jobs: %s\n", why);
            rc = 1;
        }
    }
    for (size_t k = 0; rc == 0 && r->o->jobs == 1 && k < r->n && !stop_signal; k++) {
        test_scenario(&r->cases[k], r->o, &r->out[k]);
        (void)junit_progress(r->o, r->out, r->n); /* a failure is the final report's to say */
    }
    return rc != 0 ? rc : report(r->o, r->out, r->n);
}

static int plan(const test_case *cases, size_t n, const test_options *o)
{
    tpn_item *items = calloc(n, sizeof *items);
    if (items == NULL) {
        fprintf(stderr, PROG ": out of memory for the plan\n");
        return 1;
    }
    for (size_t k = 0; k < n; k++) {
        items[k] = (tpn_item){cases[k].scn.path, cases[k].scn.name};
    }
    const tpn_line_opts lo = {o->iface, o->netns, o->controller, o->dbc, o->baseline, o->out};
    char why[600];
    const int rc = tpn_print(stdout, o->plan, &lo, items, n, why, sizeof why);
    free(items);
    if (rc < 0) {
        fprintf(stderr, PROG ": %s\n", why);
        return 2;
    }
    return 0;
}

static int merge(const test_options *o)
{
    tpn_totals t;
    char why[600];
    if (tpn_merge(o->merge, o->junit, o->values_out, &t, why, sizeof why) < 0) {
        fprintf(stderr, PROG ": %s\n", why);
        return 2;
    }
    printf("merged %zu files: %zu testsuites, %lu tests, %lu failures, %lu errors, %lu skipped\n", t.files, t.suites,
           t.tests, t.failures, t.errors, t.skipped);
    return t.failures + t.errors == 0 ? 0 : 1;
}

int cmd_test(int argc, char **argv)
{
    test_options o;
    const int prc = to_parse(argc, argv, &o);
    if (prc != 0) {
        return prc > 0 ? 0 : 2;
    }
    if (o.list || o.merge != NULL) {
        return o.list ? list_scenarios() : merge(&o);
    }
    const size_t n = (size_t)(argc - optind);
    run_set r = {.cases = calloc(n, sizeof(test_case)), .o = &o, .n = n};
    void *shared = mmap(NULL, n * sizeof(tr_outcome), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    r.out = shared != MAP_FAILED ? shared : NULL;
    int rc = r.cases == NULL || r.out == NULL ? 1 : 0;
    if (rc != 0) {
        fprintf(stderr, PROG ": out of memory for %zu scenarios\n", n);
    }
    for (size_t k = 0; rc == 0 && k < n; k++) {
        const int prepared = prepare(&r.cases[k], argv[optind + (int)k], &o);
        rc = prepared == -ENOMEM ? 1 : prepared < 0 ? 2 : 0; /* out of memory is a runtime failure, not bad input */
    }
    if (rc == 0 && (o.print_controller || o.plan != NULL)) {
        rc = o.plan != NULL ? plan(r.cases, n, &o) : print_controllers(r.cases, n, &o);
    } else if (rc == 0) {
        rc = check_bus(&o);
        rc = rc != 0 ? rc : run_all(&r);
    }
    free(r.cases);
    if (r.out != NULL) {
        munmap(r.out, n * sizeof(tr_outcome));
    }
    val_free(&o.base);
    return rc;
}
