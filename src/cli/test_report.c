/* test_report.c - see test_report.h. */
#include "cli/test_report.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli_file.h"
#include "cli/gnuplot.h"

tr_verdict tr_verdict_of(const tr_outcome *o)
{
    if (o->error) {
        return TR_ERROR;
    }
    bool all = true;
    for (size_t i = 0; i < o->scn->n_checks; i++) {
        all = all && o->res[i].pass;
    }
    if (o->scn->expect == SCN_EXPECT_FAIL) {
        return all ? TR_XPASS : TR_XFAIL;
    }
    return all ? TR_PASS : TR_FAIL;
}

const char *tr_verdict_name(tr_verdict v)
{
    static const char *const names[] = {"passed", "failed", "xfailed", "xpassed", "error"};
    return (unsigned)v < TR_VERDICT_COUNT ? names[v] : "?";
}

bool tr_verdict_ok(tr_verdict v)
{
    return v == TR_PASS || v == TR_XFAIL;
}

void tr_count(const tr_outcome *o, size_t n, size_t counts[TR_VERDICT_COUNT])
{
    memset(counts, 0, TR_VERDICT_COUNT * sizeof counts[0]);
    for (size_t k = 0; k < n; k++) {
        counts[tr_verdict_of(&o[k])]++;
    }
}

const char *tr_summary(const size_t counts[TR_VERDICT_COUNT], char *buf, size_t len)
{
    snprintf(buf, len, "scenarios: %zu passed, %zu failed, %zu xfailed, %zu xpassed", counts[TR_PASS],
             counts[TR_FAIL] + counts[TR_ERROR], counts[TR_XFAIL], counts[TR_XPASS]);
    return buf;
}

/* Why a scenario is expected to fail, for the XFAIL/XPASS messages. */
static const char *expect_reason(const scenario *s)
{
    return s->reason[0] != '\0' ? s->reason : "expected to fail";
}

const char *tr_num(double v, char *buf, size_t len)
{
    if (isnan(v)) { /* not available: the SSI before its window is full, a window with no sample */
        snprintf(buf, len, "n/a");
    } else {
        snprintf(buf, len, "%.6g", v);
    }
    return buf;
}

const char *tr_fired_text(const trg_fires *f, char *buf, size_t len)
{
    snprintf(buf, len, "%s", f->n == 0 ? "never" : "");
    size_t used = strlen(buf);
    for (size_t k = 0; k < f->n && k < TRG_MAX_FIRES && used < len; k++) {
        const int w = snprintf(buf + used, len - used, "%s%.6g", k > 0 ? " " : "", f->t_s[k]);
        used += w > 0 ? (size_t)w : 0u;
    }
    if (f->n > TRG_MAX_FIRES && used < len) {
        snprintf(buf + used, len - used, " ...");
    }
    return buf;
}

/* A check whose after event never fired: "event NAME never fired". */
static const char *never_text(const scenario *s, size_t i, char *buf, size_t len)
{
    snprintf(buf, len, "event %s never fired", s->events[s->checks[i].after_event].name);
    return buf;
}

/* A whole output file and the name messages give it. */
typedef struct {
    cli_file_tx tx;
    char label[SCN_PATH_MAX + SCN_NAME_MAX + 32];
} out_file;

/* NAME in dir_fd (DIR/NAME in messages), or the path NAME itself when dir_fd < 0. */
static int begin_out(out_file *o, int dir_fd, const char *dir, const char *name, char *msg, size_t msg_len)
{
    snprintf(o->label, sizeof o->label, "%s%s%s", dir_fd >= 0 ? dir : "", dir_fd >= 0 ? "/" : "", name);
    const int rc = dir_fd >= 0 ? cli_file_begin_at(&o->tx, dir_fd, name) : cli_file_begin(&o->tx, name);
    if (rc < 0) {
        snprintf(msg, msg_len, "%s: %s", o->label, cli_file_why(rc));
    }
    return rc;
}

