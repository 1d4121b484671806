/* fault_spec.c - see fault_spec.h. */
#include "run/fault_spec.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config/config.h"
#include "units.h"

#define DAY_S 86400.0
#define BIG 1e12
#define BIT_FOR FS_KIND_COUNT /* the given bits: the kinds at their value, then for, error_state */
#define BIT_STATE (FS_KIND_COUNT + 1)

static const char *const state_choices[] = {"warning", "passive", "bus-off", NULL};
static const char *const yes_choices[] = {"yes", NULL};

/* What each kind takes and does: its key, bounds, whether `for` applies, its action. */
typedef struct {
    const char *key;
    config_type type;
    double lo, hi;
    unsigned flags;
    bool takes_for, takes_ramp;
    fs_target target;
    int what; /* bf_kind, or plant_param */
} kind_row;

/* clang-format off */
static const kind_row kinds[FS_KIND_COUNT] = {
    [FS_NONE] = {"", CONFIG_DOUBLE, 0, 0, 0, false, false, FS_ON_BUS, 0},
    [FS_DELAY] = {"delay", CONFIG_DOUBLE, 0.0, 0.5, CONFIG_MIN_OPEN, true, false, FS_ON_BUS, BF_DELAY},
    [FS_DUPLICATE] = {"duplicate", CONFIG_DOUBLE, 0.0, 1.0, 0, true, false, FS_ON_BUS, BF_DUPLICATE},
    [FS_REORDER] = {"reorder", CONFIG_DOUBLE, 0.0, 1.0, 0, true, false, FS_ON_BUS, BF_REORDER},
    [FS_ERROR_FRAMES] = {"error_frames", CONFIG_DOUBLE, 1.0, 1e6, 0, false, false, FS_ON_BUS, BF_ERROR_FRAMES},
    [FS_BUS_OFF] = {"bus_off", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_BUS, BF_BUS_OFF},
    [FS_SENSOR_DROPOUT] = {"sensor_dropout", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_BUS,
                           BF_MUTE},
    [FS_ENCODER_FROZEN] = {"encoder_frozen", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_BUS,
                           BF_ENCODER_FROZEN},
    [FS_ENCODER_NOISE] = {"encoder_noise", CONFIG_DOUBLE, 0.0, 1e4, 0, true, false, FS_ON_BUS, BF_ENCODER_NOISE},
    [FS_ENCODER_LOSS] = {"encoder_loss", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_BUS,
                         BF_ENCODER_LOSS},
    [FS_TORQUE_LIMIT] = {"torque_limit", CONFIG_DOUBLE, 0.0, BIG, 0, true, false, FS_ON_PLANT,
                         PLANT_PARAM_TORQUE_LIMIT},
    [FS_DERATE] = {"derate", CONFIG_DOUBLE, 0.0, BIG, 0, true, true, FS_ON_PLANT, PLANT_PARAM_TORQUE_LIMIT},
    [FS_VFD_TRIP] = {"vfd_trip", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_PLANT,
                     PLANT_PARAM_TORQUE_LIMIT},
    [FS_FORMATION] = {"formation", CONFIG_DOUBLE, 0.0, 1e3, 0, true, true, FS_ON_FRICTION, 0},
    [FS_BIT_STUCK] = {"bit_stuck", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_FRICTION, 0},
    [FS_PACK_OFF] = {"pack_off", CONFIG_DOUBLE, 0.0, 1e3, 0, true, false, FS_ON_PLANT, PLANT_PARAM_PACK_OFF},
    [FS_TWIST_OFF] = {"twist_off", CONFIG_DOUBLE, 0.0, BIG, 0, false, false, FS_ON_PLANT, PLANT_PARAM_PART_DEPTH},
    [FS_HEARTBEAT_STOP] = {"heartbeat_stop", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_BUS,
                           BF_MUTE},
    [FS_RPDO_LOSS] = {"rpdo_loss", CONFIG_DOUBLE, 0.0, DAY_S, CONFIG_MIN_OPEN, false, false, FS_ON_BUS, BF_RX_LOSS},
    [FS_EMCY] = {"emcy", CONFIG_DOUBLE, 0x1000, 0xFFFF, 0, false, false, FS_ON_PROTOCOL, FE_FAULT_EMCY},
    [FS_NODE_RESET] = {"node_reset", CONFIG_ENUM, 0, 0, 0, false, false, FS_ON_PROTOCOL, FE_FAULT_RESET},
};
/* clang-format on */

