/* cia402.c - see cia402.h. */
#include "canopen/cia402.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "units.h"

/* Statusword bits 0-6 of each state, with voltage enabled (bit 4) where the power stage is on. */
static const uint16_t state_bits[] = {
    [CIA402_NOT_READY] = 0x0000,      [CIA402_SWITCH_ON_DISABLED] = 0x0040,
    [CIA402_READY] = 0x0031,          [CIA402_SWITCHED_ON] = 0x0033,
    [CIA402_OP_ENABLED] = 0x0037,     [CIA402_QUICK_STOP] = 0x0017,
    [CIA402_FAULT_REACTION] = 0x001F, [CIA402_FAULT] = 0x0008,
};
#define SW_REMOTE 0x0200u
#define SW_TARGET_REACHED 0x0400u
#define SW_INTERNAL_LIMIT 0x0800u
#define SW_MODE_BIT12 0x1000u
#define SW_MODE_BIT13 0x2000u
#define CW_BIT4 0x0010u /* HM: homing operation start; PP: new set-point */
#define CW_CHANGE_NOW 0x0020u
#define CW_RELATIVE 0x0040u
#define PP_KP_PER_S 5.0 /* PP: the position loop's gain, speed per position error */
#define CW_FAULT_RESET 0x0080u
#define CW_HALT 0x0100u
#define STANDSTILL_RAD_S (UNITS_PI / 30.0) /* 1 rpm: the quick stop has stopped the shaft */

static void statusword(const cia402 *d, co_objs *o)
{
    o->statusword = (uint16_t)(state_bits[d->state] | SW_REMOTE | (d->target_reached ? SW_TARGET_REACHED : 0u) |
                               (d->limited || d->plant_limited ? SW_INTERNAL_LIMIT : 0u) |
                               (d->bit12 ? SW_MODE_BIT12 : 0u) | (d->bit13 ? SW_MODE_BIT13 : 0u));
}

void cia402_init(cia402 *d, const cia402_config *cfg, co_objs *o)
{
    *d = (cia402){.cfg = *cfg, .state = CIA402_NOT_READY, .mode = o->modes_display};
    statusword(d, o);
}

/* velocity units (per s) -> rad/s (per s) */
static double to_rad_s(const cia402 *d, double v)
{
    return units_rad_s(v * d->cfg.velocity_unit_rpm);
}

static double inc_per_rev(const co_objs *o)
{
    return (double)o->encoder_increments / (double)o->encoder_revolutions;
}

/* rad/s <-> increments/s */
static double rad_s_to_inc_s(const co_objs *o, double w)
{
    return w / UNITS_TWO_PI * inc_per_rev(o);
}

static int64_t actual_position(const cia402 *d)
{
    return d->raw_position + d->home_shift;
}

/* The profile modes start from where the shaft is. */
static void profiles_from_actuals(cia402 *d, const co_objs *o)
{
    d->pp_pos = (double)actual_position(d);
    d->pp_vel = rad_s_to_inc_s(o, d->speed_rad_s);
    d->pp_target = actual_position(d);
    d->pp_moving = false;
    d->pp_buffered = false;
    d->ramp_rad_s = d->speed_rad_s;
    d->torque_pm = o->torque;
    d->window_s = 0.0;
    d->still_s = 0.0;
    d->follow_s = 0.0;
    d->pp_dt = 0.0;
    d->pp_following = false;
    d->pp_limited = false;
}

/* A new 0x6060 takes effect (and shows in 0x6061) only when the drive has that mode: an SDO
 * write is refused before, but an RPDO may carry any value, which leaves the mode in force. */
static void accept_mode(cia402 *d, co_objs *o)
{
    if (o->modes != d->mode && co_od_mode_supported(o->modes)) {
        d->mode = o->modes;
        profiles_from_actuals(d, o);
    }
    o->modes_display = d->mode;
}

static void enter_operation(cia402 *d, const co_objs *o)
{
    d->state = CIA402_OP_ENABLED;
    profiles_from_actuals(d, o);
}

static void enter_quick_stop(cia402 *d, const co_objs *o)
{
    d->ramp_rad_s = d->speed_rad_s;
    d->state = o->quick_stop_option == 0 ? CIA402_SWITCH_ON_DISABLED : CIA402_QUICK_STOP;
}

static bool powered(cia402_state s)
{
    return s == CIA402_READY || s == CIA402_SWITCHED_ON || s == CIA402_OP_ENABLED || s == CIA402_QUICK_STOP;
}

