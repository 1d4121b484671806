/*
 * dbc_pack.c - lookups, value tables and signal pack/unpack (see dbc.h). None of these
 * allocates or blocks: they run in the real-time loop.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "dbc/dbc_impl.h"

dbc_signal *dbc_find_sig(const dbc_message *m, const char *name, size_t len)
{
    for (size_t i = 0; i < m->n_signals; i++) {
        if (strlen(m->signals[i].name) == len && memcmp(m->signals[i].name, name, len) == 0) {
            return &m->signals[i];
        }
    }
    return NULL;
}

const dbc_message *dbc_message_by_name(const dbc_db *db, const char *name)
{
    if (db == NULL || name == NULL) {
        return NULL;
    }
    for (size_t i = 0; i < db->n_messages; i++) {
        if (strcmp(db->messages[i].name, name) == 0) {
            return &db->messages[i];
        }
    }
    return NULL;
}

const dbc_message *dbc_message_by_id(const dbc_db *db, uint32_t id, bool extended)
{
    if (db == NULL || db->id_slots == NULL) {
        return NULL;
    }
    uint32_t slot = db->id_slots[dbc_id_slot(db, id, extended)];
    return slot != 0 ? &db->messages[slot - 1u] : NULL;
}

const dbc_signal *dbc_signal_by_name(const dbc_message *msg, const char *name)
{
    if (msg == NULL || name == NULL) {
        return NULL;
    }
    return dbc_find_sig(msg, name, strlen(name));
}

long dbc_signal_index(const dbc_db *db, const dbc_signal *sig)
{
    if (db == NULL || sig == NULL) {
        return -EINVAL;
    }
    long base = 0;
    for (size_t i = 0; i < db->n_messages; i++) {
        const dbc_message *m = &db->messages[i];
        if (m->n_signals > 0 && sig >= m->signals && sig < m->signals + m->n_signals) {
            return base + (long)(sig - m->signals);
        }
        base += (long)m->n_signals;
    }
    return -ENOENT;
}

static int decimals_of(double x)
{
    double a = fabs(x);
    for (int d = 0; d < 15; d++) {
        double scaled = a * pow(10.0, d);
        if (fabs(scaled - round(scaled)) <= 1e-9 * (scaled > 1.0 ? scaled : 1.0)) {
            return d;
        }
    }
    return 15;
}

int dbc_signal_decimals(const dbc_signal *sig)
{
    if (sig == NULL) {
        return -EINVAL;
    }
    if (sig->value_type != DBC_VT_INT) {
        return -EDOM;
    }
    int a = decimals_of(sig->factor), b = decimals_of(sig->offset);
    return a > b ? a : b;
}

const char *dbc_value_name(const dbc_signal *sig, int64_t raw)
{
    if (sig == NULL) {
        return NULL;
    }
    for (size_t i = 0; i < sig->n_values; i++) {
        if (sig->values[i].value == raw) {
            return sig->values[i].name;
        }
    }
    return NULL;
}

int dbc_value_of(const dbc_signal *sig, const char *name, int64_t *raw)
{
    for (size_t i = 0; sig != NULL && i < sig->n_values; i++) {
        if (strcmp(sig->values[i].name, name) == 0) {
            *raw = sig->values[i].value;
            return 0;
        }
    }
    return -ENOENT;
}

/* --- pack / unpack ------------------------------------------------------- */

/* Data bit (8*byte + bit) that holds bit i (0 = LSB) of the signal's raw value. */
static unsigned data_bit(const dbc_signal *s, unsigned i)
{
    if (s->order == DBC_INTEL) {
        return s->layout_pos + i;
    }
    unsigned be = s->layout_pos + s->length - 1u - i; /* big-endian linear position */
    return 8u * (be / 8u) + 7u - be % 8u;
}

static bool fits(const dbc_signal *s, size_t len)
{
    return s->length >= 1u && s->length <= 64u && (size_t)(s->layout_pos + s->length - 1u) / 8u < len;
}

static uint64_t mask_of(unsigned length)
{
    return length >= 64u ? UINT64_MAX : (UINT64_C(1) << length) - 1u;
}

/* The 8 bytes from data[at], zeros beyond len. */
static uint64_t load_word(const uint8_t *data, size_t len, size_t at, bool big)
{
    if (len - at >= 8u) {
        return dbc_word(data + at, big);
    }
    uint8_t b[8] = {0};
    memcpy(b, data + at, len - at);
    return dbc_word(b, big);
}

