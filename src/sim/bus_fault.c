/* bus_fault.c - see bus_fault.h. */
#include "sim/bus_fault.h"

#include <errno.h>
#include <linux/can/error.h>
#include <math.h>
#include <string.h>

#define EPS_S 1e-9
#define LINE_SLOTS (BF_MAX_DELAY_PERIODS + 1u)
#define KEEP_MAX BF_MAX_PERIOD_FRAMES
#define RNG_SALT 0xD1B54A32D192ED03ull /* the second generator's seed from the first's */

static const char *const kind_names[BF_KIND_COUNT] = {
    "silence", "drop", "corrupt",        "delay",         "duplicate",    "reorder", "error_frames",
    "bus_off", "mute", "encoder_frozen", "encoder_noise", "encoder_loss", "rx_loss",
};

bf_config bf_config_of(uint32_t fb_id, double period_s, uint64_t seed)
{
    bf_config c = {.fb_id = fb_id, .mute_id = UINT32_MAX, .period_s = period_s, .seed = seed};
    for (size_t i = 0; i < BF_RX_LOSS_IDS; i++) {
        c.rx_loss_id[i] = UINT32_MAX;
    }
    return c;
}

int bf_init(bus_fault *f, const bf_config *cfg)
{
    if (!(cfg->period_s > 0.0) || !isfinite(cfg->period_s)) {
        return -EINVAL;
    }
    memset(f, 0, sizeof *f);
    f->cfg = *cfg;
    f->rng_drop = cfg->seed;
    f->rng = cfg->seed ^ RNG_SALT;
    return 0;
}

const char *bf_kind_name(bf_kind k)
{
    return (unsigned)k < BF_KIND_COUNT ? kind_names[k] : "?";
}

/* xorshift64*: uniform in [0, 1). The drop generator is the one drillhil test always had. */
static double uniform(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 0x2545F4914F6CDD1Dull) >> 11) * 0x1.0p-53;
}

/* A standard normal (Box-Muller, two at a time). */
static double normal(bus_fault *f)
{
    if (f->have_spare) {
        f->have_spare = false;
        return f->spare;
    }
    const double u1 = 1.0 - uniform(&f->rng); /* (0, 1]: log is finite */
    const double u2 = uniform(&f->rng);
    const double r = sqrt(-2.0 * log(u1));
    f->spare = r * sin(2.0 * 3.14159265358979323846 * u2);
    f->have_spare = true;
    return r * cos(2.0 * 3.14159265358979323846 * u2);
}

static bool in_force(const bus_fault *f, bf_kind k, double t_s)
{
    const bf_window *w = &f->w[k];
    return w->on && t_s > w->from_s - EPS_S && t_s < w->to_s - EPS_S;
}

/* What the kind's value must be: probabilities in [0, 1], counts >= 1, the rest >= 0. */
static bool value_ok(const bf_request *r)
{
    const double v = r->value;
    switch (r->kind) {
    case BF_DROP:
    case BF_DUPLICATE:
    case BF_REORDER:
        return v >= 0.0 && v <= 1.0;
    case BF_CORRUPT:
    case BF_ERROR_FRAMES:
        return v >= 1.0 && v <= 1e9;
    case BF_DELAY:
        return v > 0.0 && isfinite(v);
    case BF_ENCODER_NOISE:
        return v >= 0.0 && isfinite(v);
    case BF_SILENCE:
    case BF_BUS_OFF:
    case BF_MUTE:
    case BF_ENCODER_FROZEN:
    case BF_ENCODER_LOSS:
    case BF_RX_LOSS:
    case BF_KIND_COUNT:
        break;
    }
    return true;
}

int bf_start(bus_fault *f, const bf_request *r, double at_s)
{
    if ((unsigned)r->kind >= BF_KIND_COUNT || !value_ok(r) || !(r->for_s > 0.0)) {
        return -EINVAL;
    }
    if (r->kind == BF_ERROR_FRAMES && r->state != CAN_SOCKET_STATE_WARNING && r->state != CAN_SOCKET_STATE_PASSIVE &&
        r->state != CAN_SOCKET_STATE_BUS_OFF) {
        return -EINVAL;
    }
    const long periods = r->kind == BF_DELAY ? lround(r->value / f->cfg.period_s) : 0;
    if (r->kind == BF_DELAY && (periods < 1 || periods > (long)BF_MAX_DELAY_PERIODS)) {
        return -ERANGE;
    }
    if (r->kind == BF_SILENCE || r->kind == BF_DROP || r->kind == BF_CORRUPT) {
        f->w[BF_DROP].on = false; /* a fault event ends the drops of the one before */
    }
    f->w[r->kind] = (bf_window){true, at_s, at_s + r->for_s, r->value};
    if (r->kind == BF_CORRUPT) {
        f->corrupt_left = (long)r->value;
    } else if (r->kind == BF_ERROR_FRAMES) {
        f->error_left = (long)r->value;
        f->error_state = r->state;
    } else if (r->kind == BF_DELAY) {
        f->delay_periods = (unsigned)periods;
    } else if (r->kind == BF_ENCODER_FROZEN) {
        f->frozen_set = false;
    }
    return 0;
}