static int commit_out(out_file *o, char *msg, size_t msg_len)
{
    const int rc = cli_file_commit(&o->tx);
    if (rc < 0) {
        snprintf(msg, msg_len, "%s: write failed: %s", o->label, cli_file_why(rc));
    }
    return rc;
}

/* The length of the valid UTF-8 sequence at s that XML 1.0 allows (no surrogates, overlongs,
 * code points above U+10FFFF, U+FFFE or U+FFFF), or 0. */
static size_t utf8_len(const unsigned char *s)
{
    size_t n = s[0] >= 0xF0u ? 4u : s[0] >= 0xE0u ? 3u : s[0] >= 0xC2u ? 2u : 0u;
    if (s[0] > 0xF4u) {
        return 0;
    }
    uint32_t cp = s[0] & (0x7Fu >> n);
    for (size_t i = 1; i < n; i++) {
        if ((s[i] & 0xC0u) != 0x80u) {
            return 0; /* also the NUL at the end */
        }
        cp = (cp << 6) | (s[i] & 0x3Fu);
    }
    const uint32_t min[] = {0, 0, 0x80u, 0x800u, 0x10000u};
    if (n == 0 || cp < min[n] || cp > 0x10FFFFu || (cp >= 0xD800u && cp <= 0xDFFFu) || cp == 0xFFFEu || cp == 0xFFFFu) {
        return 0;
    }
    return n;
}

/* Text as XML attribute or element content, well-formed whatever its bytes (test_report.h). */
static void xml(FILE *f, const char *text)
{
    static const char special[] = "<>&\"";
    static const char *const entity[] = {"&lt;", "&gt;", "&amp;", "&quot;"};
    for (const unsigned char *s = (const unsigned char *)text; *s != '\0';) {
        const char *k = strchr(special, *s);
        const size_t n = *s >= 0x80u ? utf8_len(s) : 1u;
        if (k != NULL) {
            fputs(entity[k - special], f);
        } else if (*s >= 0x80u && n > 0) {
            fwrite(s, 1, n, f);
            s += n - 1u;
        } else if ((*s >= 0x20u && *s < 0x7Fu) || *s == '\t' || *s == '\n') {
            fputc(*s, f);
        } else {
            fprintf(f, "\\x%02X", *s); /* not allowed in XML 1.0, or not UTF-8 */
        }
        s++;
    }
}

/* The failures and skips of one suite: failed checks (XPASS: the one "expect" case), skipped
 * checks (XFAIL: all of them). */
static void suite_counts(const tr_outcome *o, size_t *tests, size_t *failures, size_t *skipped)
{
    const tr_verdict v = tr_verdict_of(o);
    *tests = v == TR_ERROR ? 1u : o->scn->n_checks + (v == TR_XPASS ? 1u : 0u);
    *failures = v == TR_XPASS ? 1u : 0u;
    *skipped = v == TR_XFAIL ? o->scn->n_checks : 0u;
    for (size_t i = 0; v != TR_ERROR && v != TR_XFAIL && i < o->scn->n_checks; i++) {
        *failures += !o->res[i].pass || o->base[i].moved ? 1u : 0u;
        *skipped += o->res[i].unfired && o->res[i].pass ? 1u : 0u;
    }
}

static void junit_case_open(FILE *f, const char *name, const scenario *s, double wall_s)
{
    fputs("    <testcase name=\"", f);
    xml(f, name);
    fputs("\" classname=\"", f);
    xml(f, s->name);
    fprintf(f, "\" time=\"%.3f\"", wall_s);
}

static void junit_property(FILE *f, const char *name, double v)
{
    char buf[32];
    fprintf(f, "        <property name=\"%s\" value=\"%s\"/>\n", name, tr_num(v, buf, sizeof buf));
}

static void junit_check_properties(FILE *f, const tr_outcome *o, size_t i)
{
    fputs("      <properties>\n", f);
    junit_property(f, "value", o->res[i].value);
    junit_property(f, "limit", o->res[i].limit);
    if (o->scn->checks[i].after_event >= 0) {
        junit_property(f, "from", o->res[i].t0_s);
    }
    if (o->base[i].have) {
        junit_property(f, "baseline", o->base[i].value);
        junit_property(f, "moved", o->base[i].moved ? 1.0 : 0.0);
    }
    fputs("      </properties>\n", f);
}

