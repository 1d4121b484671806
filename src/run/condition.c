/* condition.c - see condition.h. */
#include "run/condition.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "sim/iomap.h"

#define EPS_S 1e-9 /* times on the period grid: a tolerance for rounding only */
#define N_OPS 6u

static const char *const op_names[N_OPS] = {"<", "<=", ">", ">=", "==", "!="};

static const char *const syntax_hint =
    "expected SIGNAL OP VALUE [for DURATION], e.g. BIT_STATE.BIT_Speed < 1rpm for 2s";

static int bad(char *why, size_t len, int rc, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static int bad(char *why, size_t len, int rc, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, len, fmt, ap);
    va_end(ap);
    return rc;
}

const char *cond_op_name(cond_op op)
{
    return (unsigned)op < N_OPS ? op_names[op] : "?";
}

static const char *skip_blank(const char *p)
{
    return p + strspn(p, " \t");
}

/* The longest operator at p; -1 for none. */
static int match_op(const char *p)
{
    int best = -1;
    for (int k = 0; k < (int)N_OPS; k++) {
        const size_t n = strlen(op_names[k]);
        if (strncmp(p, op_names[k], n) == 0 && (best < 0 || n > strlen(op_names[best]))) {
            best = k;
        }
    }
    return best;
}

/* Whether the word at p is `for` (a blank or the end after it). */
static bool is_for(const char *p)
{
    return strncmp(p, "for", 3) == 0 && (p[3] == '\0' || p[3] == ' ' || p[3] == '\t');
}

/* A finite number and an optional unit word (not `for`) at *p, *p moved past them. */
static int number_unit(const char **p, double *v, char unit[COND_UNIT_MAX], const char *what, char *why, size_t len)
{
    char *end;
    *v = strtod(*p, &end);
    if (end == *p || !isfinite(*v)) {
        return bad(why, len, -EINVAL, "'%s': %s is not a finite number (%s)", *p, what, syntax_hint);
    }
    const char *u = skip_blank(end);
    const size_t n = is_for(u) ? 0u : strcspn(u, " \t");
    if (n >= COND_UNIT_MAX) {
        return bad(why, len, -EINVAL, "'%.*s': not a unit", (int)n, u);
    }
    memcpy(unit, u, n);
    unit[n] = '\0';
    *p = n > 0 ? u + n : end;
    return 0;
}

/* A value name (a letter or '_', then letters, digits, '_') at *p into name, *p moved past it;
 * false (nothing taken) for anything else, a number included. */
static bool value_name(const char **p, char name[COND_NAME_MAX])
{
    const char *q = *p;
    if (!(isalpha((unsigned char)*q) || *q == '_')) {
        return false;
    }
    size_t n = 0;
    while (isalnum((unsigned char)q[n]) || q[n] == '_') {
        n++;
    }
    if (n >= COND_NAME_MAX || (strncasecmp(q, "inf", 3) == 0 && n == 3) || (strncasecmp(q, "nan", 3) == 0 && n == 3)) {
        return false; /* inf, nan: the number parser refuses them with its message */
    }
    memcpy(name, q, n);
    name[n] = '\0';
    *p = q + n;
    return true;
}

/* `for DURATION` at *p (already past `for`), in s. */
static int hold_time(const char **p, double *hold_s, char *why, size_t len)
{
    char unit[COND_UNIT_MAX] = "";
    double h;
    const char *at = *p;
    int rc = number_unit(p, &h, unit, "the hold", why, len);
    if (rc < 0) {
        return rc;
    }
    if (iomap_unit_convert(h, unit[0] != '\0' ? unit : "s", "s", hold_s) < 0 || *hold_s < 0.0) {
        return bad(why, len, -EINVAL, "for '%s': the hold is a time >= 0 in s (default) or ms", at);
    }
    return 0;
}

