/* scenario_resolve.c - scn_resolve (run/scenario.h): a loaded scenario against the configuration
 * it runs with (its configuration lines, set events' keys and values, fault kinds and times). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "run/scenario.h"
#include "run/scenario_impl.h"

static bool section_known(const config *cfg, const char *key)
{
    const size_t len = strcspn(key, ".") + 1u;
    for (size_t i = 0; i < config_key_count(cfg); i++) {
        if (strncmp(config_key_at(cfg, i)->name, key, len) == 0) {
            return true;
        }
    }
    return false;
}

static int apply_lines(const scenario *s, config *cfg, scn_diag *d)
{
    for (size_t i = 0; i < s->n_lines; i++) {
        const scn_line *l = &s->lines[i];
        if (!section_known(cfg, l->key)) {
            return scn_fail(d, l->line, -EINVAL,
                            "unknown section [%.*s] (scenario, event.NAME, check.NAME or a "
                            "configuration section: drillhil config)",
                            (int)strcspn(l->key, "."), l->key);
        }
        char origin[CONFIG_ORIGIN_MAX], msg[400];
        const int n = snprintf(origin, sizeof origin, "%s:%d", s->path, l->line);
        const int rc = config_set(cfg, l->key, l->value, origin, msg, sizeof msg);
        if (rc < 0) {
            const size_t skip = n > 0 && (size_t)n + 2u <= strlen(msg) ? (size_t)n + 2u : 0u;
            return scn_fail(d, l->line, rc, "%s", msg + skip);
        }
    }
    return 0;
}

/* The plant parameter whose configuration key is the klen characters of key, or PLANT_PARAM_NONE. */
static plant_param plant_param_named(const char *key, size_t klen)
{
    for (int p = 1; p < PLANT_PARAM_COUNT; p++) {
        const char *name = plant_param_key((plant_param)p);
        if (strlen(name) == klen && strncmp(name, key, klen) == 0) {
            return (plant_param)p;
        }
    }
    return PLANT_PARAM_NONE;
}

/* "bit.wob, bit.friction_scale" and the run-time parameters of model m. */
static void runtime_keys(plant_model m, char *buf, size_t len)
{
    int used = snprintf(buf, len, "%s, %s", scn_quantity_key(SCN_QTY_WOB), scn_quantity_key(SCN_QTY_FRICTION_SCALE));
    for (int p = 1; p < PLANT_PARAM_COUNT && used > 0 && (size_t)used < len; p++) {
        if (plant_param_runtime(m, (plant_param)p)) {
            used += snprintf(buf + used, len - (size_t)used, ", %s", plant_param_key((plant_param)p));
        }
    }
}

/* What the klen characters of e->set name: an input (qty) or a run-time plant parameter. */
static int set_target(scn_event *e, size_t klen, const sim_config *sc, scn_diag *d)
{
    for (size_t q = 0; q < SCN_QTY_PLANT; q++) {
        const char *key = scn_quantity_key((scn_quantity)q);
        if (klen == strlen(key) && strncmp(e->set, key, klen) == 0) {
            e->qty = (scn_quantity)q;
            return 0;
        }
    }
    e->qty = SCN_QTY_PLANT;
    e->param = klen > 0 ? plant_param_named(e->set, klen) : PLANT_PARAM_NONE;
    if (e->param != PLANT_PARAM_NONE && plant_param_runtime(sc->plant.model, e->param)) {
        return 0;
    }
    char keys[300];
    runtime_keys(sc->plant.model, keys, sizeof keys);
    return scn_fail(d, e->set_line, -EINVAL,
                    "set = '%s': expected section.key=value with a key that can change during a run of the %s "
                    "model: %s",
                    e->set, plant_model_name(sc->plant.model), keys);
}

const char *scn_event_key(const scn_event *e)
{
    return e->qty == SCN_QTY_PLANT ? plant_param_key(e->param) : scn_quantity_key(e->qty);
}

/* A set event's key (one that can change during a run) and its value through the key's own parser. */
static int resolve_set(scn_event *e, const config *cfg, const sim_config *sc, scn_diag *d)
{
    const char *eq = strchr(e->set, '=');
    int rc = set_target(e, eq != NULL ? (size_t)(eq - e->set) : 0u, sc, d);
    if (rc < 0) {
        return rc;
    }
    const config_key *k = config_find(cfg, scn_event_key(e));
    sim_config scratch = *sc;
    char why[200];
    rc = k != NULL ? config_parse(k, &scratch, eq + 1, why, sizeof why) : -ENOENT;
    if (rc < 0) {
        return scn_fail(d, e->set_line, rc, "set = %s: %s", e->set, k != NULL ? why : "no such key");
    }
    memcpy(&e->value, (const char *)&scratch + k->offset, sizeof e->value); /* a double key */
    return 0;
}

