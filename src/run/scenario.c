/* scenario.c - see scenario.h. */
#include "run/scenario.h"
#include "run/scenario_impl.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const clock_choices[] = {"lockstep", "realtime", NULL};
static const char *const protocol_choices[] = {"dbc", "cia402", NULL};
static const char *const signal_choices[] = {"bit_rpm", "top_rpm", "torque_motor", "torque_string", "torque_bit",
                                             "wob",     "ssi",     "stuck",        "state",         NULL};
static const char *const faults_choices[] = {"none", NULL};
static const char *const expect_choices[] = {"pass", "fail", NULL};
static const char *const yes_choices[] = {"no", "yes", NULL};
static const char *const never_choices[] = {"fail", "skip", NULL};

/* clang-format off: it would turn the braced row in each macro into a block */
#define KEY(type, strukt, name, field, size, lo, hi, flags, choices, unit) \
    { \
        name, type, unit, offsetof(strukt, field), size, lo, hi, flags, choices, "" \
    }
/* clang-format on */
#define S_TEXT(name, field) KEY(CONFIG_STRING, scenario, name, field, sizeof(((scenario *)0)->field), 0, 0, 0, NULL, "")
#define E_NUM(name, field, lo, hi, flags, unit) KEY(CONFIG_DOUBLE, scn_event, name, field, 0, lo, hi, flags, NULL, unit)
#define C_NUM(name, field, lo, hi, unit) KEY(CONFIG_DOUBLE, scn_check, name, field, 0, lo, hi, 0, NULL, unit)
#define C_TEXT(name, field) KEY(CONFIG_STRING, scn_check, name, field, SCN_NAME_MAX, 0, 0, 0, NULL, "")
#define DAY_S 86400.0
#define RPM_MAX 327.67
#define BIG 1e12

static const config_key scenario_keys[] = {
    S_TEXT("name", name),
    S_TEXT("description", description),
    S_TEXT("preset", preset),
    KEY(CONFIG_DOUBLE, scenario, "duration", duration_s, 0, 0.0, DAY_S, CONFIG_MIN_OPEN, NULL, "s"),
    KEY(CONFIG_ENUM, scenario, "clock", clock, 0, 0, 0, 0, clock_choices, ""),
    KEY(CONFIG_DOUBLE, scenario, "setpoint_rpm", setpoint_rpm, 0, -RPM_MAX, RPM_MAX, 0, NULL, "rpm"),
    S_TEXT("controller", controller),
    S_TEXT("ready", ready),
    KEY(CONFIG_ENUM, scenario, "expect", expect, 0, 0, 0, 0, expect_choices, ""),
    S_TEXT("reason", reason),
    KEY(CONFIG_ENUM, scenario, "protocol", protocol, 0, 0, 0, 0, protocol_choices, ""),
    KEY(CONFIG_INT, scenario, "node_id", node_id, 0, 1, 127, 0, NULL, ""),
};

/* The first key is `at`, then `ramp`, the trigger's keys (run/condition.h); the rest are the
 * actions, in scn_action order from SET. */
static const config_key event_keys[] = {
    E_NUM("at", at_s, 0.0, DAY_S, 0, "s"),
    E_NUM("ramp", ramp_s, 0.0, DAY_S, 0, "s"),
    KEY(CONFIG_STRING, scn_event, "when", trig.when, COND_TEXT_MAX, 0, 0, 0, NULL, ""),
    KEY(CONFIG_ENUM, scn_event, "repeat", trig.repeat, 0, 0, 0, 0, yes_choices, ""),
    E_NUM("holdoff", trig.holdoff_s, 0.0, DAY_S, CONFIG_MIN_OPEN, "s"),
    KEY(CONFIG_STRING, scn_event, "set", set, SCN_TEXT_MAX, 0, 0, 0, NULL, ""),
    E_NUM("setpoint_rpm", setpoint_rpm, -RPM_MAX, RPM_MAX, 0, "rpm"),
    E_NUM("silence", silence_s, 0.0, DAY_S, CONFIG_MIN_OPEN, "s"),
    E_NUM("drop", drop_p, 0.0, 1.0, 0, ""),
    KEY(CONFIG_INT, scn_event, "corrupt", corrupt_n, 0, 1, 1e6, 0, NULL, ""),
};
#define EVENT_AT 0u
#define EVENT_RAMP 1u
#define EVENT_WHEN 2u /* then repeat, holdoff */
#define EVENT_FIRST_ACTION 5u