static void junit_check(FILE *f, const tr_outcome *o, size_t i, tr_verdict v)
{
    const scenario *s = o->scn;
    char val[32], lim[32], base[32];
    junit_case_open(f, s->checks[i].name, s, o->wall_s);
    fputs(">\n", f);
    junit_check_properties(f, o, i);
    tr_num(o->res[i].value, val, sizeof val);
    tr_num(o->res[i].limit, lim, sizeof lim);
    char never[SCN_NAME_MAX + 32];
    if (o->res[i].unfired) {
        never_text(s, i, never, sizeof never);
    }
    if (v == TR_XFAIL) {
        fputs("      <skipped message=\"xfail: ", f);
        xml(f, expect_reason(s));
        fprintf(f, " (value=%s limit=%s%s)\"/>\n", val, lim, o->res[i].pass ? "" : ": failed");
    } else if (o->res[i].unfired) {
        fputs(o->res[i].pass ? "      <skipped message=\"" : "      <failure message=\"", f);
        xml(f, never);
        fputs(o->res[i].pass ? "\"/>\n" : "\" type=\"never_fired\"/>\n", f);
    } else if (!o->res[i].pass) {
        fprintf(f, "      <failure message=\"value=%s limit=%s\" type=\"%s\"/>\n", val, lim,
                scn_criterion_name(s->checks[i].crit));
    } else if (o->base[i].moved) {
        fprintf(f, "      <failure message=\"value=%s moved from baseline=%s (tolerance %s)\" type=\"baseline\"/>\n",
                val, tr_num(o->base[i].value, base, sizeof base), tr_num(s->checks[i].tolerance, lim, sizeof lim));
    }
    fputs("    </testcase>\n", f);
}

/* What the bus saw, as drillhil run's summary says it, and when the events fired. */
static void junit_suite_properties(FILE *f, const tr_outcome *o)
{
    const tr_stats *st = &o->stats;
    if (!st->have) {
        return;
    }
    const char *name[] = {"commands", "rejected", "watchdog_trips", "tx_dropped", "bus_errors"};
    const uint64_t value[] = {st->commands, st->rejected, st->watchdog_trips, st->tx_dropped, st->bus_errors};
    fputs("    <properties>\n", f);
    for (size_t i = 0; i < sizeof value / sizeof value[0]; i++) {
        fprintf(f, "      <property name=\"%s\" value=\"%" PRIu64 "\"/>\n", name[i], value[i]);
    }
    if (st->realtime) {
        fputs("      <property name=\"stall\" value=\"", f);
        xml(f, st->stall);
        fputs("\"/>\n", f);
    }
    for (size_t i = 0; i < o->scn->n_events; i++) {
        char times[TRG_MAX_FIRES * 16];
        fputs("      <property name=\"event.", f);
        xml(f, o->scn->events[i].name);
        fprintf(f, "\" value=\"%s\"/>\n", tr_fired_text(&o->fired[i], times, sizeof times));
    }
    fputs("    </properties>\n", f);
}

static void junit_suite(FILE *f, const tr_outcome *o)
{
    const scenario *s = o->scn;
    const tr_verdict v = tr_verdict_of(o);
    size_t tests, failures, skipped;
    suite_counts(o, &tests, &failures, &skipped);
    fputs("  <testsuite name=\"", f);
    xml(f, s->name);
    fprintf(f, "\" tests=\"%zu\" failures=\"%zu\" errors=\"%d\" skipped=\"%zu\" time=\"%.3f\">\n", tests, failures,
            v == TR_ERROR ? 1 : 0, skipped, o->wall_s);
    junit_suite_properties(f, o);
    if (v == TR_ERROR) {
        junit_case_open(f, "run", s, o->wall_s);
        fputs(">\n      <error message=\"", f);
        xml(f, o->why);
        fputs("\"/>\n    </testcase>\n  </testsuite>\n", f);
        return;
    }
    for (size_t i = 0; i < s->n_checks; i++) {
        junit_check(f, o, i, v);
    }
    if (v == TR_XPASS) {
        junit_case_open(f, "expect", s, o->wall_s);
        fputs(">\n      <failure message=\"XPASS(strict): ", f);
        xml(f, expect_reason(s));
        fputs("\" type=\"xpass\"/>\n    </testcase>\n", f);
    }
    fputs("  </testsuite>\n", f);
}

