/* dh_plant.c - the plant of the public API (see drillhil.h): configured by the configuration
 * engine of the programs (config/preset.h, config/hil.h), stepped as `drillhil batch` steps it. */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/dh_impl.h"
#include "config/config.h"
#include "config/hil.h"
#include "config/preset.h"
#include "plant/plant.h"
#include "run/batch.h"
#include "run/control.h"
#include "sim/drive.h"
#include "sim/iomap.h"
#include "sim/stuck.h"

struct dh_plant {
    sim_config sc;      /* the values in force: dh_plant_set keeps them up to date */
    sim_config scratch; /* where dh_plant_set's values are parsed */
    hil_config hc;
    config cfg; /* the key tables, writing into sc and hc */
    plant *plant;
    drive drive; /* drive.source as configured: dh_plant_step_drive */
    drive speed; /* the configured speed loop: dh_plant_step_speed */
    bool speed_ok;
    plant_input u;
};

/* The key of a "section.key=value" argument into key. */
static const char *set_key(const char *arg, char *key, size_t len)
{
    const char *eq = strchr(arg, '=');
    const size_t n = eq != NULL ? (size_t)(eq - arg) : strlen(arg);
    snprintf(key, len, "%.*s", (int)(n < len ? n : len - 1u), arg);
    return key;
}

/* The preset, the sets in order, the cross-field checks: cli_load_config's order. */
static int configure(dh_plant *p, const char *preset, const char *const *sets, size_t n_sets, dh_diag *diag)
{
    char msg[512];
    if (preset_apply(preset, &p->sc) < 0) {
        return dhi_fail(diag, -ENOENT, "preset", "--preset %s: unknown preset (see drillhil presets)", preset);
    }
    hil_config_default(&p->hc);
    config_init(&p->cfg);
    if (sim_config_register(&p->cfg, &p->sc) < 0 || hil_config_register(&p->cfg, &p->hc) < 0) {
        return dhi_fail(diag, -ENOSPC, "", "too many configuration keys");
    }
    for (size_t i = 0; i < n_sets; i++) {
        char key[96];
        const int rc = sets[i] != NULL ? config_set_arg(&p->cfg, sets[i], msg, sizeof msg) : -EINVAL;
        if (rc < 0) {
            return dhi_fail(diag, rc, sets[i] != NULL ? set_key(sets[i], key, sizeof key) : "", "%s",
                            sets[i] != NULL ? msg : "set is NULL");
        }
    }
    int rc = sim_config_resolve(&p->cfg, &p->sc, msg, sizeof msg);
    if (rc == 0) {
        rc = sim_config_check(&p->cfg, &p->sc, msg, sizeof msg);
    }
    return rc < 0 ? dhi_fail(diag, rc, "", "%s", msg) : 0;
}

int dh_plant_create(const char *preset, const char *const *sets, size_t n_sets, dh_plant **out, dh_diag *diag)
{
    dhi_diag_clear(diag);
    if (out == NULL || (n_sets > 0 && sets == NULL)) {
        return dhi_fail(diag, -EINVAL, "", "dh_plant_create: NULL argument");
    }
    *out = NULL;
    dh_plant *p = calloc(1, sizeof *p);
    if (p == NULL) {
        return dhi_fail(diag, -ENOMEM, "", "out of memory");
    }
    int rc = configure(p, preset != NULL ? preset : "seed-lab", sets, n_sets, diag);
    plant_diag pd;
    if (rc == 0 && (rc = plant_create(&p->sc.plant, p->sc.dt_s, &p->plant, &pd)) < 0) {
        char msg[400];
        plant_diag_format(&pd, msg, sizeof msg);
        (void)dhi_fail(diag, rc, plant_param_key(pd.param), "%s", msg);
    }
    if (rc < 0) {
        dh_plant_free(p);
        return rc;
    }
    if (p->sc.drive.source != DRIVE_TRACE) {
        (void)drive_init(&p->drive, &p->sc.drive); /* checked by sim_config_check */
    }
    drive_params sp = p->sc.drive;
    sp.source = DRIVE_SPEED;
    p->speed_ok = drive_init(&p->speed, &sp) == 0;
    p->u = (plant_input)PLANT_INPUT_INIT;
    p->u.wob_n = p->sc.wob_n;
    p->u.friction_scale = p->sc.friction_scale;
    *out = p;
    return 0;
}