int bf_count(bus_fault *f, uint32_t id, bool extended, long n, bool corrupt)
{
    if (n < 1) {
        return -EINVAL;
    }
    size_t slot = BF_MAX_COUNTED;
    for (size_t i = 0; i < BF_MAX_COUNTED; i++) {
        const bf_counted *c = &f->counted[i];
        const bool same = c->left > 0 && c->id == id && c->extended == extended && c->corrupt == corrupt;
        slot = same || (c->left <= 0 && slot == BF_MAX_COUNTED) ? i : slot;
    }
    if (slot == BF_MAX_COUNTED) {
        return -ENOSPC;
    }
    f->counted[slot] = (bf_counted){id, extended, corrupt, n};
    return 0;
}

/* The counted faults on m: false when one drops it; a corruption inverts its byte 0. */
static bool counted_pass(bus_fault *f, can_msg *m)
{
    if ((m->flags & CAN_MSG_ERR) != 0) {
        return true;
    }
    bool send = true;
    for (size_t k = 0; k < BF_MAX_COUNTED; k++) {
        bf_counted *c = &f->counted[k];
        if (c->left > 0 && c->id == m->id && c->extended == ((m->flags & CAN_MSG_EXT) != 0)) {
            c->left--;
            send = send && c->corrupt;
            m->data[0] ^= c->corrupt ? 0xFFu : 0x00u;
            f->n.dropped += c->corrupt ? 0u : 1u;
            f->n.corrupted += c->corrupt ? 1u : 0u;
        }
    }
    return send;
}

bool bf_deaf(const bus_fault *f, double t_s)
{
    return in_force(f, BF_BUS_OFF, t_s);
}

bool bf_lost_rx(bus_fault *f, double t_s, const can_msg *m)
{
    if (!in_force(f, BF_RX_LOSS, t_s) || (m->flags & (CAN_MSG_ERR | CAN_MSG_EXT)) != 0) {
        return false;
    }
    for (unsigned i = 0; i < BF_RX_LOSS_IDS; i++) {
        if (m->id == f->cfg.rx_loss_id[i]) {
            f->n.rx_lost++;
            return true;
        }
    }
    return false;
}

void bf_report(bus_fault *f, loop_report *r)
{
    const double t = r->t_s;
    if (in_force(f, BF_ENCODER_FROZEN, t)) {
        if (!f->frozen_set) {
            f->frozen_set = true;
            f->frozen_rad_s = r->meas_speed_rad_s;
        }
        r->meas_speed_rad_s = f->frozen_rad_s;
    }
    if (in_force(f, BF_ENCODER_NOISE, t)) {
        r->meas_speed_rad_s += f->w[BF_ENCODER_NOISE].value * normal(f);
    }
    if (in_force(f, BF_ENCODER_LOSS, t)) {
        r->meas_speed_rad_s = 0.0;
        r->fb_status = LOOP_FB_ENCODER_FAULT;
    }
}

/* An error frame of the controller state s, with that state's error counters. */
static can_msg error_frame(can_socket_bus_state s)
{
    can_msg m = {.id = CAN_ERR_CRTL | CAN_ERR_CNT, .len = CAN_ERR_DLC, .flags = CAN_MSG_ERR};
    uint8_t count = CAN_ERROR_WARNING_THRESHOLD;
    if (s == CAN_SOCKET_STATE_BUS_OFF) {
        m.id = CAN_ERR_BUSOFF | CAN_ERR_CNT;
        count = 255u;
    } else if (s == CAN_SOCKET_STATE_PASSIVE) {
        m.data[1] = CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_PASSIVE;
        count = CAN_ERROR_PASSIVE_THRESHOLD;
    } else {
        m.data[1] = CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_WARNING;
    }
    m.data[6] = count;
    m.data[7] = count;
    return m;
}