/* One controlword command (bit 7 clear) in a state that takes commands. */
static void command(cia402 *d, const co_objs *o, uint16_t cw)
{
    const cia402_state s = d->state;
    if ((cw & 0x02u) == 0) { /* disable voltage */
        d->state = powered(s) ? CIA402_SWITCH_ON_DISABLED : s;
    } else if ((cw & 0x06u) == 0x02u) { /* quick stop */
        if (s == CIA402_OP_ENABLED) {
            enter_quick_stop(d, o);
        } else if (s == CIA402_READY || s == CIA402_SWITCHED_ON) {
            d->state = CIA402_SWITCH_ON_DISABLED;
        }
    } else if (s == CIA402_QUICK_STOP) {
        /* transition 16: only the options that stay in QUICK STOP ACTIVE may resume */
        if ((cw & 0x0Fu) == 0x0Fu && o->quick_stop_option >= 5) {
            enter_operation(d, o);
        }
    } else if ((cw & 0x07u) == 0x06u) { /* shutdown */
        if (s == CIA402_SWITCH_ON_DISABLED || s == CIA402_SWITCHED_ON || s == CIA402_OP_ENABLED) {
            d->state = CIA402_READY;
        }
    } else if ((cw & 0x0Fu) == 0x07u) { /* switch on, or disable operation */
        if (s == CIA402_READY || s == CIA402_OP_ENABLED) {
            d->state = CIA402_SWITCHED_ON;
        }
    } else if ((cw & 0x0Fu) == 0x0Fu) { /* enable operation (from READY: switch on as well) */
        if (s == CIA402_SWITCHED_ON || s == CIA402_READY) {
            enter_operation(d, o);
        }
    }
}

void cia402_control(cia402 *d, co_objs *o)
{
    const uint16_t cw = o->controlword;
    const bool reset = (cw & CW_FAULT_RESET) != 0;
    const bool edge = reset && !d->reset_bit;
    d->reset_bit = reset;
    /* a new set-point / homing start written and cleared between two SYNCs still counts */
    const bool bit4 = (cw & CW_BIT4) != 0;
    d->bit4_edge = d->bit4_edge || (bit4 && !d->cw_bit4);
    d->cw_bit4 = bit4;
    accept_mode(d, o);
    switch (d->state) {
    case CIA402_NOT_READY:
        d->state = CIA402_SWITCH_ON_DISABLED; /* transition 1: self-test passed */
        break;
    case CIA402_FAULT:
        if (edge) {
            d->state = CIA402_SWITCH_ON_DISABLED;
        }
        break;
    case CIA402_FAULT_REACTION:
        break;
    case CIA402_SWITCH_ON_DISABLED:
    case CIA402_READY:
    case CIA402_SWITCHED_ON:
    case CIA402_OP_ENABLED:
    case CIA402_QUICK_STOP:
        if (!reset) {
            command(d, o, cw);
        }
        break;
    }
    statusword(d, o);
}

void cia402_fault(cia402 *d, co_objs *o)
{
    if (d->state != CIA402_FAULT && d->state != CIA402_FAULT_REACTION) {
        d->state = CIA402_FAULT_REACTION;
        d->reaction_us = 0;
    }
    statusword(d, o);
}

void cia402_quick_stop(cia402 *d, co_objs *o)
{
    if (d->state == CIA402_OP_ENABLED) {
        enter_quick_stop(d, o);
    }
    statusword(d, o);
}

void cia402_disable_voltage(cia402 *d, co_objs *o)
{
    if (powered(d->state)) {
        d->state = CIA402_SWITCH_ON_DISABLED;
    }
    statusword(d, o);
}

/* *x moved towards target by at most step (>= 0); whether it got there. */
static bool approach(double *x, double target, double step)
{
    if (fabs(target - *x) <= step) {
        *x = target;
        return true;
    }
    *x = target > *x ? *x + step : *x - step;
    return false;
}

static double clamp_torque(cia402 *d, const co_objs *o, double pm)
{
    const double max = o->max_torque;
    d->limited = pm > max || pm < -max;
    return pm > max ? max : pm < -max ? -max : pm;
}

static loop_command torque_command(const co_objs *o, double pm)
{
    return (loop_command){LOOP_MODE_TORQUE, pm * ((double)o->rated_torque / 1e6), 0.0};
}