/* The first keys are signal and window, then settle_max, tolerance, after and never_fired; the
 * rest are the criteria, in scn_criterion order from MAX. */
static const config_key check_keys[] = {
    KEY(CONFIG_ENUM, scn_check, "signal", signal, 0, 0, 0, 0, signal_choices, ""),
    C_TEXT("window", window),
    C_NUM("settle_max", settle_max, 0.0, DAY_S, "s"),
    C_NUM("tolerance", tolerance, 0.0, BIG, ""),
    C_TEXT("after", after),
    KEY(CONFIG_ENUM, scn_check, "never_fired", never_fired, 0, 0, 0, 0, never_choices, ""),
    C_NUM("max", max, -BIG, BIG, ""),
    C_NUM("min", min, -BIG, BIG, ""),
    C_NUM("mean_max", mean_max, -BIG, BIG, ""),
    C_NUM("mean_min", mean_min, -BIG, BIG, ""),
    C_NUM("ssi_max", ssi_max, 0.0, BIG, ""),
    C_NUM("stuck_time_max", stuck_time_max, 0.0, DAY_S, "s"),
    C_TEXT("settle", settle),
    KEY(CONFIG_ENUM, scn_check, "faults", faults, 0, 0, 0, 0, faults_choices, ""),
    C_NUM("overruns_max", overruns_max, 0.0, BIG, ""),
};
#define CHECK_SIGNAL 0u
#define CHECK_WINDOW 1u
#define CHECK_SETTLE_MAX 2u
#define CHECK_TOLERANCE 3u
#define CHECK_AFTER 4u
#define CHECK_NEVER_FIRED 5u
#define CHECK_FIRST_CRIT 6u
#define DEFAULT_TOLERANCE 0.05 /* --baseline: a value may move by 5 % of its scale */
#define N_KEYS(t) (sizeof(t) / sizeof((t)[0]))

/* The fields of sim_config the inputs a set event changes are configured into (their keys'
 * names from the key table: sim_config_key_name). */
static const size_t quantity_fields[] = {offsetof(sim_config, wob_n), offsetof(sim_config, friction_scale)};

const char *scn_signal_name(scn_signal s)
{
    return (unsigned)s < SCN_SIG_COUNT ? signal_choices[s] : "?";
}

const char *scn_criterion_name(scn_criterion c)
{
    return c >= SCN_CRIT_MAX && c <= SCN_CRIT_OVERRUNS_MAX ? check_keys[CHECK_FIRST_CRIT + (unsigned)c - 1u].name : "?";
}

const char *scn_quantity_key(scn_quantity q)
{
    return (unsigned)q < N_KEYS(quantity_fields) ? sim_config_key_name(quantity_fields[q])
        : q == SCN_QTY_PLANT                     ? "plant"
                                                 : "?";
}

int scn_fail(scn_diag *d, int line, int rc, const char *fmt, ...)
{
    d->line = line;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->msg, sizeof d->msg, fmt, ap);
    va_end(ap);
    return rc;
}

typedef struct {
    scenario *s;
    scn_diag *d;
    FILE *f;
    int line;         /* counted by the reader: Debian's libinih passes no line to handlers */
    int section_line; /* the line of the newest [section] header */
    int rc;
    int too_long; /* a line longer than libinih's buffer: refused, not split */
    int max_line;
} scn_reader;

static char *read_line(char *str, int num, void *stream)
{
    scn_reader *x = stream;
    x->max_line = num - 1;
    char *r = config_read_line(str, num, x->f, &x->too_long);
    if (x->too_long) {
        x->line++;
    }
    if (r != NULL) {
        x->line++;
        const char *p = str + strspn(str, " \t");
        if (*p == '[') {
            x->section_line = x->line;
        }
    }
    return r;
}

static long key_index(const config_key *keys, size_t n, const char *name)
{
    for (size_t i = 0; i < n; i++) {
        if (strcmp(keys[i].name, name) == 0) {
            return (long)i;
        }
    }
    return -1;
}