int tr_write_junit(const char *path, const tr_outcome *o, size_t n, char *msg, size_t msg_len)
{
    out_file out = {.label = ""};
    const int rc = begin_out(&out, -1, NULL, path, msg, msg_len);
    if (rc < 0) {
        return rc;
    }
    FILE *f = out.tx.f;
    size_t tests = 0, failures = 0, errors = 0, skipped = 0;
    double wall = 0.0;
    for (size_t k = 0; k < n; k++) {
        size_t t, fl, sk;
        suite_counts(&o[k], &t, &fl, &sk);
        tests += t;
        failures += fl;
        skipped += sk;
        errors += o[k].error ? 1u : 0u;
        wall += o[k].wall_s;
    }
    fprintf(f,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<testsuites name=\"drillhil test\" tests=\"%zu\" failures=\"%zu\" errors=\"%zu\" skipped=\"%zu\" "
            "time=\"%.3f\">\n",
            tests, failures, errors, skipped, wall);
    for (size_t k = 0; k < n; k++) {
        junit_suite(f, &o[k]);
    }
    fputs("</testsuites>\n", f);
    return commit_out(&out, msg, msg_len);
}

/* NAME in DIR (dir_fd) written whole by body(f, ctx). 0 or -errno with msg. */
static int write_whole(int dir_fd, const char *dir, const char *name, void (*body)(FILE *, const void *),
                       const void *ctx, char *msg, size_t msg_len)
{
    out_file out = {.label = ""};
    const int rc = begin_out(&out, dir_fd, dir, name, msg, msg_len);
    if (rc < 0) {
        return rc;
    }
    body(out.tx.f, ctx);
    return commit_out(&out, msg, msg_len);
}

/* The unit that ends each trace.csv column's name (docs/traces.md, "Units"): a scenario's signal
 * name, whose unit the scenario language implies (N.m, N), or that already says it (bit_rpm); ""
 * for a ratio, a flag or a state. */
static const char *const csv_unit[SCN_SIG_COUNT] = {
    [SCN_SIG_TORQUE_MOTOR] = "_nm",
    [SCN_SIG_TORQUE_STRING] = "_nm",
    [SCN_SIG_TORQUE_BIT] = "_nm",
    [SCN_SIG_WOB] = "_n",
};

static void csv_body(FILE *f, const void *ctx)
{
    const vrd_record *rec = ctx;
    fputs("t_s", f);
    for (size_t k = 0; k < SCN_SIG_COUNT; k++) {
        fprintf(f, ",%s%s", scn_signal_name((scn_signal)k), csv_unit[k] ? csv_unit[k] : "");
    }
    fputc('\n', f);
    for (size_t i = 0; i < rec->n; i++) {
        fprintf(f, "%.3f", rec->t[i]);
        for (size_t k = 0; k < SCN_SIG_COUNT; k++) { /* not available (NaN): an empty field, gnuplot's missing */
            if (isnan(rec->col[k][i])) {
                fputc(',', f);
            } else {
                fprintf(f, ",%.6g", rec->col[k][i]);
            }
        }
        fputc('\n', f);
    }
}

int tr_write_csv(int dir_fd, const char *dir, const vrd_record *rec, char *msg, size_t msg_len)
{
    return write_whole(dir_fd, dir, "trace.csv", csv_body, rec, msg, msg_len);
}