static loop_command quick_stop_step(cia402 *d, const co_objs *o, double elapsed_s)
{
    const bool slow = o->quick_stop_option == 1 || o->quick_stop_option == 5;
    const double dec = to_rad_s(d, (double)(slow ? o->profile_decel : o->quick_stop_decel));
    /* done when the ramp is at 0 and the shaft stands still, whatever the torque limit made of the ramp */
    d->target_reached = approach(&d->ramp_rad_s, 0.0, dec * elapsed_s) && fabs(d->speed_rad_s) < STANDSTILL_RAD_S;
    if (d->target_reached && o->quick_stop_option < 5) {
        d->state = CIA402_SWITCH_ON_DISABLED; /* transition 12 */
    }
    return (loop_command){LOOP_MODE_SPEED, 0.0, d->ramp_rad_s};
}

static bool velocity_mode(int8_t mode)
{
    return mode == 1 || mode == 3 || mode == 6 || mode == 9;
}

/* Halt (controlword bit 8, as 0x605D = 1): the velocity modes ramp the speed to 0 at 0x6084, the
 * torque modes the torque to 0 at 0x6087; the drive stays in OPERATION ENABLED. */
static loop_command halt_step(cia402 *d, const co_objs *o, double elapsed_s)
{
    if (velocity_mode(d->mode)) {
        const double dec = to_rad_s(d, (double)o->profile_decel);
        d->target_reached = approach(&d->ramp_rad_s, 0.0, dec * elapsed_s) && fabs(d->speed_rad_s) < STANDSTILL_RAD_S;
        return (loop_command){LOOP_MODE_SPEED, 0.0, d->ramp_rad_s};
    }
    const double step = o->torque_slope == 0 ? HUGE_VAL : (double)o->torque_slope * elapsed_s;
    d->target_reached = approach(&d->torque_pm, 0.0, step);
    return torque_command(o, d->torque_pm);
}

static int32_t wrap_i32(int64_t v)
{
    const uint32_t u = (uint32_t)(uint64_t)v; /* an encoder counter wraps */
    return u <= (uint32_t)INT32_MAX ? (int32_t)u : (int32_t)(u - (uint32_t)INT32_MAX - 1u) + INT32_MIN;
}

/* Whether cond has held for ms: *held_s counts the plant's time it has held without a break. */
static bool held_for(double *held_s, bool cond, double elapsed_s, uint16_t ms)
{
    *held_s = cond ? *held_s + elapsed_s : 0.0;
    return cond && *held_s * 1000.0 >= (double)ms;
}

static loop_command profile_velocity_step(cia402 *d, const co_objs *o, double target_rad_s, double elapsed_s)
{
    const bool away = fabs(target_rad_s) > fabs(d->ramp_rad_s) && target_rad_s * d->ramp_rad_s >= 0.0;
    const double rate = to_rad_s(d, (double)(away ? o->profile_accel : o->profile_decel));
    approach(&d->ramp_rad_s, target_rad_s, rate * elapsed_s);
    const int64_t off = (int64_t)o->velocity - (int64_t)o->target_velocity;
    const int64_t v = o->velocity;
    d->target_reached = held_for(&d->window_s, llabs(off) <= o->velocity_window, elapsed_s, o->velocity_window_ms);
    d->bit12 = held_for(&d->still_s, llabs(v) <= o->velocity_threshold, elapsed_s, o->velocity_thresh_ms);
    return (loop_command){LOOP_MODE_SPEED, 0.0, d->ramp_rad_s};
}

/* PP: what a relative set-point adds to, as 0x60F2's relative option (bits 0-1) says */
static int64_t pp_relative_base(const cia402 *d, const co_objs *o)
{
    switch (o->pos_option & 0x3u) {
    case 1: /* the position demand value (the profile's position) */
        return llround(d->pp_pos);
    case 2: /* the position actual value */
        return actual_position(d);
    default: /* the preceding target (co_od refuses 3) */
        return d->pp_buffered ? d->pp_next : d->pp_target;
    }
}

/* PP: the set-point of bit 4's rising edge (cia402.h), within the software limits 0x607D */
static void pp_set_point(cia402 *d, const co_objs *o)
{
    const uint16_t cw = o->controlword;
    const int64_t wanted = ((cw & CW_RELATIVE) != 0 ? pp_relative_base(d, o) : 0) + o->target_position;
    const int64_t target = wanted < o->pos_limit_min ? o->pos_limit_min
        : wanted > o->pos_limit_max                  ? o->pos_limit_max
                                                     : wanted;
    d->pp_limited = target != wanted;
    if (!d->pp_moving || (cw & CW_CHANGE_NOW) != 0) {
        d->pp_target = target;
        d->pp_moving = true;
        d->pp_buffered = false;
    } else {
        d->pp_next = target;
        d->pp_buffered = true;
    }
    d->pp_acked = true;
}

