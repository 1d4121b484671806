/*
 * test_report.h - what `drillhil test` writes about its runs (prefix tr_): JUnit XML as
 * Jenkins, GitLab and GitHub read it, the per-scenario CSV and gnuplot PNG, and report.md.
 * Part of the command layer: errors come back as -errno with a message, nothing is printed.
 *
 * JUnit: <testsuites> with one <testsuite> per scenario (name, tests, failures, errors, time
 * in seconds), one <testcase> per check (name = check, classname = scenario, time = the
 * scenario's wall time) with <properties> value, limit (and baseline, moved under --baseline),
 * <failure message="value=V limit=L"> for a failed check (type = the criterion; type baseline
 * for a check whose value moved from the baseline's; a check whose after event never fired:
 * <failure message="event X never fired" type="never_fired">, or <skipped> with never_fired =
 * skip; a check with after has the property from, its window's start); a scenario whose controller did not
 * start or died, or that reached a limit (no accepted command for 20 s, the wall-clock limit),
 * has one <testcase name="run"> with <error message="...">. A scenario with
 * `expect = fail` that failed (XFAIL) has its checks as <skipped message="xfail: REASON">; one
 * that passed (XPASS, strict: it fails the run) has one more <testcase name="expect"> with
 * <failure message="XPASS(strict): REASON">. A run that took place has <properties> in its
 * testsuite: commands, rejected, watchdog_trips, tx_dropped, bus_errors, and in realtime stall
 * (the counters as `drillhil run`'s stall line says them: policy=... caught_up=... ...), and
 * per event of the scenario event.NAME = its firing times (tr_fired_text: "3.2", "never").
 * Names and messages are written as XML text whatever their bytes: valid UTF-8 passes, the XML
 * specials become entities, and any other byte (a control character other than tab and newline, DEL,
 * a byte that is not part of a valid UTF-8 sequence, U+FFFE/U+FFFF) becomes the text \xNN.
 */
#ifndef DRILLHIL_CLI_TEST_REPORT_H
#define DRILLHIL_CLI_TEST_REPORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "run/scenario.h"
#include "run/trigger.h"
#include "run/verdict.h"

/* A check's value against a baseline run's (--baseline, run/values.h). */
typedef struct {
    bool have;    /* the baseline has this scenario/check */
    double value; /* the baseline's value */
    bool moved;   /* beyond the check's tolerance */
} tr_baseline;

/* What the bus saw in one run: the summary `drillhil run` prints, for a scenario. */
typedef struct {
    bool have; /* the run took place */
    bool realtime;
    uint64_t commands, rejected, watchdog_trips, tx_dropped, bus_errors;
    char stall[160]; /* realtime: bd_stall_format of the run's clock */
} tr_stats;

typedef struct {
    const scenario *scn;
    vrd_result res[SCN_MAX_CHECKS];   /* trg_evaluate's */
    trg_fires fired[SCN_MAX_EVENTS];  /* each event's firings (run/trigger.h) */
    tr_baseline base[SCN_MAX_CHECKS]; /* all zero without --baseline */
    bool error;                       /* the run did not complete: no check was evaluated */
    char why[640];                    /* error: what happened */
    double wall_s;                    /* the run's wall-clock time */
    tr_stats stats;
} tr_outcome;

/* A scenario's verdict: its checks' against what the scenario expects of them. */
typedef enum { TR_PASS = 0, TR_FAIL, TR_XFAIL, TR_XPASS, TR_ERROR, TR_VERDICT_COUNT } tr_verdict;

/** The verdict of one outcome: ERROR when the run did not complete, else the checks' (all
 *  passed: PASS, or XPASS under expect = fail; one failed: FAIL, or XFAIL under expect = fail). */
tr_verdict tr_verdict_of(const tr_outcome *o);

/** "passed", "failed", "xfailed", "xpassed", "error". */
const char *tr_verdict_name(tr_verdict v);

/** Whether v lets the run succeed (PASS, XFAIL). */
bool tr_verdict_ok(tr_verdict v);

/** Counts the verdicts of n outcomes into counts[TR_VERDICT_COUNT]. */
void tr_count(const tr_outcome *o, size_t n, size_t counts[TR_VERDICT_COUNT]);

/** "scenarios: P passed, F failed, X xfailed, Y xpassed" (errors counted as failed) into buf. */
const char *tr_summary(const size_t counts[TR_VERDICT_COUNT], char *buf, size_t len);

/** "%.6g" of a value (inf as such, NaN "n/a": not available) into buf; returns buf. */
const char *tr_num(double v, char *buf, size_t len);

/** An event's firing times "3.2 5.7" [s] ("..." after the ones kept), or "never", into buf. */
const char *tr_fired_text(const trg_fires *f, char *buf, size_t len);

/*
 * Every file is written whole (cli/cli_file.h: a temporary renamed over the name, so a
 * killed run leaves the previous file, never a part) and never through a symbolic link.
 */

/** Writes the JUnit file. 0 or -errno with msg. */
int tr_write_junit(const char *path, const tr_outcome *o, size_t n, char *msg, size_t msg_len);

/**
 * DIR/trace.csv (dir_fd: the directory DIR, named so in messages): the recorded columns as
 * CSV, t_s,bit_rpm,top_rpm,torque_motor_nm,... (scn_signal order, each name ending in its
 * unit, docs/traces.md "Units"); a value not available (the SSI before its window is full) is
 * an empty field. 0 or -errno.
 */
int tr_write_csv(int dir_fd, const char *dir, const vrd_record *rec, char *msg, size_t msg_len);

/**
 * DIR/events.csv, the companion of trace.csv: event,trigger,n,t_s — one row per firing (trigger
 * at or when, n from 1, t_s the simulated time [s]), one row n = 0 with t_s empty for an event
 * that never fired. 0 or -errno.
 */
int tr_write_events(int dir_fd, const char *dir, const tr_outcome *o, char *msg, size_t msg_len);

/**
 * DIR/plot.gp and DIR/plot.png (gnuplot, cli/gnuplot.h; its messages in DIR/plot.log): bit
 * and top rpm, the torques, WOB, SSI and stuck against time, each firing of an event a vertical
 * line, each check's window (as measured: from its after event's firing) shaded and its limit drawn in the panel of its
 * signal. Reads DIR/trace.csv. The names (scenario, events) are data in the script, never code. When gnuplot fails, no
 * plot.png is left. 0 or negative with msg.
 */
int tr_write_plot(int dir_fd, const char *dir, const tr_outcome *o, char *msg, size_t msg_len);

/** DIR/report.md: the verdict table, each scenario linked to its files. 0 or -errno. */
int tr_write_report(int dir_fd, const char *dir, const tr_outcome *o, size_t n, char *msg, size_t msg_len);

#endif