static void key_list(const config_key *keys, size_t n, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n && used < len; i++) {
        const int w = snprintf(buf + used, len - used, "%s%s", i > 0 ? ", " : "", keys[i].name);
        used += w > 0 ? (size_t)w : 0;
    }
}

/* One fixed key into target; returns its index, or a negative code with the diagnostic. */
static long fixed_key(scn_reader *x, const char *section, const config_key *keys, size_t n, void *target,
                      const char *name, const char *value)
{
    const long i = key_index(keys, n, name);
    if (i < 0) {
        char list[300];
        key_list(keys, n, list, sizeof list);
        return scn_fail(x->d, x->line, -EINVAL, "unknown key '%s' in [%s] (keys: %s)", name, section, list);
    }
    char why[200];
    const int rc = config_parse(&keys[i], target, value, why, sizeof why);
    if (rc < 0) {
        return scn_fail(x->d, x->line, rc, "%s: %s", name, why);
    }
    return i;
}

/* What [event.NAME] and [check.NAME] sections have in common: named items of a fixed array,
 * each with its section's line and a bit mask of the keys seen. */
typedef struct {
    const char *kind; /* "event", "check" */
    size_t size, line_off, given_off, max;
    const config_key *keys;
    size_t n_keys;
} item_kind;

static const item_kind event_kind = {
    "event",        sizeof(scn_event), offsetof(scn_event, line), offsetof(scn_event, given),
    SCN_MAX_EVENTS, event_keys,        N_KEYS(event_keys)};
static const item_kind check_kind = {
    "check",        sizeof(scn_check), offsetof(scn_check, line), offsetof(scn_check, given),
    SCN_MAX_CHECKS, check_keys,        N_KEYS(check_keys)};

/* The item named by the section (created on its first key), or NULL with x->rc set. */
static char *named_item(scn_reader *x, const item_kind *k, const char *name, char *items, size_t *n)
{
    for (size_t i = 0; i < *n; i++) {
        if (strcmp(items + i * k->size, name) == 0) {
            return items + i * k->size;
        }
    }
    if (name[0] == '\0' || strlen(name) >= SCN_NAME_MAX) {
        x->rc = scn_fail(x->d, x->line, -EINVAL, "[%s.NAME]: a name of 1..%u characters is needed", k->kind,
                         SCN_NAME_MAX - 1u);
        return NULL;
    }
    if (*n == k->max) {
        x->rc = scn_fail(x->d, x->line, -ENOSPC, "more than %zu [%s.*] sections", k->max, k->kind);
        return NULL;
    }
    char *item = items + (*n)++ * k->size;
    memset(item, 0, k->size);
    snprintf(item, SCN_NAME_MAX, "%s", name);
    int line = x->section_line;
    memcpy(item + k->line_off, &line, sizeof line);
    return item;
}

/* One key of an item's section: parsed into the item, seen once only. Its index, or negative. */
static long item_key(scn_reader *x, const item_kind *k, char *items, size_t *n, const char *section, const char *name,
                     const char *value, char **out)
{
    char *item = named_item(x, k, section + strlen(k->kind) + 1u, items, n);
    *out = item;
    if (item == NULL) {
        return x->rc;
    }
    const long i = fixed_key(x, section, k->keys, k->n_keys, item, name, value);
    if (i < 0) {
        return i;
    }
    unsigned given;
    memcpy(&given, item + k->given_off, sizeof given);
    if ((given & (1u << i)) != 0) {
        return scn_fail(x->d, x->line, -EINVAL, "%s given twice in [%s]", name, section);
    }
    given |= 1u << i;
    memcpy(item + k->given_off, &given, sizeof given);
    return i;
}

/* A key of the fault catalogue (run/fault_spec.h) in [event.NAME]: 1 taken, 0 a key of
 * event_keys, negative refused (an unknown key too, with both lists). */