/* PP: the profile one step of dt on: the speed the distance left allows at 0x6084, within 0x6081 */
static void pp_advance(cia402 *d, const co_objs *o, double dt)
{
    const double unit = d->cfg.velocity_unit_rpm / 60.0 * inc_per_rev(o); /* velocity unit -> inc/s */
    const double dist = (double)d->pp_target - d->pp_pos;
    const double dec = (double)o->profile_decel * unit;
    const double v_des = (dist >= 0.0 ? 1.0 : -1.0) *
        fmin((double)o->profile_velocity * unit, sqrt(2.0 * dec * fabs(dist)));
    const bool faster = fabs(v_des) > fabs(d->pp_vel) && v_des * d->pp_vel >= 0.0;
    approach(&d->pp_vel, v_des, (faster ? (double)o->profile_accel * unit : dec) * dt);
    const double next = d->pp_pos + d->pp_vel * dt;
    if (((double)d->pp_target - next) * dist > 0.0) {
        d->pp_pos = next;
        return;
    }
    d->pp_pos = (double)d->pp_target; /* there in this period: the buffered set-point, if any, follows */
    d->pp_vel = 0.0;
    d->pp_moving = d->pp_buffered;
    d->pp_target = d->pp_buffered ? d->pp_next : d->pp_target;
    d->pp_buffered = false;
}

static loop_command profile_position_step(cia402 *d, co_objs *o, bool edge, double dt)
{
    if (edge) {
        pp_set_point(d, o);
    }
    d->pp_acked = d->pp_acked && (o->controlword & CW_BIT4) != 0;
    if (d->pp_moving) {
        pp_advance(d, o, dt);
    }
    const int64_t actual = actual_position(d);
    const double err = d->pp_pos - (double)actual;
    d->ramp_rad_s = (d->pp_vel + PP_KP_PER_S * err) / inc_per_rev(o) * UNITS_TWO_PI;
    const bool in = !d->pp_moving && llabs(d->pp_target - actual) <= (int64_t)o->position_window;
    d->target_reached = held_for(&d->window_s, in, dt, o->position_window_ms);
    d->bit12 = d->pp_acked;
    d->bit13 = d->pp_following; /* judged on the period's actual position (cia402_actuals) */
    d->limited = d->pp_limited;
    o->position_demand = wrap_i32(llround(d->pp_pos));
    d->pp_active = true;
    d->pp_dt += dt;
    return (loop_command){LOOP_MODE_SPEED, 0.0, d->ramp_rad_s};
}

/* Homing, methods 35/37 and 0 only (co_od_homing_supported): no motion, done at the start. */
static loop_command homing_step(cia402 *d, co_objs *o, bool start, double elapsed_s)
{
    if (start) {
        if (o->homing_method != 0) {
            d->home_shift = (int64_t)o->home_offset - d->raw_position;
            o->position = wrap_i32(d->raw_position + d->home_shift);
        }
        d->homed = true;
    }
    approach(&d->ramp_rad_s, 0.0, to_rad_s(d, (double)o->profile_decel) * elapsed_s);
    d->target_reached = true; /* 0 0 1 not started, 0 1 1 attained: never in progress */
    d->bit12 = d->homed;
    return (loop_command){LOOP_MODE_SPEED, 0.0, d->ramp_rad_s};
}

static loop_command mode_step(cia402 *d, co_objs *o, double elapsed_s)
{
    const bool edge4 = d->bit4_edge; /* an edge seen outside OPERATION ENABLED is dropped (cia402_command) */
    if ((o->controlword & CW_HALT) != 0) {
        const loop_command c = halt_step(d, o, elapsed_s);
        d->pp_pos = (double)actual_position(d); /* PP resumes from where the halt left the shaft */
        d->pp_vel = rad_s_to_inc_s(o, d->ramp_rad_s);
        return c;
    }
    const double target_rad_s = to_rad_s(d, (double)o->target_velocity);
    switch (d->mode) {
    case 4: { /* profile torque */
        const double target = clamp_torque(d, o, o->target_torque);
        const double step = o->torque_slope == 0 ? HUGE_VAL : (double)o->torque_slope * elapsed_s;
        d->target_reached = approach(&d->torque_pm, target, step);
        return torque_command(o, d->torque_pm);
    }
    case 9: /* cyclic synchronous velocity */
        d->ramp_rad_s = target_rad_s;
        return (loop_command){LOOP_MODE_SPEED, 0.0, target_rad_s};
    case 3:
        return profile_velocity_step(d, o, target_rad_s, elapsed_s);
    case 1:
        return profile_position_step(d, o, edge4, elapsed_s);
    case 6:
        return homing_step(d, o, edge4, elapsed_s);
    default: /* 10, cyclic synchronous torque (accept_mode lets no other mode in) */
        d->torque_pm = clamp_torque(d, o, o->target_torque);
        return torque_command(o, d->torque_pm);
    }
}