const char *fs_kind_name(fs_kind k)
{
    return (unsigned)k < FS_KIND_COUNT ? kinds[k].key : "";
}

const char *fs_kind_list(void)
{
    return "delay, duplicate, reorder, error_frames, bus_off, sensor_dropout, encoder_frozen, encoder_noise, "
           "encoder_loss, torque_limit, derate, vfd_trip, formation, bit_stuck, pack_off, twist_off, "
           "heartbeat_stop, rpdo_loss, emcy, node_reset";
}

/* The key row of name: a kind's (into arg), for, error_state; *bit its given bit. */
static bool key_of(const char *name, config_key *k, unsigned *bit)
{
    memset(k, 0, sizeof *k);
    k->name = name;
    k->unit = "";
    k->doc = "";
    if (strcmp(name, "for") == 0) {
        k->type = CONFIG_DOUBLE;
        k->offset = offsetof(fs_event, for_s);
        k->max = DAY_S;
        k->flags = CONFIG_MIN_OPEN;
        *bit = BIT_FOR;
        return true;
    }
    if (strcmp(name, "error_state") == 0) {
        k->type = CONFIG_ENUM;
        k->offset = offsetof(fs_event, error_state);
        k->choices = state_choices;
        *bit = BIT_STATE;
        return true;
    }
    for (unsigned i = 1; i < FS_KIND_COUNT; i++) {
        if (strcmp(name, kinds[i].key) == 0) {
            k->type = kinds[i].type;
            k->offset = kinds[i].type == CONFIG_ENUM ? offsetof(fs_event, yes) : offsetof(fs_event, arg);
            k->choices = kinds[i].type == CONFIG_ENUM ? yes_choices : NULL;
            k->min = kinds[i].lo;
            k->max = kinds[i].hi;
            k->flags = kinds[i].flags;
            *bit = i;
            return true;
        }
    }
    return false;
}

int fs_key(fs_event *e, const char *name, const char *value, char *why, size_t len)
{
    config_key k;
    unsigned bit;
    if (!key_of(name, &k, &bit)) {
        return 0;
    }
    if ((e->given & (1u << bit)) != 0) {
        snprintf(why, len, "%s given twice", name);
        return -EINVAL;
    }
    if (bit < FS_KIND_COUNT && fs_kinds_given(e) > 0) {
        snprintf(why, len, "%s: the event has a fault already (one action per event)", name);
        return -EINVAL;
    }
    char msg[200];
    const int rc = config_parse(&k, e, value, msg, sizeof msg);
    if (rc < 0) {
        snprintf(why, len, "%s: %s", name, msg);
        return rc;
    }
    e->given |= 1u << bit;
    return 1;
}

unsigned fs_kinds_given(const fs_event *e)
{
    unsigned n = 0;
    for (unsigned i = 1; i < FS_KIND_COUNT; i++) {
        n += (e->given >> i) & 1u;
    }
    return n;
}