static int fault_key(scn_reader *x, const char *section, const char *name, const char *value)
{
    scenario *s = x->s;
    if (key_index(event_keys, N_KEYS(event_keys), name) >= 0) {
        return 0;
    }
    char *item = named_item(x, &event_kind, section + strlen(event_kind.kind) + 1u, (char *)s->events, &s->n_events);
    if (item == NULL) {
        return x->rc;
    }
    char why[300];
    const int rc = fs_key(&((scn_event *)(void *)item)->fault, name, value, why, sizeof why);
    if (rc == 0) {
        char list[200];
        key_list(event_keys, N_KEYS(event_keys), list, sizeof list);
        return scn_fail(x->d, x->line, -EINVAL, "unknown key '%s' in [%s] (keys: %s; faults: %s; for, error_state)",
                        name, section, list, fs_kind_list());
    }
    return rc < 0 ? scn_fail(x->d, x->line, rc, "%s", why) : 1;
}

static int on_event_key(scn_reader *x, const char *section, const char *name, const char *value)
{
    scenario *s = x->s;
    const int f = fault_key(x, section, name, value);
    if (f != 0) {
        return f < 0 ? f : 0;
    }
    char *item;
    const long i = item_key(x, &event_kind, (char *)s->events, &s->n_events, section, name, value, &item);
    if (i == (long)EVENT_FIRST_ACTION) {
        ((scn_event *)(void *)item)->set_line = x->line;
    }
    if (i == (long)EVENT_WHEN) {
        ((scn_event *)(void *)item)->trig.when_line = x->line;
    }
    return i < 0 ? (int)i : 0;
}

static int on_check_key(scn_reader *x, const char *section, const char *name, const char *value)
{
    scenario *s = x->s;
    char *item;
    const long i = item_key(x, &check_kind, (char *)s->checks, &s->n_checks, section, name, value, &item);
    if (i == (long)CHECK_AFTER) {
        ((scn_check *)(void *)item)->after_line = x->line;
    }
    return i < 0 ? (int)i : 0;
}

static int on_config_line(scn_reader *x, const char *section, const char *name, const char *value)
{
    scenario *s = x->s;
    if (s->n_lines == SCN_MAX_LINES) {
        return scn_fail(x->d, x->line, -ENOSPC, "more than %u configuration lines", SCN_MAX_LINES);
    }
    scn_line *l = &s->lines[s->n_lines];
    const int n = snprintf(l->key, sizeof l->key, "%s.%s", section, name);
    if (n < 0 || (size_t)n >= sizeof l->key || strlen(value) >= sizeof l->value) {
        return scn_fail(x->d, x->line, -EINVAL, "%s.%s: too long", section, name);
    }
    snprintf(l->value, sizeof l->value, "%s", value);
    l->line = x->line;
    s->n_lines++;
    return 0;
}

/* description, controller and reason may run over several lines: an indented line continues the
 * text (Debian's libinih reads lines of at most 200 characters). True when name is one of
 * them and already has text: the line is appended after a blank. */
static bool append_line(scn_reader *x, const char *name, const char *value, int *rc)
{
    scenario *s = x->s;
    char *text = strcmp(name, "description") == 0 ? s->description
        : strcmp(name, "controller") == 0         ? s->controller
        : strcmp(name, "reason") == 0             ? s->reason
                                                  : NULL;
    if (text == NULL || text[0] == '\0') {
        return false;
    }
    const size_t used = strlen(text);
    const int n = snprintf(text + used, SCN_TEXT_MAX - used, " %s", value);
    *rc = n < 0 || (size_t)n >= SCN_TEXT_MAX - used
        ? scn_fail(x->d, x->line, -ERANGE, "%s: longer than %u characters", name, SCN_TEXT_MAX - 1u)
        : 0;
    return true;
}

static int on_key(void *user, const char *section, const char *name, const char *value)
{
    scn_reader *x = user;
    if (x->rc < 0) {
        return 0;
    }
    int rc;
    if (strcmp(section, "scenario") == 0 && append_line(x, name, value, &rc)) {
        /* a continuation line of a long text (libinih passes it as the same key again) */
    } else if (strcmp(section, "scenario") == 0) {
        const long i = fixed_key(x, section, scenario_keys, N_KEYS(scenario_keys), x->s, name, value);
        rc = i < 0 ? (int)i : 0;
        x->s->have_duration |= i >= 0 && strcmp(name, "duration") == 0;
    } else if (strncmp(section, "event.", 6) == 0) {
        rc = on_event_key(x, section, name, value);
    } else if (strncmp(section, "check.", 6) == 0) {
        rc = on_check_key(x, section, name, value);
    } else if (section[0] == '\0') {
        rc = scn_fail(x->d, x->line, -EINVAL, "key '%s' outside any [section]", name);
    } else {
        rc = on_config_line(x, section, name, value);
    }
    x->rc = rc;
    return rc < 0 ? 0 : 1;
}

