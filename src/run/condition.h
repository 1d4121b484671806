/*
 * condition.h - a condition on a signal of the run, evaluated once per loop period (prefix
 * cond_): the trigger of a scenario's `when` event (run/trigger.h, docs/testing.md).
 *
 *     SIGNAL OP VALUE[UNIT] [for DURATION[UNIT]]        e.g. BIT_STATE.BIT_Speed < 1rpm for 2s
 *
 * SIGNAL is MESSAGE.SIGNAL of the DBC catalog, whose value is the one last decoded from a frame
 * of that message on the bus (either direction: cond_frame), or the name of a column of the
 * caller's (cond_columns: the plant outputs as the trace's columns name them, their values
 * handed to cond_step). OP is one of < <= > >= == !=. VALUE is a number with an optional unit
 * (iomap_unit_convert's table: rpm, rad/s, N, kN, N.m, kN.m, s, ms, ...; blanks allowed between),
 * converted to the signal's own unit at cond_bind; without one it is in the signal's unit; or,
 * for a DBC signal with a value table (VAL_), one of its names (TD_FB.TD_FbStatus == LIMITED:
 * the name's raw value, scaled as the signal is). `for`
 * is how long the condition must hold, in s (default) or ms.
 *
 * At a period the condition is true when the signal's value compares true; a DBC signal no frame
 * has carried yet, and a NaN, compare false. It fires at the period where it has been true at
 * every period since t0 and now - t0 >= the hold (no hold: the first true period). Once, or
 * with repeat again after it re-arms, holdoff after the firing: the hold is counted from the
 * re-arming at the earliest, so a condition that stays true fires every holdoff + hold.
 *
 * Set-up: cond_parse (text only), cond_bind (names and units). In the real-time step
 * cond_frame and cond_step allocate nothing and take constant time; all state is in cond.
 *
 * Errors (negative, why filled with one line naming the part of the text): -EINVAL syntax, an
 * operator, number or unit that is not one, a unit that does not convert to the signal's, a
 * value name the signal's table does not have (the names listed) or on a column;
 * -ENOENT a signal that is neither a column nor in the DBC.
 */
#ifndef DRILLHIL_RUN_CONDITION_H
#define DRILLHIL_RUN_CONDITION_H

#include <stdbool.h>
#include <stddef.h>

#include "canbus/can_msg.h"
#include "dbc/dbc.h"

#define COND_NAME_MAX 64u
#define COND_UNIT_MAX 16u
#define COND_TEXT_MAX 256u

typedef enum { COND_LT = 0, COND_LE, COND_GT, COND_GE, COND_EQ, COND_NE } cond_op;

/* A condition as written. */
typedef struct {
    char signal[COND_NAME_MAX];
    cond_op op;
    double value;
    char unit[COND_UNIT_MAX]; /* "" = the signal's own */
    char name[COND_NAME_MAX]; /* a value name of the signal's VAL_ table instead of a number; "" = none */
    double hold_s;            /* `for`: 0 = none */
} cond_expr;

/* The caller's columns: cond_step's values[] holds one per name, in this order. */
typedef struct {
    const char *const *names;
    const char *const *units; /* "" = none */
    size_t n;
} cond_columns;

typedef struct {
    const dbc_message *msg; /* NULL: a column */
    const dbc_signal *sig;
    size_t column;
    cond_op op;
    double threshold; /* in the signal's unit */
    double hold_s, holdoff_s;
    bool repeat;
    /* state */
    bool seen; /* a DBC signal: a frame carried it */
    double value;
    bool holding;   /* true at every period since since_s */
    double since_s; /* the first period of the current true stretch */
    double armed_s; /* no firing before (a repeat's holdoff) */
    bool done;      /* fired, and not to repeat */
} cond;

/* An event's trigger as its keys write it: `at = S` (the caller's) or `when = CONDITION`, with
 * `repeat = yes` and `holdoff = S` (a when only, together). */
typedef struct {
    char when[COND_TEXT_MAX]; /* "" = none */
    int when_line;
    int repeat; /* 0 no, 1 yes */
    double holdoff_s;
    cond_expr expr; /* when: parsed by cond_trigger_check */
} cond_trigger;

/* The trigger keys given (cond_trigger_check's given). */
#define COND_GIVEN_AT 1u
#define COND_GIVEN_WHEN 2u
#define COND_GIVEN_REPEAT 4u
#define COND_GIVEN_HOLDOFF 8u

/**
 * Checks the trigger keys given together (exactly one of at and when; repeat and holdoff > 0
 * with when only, both or neither) and parses when into t->expr. 0, or -EINVAL with why and
 * *line (when's line for a condition that does not parse, else 0: the section's).
 */
int cond_trigger_check(cond_trigger *t, unsigned given, int *line, char *why, size_t len);

/** "<", "<=", ">", ">=", "==", "!="; "?" out of range. */
const char *cond_op_name(cond_op op);

/** Parses text into e (see above). 0 or -EINVAL with why. */
int cond_parse(cond_expr *e, const char *text, char *why, size_t len);

/**
 * Binds e to a column of cols (a name without '.') or a signal of db (MESSAGE.SIGNAL), the value
 * converted to its unit, into c (state reset). repeat/holdoff_s [s]: see above. 0, -ENOENT or
 * -EINVAL with why.
 */
int cond_bind(cond *c, const cond_expr *e, const cond_columns *cols, const dbc_db *db, bool repeat, double holdoff_s,
              char *why, size_t len);

/** A frame on the bus: the signal's value when f carries it. */
void cond_frame(cond *c, const can_msg *f);

/** The period at simulated time t_s with the columns' values: true when c fires now. */
bool cond_step(cond *c, double t_s, const double *values);

#endif