static void events_body(FILE *f, const void *ctx)
{
    const tr_outcome *o = ctx;
    fputs("event,trigger,n,t_s\n", f);
    for (size_t i = 0; i < o->scn->n_events; i++) {
        const scn_event *e = &o->scn->events[i];
        const trg_fires *fired = &o->fired[i];
        const char *trigger = e->trig.when[0] != '\0' ? "when" : "at";
        if (fired->n == 0) {
            fprintf(f, "%s,%s,0,\n", e->name, trigger);
        }
        for (size_t k = 0; k < fired->n && k < TRG_MAX_FIRES; k++) {
            fprintf(f, "%s,%s,%zu,%.3f\n", e->name, trigger, k + 1u, fired->t_s[k]);
        }
    }
}

int tr_write_events(int dir_fd, const char *dir, const tr_outcome *o, char *msg, size_t msg_len)
{
    return write_whole(dir_fd, dir, "events.csv", events_body, o, msg, msg_len);
}

/* The plot's panels: which columns each shows (1-based CSV columns: t is 1) and its scale. */
typedef struct {
    const char *ylabel;
    scn_signal sig[3];
    size_t n;
    double scale; /* the CSV value times this is plotted */
} panel;

static const panel panels[] = {
    {"speed [rpm]", {SCN_SIG_BIT_RPM, SCN_SIG_TOP_RPM}, 2, 1.0},
    {"torque [kN.m]", {SCN_SIG_TORQUE_MOTOR, SCN_SIG_TORQUE_STRING, SCN_SIG_TORQUE_BIT}, 3, 1e-3},
    {"WOB [kN]", {SCN_SIG_WOB}, 1, 1e-3},
    {"SSI, stuck", {SCN_SIG_SSI, SCN_SIG_STUCK}, 2, 1.0},
};
#define N_PANELS (sizeof panels / sizeof panels[0])

static bool in_panel(const panel *p, scn_signal s)
{
    for (size_t i = 0; i < p->n; i++) {
        if (p->sig[i] == s) {
            return true;
        }
    }
    return false;
}

/* A vertical line at t_s over the panel (id), dashed grey: an event. */
static void event_line(gp_script *g, int id, double t_s)
{
    gp_codef(g, "set arrow %d from ", id);
    gp_num(g, t_s);
    gp_code(g, ", graph 0 to ");
    gp_num(g, t_s);
    gp_code(g, ", graph 1 nohead dt 2 lc rgb '#7f7f7f'\n");
}

/* A check: its window shaded, its limit (or settle target) a red segment over the window. */
static void check_marks(gp_script *g, int id, const scn_check *c, const panel *p)
{
    gp_codef(g, "set object %d rect from ", id);
    gp_num(g, c->t0_s);
    gp_code(g, ", graph 0 to ");
    gp_num(g, c->t1_s);
    gp_code(g, ", graph 1 back fc rgb '#eef3ff' fs solid noborder\n");
    const bool level = c->crit != SCN_CRIT_STUCK_TIME_MAX && c->crit != SCN_CRIT_SETTLE && c->crit != SCN_CRIT_FAULTS &&
        c->crit != SCN_CRIT_OVERRUNS_MAX;
    if (!level && c->crit != SCN_CRIT_SETTLE) {
        return;
    }
    const double y = (c->crit == SCN_CRIT_SETTLE ? c->target : c->limit) * p->scale;
    gp_codef(g, "set arrow %d from ", 100 + id);
    gp_num(g, c->t0_s);
    gp_code(g, ", ");
    gp_num(g, y);
    gp_code(g, " to ");
    gp_num(g, c->t1_s);
    gp_code(g, ", ");
    gp_num(g, y);
    gp_code(g, " nohead lw 2 lc rgb '#d62728'\n");
}

#define FIRE_ARROW_ID 1000 /* the firings' arrows: FIRE_ARROW_ID + event x TRG_MAX_FIRES + firing */

/* Each firing of an event as a vertical line (named in the first panel at its first), the
 * checks of the panel's signals over the windows they measured. */