int cond_parse(cond_expr *e, const char *text, char *why, size_t len)
{
    memset(e, 0, sizeof *e);
    const char *p = skip_blank(text);
    const size_t n = strcspn(p, " \t<>=!");
    if (n == 0) {
        return bad(why, len, -EINVAL, "'%s': %s", text, syntax_hint);
    }
    if (n >= COND_NAME_MAX) {
        return bad(why, len, -EINVAL, "'%.*s': a signal name of more than %u characters", (int)n, p,
                   COND_NAME_MAX - 1u);
    }
    memcpy(e->signal, p, n);
    p = skip_blank(p + n);
    const int op = match_op(p);
    if (op < 0) {
        return bad(why, len, -EINVAL, "'%s': expected an operator (< <= > >= == !=) after %s", p, e->signal);
    }
    e->op = (cond_op)op;
    p = skip_blank(p + strlen(op_names[op]));
    int rc = value_name(&p, e->name) ? 0 : number_unit(&p, &e->value, e->unit, "the value", why, len);
    p = skip_blank(p);
    if (rc == 0 && is_for(p)) {
        p = skip_blank(p + 3);
        rc = hold_time(&p, &e->hold_s, why, len);
        p = skip_blank(p);
    }
    if (rc == 0 && *p != '\0') {
        rc = bad(why, len, -EINVAL, "'%s': unexpected after the condition (%s)", p, syntax_hint);
    }
    return rc;
}

int cond_trigger_check(cond_trigger *t, unsigned given, int *line, char *why, size_t len)
{
    const bool when = (given & COND_GIVEN_WHEN) != 0;
    *line = 0;
    if (when == ((given & COND_GIVEN_AT) != 0)) {
        return bad(why, len, -EINVAL, "%s",
                   when ? "at and when both given: one trigger (at = S or when = CONDITION)"
                        : "needs at = S or when = CONDITION");
    }
    if (!when && (given & (COND_GIVEN_REPEAT | COND_GIVEN_HOLDOFF)) != 0) {
        return bad(why, len, -EINVAL, "repeat and holdoff go with when only");
    }
    if ((t->repeat == 1) != ((given & COND_GIVEN_HOLDOFF) != 0)) {
        return bad(why, len, -EINVAL, "repeat = yes and holdoff = S go together");
    }
    if (!when) {
        return 0;
    }
    char msg[200];
    const int rc = cond_parse(&t->expr, t->when, msg, sizeof msg);
    if (rc < 0) {
        *line = t->when_line;
        return bad(why, len, rc, "when = %s: %s", t->when, msg);
    }
    return 0;
}

/* The signal e names: a column (its unit into *unit) or a DBC signal (c->msg, c->sig). */
static int bind_signal(cond *c, const cond_expr *e, const cond_columns *cols, const dbc_db *db, const char **unit,
                       char *why, size_t len)
{
    const char *dot = strchr(e->signal, '.');
    if (dot == NULL) {
        for (size_t i = 0; i < cols->n; i++) {
            if (strcmp(cols->names[i], e->signal) == 0) {
                c->column = i;
                *unit = cols->units[i];
                return 0;
            }
        }
        char list[256] = "";
        for (size_t i = 0, used = 0; i < cols->n && used < sizeof list; i++) {
            const int w = snprintf(list + used, sizeof list - used, "%s%s", i > 0 ? ", " : "", cols->names[i]);
            used += w > 0 ? (size_t)w : 0u;
        }
        return bad(why, len, -ENOENT, "unknown signal '%s' (a column: %s; or MESSAGE.SIGNAL of the DBC)", e->signal,
                   list);
    }
    char name[COND_NAME_MAX];
    snprintf(name, sizeof name, "%.*s", (int)(dot - e->signal), e->signal);
    c->msg = dbc_message_by_name(db, name);
    if (c->msg == NULL) {
        return bad(why, len, -ENOENT, "%s: no message '%s' in the DBC", e->signal, name);
    }
    c->sig = dbc_signal_by_name(c->msg, dot + 1);
    if (c->sig == NULL) {
        return bad(why, len, -ENOENT, "%s: message %s has no signal '%s'", e->signal, name, dot + 1);
    }
    *unit = c->sig->unit;
    return 0;
}