/* The plant's own rules on its parameters as the set events leave them, taken in the order of
 * their times (a ramp passes between two valid values only: the rules are bounds). */
static int check_plant_sets(const scenario *s, const config *cfg, const sim_config *sc, scn_diag *d)
{
    size_t order[SCN_MAX_EVENTS], n = 0;
    for (size_t i = 0; i < s->n_events; i++) {
        if (s->events[i].action == SCN_ACT_SET && s->events[i].qty == SCN_QTY_PLANT) {
            size_t j = n++;
            for (; j > 0 && s->events[order[j - 1]].at_s > s->events[i].at_s; j--) {
                order[j] = order[j - 1];
            }
            order[j] = i;
        }
    }
    sim_config q = *sc;
    for (size_t i = 0; i < n; i++) {
        const scn_event *e = &s->events[order[i]];
        memcpy((char *)&q + config_find(cfg, scn_event_key(e))->offset, &e->value, sizeof e->value);
        plant_diag pd;
        if (plant_validate(&q.plant, q.dt_s, &pd) < 0) {
            char why[256];
            plant_diag_format(&pd, why, sizeof why);
            return isfinite(e->at_s)
                ? scn_fail(d, e->set_line, -EINVAL, "set = %s (at %g s): %s", e->set, e->at_s, why)
                : scn_fail(d, e->set_line, -EINVAL, "set = %s (when: after the at events): %s", e->set, why);
        }
    }
    return 0;
}

/* A fault the configured model and the scenario's bus can do (fault_spec.h: twist_off, pack_off,
 * the drive's faults, the CANopen ones). */
static int resolve_fault(const scn_event *e, const sim_config *sc, bool canopen, scn_diag *d)
{
    char why[300];
    const int rc = fs_resolve(&e->fault, sc->plant.model, canopen, why, sizeof why);
    return rc < 0 ? scn_fail(d, e->line, rc, "[event.%s]: %s", e->name, why) : 0;
}

int scn_resolve(scenario *s, config *cfg, sim_config *sc, scn_diag *d)
{
    memset(d, 0, sizeof *d);
    snprintf(d->file, sizeof d->file, "%s", s->path);
    int rc = apply_lines(s, cfg, d);
    if (rc < 0) {
        return rc;
    }
    char msg[400];
    /* the well's text ([well], [string], [section.NAME]) into the plant, as every other source */
    if ((rc = sim_config_resolve(cfg, sc, msg, sizeof msg)) < 0 ||
        (rc = sim_config_check(cfg, sc, msg, sizeof msg)) < 0) {
        return scn_fail(d, 0, rc, "%s", msg);
    }
    const double end = s->duration_s;
    for (size_t i = 0; i < s->n_events; i++) {
        scn_event *e = &s->events[i];
        if (isfinite(e->at_s) && e->at_s > end + EPS_S) {
            return scn_fail(d, e->line, -EINVAL, "[event.%s]: at = %g s is after the end of the run (duration %g s)",
                            e->name, e->at_s, end);
        }
        if (e->action == SCN_ACT_SET && (rc = resolve_set(e, cfg, sc, d)) < 0) {
            return rc;
        }
        if (e->action == SCN_ACT_FAULT && (rc = resolve_fault(e, sc, s->protocol == SCN_PROTOCOL_CIA402, d)) < 0) {
            return rc;
        }
    }
    if ((rc = check_plant_sets(s, cfg, sc, d)) < 0) {
        return rc;
    }
    for (size_t i = 0; i < s->n_checks; i++) {
        scn_check *c = &s->checks[i];
        if (c->window[0] == '\0') {
            c->t0_s = 0.0;
            c->t1_s = end;
        } else if (c->after_event < 0 && c->t1_s > end + EPS_S) {
            return scn_fail(d, c->line, -EINVAL, "[check.%s]: window %s ends after the run (duration %g s)", c->name,
                            c->window, end);
        }
    }
    if (s->n_checks == 0) {
        return scn_fail(d, 0, -EINVAL,
                        "no [check.NAME] section: a scenario without a check would pass whatever happens");
    }
    return 0;
}
