/* stim.c - see stim.h. */
#include "sim/stim.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dbc/e2e.h"
#include "sim/iomap.h"

#define NAME_MAX_LEN 128u

/* kind, index and a formatted text into *d (when given); returns rc. */
static int refuse(stim_diag *d, int rc, stim_diag_kind kind, size_t index, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

static int refuse(stim_diag *d, int rc, stim_diag_kind kind, size_t index, const char *fmt, ...)
{
    if (d != NULL) {
        d->kind = kind;
        d->index = index;
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(d->text, sizeof d->text, fmt, ap);
        va_end(ap);
    }
    return rc;
}

bool stim_is_e2e_field(const dbc_message *msg, const dbc_signal *sig)
{
    if (msg == NULL || sig == NULL || !msg->e2e) {
        return false;
    }
    uint8_t probe[DBC_MAX_DLC] = {0};
    const uint64_t ones = sig->length >= 64u ? UINT64_MAX : (UINT64_C(1) << sig->length) - 1u;
    if (dbc_signal_encode_raw(sig, ones, probe, sizeof probe) < 0) {
        return false;
    }
    return probe[0] != 0 || (probe[1] & 0x0Fu) != 0;
}

/* A number with an optional unit, converted to the signal's unit, into *v. */
static int number_with_unit(const dbc_signal *sig, const char *text, double *v, stim_diag *d, size_t index)
{
    char *end = NULL;
    errno = 0;
    const double x = strtod(text, &end);
    if (end == text || errno == ERANGE || !isfinite(x)) {
        const char *names = sig->n_values > 0 ? " or a name of its value table" : "";
        return refuse(d, -EINVAL, STIM_DIAG_VALUE, index, "%s=%s: not a finite number%s", sig->name, text, names);
    }
    while (isspace((unsigned char)*end)) {
        end++;
    }
    if (*end == '\0') {
        *v = x;
        return 0;
    }
    const int rc = iomap_unit_convert(x, end, sig->unit, v);
    if (rc == -ENOENT) {
        return refuse(d, -EINVAL, STIM_DIAG_UNIT, index, "%s=%s: unit '%s' unknown (the signal is in '%s')", sig->name,
                      text, end, sig->unit);
    }
    if (rc < 0) {
        return refuse(d, -EINVAL, STIM_DIAG_UNIT, index, "%s=%s: '%s' does not convert to the signal's unit '%s'",
                      sig->name, text, end, sig->unit);
    }
    return 0;
}

/* The value text of sig as a physical value inside its range, into *v. */
static int parse_value(const dbc_signal *sig, const char *text, double *v, stim_diag *d, size_t index)
{
    int64_t raw;
    if (sig->value_type == DBC_VT_INT && dbc_value_of(sig, text, &raw) == 0) {
        *v = dbc_raw_to_physical(sig, (uint64_t)raw);
    } else {
        const int rc = number_with_unit(sig, text, v, d, index);
        if (rc < 0) {
            return rc;
        }
    }
    if (sig->has_range) {
        const double tol = 1e-9 * fmax(fabs(sig->min), fabs(sig->max)); /* a unit conversion's rounding */
        if (*v < sig->min - tol || *v > sig->max + tol) {
            return refuse(d, -ERANGE, STIM_DIAG_RANGE, index, "%s=%s: %.17g %s is out of range [%.17g, %.17g] %s",
                          sig->name, text, *v, sig->unit, sig->min, sig->max, sig->unit);
        }
        *v = fmin(fmax(*v, sig->min), sig->max);
    }
    uint8_t probe[DBC_MAX_DLC] = {0};
    if (dbc_signal_encode(sig, *v, probe, sizeof probe) != 0) {
        return refuse(d, -ERANGE, STIM_DIAG_RANGE, index, "%s=%s: does not fit the signal's %u bits", sig->name, text,
                      sig->length);
    }
    return 0;
}

/* One "SIGNAL=VALUE" into f's next slot. */
static int add_assignment(stim_frame *f, const char *text, stim_diag *d, size_t index)
{
    const char *eq = strchr(text, '=');
    char name[NAME_MAX_LEN];
    if (eq == NULL || eq == text || (size_t)(eq - text) >= sizeof name || eq[1] == '\0') {
        return refuse(d, -EINVAL, STIM_DIAG_SYNTAX, index, "'%s': expected SIGNAL=VALUE", text);
    }
    memcpy(name, text, (size_t)(eq - text));
    name[eq - text] = '\0';
    const dbc_signal *sig = dbc_signal_by_name(f->msg, name);
    if (sig == NULL) {
        return refuse(d, -ENOENT, STIM_DIAG_SIGNAL, index, "message %s has no signal '%s'", f->msg->name, name);
    }
    for (size_t i = 0; i < f->n; i++) {
        if (f->sig[i] == sig) {
            return refuse(d, -EINVAL, STIM_DIAG_TWICE, index, "%s given twice", name);
        }
    }
    if (stim_is_e2e_field(f->msg, sig)) {
        return refuse(d, -EINVAL, STIM_DIAG_E2E, index,
                      "%s is in the E2E CRC or counter of %s: filled when the frame is sent", name, f->msg->name);
    }
    const int rc = parse_value(sig, eq + 1, &f->value[f->n], d, index);
    if (rc < 0) {
        return rc;
    }
    f->sig[f->n++] = sig;
    return 0;
}

/* Every multiplexed signal named is selected by the switches' values in the frame. */
static int check_mux(const stim_frame *f, stim_diag *d)
{
    can_msg probe = {0};
    stim_encode(f, 0, &probe);
    for (size_t i = 0; i < f->n; i++) {
        if (f->sig[i]->mux == DBC_MUX_MULTIPLEXED && !dbc_signal_active(f->msg, f->sig[i], probe.data, probe.len)) {
            const char *sw = f->sig[i]->mux_parent != NULL ? f->sig[i]->mux_parent->name : "its switch";
            return refuse(d, -EINVAL, STIM_DIAG_MUX, i, "%s is not selected by %s as given (set %s)", f->sig[i]->name,
                          sw, sw);
        }
    }
    return 0;
}

int stim_prepare(stim_frame *f, const dbc_db *db, const char *message, const char *const *assign, size_t n,
                 stim_diag *d)
{
    if (f == NULL || db == NULL || message == NULL || (assign == NULL && n > 0)) {
        return refuse(d, -EINVAL, STIM_DIAG_SYNTAX, 0, "stim_prepare: NULL argument");
    }
    memset(f, 0, sizeof *f);
    f->msg = dbc_message_by_name(db, message);
    if (f->msg == NULL) {
        return refuse(d, -ENOENT, STIM_DIAG_MESSAGE, 0, "no message '%s' in the DBC", message);
    }
    if (f->msg->e2e && f->msg->dlc != 8u) {
        return refuse(d, -EINVAL, STIM_DIAG_E2E, 0, "%s is E2E-protected but has DLC %u (the profile needs 8)",
                      f->msg->name, f->msg->dlc);
    }
    if (n > STIM_MAX_VALUES) {
        return refuse(d, -EINVAL, STIM_DIAG_SYNTAX, STIM_MAX_VALUES, "more than %u values", STIM_MAX_VALUES);
    }
    for (size_t i = 0; i < n; i++) {
        const int rc = add_assignment(f, assign[i], d, i);
        if (rc < 0) {
            return rc;
        }
    }
    if (d != NULL) {
        *d = (stim_diag){STIM_DIAG_NONE, 0, ""};
    }
    return check_mux(f, d);
}

int stim_encode(const stim_frame *f, uint8_t counter, can_msg *out)
{
    if (f == NULL || out == NULL || f->msg == NULL) {
        return -EINVAL;
    }
    const dbc_message *m = f->msg;
    *out = (can_msg){.id = m->id, .len = (uint8_t)m->dlc};
    out->flags = (uint8_t)((m->extended ? CAN_MSG_EXT : 0u) | (m->dlc > 8u ? CAN_MSG_FD : 0u));
    memcpy(out->data, f->base, m->dlc);
    for (size_t i = 0; i < f->n; i++) {
        dbc_signal_encode(f->sig[i], f->value[i], out->data, m->dlc); /* checked by stim_prepare */
    }
    if (m->e2e) {
        e2e_set_counter(out->data, counter);
        e2e_protect((uint16_t)m->id, out->data);
    }
    return 0;
}