static unsigned popcount(unsigned v)
{
    unsigned n = 0;
    for (; v != 0; v &= v - 1u) {
        n++;
    }
    return n;
}

/* The one bit of mask set in given, as an index from first; -1 for none, -2 for several. */
static int one_of(unsigned given, unsigned first, size_t n)
{
    const unsigned mask = ((1u << n) - 1u) & ~((1u << first) - 1u);
    const unsigned g = given & mask;
    if (popcount(g) != 1u) {
        return g == 0 ? -1 : -2;
    }
    int i = 0;
    while ((g & (1u << i)) == 0) {
        i++;
    }
    return i - (int)first;
}

/* at, or when with its repeat and holdoff (run/condition.h); a when event's time is unknown. */
static int check_trigger(scn_event *e, scn_diag *d)
{
    const unsigned bits[] = {COND_GIVEN_AT, COND_GIVEN_WHEN, COND_GIVEN_REPEAT, COND_GIVEN_HOLDOFF};
    const unsigned keys[] = {EVENT_AT, EVENT_WHEN, EVENT_WHEN + 1u, EVENT_WHEN + 2u};
    unsigned given = 0;
    for (size_t k = 0; k < N_KEYS(keys); k++) {
        given |= (e->given & (1u << keys[k])) != 0 ? bits[k] : 0u;
    }
    char why[300];
    int line;
    const int rc = cond_trigger_check(&e->trig, given, &line, why, sizeof why);
    if (rc < 0) {
        return scn_fail(d, line > 0 ? line : e->line, rc, "[event.%s]: %s", e->name, why);
    }
    e->at_s = (given & COND_GIVEN_WHEN) != 0 ? (double)INFINITY : e->at_s;
    return 0;
}

/* The event's one action: e->action, e->value, the fault's keys (fault_spec.h). */
static int event_action(scn_event *e, scn_diag *d)
{
    const int a = one_of(e->given, EVENT_FIRST_ACTION, N_KEYS(event_keys));
    const unsigned faults = fs_kinds_given(&e->fault);
    if (a == -2 || (a >= 0 && faults > 0) || (a == -1 && faults == 0)) {
        return scn_fail(d, e->line, -EINVAL,
                        "[event.%s]: %s action (set, setpoint_rpm, silence, drop, corrupt or a fault: %s)", e->name,
                        a == -1 && faults == 0 ? "needs one" : "has more than one", fs_kind_list());
    }
    const bool ramp = (e->given & (1u << EVENT_RAMP)) != 0;
    char why[300];
    const bool timed = a == (int)(SCN_ACT_DROP - SCN_ACT_SET); /* drop = P with for = S */
    if (fs_check(&e->fault, ramp, timed, why, sizeof why) < 0) {
        return scn_fail(d, e->line, -EINVAL, "[event.%s]: %s", e->name, why);
    }
    e->action = a >= 0 ? (scn_action)(a + (int)SCN_ACT_SET) : SCN_ACT_FAULT;
    if (ramp && e->action != SCN_ACT_SET && e->action != SCN_ACT_FAULT) {
        return scn_fail(d, e->line, -EINVAL, "[event.%s]: ramp goes with set, derate and formation only", e->name);
    }
    const double values[] = {0.0, e->setpoint_rpm, e->silence_s, e->drop_p, (double)e->corrupt_n};
    e->value = a >= 0 && (size_t)a < sizeof values / sizeof values[0] ? values[a] : e->fault.arg;
    return 0;
}

static int check_event(scn_event *e, scn_diag *d)
{
    const int rc = event_action(e, d);
    return rc < 0 ? rc : check_trigger(e, d);
}

/* "A:B" into two numbers; false when it is not two finite numbers. */
static bool parse_pair(const char *text, double *a, double *b)
{
    char *end;
    *a = strtod(text, &end);
    if (end == text || *end != ':') {
        return false;
    }
    const char *rest = end + 1;
    *b = strtod(rest, &end);
    return end != rest && *end == '\0' && isfinite(*a) && isfinite(*b);
}