void dh_plant_free(dh_plant *p)
{
    if (p != NULL) {
        plant_free(p->plant);
        free(p);
    }
}

/* dt_s, or sim.dt for 0; -EINVAL for a NULL plant or a step not > 0. */
static int step_dt(const dh_plant *p, double *dt_s)
{
    if (p == NULL || !(*dt_s >= 0.0)) {
        return -EINVAL;
    }
    if (!(*dt_s > 0.0)) {
        *dt_s = p->sc.dt_s;
    }
    return 0;
}

int dh_plant_step(dh_plant *p, double torque_nm, double dt_s)
{
    if (step_dt(p, &dt_s) < 0) {
        return -EINVAL;
    }
    p->u.torque_fn = NULL;
    p->u.torque_ctx = NULL;
    p->u.torque_motor_nm = torque_nm;
    return plant_step(p->plant, &p->u, dt_s);
}

/* batch_run's step: the drive sets the input from the state at the step's start. */
static int drive_step(dh_plant *p, drive *d, double dt_s)
{
    const plant_outputs *y = plant_outputs_get(p->plant);
    drive_apply(d, y->t_s, y->omega_top_rad_s, dt_s, &p->u);
    return plant_step(p->plant, &p->u, dt_s);
}

int dh_plant_step_speed(dh_plant *p, double speed_rpm, double dt_s)
{
    if (step_dt(p, &dt_s) < 0 || !p->speed_ok || isnan(speed_rpm)) {
        return -EINVAL;
    }
    if (p->sc.plant.model == PLANT_RGD2DOF && fabs(speed_rpm - p->sc.drive.speed_rpm) > 0.0) {
        return -EINVAL; /* its top turns at the imposed drive.speed_rpm (plant.omega_top) */
    }
    p->speed.prm.speed_rpm = speed_rpm;
    return drive_step(p, &p->speed, dt_s);
}

int dh_plant_step_drive(dh_plant *p, double dt_s)
{
    if (step_dt(p, &dt_s) < 0) {
        return -EINVAL;
    }
    if (p->sc.drive.source == DRIVE_TRACE) {
        return -ENOTSUP;
    }
    return drive_step(p, &p->drive, dt_s);
}

int dh_plant_outputs(const dh_plant *p, dh_outputs *out)
{
    if (p == NULL || out == NULL) {
        return -EINVAL;
    }
    const plant_outputs *y = plant_outputs_get(p->plant);
    *out = (dh_outputs){y->t_s,
                        y->phi_top_rad,
                        y->phi_bit_rad,
                        y->omega_top_rad_s,
                        y->omega_bit_rad_s,
                        y->torque_motor_nm,
                        y->torque_string_nm,
                        y->torque_bit_nm,
                        y->wob_n,
                        stuck_below(y->omega_bit_rad_s, p->sc.stuck_speed_rad_s) ? 1 : 0,
                        y->depth_m,
                        y->rop_m_s,
                        batch_hooked(&p->sc) ? y->hook_load_n : (double)NAN};
    return 0;
}

int dh_plant_energy(const dh_plant *p, dh_energy *out)
{
    if (p == NULL || out == NULL) {
        return -EINVAL;
    }
    const plant_energy e = plant_energy_get(p->plant);
    *out = (dh_energy){e.stored_j, e.work_in_j, e.dissipated_j, e.numerical_j, e.axial_work_j};
    return 0;
}