int fs_check(fs_event *e, bool ramp, bool timed, char *why, size_t len)
{
    e->kind = FS_NONE;
    for (unsigned i = 1; i < FS_KIND_COUNT; i++) {
        if ((e->given & (1u << i)) != 0) {
            e->kind = (fs_kind)i;
        }
    }
    const kind_row *r = &kinds[e->kind];
    const bool has_for = (e->given & (1u << BIT_FOR)) != 0, has_state = (e->given & (1u << BIT_STATE)) != 0;
    if (!has_for) {
        e->for_s = HUGE_VAL;
    } else if (!r->takes_for && !(timed && e->kind == FS_NONE)) {
        snprintf(why, len,
                 "for = S goes with drop, delay, duplicate, reorder, encoder_noise, torque_limit, derate, "
                 "formation or pack_off (the other faults take their length as their value)");
        return -EINVAL;
    }
    if (has_state && e->kind != FS_ERROR_FRAMES) {
        snprintf(why, len, "error_state goes with error_frames only");
        return -EINVAL;
    }
    if (!has_state) {
        e->error_state = 1;
    }
    if (e->kind == FS_EMCY && fabs(e->arg - floor(e->arg)) > 0.0) {
        snprintf(why, len, "emcy = %g: an error code is a whole number (0x1000..0xFFFF, e.g. 0x4310)", e->arg);
        return -EINVAL;
    }
    if (ramp && e->kind != FS_NONE && !r->takes_ramp) {
        snprintf(why, len, "ramp goes with set, derate and formation only");
        return -EINVAL;
    }
    return 0;
}

/* "a, b" of the models that have the run-time capability caps. */
static void models_with(unsigned caps, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int m = 0; m < PLANT_MODEL_COUNT && used < len; m++) {
        if (plant_model_has((plant_model)m, caps)) {
            const int w = snprintf(buf + used, len - used, "%s%s", used > 0 ? ", " : "",
                                   plant_model_name((plant_model)m));
            used += w > 0 ? (size_t)w : 0u;
        }
    }
}

static bool canopen_only(fs_kind k)
{
    return k == FS_HEARTBEAT_STOP || k == FS_RPDO_LOSS || k == FS_EMCY || k == FS_NODE_RESET;
}

int fs_resolve(const fs_event *e, plant_model m, bool canopen, char *why, size_t len)
{
    const kind_row *r = &kinds[e->kind];
    if (canopen_only(e->kind) && !canopen) {
        snprintf(why, len, "%s: a CANopen fault: the scenario needs protocol = cia402 ([scenario])", r->key);
        return -EINVAL;
    }
    if (e->kind == FS_SENSOR_DROPOUT && canopen) {
        snprintf(why, len, "sensor_dropout: BIT_STATE is not on a CANopen bus (protocol = cia402)");
        return -EINVAL;
    }
    if (e->kind == FS_NONE || r->target != FS_ON_PLANT || plant_param_runtime(m, (plant_param)r->what)) {
        return 0;
    }
    char names[160];
    models_with(plant_param_info_get((plant_param)r->what)->runtime, names, sizeof names);
    snprintf(why, len, "%s: the %s model cannot do it (%s during a run: %s; plant.model = ...)", r->key,
             plant_model_name(m), plant_param_key((plant_param)r->what), names);
    return -EINVAL;
}

static const can_socket_bus_state states[] = {CAN_SOCKET_STATE_WARNING, CAN_SOCKET_STATE_PASSIVE,
                                              CAN_SOCKET_STATE_BUS_OFF};

fs_action fs_action_of(const fs_event *e)
{
    const kind_row *r = &kinds[e->kind];
    fs_action a = {.target = r->target, .param = PLANT_PARAM_NONE, .value = e->arg, .for_s = e->for_s};
    if (r->target == FS_ON_BUS) {
        const bool timed = !r->takes_for && e->kind != FS_ERROR_FRAMES; /* the value is the length */
        a.bus = (bf_request){(bf_kind)r->what, e->arg, timed ? e->arg : e->for_s, states[e->error_state]};
        if (e->kind == FS_ENCODER_NOISE) {
            a.bus.value = units_rad_s(e->arg);
        }
        return a;
    }
    if (r->target == FS_ON_PROTOCOL) {
        a.node = (fe_fault){(fe_fault_kind)r->what, (uint16_t)e->arg};
        return a;
    }
    a.param = r->target == FS_ON_PLANT ? (plant_param)r->what : PLANT_PARAM_NONE;
    a.from_load = e->kind == FS_DERATE;
    if (e->kind == FS_VFD_TRIP || e->kind == FS_BIT_STUCK) {
        a.value = e->kind == FS_VFD_TRIP ? 0.0 : FS_STUCK_FACTOR;
        a.for_s = e->arg;
    }
    return a;
}