/* Which signals a criterion admits when one is given, and the one it reads when omitted. */
static int check_signal(scn_check *c, scn_diag *d)
{
    scn_signal only = SCN_SIG_COUNT;
    switch (c->crit) {
    case SCN_CRIT_SSI_MAX:
        if (c->have_signal && c->signal != SCN_SIG_SSI && c->signal != SCN_SIG_BIT_RPM) {
            return scn_fail(d, c->line, -EINVAL, "[check.%s]: ssi_max reads the SSI of bit_rpm: signal ssi or bit_rpm",
                            c->name);
        }
        c->signal = SCN_SIG_SSI;
        return 0;
    case SCN_CRIT_STUCK_TIME_MAX:
        only = SCN_SIG_STUCK;
        break;
    case SCN_CRIT_FAULTS:
        only = SCN_SIG_STATE;
        break;
    case SCN_CRIT_OVERRUNS_MAX:
        if (c->have_signal) {
            return scn_fail(d, c->line, -EINVAL, "[check.%s]: overruns_max takes no signal", c->name);
        }
        return 0;
    case SCN_CRIT_NONE:
    case SCN_CRIT_MAX:
    case SCN_CRIT_MIN:
    case SCN_CRIT_MEAN_MAX:
    case SCN_CRIT_MEAN_MIN:
    case SCN_CRIT_SETTLE:
        if (!c->have_signal) {
            return scn_fail(d, c->line, -EINVAL, "[check.%s]: %s needs signal = NAME", c->name,
                            scn_criterion_name(c->crit));
        }
        return 0;
    }
    if (c->have_signal && c->signal != only) {
        return scn_fail(d, c->line, -EINVAL, "[check.%s]: %s reads signal %s", c->name, scn_criterion_name(c->crit),
                        scn_signal_name(only));
    }
    c->signal = only;
    return 0;
}

static int check_check(scn_check *c, scn_diag *d)
{
    const int k = one_of(c->given, CHECK_FIRST_CRIT, N_KEYS(check_keys));
    if (k < 0) {
        return scn_fail(d, c->line, -EINVAL,
                        "[check.%s]: %s criterion (max, min, mean_max, mean_min, ssi_max, "
                        "stuck_time_max, settle, faults, overruns_max)",
                        c->name, k == -1 ? "needs one" : "has more than one");
    }
    c->crit = (scn_criterion)(k + (int)SCN_CRIT_MAX);
    c->have_signal = (c->given & (1u << CHECK_SIGNAL)) != 0;
    if ((c->given & (1u << CHECK_TOLERANCE)) == 0) {
        c->tolerance = DEFAULT_TOLERANCE;
    }
    const bool settle_max = (c->given & (1u << CHECK_SETTLE_MAX)) != 0;
    if (settle_max != (c->crit == SCN_CRIT_SETTLE)) {
        return scn_fail(d, c->line, -EINVAL, "[check.%s]: settle = TARGET:TOL and settle_max = S go together", c->name);
    }
    if (c->crit == SCN_CRIT_SETTLE && (!parse_pair(c->settle, &c->target, &c->tol) || !(c->tol > 0.0))) {
        return scn_fail(d, c->line, -EINVAL, "[check.%s]: settle = '%s': expected TARGET:TOL with TOL > 0", c->name,
                        c->settle);
    }
    if (c->window[0] != '\0' && (!parse_pair(c->window, &c->t0_s, &c->t1_s) || c->t0_s < 0.0 || c->t1_s <= c->t0_s)) {
        return scn_fail(d, c->line, -EINVAL, "[check.%s]: window = '%s': expected T0:T1 with 0 <= T0 < T1 (s)", c->name,
                        c->window);
    }
    const double limits[] = {c->max,        c->min, c->mean_max,    c->mean_min, c->ssi_max, c->stuck_time_max,
                             c->settle_max, 0.0,    c->overruns_max};
    c->limit = limits[k];
    return check_signal(c, d);
}

