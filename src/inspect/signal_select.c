/*
 * signal_select.c - signals by name, and the closest names (see signal_select.h).
 */
#include "inspect/signal_select.h"

#include <ctype.h>
#include <errno.h>
#include <string.h>

#define NAME_MAX_LEN 128u /* longer names are compared by their first 128 characters */

int sigsel_resolve(const dbc_db *db, const char *spec, const dbc_message **msg, const dbc_signal **sig)
{
    if (db == NULL || spec == NULL || msg == NULL || sig == NULL) {
        return -EINVAL;
    }
    const char *dot = strchr(spec, '.');
    if (dot != NULL) {
        for (size_t i = 0; i < db->n_messages; i++) {
            const dbc_message *m = &db->messages[i];
            if (strlen(m->name) == (size_t)(dot - spec) && strncmp(m->name, spec, (size_t)(dot - spec)) == 0) {
                *msg = m;
                *sig = dbc_signal_by_name(m, dot + 1);
                return *sig != NULL ? 0 : -ENOENT;
            }
        }
        return -ENOENT;
    }
    int found = 0;
    for (size_t i = 0; i < db->n_messages; i++) {
        const dbc_signal *s = dbc_signal_by_name(&db->messages[i], spec);
        if (s != NULL && found++ == 0) {
            *msg = &db->messages[i];
            *sig = s;
        }
    }
    return found == 1 ? 0 : found == 0 ? -ENOENT : -ENOTUNIQ;
}

/* Levenshtein distance, case-insensitive, on the first NAME_MAX_LEN characters. */
static size_t distance(const char *a, const char *b)
{
    size_t row[NAME_MAX_LEN + 1];
    const size_t lb = strnlen(b, NAME_MAX_LEN);
    for (size_t j = 0; j <= lb; j++) {
        row[j] = j;
    }
    for (size_t i = 0; i < NAME_MAX_LEN && a[i] != '\0'; i++) {
        size_t diag = row[0];
        row[0] = i + 1u;
        for (size_t j = 1; j <= lb; j++) {
            const size_t up = row[j];
            const size_t cost = tolower((unsigned char)a[i]) == tolower((unsigned char)b[j - 1u]) ? 0u : 1u;
            size_t best = diag + cost;
            if (up + 1u < best) {
                best = up + 1u;
            }
            if (row[j - 1u] + 1u < best) {
                best = row[j - 1u] + 1u;
            }
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

size_t sigsel_closest(const dbc_db *db, const char *spec, const dbc_message **msgs, const dbc_signal **sigs, size_t max)
{
    size_t best_d[SIGSEL_MAX_CLOSEST];
    size_t n = 0;
    if (db == NULL || spec == NULL || msgs == NULL || sigs == NULL) {
        return 0;
    }
    if (max > SIGSEL_MAX_CLOSEST) {
        max = SIGSEL_MAX_CLOSEST;
    }
    const char *dot = strchr(spec, '.');
    const char *bare = dot != NULL ? dot + 1 : spec;
    for (size_t i = 0; max > 0 && i < db->n_messages; i++) {
        for (size_t k = 0; k < db->messages[i].n_signals; k++) {
            const size_t d = distance(bare, db->messages[i].signals[k].name);
            size_t at = n;
            while (at > 0 && best_d[at - 1u] > d) {
                at--;
            }
            if (at >= max) {
                continue;
            }
            const size_t last = n < max ? n : max - 1u;
            for (size_t j = last; j > at; j--) {
                best_d[j] = best_d[j - 1u];
                msgs[j] = msgs[j - 1u];
                sigs[j] = sigs[j - 1u];
            }
            best_d[at] = d;
            msgs[at] = &db->messages[i];
            sigs[at] = &db->messages[i].signals[k];
            n = n < max ? n + 1u : n;
        }
    }
    return n;
}
