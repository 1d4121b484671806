/*
 * scenario_impl.h - what scenario.c (the reader) and scenario_resolve.c (scn_resolve) share;
 * not for other modules.
 */
#ifndef DRILLHIL_RUN_SCENARIO_IMPL_H
#define DRILLHIL_RUN_SCENARIO_IMPL_H

#include "run/scenario.h"

#define EPS_S 1e-9 /* times are compared on the period grid: a tolerance for rounding only */

/** Fills d (line, the message) and returns rc. */
int scn_fail(scn_diag *d, int line, int rc, const char *fmt, ...) __attribute__((format(printf, 4, 5)));

#endif