static void plot_marks(gp_script *g, const tr_outcome *o, const panel *p)
{
    const scenario *s = o->scn;
    int id = 1;
    for (size_t i = 0; i < s->n_events; i++, id++) {
        const trg_fires *f = &o->fired[i];
        for (size_t k = 0; k < f->n && k < TRG_MAX_FIRES; k++) {
            event_line(g, FIRE_ARROW_ID + (int)(i * TRG_MAX_FIRES + k), f->t_s[k]);
        }
        if (p == &panels[0] && f->n > 0) {
            gp_codef(g, "set label %d ", id);
            gp_str(g, s->events[i].name);
            gp_code(g, " at ");
            gp_num(g, f->t_s[0]);
            gp_code(g, ", graph 0.95 left offset 0.3,0 font ',8'\n");
        }
    }
    for (size_t i = 0; i < s->n_checks; i++, id++) {
        scn_check measured = s->checks[i];
        measured.t0_s = o->res[i].t0_s;
        measured.t1_s = o->res[i].t1_s;
        if (in_panel(p, measured.signal) && !o->res[i].unfired) {
            check_marks(g, id, &measured, p);
        }
    }
}

/* The script of plot.png: run in the scenario's directory (trace.csv), the picture on stdout. */
static void plot_script(gp_script *g, const tr_outcome *o)
{
    gp_code(g,
            "# gnuplot plot.gp > plot.png (in this directory)\n"
            "set terminal png noenhanced size 1000,1100\nset output\n"
            "set datafile separator ','\nset key top right\nset grid\nset offsets graph 0, 0, 0.05, 0.05\n");
    gp_codef(g, "set multiplot layout %zu,1 title ", N_PANELS);
    gp_str(g, o->scn->name);
    gp_code(g, "\n");
    for (size_t k = 0; k < N_PANELS; k++) {
        const panel *p = &panels[k];
        gp_code(g, "unset arrow\nunset object\nunset label\nset ylabel ");
        gp_str(g, p->ylabel);
        gp_code(g, k + 1u == N_PANELS ? "\nset xlabel 't [s]'\n" : "\nunset xlabel\n");
        plot_marks(g, o, p);
        gp_code(g, "plot ");
        for (size_t i = 0; i < p->n; i++) {
            gp_code(g, i > 0 ? ", " : "");
            gp_codef(g, "'trace.csv' using 1:($%d*", (int)p->sig[i] + 2);
            gp_num(g, p->scale);
            gp_code(g, ") with lines title ");
            gp_str(g, scn_signal_name(p->sig[i]));
        }
        gp_code(g, "\n");
    }
    gp_code(g, "unset multiplot\n");
}

/* plot.gp written whole; rc < 0 with msg. */
static int write_script(int dir_fd, const char *dir, const tr_outcome *o, char *msg, size_t msg_len)
{
    out_file gp = {.label = ""};
    int rc = begin_out(&gp, dir_fd, dir, "plot.gp", msg, msg_len);
    if (rc < 0) {
        return rc;
    }
    gp_script g;
    gp_init(&g, gp.tx.f);
    plot_script(&g, o);
    if ((rc = gp_finish(&g)) < 0 && rc != -EIO) {
        snprintf(msg, msg_len, "%s: a name or value cannot be plotted: %s", gp.label, strerror(-rc));
        cli_file_abort(&gp.tx, true);
        return rc;
    }
    return commit_out(&gp, msg, msg_len);
}

/* gnuplot on plot.gp into plot.png (whole, or the old one removed), its stderr to plot.log. */
static int draw(int dir_fd, const char *dir, char *msg, size_t msg_len)
{
    int rc;
    FILE *log = cli_file_open_at(dir_fd, "plot.log", &rc);
    if (log == NULL) {
        snprintf(msg, msg_len, "%s/plot.log: %s", dir, cli_file_why(rc));
        return rc;
    }
    out_file png = {.label = ""};
    if ((rc = begin_out(&png, dir_fd, dir, "plot.png", msg, msg_len)) == 0 &&
        (rc = gp_render(dir_fd, "plot.gp", fileno(log), &png.tx)) != 0) {
        char why[160];
        snprintf(msg, msg_len, "%s: gnuplot %s (see plot.log)", png.label, gp_why(rc, why, sizeof why));
        rc = rc < 0 ? rc : -ECHILD;
    }
    (void)cli_file_close(log); /* gnuplot's own messages: its exit status says whether it worked */
    return rc;
}