/* The event after = NAME measures from: its index (-1 for none), or a refusal. */
static int check_after(const scenario *s, scn_check *c, scn_diag *d)
{
    c->after_event = -1;
    if ((c->given & (1u << CHECK_AFTER)) == 0) {
        return (c->given & (1u << CHECK_NEVER_FIRED)) == 0
            ? 0
            : scn_fail(d, c->line, -EINVAL, "[check.%s]: never_fired goes with after = EVENT", c->name);
    }
    for (size_t i = 0; i < s->n_events; i++) {
        if (strcmp(s->events[i].name, c->after) == 0) {
            c->after_event = (int)i;
            return 0;
        }
    }
    return scn_fail(d, c->after_line, -EINVAL, "[check.%s]: after = %s: no [event.%s] in the scenario", c->name,
                    c->after, c->after);
}

static const char *base_name(const char *path, char *buf, size_t len)
{
    const char *slash = strrchr(path, '/');
    snprintf(buf, len, "%.*s", (int)(len - 1u), slash != NULL ? slash + 1 : path);
    char *dot = strrchr(buf, '.');
    if (dot != NULL && strcmp(dot, ".ini") == 0) {
        *dot = '\0';
    }
    return buf;
}

static int check_all(scenario *s, scn_diag *d)
{
    if (!s->have_duration) {
        return scn_fail(d, 0, -EINVAL, "[scenario] duration = S is required");
    }
    if (s->name[0] == '\0') {
        base_name(s->path, s->name, sizeof s->name);
    }
    for (size_t i = 0; i < s->n_events; i++) {
        const int rc = check_event(&s->events[i], d);
        if (rc < 0) {
            return rc;
        }
    }
    for (size_t i = 0; i < s->n_checks; i++) {
        int rc = check_check(&s->checks[i], d);
        rc = rc < 0 ? rc : check_after(s, &s->checks[i], d);
        if (rc < 0) {
            return rc;
        }
    }
    return 0;
}

/* The line of the first NUL byte in f (0: none; -1: f could not be set back), f left where it
 * was. fgets ends a line's text at a NUL, so the INI reader took such a line for one too long
 * ("line longer than 199 characters"). A stream that cannot seek (a pipe) is not looked at. */
static int nul_line(FILE *f)
{
    const long start = ftell(f);
    if (start < 0) {
        return 0;
    }
    int line = 1, c;
    while ((c = getc(f)) != EOF && c != '\0') {
        line += c == '\n';
    }
    clearerr(f);
    if (fseek(f, start, SEEK_SET) != 0) {
        return -1;
    }
    return c == '\0' ? line : 0;
}

int scn_load(scenario *s, const char *path, scn_diag *d)
{
    memset(s, 0, sizeof *s);
    memset(d, 0, sizeof *d);
    snprintf(s->path, sizeof s->path, "%s", path);
    snprintf(s->preset, sizeof s->preset, "field-wave");
    s->node_id = 1;
    snprintf(d->file, sizeof d->file, "%s", path);
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        return scn_fail(d, 0, -EIO, "cannot open: %s", strerror(errno));
    }
    const int nul = nul_line(f);
    if (nul != 0) {
        fclose(f);
        return nul < 0 ? scn_fail(d, 0, -EIO, "cannot read")
                       : scn_fail(d, nul, -EINVAL, "NUL byte in the line (a scenario is a text file)");
    }
    scn_reader x = {s, d, f, 0, 0, 0, 0, 0};
    const int line = ini_parse_stream(read_line, &x, on_key, &x);
    const int read_error = ferror(f);
    fclose(f);
    if (x.rc < 0) {
        return x.rc;
    }
    if (x.too_long) {
        return scn_fail(d, x.line, -EINVAL, "line longer than %d characters (the INI parser's limit)", x.max_line);
    }
    if (line < 0 || read_error) {
        return scn_fail(d, 0, -EIO, "cannot read");
    }
    if (line > 0) {
        return scn_fail(d, line, -EINVAL, "syntax error (expected [section] or key = value)");
    }
    return check_all(s, d);
}

const char *scn_diag_format(const scn_diag *d, char *buf, size_t len)
{
    if (d->line > 0) {
        snprintf(buf, len, "%s:%d: %s", d->file, d->line, d->msg);
    } else {
        snprintf(buf, len, "%s: %s", d->file, d->msg);
    }
    return buf;
}