int dh_plant_runtime_key(const dh_plant *p, const char *key)
{
    return p != NULL && control_runtime_key(p->sc.plant.model, key);
}

int dh_plant_set(dh_plant *p, const char *key, const char *value, dh_diag *diag)
{
    dhi_diag_clear(diag);
    if (p == NULL || key == NULL || value == NULL) {
        return dhi_fail(diag, -EINVAL, key, "dh_plant_set: NULL argument");
    }
    char msg[512];
    control_set s;
    int rc = control_parse_set(&p->cfg, p->sc.plant.model, &p->scratch, key, value, &s, msg, sizeof msg);
    if (rc < 0) {
        return dhi_fail(diag, rc, key, "%s", msg);
    }
    plant_diag pd;
    if (s.kind == CONTROL_SET_PLANT && (rc = plant_set_param(p->plant, s.param, s.value, &pd)) < 0) {
        plant_diag_format(&pd, msg, sizeof msg);
        return dhi_fail(diag, rc, key, "%s", msg);
    }
    if (s.kind == CONTROL_SET_WOB) {
        p->u.wob_n = s.value;
    } else if (s.kind == CONTROL_SET_FRICTION_SCALE) {
        p->u.friction_scale = s.value;
    }
    const config_key *k = config_find(&p->cfg, key);              /* found by control_parse_set */
    memcpy((char *)&p->sc + k->offset, &s.value, sizeof s.value); /* what dh_plant_get reports */
    return 0;
}

int dh_plant_get(const dh_plant *p, const char *key, char *buf, size_t size)
{
    if (p == NULL || key == NULL || buf == NULL) {
        return -EINVAL;
    }
    for (size_t i = 0; i < config_key_count(&p->cfg); i++) {
        if (strcmp(config_key_at(&p->cfg, i)->name, key) == 0) {
            char text[600];
            config_format(&p->cfg, i, text, sizeof text);
            if (strlen(text) >= size) {
                return -ERANGE;
            }
            memcpy(buf, text, strlen(text) + 1u);
            return 0;
        }
    }
    return -ENOENT;
}

/* The I/O map `drillhil run` binds on db: the period and the send schedule. */
static int schedule(const dh_plant *p, const dbc_db *db, double *period_s, unsigned *every, size_t cap, dh_diag *diag)
{
    if (cap < db->n_messages) {
        return dhi_fail(diag, -ERANGE, "", "dh_plant_schedule: room for %zu of %zu messages", cap, db->n_messages);
    }
    iomap_config ic;
    hil_iomap_config(&p->hc, &ic);
    static const iomap zero;
    iomap m = zero;
    char msg[400];
    const int rc = iomap_init(&m, db, &ic, p->hc.cmd_period_s, msg, sizeof msg);
    if (rc < 0) {
        return dhi_fail(diag, rc, "", "%s", msg);
    }
    *period_s = m.period_s;
    for (size_t i = 0; i < db->n_messages; i++) {
        every[i] = 0;
        for (size_t t = 0; t < m.n_tx; t++) {
            every[i] = m.tx[t].msg == &db->messages[i] ? m.tx[t].every_periods : every[i];
        }
    }
    return 0;
}

int dh_plant_schedule(const dh_plant *p, const dh_dbc *db, double *period_s, unsigned *every, size_t cap, dh_diag *diag)
{
    dhi_diag_clear(diag);
    if (p == NULL || period_s == NULL || every == NULL) {
        return dhi_fail(diag, -EINVAL, "", "dh_plant_schedule: NULL argument");
    }
    dh_dbc *own = NULL;
    if (db == NULL) {
        const int rc = dh_dbc_load(NULL, 0, &own, diag);
        if (rc < 0) {
            return rc;
        }
        db = own;
    }
    const int rc = schedule(p, &db->db, period_s, every, cap, diag);
    dh_dbc_free(own);
    return rc;
}