loop_command cia402_command(cia402 *d, co_objs *o, double elapsed_s)
{
    loop_command c = {LOOP_MODE_COAST, 0.0, 0.0};
    accept_mode(d, o);
    d->limited = false;
    d->target_reached = false;
    d->bit12 = false;
    d->bit13 = false;
    d->pp_active = false;
    switch (d->state) {
    case CIA402_OP_ENABLED:
        c = mode_step(d, o, elapsed_s);
        break;
    case CIA402_QUICK_STOP:
        c = quick_stop_step(d, o, elapsed_s);
        break;
    case CIA402_NOT_READY:
    case CIA402_SWITCH_ON_DISABLED:
    case CIA402_READY:
    case CIA402_SWITCHED_ON:
    case CIA402_FAULT_REACTION: /* the reaction is to coast */
    case CIA402_FAULT:
        break;
    }
    d->bit4_edge = false;
    statusword(d, o);
    return c;
}

static int64_t clamp_round(double v, double lo, double hi)
{
    return (int64_t)llround(v > hi ? hi : v < lo ? lo : v);
}

/* PP: 0x60F4 from the period's actual position and bit 13 (beyond 0x6065 for 0x6066 ms; 0x6065 =
 * 0xFFFFFFFF switches the check off); outside PP the demand is the actual position. */
static void pp_following(cia402 *d, co_objs *o)
{
    if (!d->pp_active) {
        o->position_demand = o->position;
        o->following_error = 0;
        return;
    }
    const int64_t err = llround(d->pp_pos) - actual_position(d);
    o->following_error = (int32_t)(err > INT32_MAX ? INT32_MAX : err < INT32_MIN ? INT32_MIN : err);
    const bool lagging = o->following_window != UINT32_MAX && llabs(err) > (int64_t)o->following_window;
    d->pp_following = held_for(&d->follow_s, lagging, d->pp_dt, o->following_ms);
    d->pp_dt = 0.0;
    d->bit13 = d->pp_following;
}

void cia402_actuals(cia402 *d, co_objs *o, const loop_report *r)
{
    d->speed_rad_s = r->meas_speed_rad_s;
    o->velocity = (int32_t)clamp_round(units_rpm(r->meas_speed_rad_s) / d->cfg.velocity_unit_rpm, INT32_MIN, INT32_MAX);
    const double rated_nm = (double)o->rated_torque / 1000.0;
    const double pm = rated_nm > 0.0 ? r->torque_motor_nm * 1000.0 / rated_nm : 0.0;
    o->torque = (int16_t)clamp_round(pm, INT16_MIN, INT16_MAX);
    const double revs = (double)r->top_revolutions + r->top_angle_rad / UNITS_TWO_PI;
    const double inc = (double)o->encoder_increments / (double)o->encoder_revolutions;
    /* bounded so that the home shift (a difference of such counts and an I32) cannot overflow */
    d->raw_position = clamp_round(revs * inc, -4.0e18, 4.0e18);
    o->position = wrap_i32(d->raw_position + d->home_shift);
    d->plant_limited = r->fb_status == LOOP_FB_LIMITED;
    pp_following(d, o);
    statusword(d, o);
}

static void reaction_done(cia402 *d, co_objs *o)
{
    if (d->state == CIA402_FAULT_REACTION) {
        d->state = CIA402_FAULT;
        statusword(d, o);
    }
}

void cia402_period_end(cia402 *d, co_objs *o)
{
    reaction_done(d, o);
}

void cia402_wall(cia402 *d, co_objs *o, uint32_t dt_us, uint32_t period_us)
{
    if (d->state != CIA402_FAULT_REACTION) {
        return;
    }
    d->reaction_us = dt_us > UINT32_MAX - d->reaction_us ? UINT32_MAX : d->reaction_us + dt_us;
    if (d->reaction_us >= period_us) {
        reaction_done(d, o);
    }
}

bool cia402_in_fault(const cia402 *d)
{
    return d->state == CIA402_FAULT || d->state == CIA402_FAULT_REACTION;
}