/* The threshold of a value name: its raw value in the signal's table, scaled. */
static int bind_name(cond *c, const cond_expr *e, char *why, size_t len)
{
    if (c->sig == NULL) {
        return bad(why, len, -EINVAL, "%s: '%s' is not a number (a value name needs a DBC signal with a value table)",
                   e->signal, e->name);
    }
    int64_t raw;
    if (dbc_value_of(c->sig, e->name, &raw) == 0) {
        c->threshold = (double)raw * c->sig->factor + c->sig->offset;
        return 0;
    }
    char names[200] = "";
    size_t used = 0;
    for (size_t i = 0; i < c->sig->n_values && used < sizeof names; i++) {
        const int w = snprintf(names + used, sizeof names - used, "%s%s", i > 0 ? " " : "", c->sig->values[i].name);
        used += w > 0 ? (size_t)w : 0u;
    }
    return bad(why, len, -EINVAL, "%s: no value named '%s' (%s)", e->signal, e->name,
               c->sig->n_values > 0 ? names : "the signal has no value table");
}

int cond_bind(cond *c, const cond_expr *e, const cond_columns *cols, const dbc_db *db, bool repeat, double holdoff_s,
              char *why, size_t len)
{
    *c = (cond){.op = e->op, .hold_s = e->hold_s, .holdoff_s = holdoff_s, .repeat = repeat, .armed_s = -INFINITY};
    const char *unit = "";
    int rc = bind_signal(c, e, cols, db, &unit, why, len);
    if (rc == 0 && e->name[0] != '\0') {
        return bind_name(c, e, why, len);
    }
    if (rc < 0 || e->unit[0] == '\0') {
        c->threshold = e->value;
        return rc;
    }
    double probe;
    if (iomap_unit_convert(1.0, e->unit, "s", &probe) == -ENOENT) {
        return bad(why, len, -EINVAL, "%s: unit '%s' unknown (rpm, rad/s, N, kN, N.m, kN.m, s, ms, ...)", e->signal,
                   e->unit);
    }
    rc = iomap_unit_convert(e->value, e->unit, unit, &c->threshold);
    if (rc < 0) {
        return bad(why, len, -EINVAL, "%s: '%s' does not convert to the signal's unit '%s'", e->signal, e->unit,
                   unit[0] != '\0' ? unit : "(none: a plain number)");
    }
    return 0;
}

void cond_frame(cond *c, const can_msg *f)
{
    const bool ext = (f->flags & CAN_MSG_EXT) != 0;
    if (c->msg == NULL || f->id != c->msg->id || ext != c->msg->extended ||
        (f->flags & (CAN_MSG_ERR | CAN_MSG_RTR)) != 0 || !dbc_signal_active(c->msg, c->sig, f->data, f->len)) {
        return;
    }
    double v;
    if (dbc_signal_decode(c->sig, f->data, f->len, &v) == 0) {
        c->value = v;
        c->seen = true;
    }
}

static bool compare(double v, cond_op op, double x)
{
    switch (op) {
    case COND_LT:
        return v < x;
    case COND_LE:
        return v <= x;
    case COND_GT:
        return v > x;
    case COND_GE:
        return v >= x;
    case COND_EQ:
        return v <= x && v >= x;
    case COND_NE:
        return v < x || v > x; /* a NaN is not unequal either */
    }
    return false;
}

bool cond_step(cond *c, double t_s, const double *values)
{
    const bool known = c->msg == NULL || c->seen;
    const double v = c->msg == NULL ? values[c->column] : c->value;
    if (c->done || !known || !compare(v, c->op, c->threshold)) {
        c->holding = false;
        return false;
    }
    if (!c->holding) {
        c->holding = true;
        c->since_s = t_s;
    }
    const double start = fmax(c->since_s, c->armed_s);
    if (t_s < c->armed_s - EPS_S || t_s - start < c->hold_s - EPS_S) {
        return false;
    }
    c->done = !c->repeat;
    c->armed_s = t_s + c->holdoff_s;
    return true;
}