/* The first n (<= 8) bytes of word w to p, in load_word's byte order. */
static void store_word(uint8_t *p, uint64_t w, size_t n, bool big)
{
    for (size_t i = 0; i < n; i++) {
        p[i] = (uint8_t)(big ? w >> (56u - 8u * i) : w >> (8u * i));
    }
}

int dbc_signal_decode_raw(const dbc_signal *sig, const uint8_t *data, size_t len, uint64_t *raw)
{
    if (sig == NULL || data == NULL || raw == NULL) {
        return -EINVAL;
    }
    if (!fits(sig, len)) {
        return -ERANGE;
    }
    const bool big = sig->order == DBC_MOTOROLA;
    if (len >= 8u && sig->layout_pos + sig->length <= 64u) {
        /* within the frame's first 8 bytes: one load of them, the same bits as the word from the
         * signal's first byte (load_word) shifted by that byte */
        const uint64_t w = dbc_word(data, big);
        *raw = (big ? w >> (64u - sig->layout_pos - sig->length) : w >> sig->layout_pos) & mask_of(sig->length);
        return 0;
    }
    const unsigned shift = sig->layout_pos % 8u;
    if (shift + sig->length <= 64u) { /* within one 8-byte word from the signal's first byte */
        const uint64_t w = load_word(data, len, sig->layout_pos / 8u, big);
        *raw = (big ? w >> (64u - shift - sig->length) : w >> shift) & mask_of(sig->length);
        return 0;
    }
    uint64_t r = 0;
    for (unsigned i = 0; i < sig->length; i++) {
        unsigned b = data_bit(sig, i);
        r |= (uint64_t)(((unsigned)data[b / 8u] >> (b % 8u)) & 1u) << i;
    }
    *raw = r;
    return 0;
}

int dbc_signal_encode_raw(const dbc_signal *sig, uint64_t raw, uint8_t *data, size_t len)
{
    if (sig == NULL || data == NULL) {
        return -EINVAL;
    }
    if (!fits(sig, len)) {
        return -ERANGE;
    }
    uint64_t mask = mask_of(sig->length);
    if ((raw & ~mask) != 0) {
        /* a signed signal may be given its value sign-extended */
        bool neg_ok = sig->is_signed && sig->value_type == DBC_VT_INT && (raw | (mask >> 1)) == UINT64_MAX;
        if (!neg_ok) {
            return -ERANGE;
        }
        raw &= mask;
    }
    const unsigned shift = sig->layout_pos % 8u;
    if (shift + sig->length <= 64u) { /* as the decoder reads it: one word from the first byte */
        const bool big = sig->order == DBC_MOTOROLA;
        const size_t at = sig->layout_pos / 8u;
        const unsigned pos = big ? 64u - shift - sig->length : shift;
        const uint64_t w = load_word(data, len, at, big);
        store_word(data + at, (w & ~(mask << pos)) | raw << pos, len - at < 8u ? len - at : 8u, big);
        return 0;
    }
    for (unsigned i = 0; i < sig->length; i++) {
        unsigned b = data_bit(sig, i);
        uint8_t bit = (uint8_t)(1u << (b % 8u));
        if ((raw >> i) & 1u) {
            data[b / 8u] = (uint8_t)(data[b / 8u] | bit);
        } else {
            data[b / 8u] = (uint8_t)(data[b / 8u] & (uint8_t)~bit);
        }
    }
    return 0;
}

int64_t dbc_raw_to_signed(const dbc_signal *sig, uint64_t raw)
{
    if (sig == NULL || !sig->is_signed || sig->length >= 64u) {
        return (int64_t)raw; /* 64-bit: the pattern is already two's complement */
    }
    uint64_t sign = UINT64_C(1) << (sig->length - 1u);
    raw &= mask_of(sig->length);
    if (raw & sign) {
        return -(int64_t)(((~raw) & mask_of(sig->length)) + 1u);
    }
    return (int64_t)raw;
}