int tr_write_plot(int dir_fd, const char *dir, const tr_outcome *o, char *msg, size_t msg_len)
{
    const int rc = write_script(dir_fd, dir, o, msg, msg_len);
    return rc < 0 ? rc : draw(dir_fd, dir, msg, msg_len);
}

static void report_rows(FILE *f, const tr_outcome *o)
{
    const scenario *s = o->scn;
    if (o->error) {
        fprintf(f, "| %s | (run) | | | | | **ERROR**: %s |\n", s->name, o->why);
        return;
    }
    for (size_t i = 0; i < s->n_events; i++) {
        const scn_event *e = &s->events[i];
        char times[TRG_MAX_FIRES * 16], trigger[COND_TEXT_MAX + 8];
        if (e->trig.when[0] != '\0') {
            snprintf(trigger, sizeof trigger, "when %s", e->trig.when);
        } else {
            snprintf(trigger, sizeof trigger, "at %g", e->at_s);
        }
        fprintf(f, "| %s | (event %s) | %s | | fired: %s | | |\n", s->name, e->name, trigger,
                tr_fired_text(&o->fired[i], times, sizeof times));
    }
    for (size_t i = 0; i < s->n_checks; i++) {
        const scn_check *c = &s->checks[i];
        const vrd_result *r = &o->res[i];
        char v[SCN_NAME_MAX + 32], l[32];
        fprintf(f, "| %s | %s | %s %s | %g:%g | %s | %s | %s |\n", s->name, c->name, scn_criterion_name(c->crit),
                c->crit == SCN_CRIT_OVERRUNS_MAX ? "" : scn_signal_name(c->signal), r->t0_s, r->t1_s,
                r->unfired ? never_text(s, i, v, sizeof v) : tr_num(r->value, v, sizeof v),
                tr_num(r->limit, l, sizeof l), r->pass ? (r->unfired ? "SKIP" : "PASS") : "**FAIL**");
    }
    const tr_verdict verdict = tr_verdict_of(o);
    if (verdict == TR_XFAIL || verdict == TR_XPASS) {
        fprintf(f, "| %s | (expect = fail) | | | | | %s: %s |\n", s->name, verdict == TR_XFAIL ? "XFAIL" : "**XPASS**",
                expect_reason(s));
    }
}

int tr_write_report(int dir_fd, const char *dir, const tr_outcome *o, size_t n, char *msg, size_t msg_len)
{
    out_file out = {.label = ""};
    const int rc = begin_out(&out, dir_fd, dir, "report.md", msg, msg_len);
    if (rc < 0) {
        return rc;
    }
    FILE *f = out.tx.f;
    size_t counts[TR_VERDICT_COUNT];
    char summary[160];
    tr_count(o, n, counts);
    fprintf(f, "# drillhil test report\n\n%s\n\n", tr_summary(counts, summary, sizeof summary));
    fputs("| scenario | check | criterion | window [s] | value | limit | verdict |\n|---|---|---|---|---|---|---|\n",
          f);
    for (size_t k = 0; k < n; k++) {
        report_rows(f, &o[k]);
    }
    for (size_t k = 0; k < n; k++) {
        const char *name = o[k].scn->name;
        fprintf(f,
                "\n## %s\n\n%s\n\n[trace.log](%s/trace.log) (candump -L) | [trace.csv](%s/trace.csv) | "
                "[controller.log](%s/controller.log)\n\n![%s](%s/plot.png)\n",
                name, o[k].scn->description, name, name, name, name, name);
    }
    return commit_out(&out, msg, msg_len);
}