static void put(bus_fault *f, size_t *n, const can_msg *m)
{
    if (*n < BF_MAX_OUT) {
        f->out[(*n)++] = *m;
    } else {
        f->n.lost++;
    }
}

static void keep_put(bus_fault *f, can_msg *keep, size_t *k, const can_msg *m)
{
    if (*k < KEEP_MAX) {
        keep[(*k)++] = *m;
    } else {
        f->n.lost++;
    }
}

/* One frame of the period through the counted faults, mute, drop, corrupt, reorder and duplicate
 * into keep[]. */
static void one_frame(bus_fault *f, double t, const can_msg *in, can_msg *keep, size_t *k)
{
    can_msg m = *in;
    if (!counted_pass(f, &m)) {
        return;
    }
    const bool fb = m.id == f->cfg.fb_id && (m.flags & (CAN_MSG_ERR | CAN_MSG_EXT)) == 0;
    if (in_force(f, BF_MUTE, t) && m.id == f->cfg.mute_id && (m.flags & (CAN_MSG_ERR | CAN_MSG_EXT)) == 0) {
        f->n.muted++;
        return;
    }
    if (!fb) {
        keep_put(f, keep, k, &m);
        return;
    }
    if (in_force(f, BF_DROP, t) && f->w[BF_DROP].value > 0.0 && uniform(&f->rng_drop) < f->w[BF_DROP].value) {
        f->n.dropped++;
        return;
    }
    if (f->corrupt_left > 0) {
        f->corrupt_left--;
        f->n.corrupted++;
        m.data[0] ^= 0xFFu; /* the E2E CRC byte of TD_FB */
    }
    const bool hold = in_force(f, BF_REORDER, t) && uniform(&f->rng) < f->w[BF_REORDER].value;
    if (f->have_held && !hold) {
        keep_put(f, keep, k, &m); /* the newer one first, then the one held back */
        m = f->held;
        f->have_held = false;
        f->n.reordered++;
    } else if (!f->have_held && hold) {
        f->held = m;
        f->have_held = true;
        return;
    }
    keep_put(f, keep, k, &m);
    if (in_force(f, BF_DUPLICATE, t) && uniform(&f->rng) < f->w[BF_DUPLICATE].value) {
        keep_put(f, keep, k, &m);
        f->n.duplicated++;
    }
}

/* The delay line: this period's kept frames in, the due ones (all of them once the delay is
 * over) out. */
static void delay_line(bus_fault *f, double t, const can_msg *keep, size_t k, size_t *n)
{
    const bool delaying = in_force(f, BF_DELAY, t);
    if (delaying) {
        const unsigned slot = (f->head + f->delay_periods) % LINE_SLOTS;
        for (size_t i = 0; i < k && f->line_n[slot] < KEEP_MAX; i++) {
            f->line[slot][f->line_n[slot]++] = keep[i];
            f->n.delayed++;
        }
    }
    for (unsigned s = 0; s < (delaying ? 1u : LINE_SLOTS); s++) {
        const unsigned slot = (f->head + s) % LINE_SLOTS;
        for (size_t i = 0; i < f->line_n[slot]; i++) {
            put(f, n, &f->line[slot][i]);
        }
        f->line_n[slot] = 0;
    }
    f->head = (f->head + 1u) % LINE_SLOTS;
    for (size_t i = 0; !delaying && i < k; i++) {
        put(f, n, &keep[i]);
    }
}

/* Off the bus or silent: what was held is lost. */
static void held_lost(bus_fault *f)
{
    for (unsigned s = 0; s < LINE_SLOTS; s++) {
        f->n.lost += f->line_n[s];
        f->line_n[s] = 0;
    }
    f->n.lost += f->have_held ? 1u : 0u;
    f->have_held = false;
}

size_t bf_outgoing(bus_fault *f, double t_s, const can_msg *in, size_t n_in)
{
    size_t n = 0;
    if (in_force(f, BF_BUS_OFF, t_s)) {
        held_lost(f);
        f->n.deaf += n_in;
        return 0;
    }
    if (in_force(f, BF_SILENCE, t_s)) {
        held_lost(f);
    } else {
        can_msg keep[KEEP_MAX];
        size_t k = 0;
        for (size_t i = 0; i < n_in && i < FE_MAX_FRAMES; i++) {
            one_frame(f, t_s, &in[i], keep, &k);
        }
        delay_line(f, t_s, keep, k, &n);
    }
    if (f->error_left > 0) {
        f->error_left--;
        f->n.error_frames++;
        const can_msg e = error_frame(f->error_state);
        put(f, &n, &e);
    }
    return n;
}