double dbc_raw_to_physical(const dbc_signal *sig, uint64_t raw)
{
    if (sig == NULL) {
        return NAN;
    }
    switch (sig->value_type) {
    case DBC_VT_FLOAT32: {
        uint32_t u = (uint32_t)raw;
        float f;
        memcpy(&f, &u, sizeof f);
        return (double)f * sig->factor + sig->offset;
    }
    case DBC_VT_FLOAT64: {
        double d;
        memcpy(&d, &raw, sizeof d);
        return d * sig->factor + sig->offset;
    }
    case DBC_VT_INT:
        break;
    }
    double r = sig->is_signed ? (double)dbc_raw_to_signed(sig, raw) : (double)raw;
    return r * sig->factor + sig->offset;
}

int dbc_signal_decode(const dbc_signal *sig, const uint8_t *data, size_t len, double *physical)
{
    if (physical == NULL) {
        return -EINVAL;
    }
    uint64_t raw;
    int rc = dbc_signal_decode_raw(sig, data, len, &raw);
    if (rc == 0) {
        *physical = dbc_raw_to_physical(sig, raw);
    }
    return rc;
}

/* Clamp v into [lo, hi]; sets *sat when it had to. */
static double clampd(double v, double lo, double hi, bool *sat)
{
    if (v < lo) {
        *sat = true;
        return lo;
    }
    if (v > hi) {
        *sat = true;
        return hi;
    }
    return v;
}

int dbc_signal_encode(const dbc_signal *sig, double physical, uint8_t *data, size_t len)
{
    if (sig == NULL || data == NULL || isnan(physical)) {
        return -EINVAL;
    }
    if (!fits(sig, len)) {
        return -ERANGE;
    }
    bool sat = false;
    double v = physical;
    if (sig->has_range) {
        v = clampd(v, sig->min, sig->max, &sat);
    }
    double r = (v - sig->offset) / sig->factor;
    uint64_t raw;
    switch (sig->value_type) {
    case DBC_VT_FLOAT32: {
        float f = (float)clampd(r, -(double)FLT_MAX, (double)FLT_MAX, &sat);
        uint32_t u;
        memcpy(&u, &f, sizeof u);
        raw = u;
        break;
    }
    case DBC_VT_FLOAT64: {
        r = clampd(r, -DBL_MAX, DBL_MAX, &sat);
        memcpy(&raw, &r, sizeof raw);
        break;
    }
    case DBC_VT_INT:
    default: {
        r = round(r);
        if (sig->is_signed) {
            double lim = ldexp(1.0, (int)sig->length - 1); /* 2^(n-1), exact */
            if (r >= lim) {
                sat = true;
                raw = mask_of(sig->length) >> 1;
            } else if (r < -lim) {
                sat = true;
                raw = (mask_of(sig->length) >> 1) + 1u; /* the most negative value's pattern */
            } else {
                raw = (uint64_t)(int64_t)r & mask_of(sig->length);
            }
        } else {
            double lim = ldexp(1.0, (int)sig->length); /* 2^n, exact */
            if (r >= lim) {
                sat = true;
                raw = mask_of(sig->length);
            } else if (r < 0.0) {
                sat = true;
                raw = 0;
            } else {
                raw = (uint64_t)r;
            }
        }
        break;
    }
    }
    int rc = dbc_signal_encode_raw(sig, raw, data, len);
    if (rc != 0) {
        return rc;
    }
    return sat ? DBC_SATURATED : 0;
}

/* Whether the switch value sw selects s: its SG_MUL_VAL_ ranges, else its mN value. */
static bool selected(const dbc_signal *s, uint64_t sw)
{
    if (s->n_mux_ranges == 0) {
        return sw == s->mux_value;
    }
    for (size_t i = 0; i < s->n_mux_ranges; i++) {
        if (sw >= s->mux_ranges[i].lo && sw <= s->mux_ranges[i].hi) {
            return true;
        }
    }
    return false;
}

bool dbc_signal_active(const dbc_message *msg, const dbc_signal *sig, const uint8_t *data, size_t len)
{
    if (msg == NULL || sig == NULL) {
        return false;
    }
    /* up the chain of nested switches; the loader refuses loops, the bound is a guard */
    for (size_t depth = 0; depth <= msg->n_signals; depth++) {
        if (sig->mux != DBC_MUX_MULTIPLEXED) {
            return true;
        }
        const dbc_signal *sw = sig->mux_parent != NULL ? sig->mux_parent : msg->mux_switch;
        uint64_t raw;
        if (sw == NULL || dbc_signal_decode_raw(sw, data, len, &raw) != 0 || !selected(sig, raw)) {
            return false;
        }
        sig = sw;
    }
    return false;
}
